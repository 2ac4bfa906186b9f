/* motion.h: the kinematics of DESIGN section 2 (motion/kinematics.py). */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "motion.h"

void ramp(double t, double t0, double duration, double r[3]) {
    r[0] = 1.0, r[1] = 0.0, r[2] = 0.0;
    if (duration <= 0.0) return;
    double tau = (t - t0) / duration;
    if (tau <= 0.0) {
        r[0] = 0.0;
        return;
    }
    if (tau >= 1.0) return;
    r[0] = tau * tau * tau * (6.0 * tau * tau - 15.0 * tau + 10.0);           /* eq. III.10 */
    r[1] = 30.0 * tau * tau * (tau - 1.0) * (tau - 1.0) / duration;
    r[2] = 60.0 * tau * (2.0 * tau - 1.0) * (tau - 1.0) / (duration * duration);
}

/* Slopes s_i of the not-a-knot cubic spline through (x_i, y_i), n >= 4: the tridiagonal system of
 * scipy.interpolate.CubicSpline (continuity of the second derivative inside, a continuous third derivative
 * at the second and the last but one knot), by the Thomas algorithm. */
static void spline_slopes(size_t n, const double *x, const double *y, size_t stride, double *s, double *work) {
    double *lower = work, *diag = work + n, *upper = work + 2 * n, *b = work + 3 * n;
    for (size_t i = 1; i + 1 < n; i++) {
        double dl = x[i] - x[i - 1], dr = x[i + 1] - x[i];
        double ml = (y[i * stride] - y[(i - 1) * stride]) / dl, mr = (y[(i + 1) * stride] - y[i * stride]) / dr;
        lower[i] = dr;
        diag[i] = 2.0 * (dl + dr);
        upper[i] = dl;
        b[i] = 3.0 * (dr * ml + dl * mr);
    }
    double dx0 = x[1] - x[0], dx1 = x[2] - x[1], d = x[2] - x[0];
    double m0 = (y[stride] - y[0]) / dx0, m1 = (y[2 * stride] - y[stride]) / dx1;
    diag[0] = dx1;
    upper[0] = d;
    b[0] = ((dx0 + 2.0 * d) * dx1 * m0 + dx0 * dx0 * m1) / d;
    double ea = x[n - 2] - x[n - 3], eb = x[n - 1] - x[n - 2], e = x[n - 1] - x[n - 3];
    double ma = (y[(n - 2) * stride] - y[(n - 3) * stride]) / ea, mb = (y[(n - 1) * stride] - y[(n - 2) * stride]) / eb;
    lower[n - 1] = e;
    diag[n - 1] = ea;
    b[n - 1] = (eb * eb * ma + (2.0 * e + eb) * ea * mb) / e;
    for (size_t i = 1; i < n; i++) { /* forward elimination */
        double f = lower[i] / diag[i - 1];
        diag[i] -= f * upper[i - 1];
        b[i] -= f * b[i - 1];
    }
    s[n - 1] = b[n - 1] / diag[n - 1];
    for (size_t i = n - 1; i-- > 0;) s[i] = (b[i] - upper[i] * s[i + 1]) / diag[i];
}

static int parse_row(char *line, double v[4]) {
    char *hash = strchr(line, '#');
    if (hash) *hash = 0;
    int k = 0;
    for (char *p = line; k < 4;) {
        char *end;
        v[k] = strtod(p, &end);
        if (end == p) return k == 0 ? 0 : -1;
        k++;
        while (*end == ' ' || *end == '\t') end++;
        if (*end == ',') end++;
        p = end;
    }
    return 4;
}

int motion_table_read(const char *path, MotionTable *out, char *why, size_t size) {
    memset(out, 0, sizeof *out);
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(why, size, "file not found: %s", path);
        return 0;
    }
    size_t cap = 64, n = 0;
    double *rows = malloc(cap * 4 * sizeof *rows);
    char line[1024];
    int bad = 0, first = 1;
    while (rows && fgets(line, sizeof line, f)) {
        double v[4];
        int k = parse_row(line, v);
        if (k == 0 && first) continue; /* a header line, or a comment */
        if (k == 0) {
            char *p = line;
            while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') p++;
            if (!*p) continue; /* an empty line */
        }
        first = 0;
        if (k != 4) {
            bad = 1;
            break;
        }
        if (n == cap) rows = realloc(rows, (cap *= 2) * 4 * sizeof *rows);
        if (rows) memcpy(rows + 4 * n++, v, sizeof v);
    }
    fclose(f);
    const char *problem = !rows ? "out of memory" : bad || n < 4 ? "needs at least 4 rows of 4 columns: t, x_T, y_T, theta" : NULL;
    for (size_t i = 0; !problem && i < 4 * n; i++)
        if (!isfinite(rows[i])) problem = "contains non-finite values";
    for (size_t i = 1; !problem && i < n; i++)
        if (!(rows[4 * i] > rows[4 * (i - 1)])) problem = "time column must be strictly increasing";
    if (problem) {
        snprintf(why, size, "%s", problem);
        free(rows);
        return 0;
    }
    out->n = n;
    out->t = malloc(n * sizeof *out->t);
    out->c = malloc(4 * (n - 1) * 3 * sizeof *out->c);
    double *s = malloc(n * sizeof *s), *work = malloc(4 * n * sizeof *work);
    for (size_t i = 0; i < n; i++) out->t[i] = rows[4 * i];
    for (int dof = 0; dof < 3; dof++) {
        const double *y = rows + 1 + dof;
        spline_slopes(n, out->t, y, 4, s, work);
        for (size_t i = 0; i + 1 < n; i++) { /* Hermite coefficients (scipy's CubicHermiteSpline) */
            double dx = out->t[i + 1] - out->t[i], m = (y[4 * (i + 1)] - y[4 * i]) / dx;
            double t = (s[i] + s[i + 1] - 2.0 * m) / dx;
            out->c[(0 * (n - 1) + i) * 3 + dof] = t / dx;
            out->c[(1 * (n - 1) + i) * 3 + dof] = (m - s[i]) / dx - t;
            out->c[(2 * (n - 1) + i) * 3 + dof] = s[i];
            out->c[(3 * (n - 1) + i) * 3 + dof] = y[4 * i];
        }
    }
    free(s);
    free(work);
    free(rows);
    return 1;
}

void motion_table_free(MotionTable *table) {
    free(table->t);
    free(table->c);
    memset(table, 0, sizeof *table);
}

/* Value and two derivatives of the table's spline for one degree of freedom at t (the end pieces extrapolate). */
static void spline(const MotionTable *tab, double t, int dof, double q[3]) {
    size_t n = tab->n, lo = 0, hi = n; /* i: the last break <= t (searchsorted, side right, minus one) */
    while (lo < hi) {
        size_t mid = (lo + hi) / 2;
        if (tab->t[mid] <= t) lo = mid + 1;
        else hi = mid;
    }
    size_t i = lo == 0 ? 0 : lo - 1;
    if (i > n - 2) i = n - 2;
    double d = t - tab->t[i];
    double c0 = tab->c[(0 * (n - 1) + i) * 3 + dof], c1 = tab->c[(1 * (n - 1) + i) * 3 + dof];
    double c2 = tab->c[(2 * (n - 1) + i) * 3 + dof], c3 = tab->c[(3 * (n - 1) + i) * 3 + dof];
    q[0] = ((c0 * d + c1) * d + c2) * d + c3;
    q[1] = (3.0 * c0 * d + 2.0 * c1) * d + c2;
    q[2] = 6.0 * c0 * d + 2.0 * c1;
}

void kinematics(double t, const double amplitude[3], const double omega[3], const double phase[3], double t0,
                double duration, const MotionTable *table, double out[9]) {
    double r[3], q[3];
    ramp(t, t0, duration, r);
    for (int dof = 0; dof < 3; dof++) {
        if (table && table->n) {
            spline(table, t, dof, q);
        } else {
            double a = amplitude[dof], w = omega[dof], sn = sin(w * t + phase[dof]), cs = cos(w * t + phase[dof]);
            q[0] = a * sn, q[1] = a * w * cs, q[2] = -a * w * w * sn;
        }
        out[3 * dof] = r[0] * q[0];
        out[3 * dof + 1] = r[1] * q[0] + r[0] * q[1];
        out[3 * dof + 2] = r[2] * q[0] + 2.0 * r[1] * q[1] + r[0] * q[2];
    }
}
