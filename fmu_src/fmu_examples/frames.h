/* The frames the 6-DOF example's rigid body (rigidbody.c) and flight controller (flightcontrol.c) share: the world's
 * x forward (the heading at the start), y left, z up; the body's FLU; rotor k of n in an X, numbered clockwise seen
 * from above from the front right. */
#ifndef FRAMES_H
#define FRAMES_H

#include <math.h>

#define PI 3.141592653589793
#define N_MAX 8 /* rotors the FMUs have variables for (interface.ROTORS) */

/* the rotation body to world of the unit quaternion q = (w, x, y, z): its columns are the body's axes */
static void rotation(const double *q, double r[3][3]) {
    double w = q[0], x = q[1], y = q[2], z = q[3];
    r[0][0] = 1 - 2 * (y * y + z * z); r[0][1] = 2 * (x * y - w * z); r[0][2] = 2 * (x * z + w * y);
    r[1][0] = 2 * (x * y + w * z); r[1][1] = 1 - 2 * (x * x + z * z); r[1][2] = 2 * (y * z - w * x);
    r[2][0] = 2 * (x * z - w * y); r[2][1] = 2 * (y * z + w * x); r[2][2] = 1 - 2 * (x * x + y * y);
}

/* rotor k's hub (k from 0) in the body frame on an arm of length arm [m]: azimuth -(2k + 1) pi / n */
static void hub(int k, int n, double arm, double *r) {
    double psi = -(2.0 * k + 1.0) * PI / n;
    r[0] = arm * cos(psi);
    r[1] = arm * sin(psi);
    r[2] = 0.0;
}

#endif
