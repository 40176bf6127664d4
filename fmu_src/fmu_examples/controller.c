/* Altitude controller of the closed-loop example: a commanded profile (take off at takeoff_time, climb at
 * climb_rate to target_altitude, hold it for hold_time, descend at descent_rate, motors off once landed) and
 * a PI controller on the altitude error with a damping term on the vertical-speed error, the hover throttle
 * as feed-forward:
 *
 *   throttle = hover_throttle + kp e + ki integral(e) + kd (dr/dt - v),   e = r - z
 *
 * clamped to [throttle_min, throttle_max]; anti-windup by conditional integration (the integral stops while
 * the throttle is clamped and the error would drive it further). The damping term is what a pure PI lacks
 * on a double integrator (thrust to altitude): without it the loop is unstable. */
#include "small.h"

/* the commanded altitude r [m] and its rate dr/dt [m/s] at time t; 1 once the descent is over */
static int profile(const double *v, double t, double *r, double *rate) {
    double climb_end = v[VR_TAKEOFF_TIME] + v[VR_TARGET_ALTITUDE] / v[VR_CLIMB_RATE];
    double descent_start = climb_end + v[VR_HOLD_TIME];
    double descent_end = descent_start + v[VR_TARGET_ALTITUDE] / v[VR_DESCENT_RATE];
    *r = *rate = 0.0;
    if (t < v[VR_TAKEOFF_TIME]) return 0;
    if (t < climb_end) {
        *r = v[VR_CLIMB_RATE] * (t - v[VR_TAKEOFF_TIME]);
        *rate = v[VR_CLIMB_RATE];
    } else if (t < descent_start) {
        *r = v[VR_TARGET_ALTITUDE];
    } else if (t < descent_end) {
        *r = v[VR_TARGET_ALTITUDE] - v[VR_DESCENT_RATE] * (t - descent_start);
        *rate = -v[VR_DESCENT_RATE];
    } else {
        return 1;
    }
    return 0;
}

/* the throttle before clamping; the motors are off before take-off and once landed */
static double command(const double *v, double t, int *off) {
    double r, rate;
    int landed = profile(v, t, &r, &rate) && v[VR_ALTITUDE] <= v[VR_LANDED_ALTITUDE];
    *off = t < v[VR_TAKEOFF_TIME] || landed;
    return v[VR_HOVER_THROTTLE] + v[VR_KP] * (r - v[VR_ALTITUDE]) + v[VR_KI] * v[VR_INTEGRAL]
           + v[VR_KD] * (rate - v[VR_VERTICAL_SPEED]);
}

static double clamp(double x, double low, double high) { return x < low ? low : (x > high ? high : x); }

void model_outputs(double *v, double time) {
    double r, rate;
    int off;
    double u = command(v, time, &off);
    profile(v, time, &r, &rate);
    v[VR_ALTITUDE_SETPOINT] = r;
    v[VR_THROTTLE] = off ? 0.0 : clamp(u, v[VR_THROTTLE_MIN], v[VR_THROTTLE_MAX]);
    v[VR_CLAMPED] = !off && (u < v[VR_THROTTLE_MIN] || u > v[VR_THROTTLE_MAX]);
}

int model_step(double *v, double time, double h, char *why, size_t size) {
    double r, rate, error;
    int off;
    double u = command(v, time, &off);
    (void)why; (void)size;
    profile(v, time, &r, &rate);
    error = r - v[VR_ALTITUDE];
    if (!off && !((u > v[VR_THROTTLE_MAX] && error > 0) || (u < v[VR_THROTTLE_MIN] && error < 0)))
        v[VR_INTEGRAL] += error * h; /* anti-windup: not while clamped and the error drives further */
    return 0;
}
