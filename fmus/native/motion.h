/* Tank kinematics of DESIGN section 2 in C, as motion/ramp.py and
 * motion/kinematics.py compute them: the ramp of eq. III.10, harmonics, and a
 * motion table through a not-a-knot cubic spline (scipy's CubicSpline). */

#ifndef SLOSH_MOTION_H
#define SLOSH_MOTION_H

#include <stddef.h>

/* r(t), r'(t), r''(t) of the ramp tau^3 (6 tau^2 - 15 tau + 10), tau = (t - t0)/Td in [0, 1] (eq. III.10). */
void ramp(double t, double t0, double duration, double r[3]);

/* A motion table's spline: rows (t_i, x_T, y_T, theta), c[k][i][dof] multiplies (t - t_i)^(3 - k). */
typedef struct {
    size_t n; /* rows */
    double *t;
    double *c; /* 4 x (n - 1) x 3 */
} MotionTable;

/* Read the CSV of t, x_T, y_T, theta ('#' comments, a header line allowed) and fit the spline; 0 with why
 * filled if the file is missing, has fewer than 4 rows of 4 columns, non-finite values or a time that does not
 * increase. */
int motion_table_read(const char *path, MotionTable *out, char *why, size_t size);
void motion_table_free(MotionTable *table);

/* The nine kinematics at t: sway, heave, roll harmonics (a[dof], w[dof], phase[dof]) or the table, times the
 * ramp, with exact derivatives (q' = r' q + r q', q'' = r'' q + 2 r' q' + r q''). */
void kinematics(double t, const double amplitude[3], const double omega[3], const double phase[3], double t0,
                double duration, const MotionTable *table, double out[9]);

#endif
