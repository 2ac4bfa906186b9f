/* ShipRoll in C: the model hooks (model.h) of the one-degree-of-freedom ship
 * roll of motion/ship_roll.py and fmus/ship_roll.py,
 *
 *     (I + I_l) phi'' + b phi' + c phi = r(t) M_w(t) + M_tank,
 *
 * M_w a harmonic A sin(omega t + phase), a JONSWAP sea (jonswap.c, the
 * Python FMU's components from the same seed) or a table linear between its
 * rows; M_tank the input tank_moment, held or linear over a step by
 * input_mode; RK4 in equal sub-steps, 200 a shortest period. Outputs the nine
 * kinematics (sway and heave zero). */

#include <math.h>
#include <string.h>

#include "jonswap.h"
#include "model.h"
#include "motion.h"

#define SUBSTEPS_PER_PERIOD 200 /* motion/ship_roll.py: phase error ~ (2 pi/200)^4/120 ~ 1e-8 a period */
#define PI 3.14159265358979323846
enum { HARMONIC, JONSWAP, TABLE };
static const char *INPUT_MODES[] = {"hold", "interpolate", "extrapolate"}; /* fmus/parameters.py INPUT_MODES */

typedef struct {
    int n;           /* components or rows */
    double *a, *w, *phi; /* components: a_i [N m], w_i [rad/s], phi_i [rad]; table: t in a, M in w */
} Sea;

typedef struct {
    int kind, mode;
    double t, phi, rate;           /* [s], [rad], [rad/s] */
    double previous, previous_dt;  /* tank_moment of the last step (input modes) */
    int has_previous, has_end;
    double moment_end;             /* [N m] the tank moment at the step's end when linear */
} Roll;

PLAIN_MODEL(Roll) /* model.h: its state is the Roll at s->m */

void model_release(Instance *s) {
    Sea *sea = s->built;
    if (sea) {
        free(sea->a);
        free(sea->w);
        free(sea->phi);
    }
    free(sea);
    s->built = NULL;
}

/* r(t) M_w(t) [N m]. */
static double wave_moment(const Instance *s, double t) {
    const Roll *m = s->m;
    const Sea *sea = s->built;
    double r[3], moment = 0.0;
    if (m->kind == TABLE) { /* numpy.interp: linear, the end values beyond */
        const double *tt = sea->a, *M = sea->w;
        if (t <= tt[0]) moment = M[0];
        else if (t >= tt[sea->n - 1]) moment = M[sea->n - 1];
        else {
            int lo = 0, hi = sea->n - 1;
            while (hi - lo > 1) {
                int mid = (lo + hi) / 2;
                if (tt[mid] <= t) lo = mid;
                else hi = mid;
            }
            moment = M[lo] + (M[hi] - M[lo]) * (t - tt[lo]) / (tt[hi] - tt[lo]);
        }
    } else if (m->kind == JONSWAP) {
        for (int i = 0; i < sea->n; i++) moment += sea->a[i] * sin(sea->w[i] * t + sea->phi[i]);
    } else {
        moment = s->v.wave_amplitude * sin(s->v.wave_omega * t + s->v.wave_phase);
    }
    ramp(t, s->v.ramp_start, s->v.ramp_duration, r);
    return r[0] * moment;
}

static double acceleration(const Instance *s, double t, double phi, double rate, double tank_moment) {
    const Values *v = &s->v;
    return (wave_moment(s, t) + tank_moment - v->roll_damping * rate - v->roll_stiffness * phi)
           / (v->roll_inertia + v->liquid_inertia);
}

static void publish(Instance *s) {
    static const size_t AT[] = KINEMATICS_OFFSETS;
    Roll *m = s->m;
    double moment = m->has_end ? m->moment_end : s->v.tank_moment;
    double out[9] = {0, 0, 0, 0, 0, 0, m->phi, m->rate, acceleration(s, m->t, m->phi, m->rate, moment)};
    for (int i = 0; i < 9; i++) *(double *)((char *)&s->v + AT[i]) = out[i];
}

/* (t, M) of a CSV with a header and columns t, M (motion/wave_moment.py read_moment_table). */
static int read_table(const char *path, Sea *sea, char *why, size_t size) {
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(why, size, "[Errno 2] No such file or directory: '%s'", path);
        return 0;
    }
    char line[1024];
    int cap = 64, ok = 1;
    sea->a = malloc(cap * sizeof *sea->a);
    sea->w = malloc(cap * sizeof *sea->w);
    if (!fgets(line, sizeof line, f)) ok = 0; /* the header */
    while (ok && sea->a && sea->w && fgets(line, sizeof line, f)) {
        char *p = line, *end;
        while (*p == ' ' || *p == '\t') p++;
        if (*p == ',' || *p == '\n' || *p == '\r' || !*p) continue;
        double t = strtod(p, &end);
        if (end == p || *end != ',') ok = 0;
        double M = strtod(end + 1, &p);
        if (p == end + 1) ok = 0;
        if (sea->n == cap) {
            cap *= 2;
            sea->a = realloc(sea->a, cap * sizeof *sea->a);
            sea->w = realloc(sea->w, cap * sizeof *sea->w);
        }
        if (ok && sea->a && sea->w) sea->a[sea->n] = t, sea->w[sea->n++] = M;
    }
    fclose(f);
    for (int i = 1; ok && i < sea->n; i++)
        if (!(sea->a[i] > sea->a[i - 1])) ok = 0;
    for (int i = 0; ok && i < sea->n; i++)
        if (!isfinite(sea->w[i])) ok = 0;
    if (!ok || sea->n < 2 || !sea->a || !sea->w) {
        snprintf(why, size, "%s: needs two rows or more, t strictly increasing and finite moments", path);
        return 0;
    }
    return 1;
}

int model_build(Instance *s) {
    Values *v = &s->v;
    Roll *m = s->m;
    static const char *KINDS[] = {"harmonic", "jonswap", "table"};
    m->mode = m->kind = -1;
    for (int i = 0; i < 3; i++) {
        if (strcmp(v->input_mode, INPUT_MODES[i]) == 0) m->mode = i;
        if (strcmp(v->wave_kind, KINDS[i]) == 0) m->kind = i;
    }
    if (m->mode < 0) {
        log_status(s, ST_ERROR, "parameter input_mode: run.inputs: input_mode must be one of ['hold', 'interpolate', "
                   "'extrapolate'], got '%s'", v->input_mode);
        return 0;
    }
    if (m->kind < 0) {
        log_status(s, ST_ERROR, "parameter wave_kind: ship.wave_moment.spectrum: wave_kind must be one of "
                   "['harmonic', 'jonswap', 'table'], got '%s'", v->wave_kind);
        return 0;
    }
    int ok = check_range(s, "roll_inertia", "ship.roll_inertia", v->roll_inertia, 0, INFINITY, 1, 1,
                         "in (0, inf) kg m^2")
             && check_range(s, "roll_damping", "ship.roll_damping", v->roll_damping, 0, INFINITY, 0, 1,
                            "in [0, inf) N m s/rad")
             && check_range(s, "roll_stiffness", "ship.roll_stiffness", v->roll_stiffness, 0, INFINITY, 1, 1,
                            "in (0, inf) N m/rad")
             && check_range(s, "liquid_inertia", "ship.liquid_inertia", v->liquid_inertia, 0, INFINITY, 0, 1,
                            "in [0, inf) kg m^2")
             && check_range(s, "ramp_start", "motion.ramp.start", v->ramp_start, 0, INFINITY, 0, 1, "in [0, inf)")
             && check_range(s, "ramp_duration", "motion.ramp.duration", v->ramp_duration, 0, INFINITY, 0, 1,
                            "in [0, inf)");
    if (ok && m->kind == HARMONIC)
        ok = check_range(s, "wave_amplitude", "ship.wave_moment.amplitude", v->wave_amplitude, 0, INFINITY, 0, 1,
                         "in [0, inf) N m")
             && check_range(s, "wave_omega", "ship.wave_moment.omega", v->wave_omega, 0, INFINITY, 1, 1, "in (0, inf)")
             && check_range(s, "wave_phase", "ship.wave_moment.phase", v->wave_phase, -INFINITY, INFINITY, 0, 0,
                            "(any finite value)");
    if (ok && m->kind == JONSWAP)
        ok = check_range(s, "wave_amplitude", "ship.wave_moment.significant_amplitude", v->wave_amplitude, 0,
                         INFINITY, 1, 1, "in (0, inf) N m")
             && check_range(s, "wave_omega", "ship.wave_moment.peak_omega", v->wave_omega, 0, INFINITY, 1, 1,
                            "in (0, inf)")
             && check_range(s, "wave_peak_enhancement", "ship.wave_moment.peak_enhancement", v->wave_peak_enhancement,
                            1, 7, 0, 0, "in [1, 7]")
             && check_range(s, "wave_seed", "ship.wave_moment.seed", v->wave_seed, 0, 4294967295.0, 0, 0,
                            "in [0, 4294967295]")
             && check_range(s, "wave_components", "ship.wave_moment.components", v->wave_components, 10, 10000, 0, 0,
                            "in [10, 10000]");
    if (!ok) return 0;
    Sea *sea = calloc(1, sizeof *sea);
    if (!sea) return 0;
    s->built = sea;
    if (m->kind == JONSWAP) {
        sea->n = v->wave_components;
        sea->a = malloc(sea->n * sizeof *sea->a);
        sea->w = malloc(sea->n * sizeof *sea->w);
        sea->phi = malloc(sea->n * sizeof *sea->phi);
        if (!sea->a || !sea->w || !sea->phi) return 0;
        jonswap_components(v->wave_amplitude, v->wave_omega, v->wave_peak_enhancement, (uint32_t)v->wave_seed, sea->n,
                           sea->a, sea->w, sea->phi);
    } else if (m->kind == TABLE) {
        char path[PATH_SIZE], why[PATH_SIZE + 128];
        resource_path(s, v->wave_table, path, sizeof path);
        if (!read_table(path, sea, why, sizeof why)) {
            log_status(s, ST_ERROR, "parameter wave_table: ship.wave_moment.table: wave_table cannot be read: %s", why);
            return 0;
        }
    }
    m->t = s->start;
    publish(s);
    return 1;
}

/* RK4 sub-steps for dt: SUBSTEPS_PER_PERIOD a period of the fastest of the ship and the sea. */
static int substeps(const Instance *s, double dt) {
    const Roll *m = s->m;
    const Sea *sea = s->built;
    double wave = s->v.wave_omega;
    if (m->kind == JONSWAP) {
        wave = sea->w[0];
        for (int i = 1; i < sea->n; i++) wave = fmax(wave, sea->w[i]);
    }
    double fastest = fmax(sqrt(s->v.roll_stiffness / (s->v.roll_inertia + s->v.liquid_inertia)), wave);
    int n = (int)ceil(dt * fastest * SUBSTEPS_PER_PERIOD / (2 * PI));
    return n < 1 ? 1 : n;
}

int model_step(Instance *s, double t, double dt) {
    Roll *m = s->m;
    double now = s->v.tank_moment, moment = now;
    if (!isfinite(now)) {
        log_status(s, ST_ERROR, "non-finite input tank_moment at t = %g s; step refused", t);
        return ST_DISCARD;
    }
    m->has_end = 0; /* fmus/adapter.py step_inputs */
    if (m->mode == 1 && m->has_previous) moment = m->previous, m->moment_end = now, m->has_end = 1;
    else if (m->mode == 2 && m->has_previous) m->moment_end = now + (now - m->previous) * dt / m->previous_dt,
                                              m->has_end = 1;
    m->previous = now, m->previous_dt = dt, m->has_previous = 1;
    int n = substeps(s, dt);
    double h = dt / n, phi = m->phi, rate = m->rate;
    double slope = m->has_end ? (m->moment_end - moment) / dt : 0.0;
    for (int i = 0; i < n; i++) {
        double ti = m->t + i * h;
        double m0 = moment + slope * (ti + 0.0 - m->t), m1 = moment + slope * (ti + 0.5 * h - m->t);
        double m2 = moment + slope * (ti + h - m->t);
        double k1p = rate, k1v = acceleration(s, ti, phi, rate, m0);
        double k2p = rate + 0.5 * h * k1v, k2v = acceleration(s, ti + 0.5 * h, phi + 0.5 * h * k1p, k2p, m1);
        double k3p = rate + 0.5 * h * k2v, k3v = acceleration(s, ti + 0.5 * h, phi + 0.5 * h * k2p, k3p, m1);
        double k4p = rate + h * k3v, k4v = acceleration(s, ti + h, phi + h * k3p, k4p, m2);
        phi += h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p);
        rate += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    if (!isfinite(phi) || !isfinite(rate)) {
        log_status(s, ST_ERROR, "the roll diverged in the step from t = %g s", t);
        return ST_DISCARD;
    }
    m->t += dt, m->phi = phi, m->rate = rate;
    publish(s);
    return ST_OK;
}
