/* Flight controller of the 6-DOF example (quadrotor.ssp): a flight plan, cascaded position, velocity, attitude and
 * rate loops, and an X mixer into one duty cycle per rotor; yaw by the rotors' reaction torques.
 *
 * The plan (a function of time, from the parameters): motors off until takeoff_time; climb to cruise_altitude at
 * climb_rate and hover for hover_time; a square of side metres, its legs flown at cruise_speed with the acceleration accel at each end (a
 * trapezoidal speed profile, a dwell of dwell_time at each corner): forward (world x), left (y), back; at the third
 * corner a turn of yaw_angle at yaw_rate; the fourth leg back to the start; descend at descent_rate and, once on
 * the ground (altitude below landed_altitude), motors off.
 *
 * The loops (the frames are the rigid body's: world x forward, y left, z up; body FLU):
 *   velocity command   v_c = v_ref + k_position (p_ref - p)
 *   force command      F = m (a_ref + k_velocity (v_c - v) + k_integral int(v_c - v) dt + g z)  (tilt <= max_tilt)
 *   attitude           z_d = F / |F|, heading yaw_ref; e_R = vee(R_d^T R - R^T R_d) / 2 (Lee, Leok, McClamroch 2010)
 *   rate command       w_c = -k_attitude e_R + yaw_rate_ref z
 *   torque             tau = J k_rate (w_c - w) + w x J w,   thrust T = F . z_body
 *   mixer              T_k = T / n + y_k tau_x / sum y^2 - x_k tau_y / sum x^2 - d_k tau_z / (n kappa)
 *   duty cycle         sigma_k = hover_throttle sqrt(T_k / hover_thrust), within [throttle_min, 1]
 * kappa = M / T, the rotor's torque per thrust (the propeller's C_M D_p / C_T), d_k its spin direction. The duty
 * cycle's square root inverts the rotor's T ~ w^2 ~ sigma^2 about the hover; the integral takes up the rest. */
#include <math.h>

#include "frames.h"
#include "small.h"

#define LEGS 4

typedef struct {
    double p[3], v[3], a[3], yaw, yaw_rate; /* the reference: position, velocity, acceleration, heading and its rate */
    int motors;                              /* 0: off (before take-off, after landing) */
} Reference;

/* s(t) of a trapezoidal profile over distance d at top speed vmax, acceleration a: (s, ds/dt, d2s/dt2); its length */
static double profile(double d, double vmax, double a, double t, double *s, double *ds, double *dds) {
    double ta = vmax / a, total;
    if (d <= vmax * ta) { /* too short to reach vmax: a triangle */
        ta = sqrt(d / a);
        vmax = a * ta;
    }
    total = 2 * ta + (d - vmax * ta) / vmax;
    if (t <= 0) { *s = *ds = *dds = 0.0; }
    else if (t < ta) { *s = 0.5 * a * t * t; *ds = a * t; *dds = a; }
    else if (t < total - ta) { *s = 0.5 * a * ta * ta + vmax * (t - ta); *ds = vmax; *dds = 0.0; }
    else if (t < total) { double u = total - t; *s = d - 0.5 * a * u * u; *ds = a * u; *dds = -a; }
    else { *s = d; *ds = *dds = 0.0; }
    return total;
}

/* a straight move from a to b over [start, start + its length): the reference on it; returns its end time */
static double move(const double *a, const double *b, double vmax, double accel, double start, double t,
                   Reference *ref) {
    double d = sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) + (b[2] - a[2]) * (b[2] - a[2]));
    double s, ds, dds, end;
    int i;
    if (d <= 0) return start;
    end = start + profile(d, vmax, accel, t - start, &s, &ds, &dds);
    if (t >= start) {
        for (i = 0; i < 3; i++) {
            double u = (b[i] - a[i]) / d;
            ref->p[i] = a[i] + s * u;
            ref->v[i] = ds * u;
            ref->a[i] = dds * u;
        }
    }
    return end;
}

static void reference(const double *v, double t, Reference *ref) {
    double side = v[VR_SIDE], h = v[VR_CRUISE_ALTITUDE], speed = v[VR_CRUISE_SPEED], accel = v[VR_ACCEL];
    double corners[LEGS + 2][3] = {{0, 0, 0}, {0, 0, h}, {side, 0, h}, {side, side, h}, {0, side, h}, {0, 0, h}};
    double ground[3] = {0, 0, 0}, end = v[VR_TAKEOFF_TIME], yaw_end, s, ds, dds;
    int leg, i;
    for (i = 0; i < 3; i++) ref->p[i] = ref->v[i] = ref->a[i] = 0.0;
    ref->yaw = ref->yaw_rate = 0.0;
    ref->motors = t >= v[VR_TAKEOFF_TIME];
    if (t < end) return;
    /* climb, then the legs: each move overwrites the reference from its start on, so the last begun holds */
    end = move(corners[0], corners[1], v[VR_CLIMB_RATE], accel, end, t, ref) + v[VR_HOVER_TIME];
    for (leg = 1; leg <= LEGS; leg++) {
        if (leg == LEGS) { /* the turn at the third corner, before the last leg */
            yaw_end = end + profile(fabs(v[VR_YAW_ANGLE]), v[VR_YAW_RATE_MAX], v[VR_YAW_ACCEL], t - end, &s, &ds, &dds);
            if (t >= end) {
                double sign = v[VR_YAW_ANGLE] < 0 ? -1.0 : 1.0;
                ref->yaw = sign * s;
                ref->yaw_rate = sign * ds;
            }
            end = yaw_end + v[VR_DWELL_TIME];
        }
        end = move(corners[leg], corners[leg + 1], speed, accel, end, t, ref) + v[VR_DWELL_TIME];
    }
    end = move(corners[LEGS + 1], ground, v[VR_DESCENT_RATE], accel, end, t, ref);
    if (t >= end) ref->p[2] = -v[VR_LANDED_ALTITUDE]; /* pressed to the ground until the motors stop */
    if (t >= end && v[VR_ALTITUDE] < v[VR_LANDED_ALTITUDE]) ref->motors = 0;
}

static double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross(const double *a, const double *b, double *c) {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static void normalize(double *a) {
    double n = sqrt(dot(a, a));
    a[0] /= n; a[1] /= n; a[2] /= n;
}

/* the velocity error (into the integral) and the duty cycles at the present values */
static void control(double *v, double t, double *velocity_error, double *throttle) {
    Reference ref;
    double p[3] = {v[VR_X], v[VR_Y], v[VR_ALTITUDE]}, vel[3] = {v[VR_VX], v[VR_VY], v[VR_VZ]};
    double w[3] = {v[VR_ROLL_RATE], v[VR_PITCH_RATE], v[VR_YAW_RATE]}, integral[3] = {v[VR_INTEGRAL_X],
                                                                                      v[VR_INTEGRAL_Y], v[VR_INTEGRAL_Z]};
    double inertia[3] = {v[VR_INERTIA_XX], v[VR_INERTIA_YY], v[VR_INERTIA_ZZ]};
    double mass = v[VR_WEIGHT] / v[VR_GRAVITY], force[3], r[3][3], rd[3][3], zd[3], xc[3], yd[3], xd[3];
    double e[3], wc[3], jw[3], tau[3], gyro[3], horizontal, limit, total, sum_x2 = 0.0, sum_y2 = 0.0, m[3][3];
    int n = (int)v[VR_ROTOR_COUNT] < N_MAX ? (int)v[VR_ROTOR_COUNT] : N_MAX, i, j, k;
    reference(v, t, &ref);
    v[VR_X_SETPOINT] = ref.p[0];
    v[VR_Y_SETPOINT] = ref.p[1];
    v[VR_ALTITUDE_SETPOINT] = ref.p[2];
    v[VR_YAW_SETPOINT] = ref.yaw;
    for (k = 0; k < N_MAX; k++) throttle[k] = 0.0;
    for (i = 0; i < 3; i++) {
        double vc = ref.v[i] + v[VR_K_POSITION] * (ref.p[i] - p[i]);
        velocity_error[i] = vc - vel[i];
        force[i] = mass * (ref.a[i] + v[VR_K_VELOCITY] * velocity_error[i] + v[VR_K_INTEGRAL] * integral[i]);
    }
    force[2] += mass * v[VR_GRAVITY];
    if (force[2] < 0.1 * mass * v[VR_GRAVITY]) force[2] = 0.1 * mass * v[VR_GRAVITY];
    horizontal = sqrt(force[0] * force[0] + force[1] * force[1]);
    limit = force[2] * tan(v[VR_MAX_TILT]);
    if (horizontal > limit) { force[0] *= limit / horizontal; force[1] *= limit / horizontal; }
    rotation(&v[VR_Q0], r);
    for (i = 0; i < 3; i++) zd[i] = force[i];
    normalize(zd);
    xc[0] = cos(ref.yaw); xc[1] = sin(ref.yaw); xc[2] = 0.0;
    cross(zd, xc, yd);
    normalize(yd);
    cross(yd, zd, xd);
    for (i = 0; i < 3; i++) { rd[i][0] = xd[i]; rd[i][1] = yd[i]; rd[i][2] = zd[i]; }
    for (i = 0; i < 3; i++) /* m = R_d^T R - R^T R_d */
        for (j = 0; j < 3; j++) {
            double a = 0.0, b = 0.0;
            for (k = 0; k < 3; k++) { a += rd[k][i] * r[k][j]; b += r[k][i] * rd[k][j]; }
            m[i][j] = a - b;
        }
    e[0] = 0.5 * m[2][1]; e[1] = 0.5 * m[0][2]; e[2] = 0.5 * m[1][0];
    for (i = 0; i < 3; i++) {
        double body_z = r[2][i]; /* the world's z in the body frame: the heading rate's axis */
        wc[i] = -v[VR_K_ATTITUDE] * e[i] + ref.yaw_rate * body_z;
        wc[i] = fmax(-v[VR_MAX_RATE], fmin(v[VR_MAX_RATE], wc[i]));
        jw[i] = inertia[i] * w[i];
    }
    cross(w, jw, gyro);
    for (i = 0; i < 3; i++) tau[i] = inertia[i] * v[VR_K_RATE] * (wc[i] - w[i]) + gyro[i];
    total = dot(force, (double[3]){r[0][2], r[1][2], r[2][2]});
    if (!ref.motors) return;
    for (k = 0; k < n; k++) {
        double h[3];
        hub(k, n, v[VR_ARM_LENGTH], h);
        sum_x2 += h[0] * h[0];
        sum_y2 += h[1] * h[1];
    }
    for (k = 0; k < n; k++) {
        double h[3], d = v[VR_ROTOR_1__DIRECTION + k], tk, sigma;
        hub(k, n, v[VR_ARM_LENGTH], h);
        tk = total / n + h[1] * tau[0] / sum_y2 - h[0] * tau[1] / sum_x2 - d * tau[2] / (n * v[VR_TORQUE_PER_THRUST]);
        sigma = v[VR_HOVER_THROTTLE] * sqrt(fmax(tk, 0.0) / v[VR_HOVER_THRUST]);
        throttle[k] = fmax(v[VR_THROTTLE_MIN], fmin(1.0, sigma));
    }
}

void model_outputs(double *v, double time) {
    double error[3], throttle[N_MAX];
    int k;
    control(v, time, error, throttle);
    for (k = 0; k < N_MAX; k++) v[VR_ROTOR_1__THROTTLE + k] = throttle[k];
}

int model_step(double *v, double time, double h, char *why, size_t size) {
    double error[3], throttle[N_MAX], on = time >= v[VR_TAKEOFF_TIME] && v[VR_ROTOR_1__THROTTLE] > 0;
    int i;
    (void)why; (void)size;
    control(v, time, error, throttle);
    for (i = 0; i < 3; i++) {
        double *integral = &v[VR_INTEGRAL_X + i];
        if (on) *integral = fmax(-v[VR_INTEGRAL_LIMIT], fmin(v[VR_INTEGRAL_LIMIT], *integral + error[i] * h));
    }
    return 0;
}
