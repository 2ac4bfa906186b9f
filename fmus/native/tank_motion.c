/* TankMotion in C: the model hooks (model.h) of the nine tank kinematics of
 * DESIGN section 2, sway, heave and roll as harmonics or from a motion table,
 * with the ramp of eq. III.10 (fmus/tank_motion.py, motion/kinematics.py). */

#include <math.h>
#include <string.h>

#include "model.h"
#include "motion.h"

typedef struct { int unused; } Motionless; /* the kinematics are a function of time: no evolving state */

PLAIN_MODEL(Motionless) /* model.h: its state is the Motionless at s->m */

void model_release(Instance *s) {
    if (s->built) motion_table_free(s->built);
    free(s->built);
    s->built = NULL;
}

static void publish(Instance *s, double t) {
    static const size_t AT[] = KINEMATICS_OFFSETS;
    const Values *v = &s->v;
    double a[3] = {v->sway_amplitude, v->heave_amplitude, v->roll_amplitude};
    double w[3] = {v->sway_omega, v->heave_omega, v->roll_omega};
    double p[3] = {v->sway_phase, v->heave_phase, v->roll_phase};
    double out[9];
    kinematics(t, a, w, p, v->ramp_start, v->ramp_duration, s->built, out);
    for (int i = 0; i < 9; i++) *(double *)((char *)&s->v + AT[i]) = out[i];
}

/* The checks of scene.parse motion_from_dict on the degrees of freedom that move (amplitude != 0). */
static int check_dof(Instance *s, const char *dof, double amplitude, double omega, double phase) {
    char param[32], field[48];
    if (amplitude == 0.0) return 1;
    int roll = strcmp(dof, "roll") == 0;
    snprintf(param, sizeof param, "%s_amplitude", dof);
    snprintf(field, sizeof field, "motion.%s.amplitude", dof);
    if (!check_range(s, param, field, amplitude, 0.0, roll ? 2.0 * atan(1.0) : INFINITY, 0, 1,
                     roll ? "in [0, pi/2) rad" : "in [0, inf) m"))
        return 0;
    snprintf(param, sizeof param, "%s_omega", dof);
    snprintf(field, sizeof field, "motion.%s.omega", dof);
    if (!check_range(s, param, field, omega, 0.0, INFINITY, 1, 1, "in (0, inf)")) return 0;
    snprintf(param, sizeof param, "%s_phase", dof);
    snprintf(field, sizeof field, "motion.%s.phase", dof);
    return check_range(s, param, field, phase, -INFINITY, INFINITY, 0, 0, "(any finite value)");
}

int model_build(Instance *s) {
    const Values *v = &s->v;
    if (!check_range(s, "ramp_start", "motion.ramp.start", v->ramp_start, 0.0, INFINITY, 0, 1, "in [0, inf)")
        || !check_range(s, "ramp_duration", "motion.ramp.duration", v->ramp_duration, 0.0, INFINITY, 0, 1,
                        "in [0, inf)"))
        return 0;
    if (v->motion_table[0]) { /* a table replaces the harmonics (fmus/parameters.py motion_section) */
        char path[PATH_SIZE], why[PATH_SIZE + 128];
        resource_path(s, v->motion_table, path, sizeof path);
        MotionTable *table = calloc(1, sizeof *table);
        if (!table || !motion_table_read(path, table, why, sizeof why)) {
            log_status(s, ST_ERROR, "parameter motion_table: motion.table: %s", table ? why : "out of memory");
            free(table);
            return 0;
        }
        s->built = table;
    } else if (!check_dof(s, "sway", v->sway_amplitude, v->sway_omega, v->sway_phase)
               || !check_dof(s, "heave", v->heave_amplitude, v->heave_omega, v->heave_phase)
               || !check_dof(s, "roll", v->roll_amplitude, v->roll_omega, v->roll_phase)) {
        return 0;
    }
    publish(s, s->start);
    return 1;
}

int model_step(Instance *s, double t, double h) {
    publish(s, t + h);
    return ST_OK;
}
