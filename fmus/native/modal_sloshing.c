/* ModalSloshing in C: the model hooks (model.h) of the Boussinesq modal
 * system of Antuono, Bouscasse, Colagrossi & Lugni (eqs. III.3-III.9) driven
 * by the nine tank kinematics, as fmus/modal_sloshing.py and modal_core
 * compute it: the 2N ODEs with Keulegan damping (II.2) by classical RK4 under
 * the forcing held or linear over a step, the probes, the loads, the
 * long-wave pressure at the sensors, the validity monitor. */

#include <math.h>
#include <string.h>

#include "model.h"

#define MAX_MODES 512 /* scene: modal.modes in [1, 512] */
#define PI 3.14159265358979323846
enum { VALID, NOT_FINITE, DRY_BED, TOO_STEEP }; /* modal_core/observe.py */
static const char *REASON[] = {
    "within the range of the Boussinesq modal model",
    "the modal state is not finite (the integration diverged)",
    "the free surface touches the bottom (h + eta <= 0): dry bed, outside the model",
    "the free-surface slope exceeds the steepness limit: breaking, outside the model",
};
static const char *INPUT_MODES[] = {"hold", "interpolate", "extrapolate"}; /* fmus/parameters.py INPUT_MODES */

typedef struct {
    int n, mode, warned;                         /* modes; input mode (INPUT_MODES); validity warning given */
    double L, h, k, dt_solver, liquid_inertia;   /* [m], [m], pi/L [1/m], RK4 step [s], I_l [kg m^2] */
    double mk[MAX_MODES], M[MAX_MODES], inv_inertia[MAX_MODES], beta[MAX_MODES], sign[MAX_MODES];
    double y[2 * MAX_MODES];                     /* [H_1..H_N, U_1..U_N] [m, m/s] */
    double t;                                    /* [s] the solver's time (from 0, as modal_core's) */
    double F1, F2, roll_acc;                     /* the last held forcing [m/s^2] and roll acceleration [rad/s^2] */
    double previous[9], previous_dt;             /* inputs of the last step (input modes) */
    int has_previous;
    double scratch[6][2 * MAX_MODES];
} Modal;

PLAIN_MODEL(Modal) /* model.h: its state is the Modal at s->m */
void model_release(Instance *s) { (void)s; }

/* (F1, F2) at the roll axis: gravity and the translation in tank axes (DESIGN section 3,
 * motion/body_force.py translational_force). */
static void forcing(const double kin[9], double *F1, double *F2) {
    double c = cos(kin[6]), s = sin(kin[6]);
    *F1 = -GRAVITY * s - kin[2] * c - kin[5] * s;
    *F2 = -GRAVITY * c + kin[2] * s - kin[5] * c;
}

/* dydt of the 2N ODEs (modal_core/rhs.py, from III.7 with III.6 and III.8), the quadratic sums direct. */
static void rhs(const Modal *m, const double *y, double F1, double F2, double *dydt, double *work) {
    int n = m->n;
    const double *H = y, *U = y + n;
    double *conv_h = work, *conv_u = work + n;
    for (int q = 1; q <= n; q++) {
        double sh = 0.0, su = 0.0;
        for (int i = 1; i < q; i++) { /* i + j = m */
            sh += H[i - 1] * U[q - i - 1];
            su += U[i - 1] * U[q - i - 1];
        }
        for (int i = 1; i < n - q + 1; i++) { /* j - i = m and i - j = m */
            sh += H[i - 1] * U[i + q - 1] - H[i + q - 1] * U[i - 1];
            su -= 2.0 * U[i - 1] * U[i + q - 1];
        }
        conv_h[q - 1] = sh;
        conv_u[q - 1] = su;
    }
    for (int q = 0; q < n; q++) {
        dydt[q] = -m->h * m->mk[q] * U[q] - 0.5 * m->mk[q] * conv_h[q];
        dydt[n + q] = (m->inv_inertia[q] * (m->M[q] * F1 - F2 * m->mk[q] * H[q] - 0.25 * m->mk[q] * conv_u[q])
                       - m->beta[q] * U[q]);
    }
}

/* One RK4 step of dt with the forcing at its start (a), middle (b) and end (c). */
static void rk4_step(Modal *m, double dt, double F1a, double F2a, double F1b, double F2b, double F1c, double F2c) {
    double *k1 = m->scratch[0], *k2 = m->scratch[1], *k3 = m->scratch[2], *k4 = m->scratch[3];
    double *tmp = m->scratch[4], *work = m->scratch[5], *y = m->y;
    int size = 2 * m->n;
    rhs(m, y, F1a, F2a, k1, work);
    for (int i = 0; i < size; i++) tmp[i] = y[i] + 0.5 * dt * k1[i];
    rhs(m, tmp, F1b, F2b, k2, work);
    for (int i = 0; i < size; i++) tmp[i] = y[i] + 0.5 * dt * k2[i];
    rhs(m, tmp, F1b, F2b, k3, work);
    for (int i = 0; i < size; i++) tmp[i] = y[i] + dt * k3[i];
    rhs(m, tmp, F1c, F2c, k4, work);
    for (int i = 0; i < size; i++) y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

/* From t to t + dt in nsub RK4 steps, the forcing linear from (F1, F2) to (F1e, F2e) (modal_core/rhs.py). */
static void advance(Modal *m, double dt, const double kin[9], const double *kin_end) {
    double F1, F2, F1e, F2e;
    forcing(kin, &F1, &F2);
    F1e = F1, F2e = F2;
    if (kin_end) forcing(kin_end, &F1e, &F2e);
    int nsub = (int)ceil(dt / m->dt_solver - 1e-9);
    if (nsub < 1) nsub = 1;
    double d = dt / nsub;
    for (int i = 0; i < nsub; i++) {
        double sa = (double)i / nsub, sb = (i + 0.5) / nsub, sc = (i + 1.0) / nsub;
        rk4_step(m, d, F1 + (F1e - F1) * sa, F2 + (F2e - F2) * sa, F1 + (F1e - F1) * sb, F2 + (F2e - F2) * sb,
                 F1 + (F1e - F1) * sc, F2 + (F2e - F2) * sc);
    }
    m->F1 = F1e, m->F2 = F2e;
    m->roll_acc = (kin_end ? kin_end : kin)[8];
}

/* eta(x) = sum_n H_n cos(n k x) [m] (III.6); cos(n theta), sin(n theta) by the rotation through theta = k x
 * (one cos and one sin a point instead of one a mode: round-off of order n 1e-16). */
static double elevation(const Modal *m, double x) {
    double c1 = cos(m->k * x), s1 = sin(m->k * x), c = c1, sn = s1, eta = 0.0;
    for (int q = 0; q < m->n; q++) {
        eta += m->y[q] * c;
        double next = c * c1 - sn * s1;
        sn = sn * c1 + c * s1;
        c = next;
    }
    return eta;
}

/* Scan eta and eta_x on 8N + 1 points over [0, L] (modal_core/observe.py validity_code). */
static int validity(const Modal *m, double steepness_limit, double *min_depth, double *max_slope) {
    int n = m->n, npts = 8 * n + 1;
    for (int i = 0; i < 2 * n; i++)
        if (!isfinite(m->y[i])) {
            *min_depth = *max_slope = NAN;
            return NOT_FINITE;
        }
    *min_depth = INFINITY, *max_slope = 0.0;
    for (int j = 0; j < npts; j++) {
        double x = m->L * j / (npts - 1), eta = 0.0, slope = 0.0;
        double c1 = cos(m->k * x), s1 = sin(m->k * x), c = c1, sn = s1; /* as in elevation() */
        for (int q = 0; q < n; q++) {
            eta += m->y[q] * c;
            slope -= m->mk[q] * m->y[q] * sn;
            double next = c * c1 - sn * s1;
            sn = sn * c1 + c * s1;
            c = next;
        }
        *min_depth = fmin(*min_depth, m->h + eta);
        *max_slope = fmax(*max_slope, fabs(slope));
    }
    if (*min_depth <= 0.0) return DRY_BED;
    if (*max_slope > steepness_limit) return TOO_STEEP;
    return VALID;
}

#define FIELD(s, offset) (*(double *)((char *)&(s)->v + (offset)))

/* The outputs of the state: probes, profile, loads, sensors, validity (fmus/modal_sloshing.py _publish). */
static int publish(Instance *s) {
    Modal *m = s->m;
    Values *v = &s->v;
    static const double PROBES[] = PROBE_X_OVER_L;
    static const size_t PROBE_AT[] = PROBE_OFFSETS, SENSOR_AT[] = SENSOR_OFFSETS;
    static const size_t SENSOR_X[] = SENSOR_X_OFFSETS, SENSOR_Y[] = SENSOR_Y_OFFSETS;
    for (int i = 0; i < PROBE_COUNT; i++) FIELD(s, PROBE_AT[i]) = elevation(m, PROBES[i] * v->tank_length);
#ifdef PROFILE_COUNT
    for (int i = 0; i < PROFILE_COUNT; i++)
        v->eta_profile[i] = elevation(m, (double)i / (PROFILE_COUNT - 1) * v->tank_length);
#endif
    /* loads of the long-wave pressure p = rho g' (h + eta - y), g' = -F2 (modal_core/observe.py liquid_loads) */
    double rho = v->fluid_density, D = v->tank_breadth, L = m->L, h = m->h, x0 = v->roll_axis_x, y0 = v->roll_axis_y;
    double g = -m->F2, sum = 0.0, alternating = 0.0, bottom_modes = 0.0;
    for (int q = 0; q < m->n; q++) {
        sum += m->y[q];
        alternating += m->y[q] * m->sign[q];
        bottom_modes += m->y[q] * (m->sign[q] - 1.0) / (m->mk[q] * m->mk[q]);
    }
    double d0 = h + sum, dL = h + alternating;
    double walls = -rho * g * (dL * dL * dL / 6.0 - y0 * dL * dL / 2.0) + rho * g * (d0 * d0 * d0 / 6.0 - y0 * d0 * d0 / 2.0);
    double bottom = -rho * g * (bottom_modes + h * L * (L / 2.0 - x0));
    v->force_x = rho * g * (dL * dL - d0 * d0) / 2.0 * D;
    v->force_y = -rho * g * h * L * D;
    v->moment = (walls + bottom) * D - m->liquid_inertia * m->roll_acc;
    v->ship_moment = v->moment + m->liquid_inertia * m->roll_acc; /* fmus/adapter.py publish_loads */
    for (int i = 0; i < v->sensor_count; i++) { /* modal_core/observe.py pressures */
        double px = FIELD(s, SENSOR_X[i]), py = FIELD(s, SENSOR_Y[i]);
        FIELD(s, SENSOR_AT[i]) = fmax(rho * -m->F2 * (h + elevation(m, px) - py), 0.0);
    }
    double min_depth, max_slope;
    int code = validity(m, v->steepness_limit, &min_depth, &max_slope);
    v->valid = code == VALID;
    if (code != VALID && !m->warned) {
        m->warned = 1;
        log_status(s, ST_WARNING, "at t = %.6g s the modal state left its range: %s (min depth %.4g m, max slope %.3g)",
                   m->t, REASON[code], min_depth, max_slope);
    }
    return code;
}

/* I_l = rho D int int r^2 over the still layer about the axis (motion/still_liquid.py). */
static double liquid_roll_inertia(double L, double D, double h, double rho, double x0, double y0) {
    return rho * D * (h * (pow(L - x0, 3) + pow(x0, 3)) + L * (pow(h - y0, 3) + pow(y0, 3))) / 3.0;
}

/* The range warnings of modal_core/coefficients.py range_warnings (limits 1% and 0.1 h). */
static void range_warnings(Instance *s, double L, double h, double nu) {
    double k2 = 2.0 * PI / L, k1 = PI / L;
    double w2b = sqrt(GRAVITY * h * k2 * k2 / (1.0 + (k2 * h) * (k2 * h) / 3.0));
    double w2p = sqrt(GRAVITY * k2 * tanh(k2 * h)), err2 = w2b / w2p - 1.0;
    if (fabs(err2) > 0.01)
        log_status(s, ST_WARNING, "h/L = %.3g is too deep for the Boussinesq model: its mode-2 frequency is %+.2g%% "
                   "off potential flow (limit 1%%)", h / L, 100 * err2);
    if (nu > 0.0) {
        double delta = sqrt(2.0 * nu / sqrt(GRAVITY * k1 * tanh(k1 * h)));
        if (delta > 0.1 * h)
            log_status(s, ST_WARNING, "h = %.3g m is too shallow for Keulegan's damping: the boundary layer "
                       "sqrt(2 nu/omega_1) = %.3g m is %.2g h (limit 0.1 h)", h, delta, delta / h);
    }
}

int model_build(Instance *s) {
    Values *v = &s->v;
    Modal *m = s->m;
    char range[128];
    int ok = check_range(s, "tank_length", "tank.length", v->tank_length, 0, INFINITY, 1, 1, "in (0, inf)")
             && check_range(s, "tank_breadth", "tank.breadth", v->tank_breadth, 0, INFINITY, 1, 1, "in (0, inf)")
             && check_range(s, "tank_height", "tank.height", v->tank_height, 0, INFINITY, 1, 1, "in (0, inf)");
    if (!ok) return 0;
    snprintf(range, sizeof range, "in (0, tank.height = %g) m", v->tank_height);
    ok = check_range(s, "fluid_depth", "fluid.depth", v->fluid_depth, 0, v->tank_height, 1, 1, range)
         && check_range(s, "fluid_density", "fluid.density", v->fluid_density, 0, INFINITY, 1, 1, "in (0, inf)")
         && check_range(s, "fluid_viscosity", "fluid.viscosity", v->fluid_viscosity, 0, INFINITY, 0, 1, "in [0, inf)")
         && check_range(s, "modes", "modal.modes", v->modes, 1, MAX_MODES, 0, 0, "in [1, 512]")
         && check_range(s, "solver_step", "modal.dt", v->solver_step, 0, INFINITY, 0, 1, "in [0, inf)")
         && check_range(s, "steepness_limit", "modal.steepness_limit", v->steepness_limit, 0, INFINITY, 1, 1,
                        "in (0, inf)")
         && check_range(s, "roll_axis_x", "motion.roll.axis[0]", v->roll_axis_x, -INFINITY, INFINITY, 0, 0,
                        "(any finite value)")
         && check_range(s, "roll_axis_y", "motion.roll.axis[1]", v->roll_axis_y, -INFINITY, INFINITY, 0, 0,
                        "(any finite value)")
         && check_range(s, "sensor_count", "sensors.pressure", v->sensor_count, 0, SENSOR_SLOTS, 0, 0, "in [0, 8]");
    if (!ok) return 0;
    static const size_t SENSOR_X[] = SENSOR_X_OFFSETS, SENSOR_Y[] = SENSOR_Y_OFFSETS;
    for (int i = 0; i < v->sensor_count; i++) { /* scene.parse sensors_from_dict: inside the tank */
        char param[32], field[48];
        snprintf(param, sizeof param, "sensor_%d_x", i + 1);
        snprintf(field, sizeof field, "sensors.pressure[%d].x", i);
        snprintf(range, sizeof range, "in [0, tank.length = %g] m", v->tank_length);
        if (!check_range(s, param, field, FIELD(s, SENSOR_X[i]), 0, v->tank_length, 0, 0, range)) return 0;
        snprintf(param, sizeof param, "sensor_%d_y", i + 1);
        snprintf(field, sizeof field, "sensors.pressure[%d].y", i);
        snprintf(range, sizeof range, "in [0, tank.height = %g] m", v->tank_height);
        if (!check_range(s, param, field, FIELD(s, SENSOR_Y[i]), 0, v->tank_height, 0, 0, range)) return 0;
    }
    m->mode = -1;
    for (int i = 0; i < 3; i++)
        if (strcmp(v->input_mode, INPUT_MODES[i]) == 0) m->mode = i;
    if (m->mode < 0) {
        log_status(s, ST_ERROR, "parameter input_mode: run.inputs: input_mode must be one of ['hold', 'interpolate', "
                   "'extrapolate'], got '%s'", v->input_mode);
        return 0;
    }
    /* coefficients (modal_core/coefficients.py): k = pi/L (III.6), M_m (III.9), the inertia 1 + (m k h)^2/3
     * (III.3), Keulegan's beta_m (II.2) */
    m->n = v->modes, m->L = v->tank_length, m->h = v->fluid_depth, m->k = PI / m->L;
    double c = sqrt(GRAVITY * m->h), nu = v->fluid_viscosity, D = v->tank_breadth;
    for (int q = 0; q < m->n; q++) {
        double n = q + 1.0;
        m->sign[q] = (q % 2 == 0) ? -1.0 : 1.0; /* (-1)^n */
        m->mk[q] = n * m->k;
        m->M[q] = -2.0 * (m->sign[q] - 1.0) / (n * PI);
        m->inv_inertia[q] = 1.0 / (1.0 + (m->mk[q] * m->h) * (m->mk[q] * m->h) / 3.0);
        m->beta[q] = sqrt(n * m->k * c * nu / 2.0) * (2.0 * m->h + D) / (m->h * D) + 4.0 * nu * n * n * m->k * m->k;
    }
    double kN = m->mk[m->n - 1];
    double omega_N = sqrt(GRAVITY * m->h * kN * kN / (1.0 + (kN * m->h) * (kN * m->h) / 3.0));
    m->dt_solver = v->solver_step > 0.0 ? v->solver_step : 0.25 / omega_N; /* ModalCoefficients.auto_step */
    m->F1 = 0.0, m->F2 = -GRAVITY, m->roll_acc = 0.0;
    m->liquid_inertia = liquid_roll_inertia(m->L, D, m->h, v->fluid_density, v->roll_axis_x, v->roll_axis_y);
    range_warnings(s, m->L, m->h, nu);
    publish(s);
    return 1;
}

/* The kinematics over the step by the input mode (fmus/adapter.py step_inputs): start in kin, end in kin_end
 * (NULL: held). */
static const double *step_inputs(Modal *m, const double now[9], double dt, double kin[9], double kin_end[9]) {
    const double *end = NULL;
    memcpy(kin, now, 9 * sizeof *kin);
    if (m->mode == 1 && m->has_previous) { /* interpolate: set at the step's end */
        memcpy(kin, m->previous, 9 * sizeof *kin);
        memcpy(kin_end, now, 9 * sizeof *kin_end);
        end = kin_end;
    } else if (m->mode == 2 && m->has_previous) { /* extrapolate: set at its start */
        for (int i = 0; i < 9; i++) kin_end[i] = now[i] + (now[i] - m->previous[i]) * dt / m->previous_dt;
        end = kin_end;
    }
    memcpy(m->previous, now, 9 * sizeof *now);
    m->previous_dt = dt;
    m->has_previous = 1;
    return end;
}

int model_step(Instance *s, double t, double h) {
    static const char *NAMES[] = {"sway", "sway_vel", "sway_acc", "heave", "heave_vel", "heave_acc", "roll",
                                  "roll_rate", "roll_acc"};
    static const size_t KIN[] = KINEMATICS_OFFSETS;
    Modal *m = s->m;
    double now[9], kin[9], kin_end[9], saved[2 * MAX_MODES];
    for (int i = 0; i < 9; i++) {
        now[i] = FIELD(s, KIN[i]);
        if (!isfinite(now[i])) {
            log_status(s, ST_ERROR, "non-finite input %s at t = %g s; step refused, state unchanged", NAMES[i], t);
            return ST_DISCARD;
        }
    }
    double F1, F2;
    forcing(now, &F1, &F2);
    if (-F2 <= 0.0) { /* motion/body_force.py effective_gravity */
        log_status(s, ST_ERROR, "effective gravity %.4g m/s^2 <= 0 at t = %g s (heave_acc = %.4g m/s^2): the liquid "
                   "would leave the tank bottom, which this solver does not model; step refused, state unchanged",
                   -F2, t, now[5]);
        return ST_DISCARD;
    }
    const double *end = step_inputs(m, now, h, kin, kin_end);
    memcpy(saved, m->y, 2 * m->n * sizeof *saved);
    advance(m, h, kin, end);
    m->t = t + h;
    if (publish(s) == NOT_FINITE) { /* back to the state before the step, F held at its end as modal_core does */
        memcpy(m->y, saved, 2 * m->n * sizeof *saved);
        publish(s);
        log_status(s, ST_ERROR, "the modal integration diverged in the step from t = %g s", t);
        return ST_DISCARD;
    }
    return ST_OK;
}
