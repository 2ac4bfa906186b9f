/* The calling rules of FMI 2.0 and 3.0 co-simulation that every slosh FMU
 * answers alike (docs/fmus.md, "What a host may call"): the phases of an
 * instance, the rule of each get and set, the header of serialized FMU
 * states, the checks of a step. Portable C99 (no POSIX): the pythonfmu layers
 * (strict_common.h) and the native FMUs (fmus/native) include it. */

#ifndef SLOSH_FMI_RULES_H
#define SLOSH_FMI_RULES_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TIME_RTOL 1e-9 /* currentCommunicationPoint must be the FMU's time within 1e-9 max(|t|, 1 s) */

enum Phase { INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED };
static inline const char *phase_name(enum Phase p) {
    static const char *NAME[] = {"instantiated", "initialization mode", "step mode", "terminated"};
    return NAME[p];
}

/* causality: p(arameter), c(alculatedParameter), i(nput), o(utput), l(ocal), x (independent);
 * variability: f(ixed), t(unable), c(onstant), d(iscrete), c(ontinuous) */
typedef struct { unsigned vr; char type[16]; char causality, variability; char name[96]; } Variable;
typedef struct { Variable *v; size_t n; } Variables;

static inline const Variable *find_variable(const Variables *vars, const char *type, unsigned vr) {
    for (size_t i = 0; i < vars->n; i++)
        if (vars->v[i].vr == vr && strcmp(vars->v[i].type, type) == 0) return &vars->v[i];
    return NULL;
}

typedef struct { const char *enter, *exit, *terminate; } Names; /* the standard's function names */

/* The rules of a get or set of one variable in a phase (FMI 2.0.4 4.2.4, FMI 3.0 5.2.2); NULL if allowed,
 * else the reason, written into why. */
static inline const char *variable_rule(const Variables *vars, const char *type, unsigned vr, int set, enum Phase phase,
                                 const Names *names, char *why, size_t size) {
    if (!set && phase == INSTANTIATED) {
        snprintf(why, size, "not allowed before %s", names->enter);
        return why;
    }
    if (set && phase == TERMINATED) {
        snprintf(why, size, "not allowed after %s", names->terminate);
        return why;
    }
    const Variable *v = find_variable(vars, type, vr);
    if (!v) {
        snprintf(why, size, "unknown value reference %u (no %s variable has it)", vr, type);
        return why;
    }
    if (!set) return NULL;
    if (v->causality != 'p' && v->causality != 'i') {
        snprintf(why, size, "variable %s (value reference %u) is not an input or a parameter and cannot be set",
                 v->name, vr);
        return why;
    }
    if (v->causality == 'p' && v->variability == 'f' && phase == STEPPING) {
        snprintf(why, size, "variable %s (value reference %u) is a fixed parameter; it can be set only before "
                 "%s, not in step mode", v->name, vr, names->exit);
        return why;
    }
    return NULL;
}

/* Serialized FMU states: MAGIC, the time (double), the phase (int), then the model's bytes (fmus.strict.model_state). */
static const char MAGIC[8] = {'s', 'l', 'o', 's', 'h', 's', 't', '1'};
#define HEADER (sizeof MAGIC + sizeof(double) + sizeof(int))

static inline void write_header(unsigned char *bytes, double time, enum Phase phase) {
    int p = phase;
    memcpy(bytes, MAGIC, sizeof MAGIC);
    memcpy(bytes + sizeof MAGIC, &time, sizeof time);
    memcpy(bytes + sizeof MAGIC + sizeof time, &p, sizeof p);
}

static inline int read_header(const unsigned char *bytes, size_t size, double *time, enum Phase *phase) {
    int p;
    if (size < HEADER || memcmp(bytes, MAGIC, sizeof MAGIC) != 0) return 0;
    memcpy(time, bytes + sizeof MAGIC, sizeof *time);
    memcpy(&p, bytes + sizeof MAGIC + sizeof *time, sizeof p);
    *phase = (enum Phase)p;
    return 1;
}

/* The folder of a resources location (a path, or a file: URI, percent-encoded) as a path that ends in '/'. */
static inline void folder_path(const char *location, char *out, size_t size) {
    const char *p = location ? location : "";
    size_t k = 0;
    if (strncmp(p, "file://", 7) == 0) p += 7;
    if (strncmp(p, "localhost/", 10) == 0) p += 9;
#ifdef _WIN32
    if (p[0] == '/' && p[1] && p[2] == ':') p++; /* file:///C:/... */
#endif
    for (; *p && k + 2 < size; p++) {
        if (*p == '%' && p[1] && p[2]) {
            char hex[3] = {p[1], p[2], 0};
            out[k++] = (char)strtol(hex, NULL, 16);
            p += 2;
        } else {
            out[k++] = *p;
        }
    }
    if (k && out[k - 1] != '/' && out[k - 1] != '\\') out[k++] = '/';
    out[k] = 0;
}

/* The message as its own format ('%' doubled), for loggers that take a format (FMI 2.0). */
static inline void as_format(char *out, size_t size, const char *msg) {
    size_t k = 0;
    for (const char *p = msg; *p && k + 2 < size; p++) {
        if (*p == '%') out[k++] = '%';
        out[k++] = *p;
    }
    out[k] = 0;
}

static inline void echo(const char *instance, const char *msg) {
    const char *e = getenv("SLOSH_FMU_ECHO");
    if (!e || strcmp(e, "0") != 0) fprintf(stderr, "'%s': error: %s\n", instance, msg);
}

/* The phase and variable checks of an instance, each refusal logged (log_error of the including file). */
#define RULE_HELPERS(VR)                                                                                    \
    static int in_phase(Instance *s, const char *fn, enum Phase want) {                                     \
        if (s->phase == want) return 1;                                                                     \
        log_error(s, "%s: not allowed in %s (only in %s)", fn, phase_name(s->phase), phase_name(want));    \
        return 0;                                                                                           \
    }                                                                                                       \
    static int refs_allowed(Instance *s, const char *fn, const char *type, const VR vr[], size_t nvr,      \
                            int set) {                                                                      \
        char why[512];                                                                                      \
        for (size_t i = 0; i < nvr; i++) {                                                                  \
            const char *rule = variable_rule(&s->vars, type, vr[i], set, s->phase, &NAMES, why, sizeof why); \
            if (rule) {                                                                                     \
                log_error(s, "%s: %s", fn, rule);                                                           \
                return 0;                                                                                   \
            }                                                                                               \
        }                                                                                                   \
        return 1;                                                                                           \
    }                                                                                                       \
    static int step_allowed(Instance *s, const char *fn, double t, double h) {                              \
        if (!in_phase(s, fn, STEPPING)) return 0;                                                           \
        if (!(h > 0.0)) {                                                                                   \
            log_error(s, "%s: communication step size must be > 0 but was %.17g", fn, h);                 \
            return 0;                                                                                       \
        }                                                                                                   \
        if (!(fabs(t - s->time) <= TIME_RTOL * fmax(1.0, fabs(s->time)))) {                                 \
            log_error(s, "%s: expected currentCommunicationPoint = %.17g (the FMU's time) but was %.17g",  \
                      fn, s->time, t);                                                                      \
            return 0;                                                                                       \
        }                                                                                                   \
        return 1;                                                                                           \
    }

#endif
