/* Vertical dynamics of a multicopter, for the closed-loop example: the vehicle's mass m = weight / g
 * under its rotors' thrust, its weight and a quadratic vertical drag, on the ground until the thrust lifts
 * it. Semi-implicit Euler at a fixed internal step of at most INTERNAL_STEP within each communication step.
 *
 *   m dv/dt = thrust - weight - drag * v |v|,   dz/dt = v,   z >= 0 (ground contact: z = 0, v >= 0) */
#include <math.h>

#include "small.h"

#define INTERNAL_STEP 1e-3 /* [s] */

void model_outputs(double *v, double time) {
    (void)time;
    v[VR_ON_GROUND] = v[VR_ALTITUDE] <= 0 && v[VR_THRUST] <= v[VR_WEIGHT];
}

int model_step(double *v, double time, double h, char *why, size_t size) {
    double mass = v[VR_WEIGHT] / v[VR_GRAVITY], z = v[VR_ALTITUDE], w = v[VR_VERTICAL_SPEED];
    int n = (int)ceil(h / INTERNAL_STEP), k;
    double dt = h / n;
    (void)time; (void)why; (void)size;
    for (k = 0; k < n; k++) {
        double force = v[VR_THRUST] - v[VR_WEIGHT] - v[VR_DRAG] * w * fabs(w);
        w += force / mass * dt;
        z += w * dt;
        if (z <= 0) { /* the ground holds the vehicle up, and stops it */
            z = 0;
            if (w < 0) w = 0;
        }
    }
    v[VR_ALTITUDE] = z;
    v[VR_VERTICAL_SPEED] = w;
    return 0;
}
