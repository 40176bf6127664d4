/* Rigid-body dynamics of a multicopter in six degrees of freedom, for the 6-DOF example (quadrotor.ssp): the body
 * under its rotors' thrusts and reaction torques, its weight and its drag, on the ground until the thrust lifts it.
 *
 * Frames (frames.h): the world's x forward (the heading at the start), y to the left, z up; the body's FLU (x
 * forward, y left, z up), the rotors' axes along its z. Rotor k (k = 1 ... n, numbered clockwise seen from above, from
 * the front right) sits at azimuth psi_k = -(2k - 1) pi / n on an arm of arm_length. The attitude is a unit
 * quaternion q (body to world); the body rates w are in the body frame.
 *
 *   m dv/dt = R (0, 0, sum T_k) - (0, 0, m g) - 1/2 rho S C_d(phi) |v| v
 *   J dw/dt = sum r_k x (0, 0, T_k) + (0, 0, sum Q_k) - w x J w,   dq/dt = q (0, w) / 2
 *
 * C_d(phi) = C_1 (1 - cos^3 phi) + C_2 (1 - sin^3 phi) is [1] eq. (67), phi the angle between the air's velocity
 * and the body's plane: in level flight at a pitch theta, phi = theta, so the body flies [1] eq. (37)'s speed. RK4 at
 * a fixed internal step of at most INTERNAL_STEP within each communication step; the quaternion kept at unit norm. */
#include <math.h>

#include "frames.h"
#include "small.h"

#define INTERNAL_STEP 1e-3 /* [s] */

typedef struct {
    double p[3], v[3], q[4], w[3]; /* position, velocity (world), attitude (w, x, y, z), body rates */
} Body;

static int rotors(const double *v) {
    int n = (int)v[VR_ROTOR_COUNT];
    return n < N_MAX ? n : N_MAX;
}

/* [1] eq. (67) at the angle between the velocity u (world) and the body's plane (normal n, world) */
static double drag_coefficient(const double *v, const double *u, const double *n, double speed) {
    double s = speed > 0 ? fabs(u[0] * n[0] + u[1] * n[1] + u[2] * n[2]) / speed : 0.0, c = sqrt(1 - s * s);
    return v[VR_DRAG_C1] * (1 - c * c * c) + v[VR_DRAG_C2] * (1 - s * s * s);
}

static void derivative(const double *v, const Body *b, Body *d) {
    double r[3][3], mass = v[VR_WEIGHT] / v[VR_GRAVITY], thrust = 0.0, torque[3] = {0, 0, 0}, n[3], speed, cd, jw[3];
    double inertia[3] = {v[VR_INERTIA_XX], v[VR_INERTIA_YY], v[VR_INERTIA_ZZ]};
    const double *w = b->w, *q = b->q;
    int k, i;
    rotation(q, r);
    for (k = 0; k < rotors(v); k++) {
        double t = v[VR_ROTOR_1__THRUST + k], h[3];
        hub(k, rotors(v), v[VR_ARM_LENGTH], h);
        thrust += t;
        torque[0] += h[1] * t; /* r x (0, 0, T) */
        torque[1] -= h[0] * t;
        torque[2] += v[VR_ROTOR_1__TORQUE + k];
    }
    for (i = 0; i < 3; i++) n[i] = r[i][2];
    speed = sqrt(b->v[0] * b->v[0] + b->v[1] * b->v[1] + b->v[2] * b->v[2]);
    cd = drag_coefficient(v, b->v, n, speed);
    for (i = 0; i < 3; i++) {
        double drag = -0.5 * v[VR_AIR_DENSITY] * v[VR_FRONTAL_AREA] * cd * speed * b->v[i];
        d->p[i] = b->v[i];
        d->v[i] = (n[i] * thrust + drag) / mass - (i == 2 ? v[VR_GRAVITY] : 0.0);
        jw[i] = inertia[i] * w[i];
    }
    d->w[0] = (torque[0] - (w[1] * jw[2] - w[2] * jw[1])) / inertia[0];
    d->w[1] = (torque[1] - (w[2] * jw[0] - w[0] * jw[2])) / inertia[1];
    d->w[2] = (torque[2] - (w[0] * jw[1] - w[1] * jw[0])) / inertia[2];
    d->q[0] = -0.5 * (q[1] * w[0] + q[2] * w[1] + q[3] * w[2]);
    d->q[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]);
    d->q[2] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2]);
    d->q[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]);
}

static void load(const double *v, Body *b) {
    int i;
    b->p[0] = v[VR_X]; b->p[1] = v[VR_Y]; b->p[2] = v[VR_ALTITUDE];
    b->v[0] = v[VR_VX]; b->v[1] = v[VR_VY]; b->v[2] = v[VR_VZ];
    for (i = 0; i < 4; i++) b->q[i] = v[VR_Q0 + i];
    b->w[0] = v[VR_ROLL_RATE]; b->w[1] = v[VR_PITCH_RATE]; b->w[2] = v[VR_YAW_RATE];
}

static void store(double *v, const Body *b) {
    int i;
    v[VR_X] = b->p[0]; v[VR_Y] = b->p[1]; v[VR_ALTITUDE] = b->p[2];
    v[VR_VX] = b->v[0]; v[VR_VY] = b->v[1]; v[VR_VZ] = b->v[2];
    for (i = 0; i < 4; i++) v[VR_Q0 + i] = b->q[i];
    v[VR_ROLL_RATE] = b->w[0]; v[VR_PITCH_RATE] = b->w[1]; v[VR_YAW_RATE] = b->w[2];
}

static void axpy(Body *out, const Body *x, double h, const Body *d) {
    const double *a = (const double *)x, *b = (const double *)d;
    double *o = (double *)out;
    int i;
    for (i = 0; i < (int)(sizeof(Body) / sizeof(double)); i++) o[i] = a[i] + h * b[i];
}

static void rk4(const double *v, Body *b, double h) {
    Body k1, k2, k3, k4, y;
    double *o = (double *)b, *a1 = (double *)&k1, *a2 = (double *)&k2, *a3 = (double *)&k3, *a4 = (double *)&k4;
    double norm;
    int i;
    derivative(v, b, &k1);
    axpy(&y, b, 0.5 * h, &k1);
    derivative(v, &y, &k2);
    axpy(&y, b, 0.5 * h, &k2);
    derivative(v, &y, &k3);
    axpy(&y, b, h, &k3);
    derivative(v, &y, &k4);
    for (i = 0; i < (int)(sizeof(Body) / sizeof(double)); i++) o[i] += h / 6 * (a1[i] + 2 * a2[i] + 2 * a3[i] + a4[i]);
    norm = sqrt(b->q[0] * b->q[0] + b->q[1] * b->q[1] + b->q[2] * b->q[2] + b->q[3] * b->q[3]);
    for (i = 0; i < 4; i++) b->q[i] /= norm;
}

/* the ground holds the body up, and stops it while the thrust does not lift it */
static void grounded(const double *v, Body *b) {
    double r[3][3], thrust = 0.0;
    int k, i;
    if (b->p[2] > 0) return;
    rotation(b->q, r);
    for (k = 0; k < rotors(v); k++) thrust += v[VR_ROTOR_1__THRUST + k];
    b->p[2] = 0.0;
    if (b->v[2] < 0 || r[2][2] * thrust <= v[VR_WEIGHT])
        for (i = 0; i < 3; i++) b->v[i] = b->w[i] = 0.0;
}

void model_outputs(double *v, double time) {
    double r[3][3], q0 = v[VR_Q0], q1 = v[VR_Q0 + 1], q2 = v[VR_Q0 + 2], q3 = v[VR_Q0 + 3];
    Body b;
    int k, i;
    (void)time;
    load(v, &b);
    rotation(b.q, r);
    v[VR_ROLL] = atan2(2 * (q0 * q1 + q2 * q3), 1 - 2 * (q1 * q1 + q2 * q2));
    v[VR_PITCH] = asin(fmax(-1.0, fmin(1.0, 2 * (q0 * q2 - q3 * q1))));
    v[VR_YAW] = atan2(2 * (q0 * q3 + q1 * q2), 1 - 2 * (q2 * q2 + q3 * q3));
    v[VR_GROUND_SPEED] = sqrt(b.v[0] * b.v[0] + b.v[1] * b.v[1]);
    v[VR_ON_GROUND] = b.p[2] <= 0 && b.v[2] <= 0;
    for (k = 0; k < N_MAX; k++) { /* the air's velocity at rotor k's hub, body frame: -(R^T v + w x r_k) */
        double h[3], u[3], body[3];
        if (k >= rotors(v)) {
            v[VR_ROTOR_1__AXIAL_SPEED + k] = v[VR_ROTOR_1__EDGEWISE_SPEED + k] = 0.0;
            continue;
        }
        hub(k, rotors(v), v[VR_ARM_LENGTH], h);
        for (i = 0; i < 3; i++) body[i] = r[0][i] * b.v[0] + r[1][i] * b.v[1] + r[2][i] * b.v[2];
        u[0] = body[0] + b.w[1] * h[2] - b.w[2] * h[1];
        u[1] = body[1] + b.w[2] * h[0] - b.w[0] * h[2];
        u[2] = body[2] + b.w[0] * h[1] - b.w[1] * h[0];
        v[VR_ROTOR_1__AXIAL_SPEED + k] = u[2]; /* the disc rising through still air: a climb */
        v[VR_ROTOR_1__EDGEWISE_SPEED + k] = sqrt(u[0] * u[0] + u[1] * u[1]);
    }
}

int model_step(double *v, double time, double h, char *why, size_t size) {
    int n = (int)ceil(h / INTERNAL_STEP), k;
    double dt = h / n;
    Body b;
    (void)time; (void)why; (void)size;
    load(v, &b);
    for (k = 0; k < n; k++) {
        rk4(v, &b, dt);
        grounded(v, &b);
    }
    store(v, &b);
    return 0;
}
