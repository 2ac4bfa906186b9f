/* What the FMI 2.0 and 3.0 layers of a native FMU share (model.h): an
 * instance's values by value reference, its start values, the FMU state as
 * plain bytes, the log, the checks the models use. */

#include <stdarg.h>

#define VARIABLE_TABLE /* native_layer.c holds the generated table */
#include "native_layer.h"

static void vlog_status(Instance *s, int status, const char *fmt, va_list ap) {
    static const char *CATEGORY[] = {"logAll", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                     "logStatusFatal"};
    char msg[2048];
    vsnprintf(msg, sizeof msg, fmt, ap);
    if (s->logger) s->logger(s, status, CATEGORY[status < 0 || status > ST_FATAL ? 0 : status], msg);
    if (status >= ST_DISCARD) echo(s->name, msg);
}

void log_status(Instance *s, int status, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vlog_status(s, status, fmt, ap);
    va_end(ap);
}

void log_error(Instance *s, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vlog_status(s, ST_ERROR, fmt, ap);
    va_end(ap);
}

int check_range(Instance *s, const char *parameter, const char *field, double v, double lo, double hi, int lo_open,
                int hi_open, const char *range) {
    if (!isfinite(v)) {
        log_status(s, ST_ERROR, "parameter %s: %s: must be a finite number %s, got %g", parameter, field, range, v);
        return 0;
    }
    if (v < lo || (lo_open && v == lo) || v > hi || (hi_open && v == hi)) {
        log_status(s, ST_ERROR, "parameter %s: %s: = %g is out of range: allowed %s", parameter, field, v, range);
        return 0;
    }
    return 1;
}

void resource_path(const Instance *s, const char *given, char *out, size_t size) {
    int absolute = given[0] == '/' || given[0] == '\\' || (given[0] && given[1] == ':');
    snprintf(out, size, "%s%s", absolute ? "" : s->resources, given);
}

/* --- values ------------------------------------------------------------------ */

const VarInfo *variable_info(unsigned vr, enum VarType type) {
    for (size_t i = 0; i < VARIABLE_COUNT; i++)
        if (VARIABLES[i].vr == vr && VARIABLES[i].type == type) return &VARIABLES[i];
    return NULL;
}

void *value_at(Instance *s, const VarInfo *info) { return (char *)&s->v + info->offset; }

void set_start_values(Values *v) {
    memset(v, 0, sizeof *v);
    for (size_t i = 0; i < VARIABLE_COUNT; i++) {
        const VarInfo *x = &VARIABLES[i];
        char *at = (char *)v + x->offset;
        for (size_t k = 0; k < x->size; k++) {
            if (x->type == T_REAL) ((double *)at)[k] = x->start;
            if (x->type == T_INT || x->type == T_BOOL) ((int *)at)[k] = (int)x->start;
        }
        if (x->type == T_STRING) snprintf(at, STRING_SIZE, "%s", x->start_string);
    }
}

int parameters_equal(const Values *a, const Values *b) {
    for (size_t i = 0; i < VARIABLE_COUNT; i++) {
        const VarInfo *x = &VARIABLES[i];
        if (x->causality != 'p') continue;
        size_t n = x->type == T_STRING ? strlen((const char *)a + x->offset) + 1
                   : x->type == T_REAL ? x->size * sizeof(double) : x->size * sizeof(int);
        if (memcmp((const char *)a + x->offset, (const char *)b + x->offset, n) != 0) return 0;
    }
    return 1;
}

void set_resources(Instance *s, const char *location) { folder_path(location, s->resources, sizeof s->resources); }

/* --- instances ------------------------------------------------------------------ */

Instance *new_instance(const char *name, const char *type_names[4]) {
    Instance *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    s->m = calloc(1, model_state_size());
    s->vars.v = calloc(VARIABLE_COUNT, sizeof *s->vars.v);
    if (!s->m || !s->vars.v) {
        free(s->m);
        free(s->vars.v);
        free(s);
        return NULL;
    }
    snprintf(s->name, sizeof s->name, "%s", name ? name : "");
    for (size_t i = 0; i < VARIABLE_COUNT; i++) {
        Variable *x = &s->vars.v[i];
        x->vr = VARIABLES[i].vr;
        snprintf(x->type, sizeof x->type, "%s", type_names[VARIABLES[i].type]);
        x->causality = VARIABLES[i].causality;
        x->variability = VARIABLES[i].variability;
        snprintf(x->name, sizeof x->name, "%s", VARIABLES[i].name);
    }
    s->vars.n = VARIABLE_COUNT;
    set_start_values(&s->v);
    return s;
}

void free_instance(Instance *s) {
    if (!s) return;
    model_release(s);
    model_free(s);
    free(s->m);
    free(s->vars.v);
    free(s);
}

int reset_instance(Instance *s) {
    model_release(s);
    model_free(s);
    s->is_built = 0;
    memset(s->m, 0, model_state_size());
    set_start_values(&s->v);
    s->phase = INSTANTIATED;
    s->time = s->start = 0.0;
    return model_instantiate(s);
}

int build_instance(Instance *s) {
    model_release(s);
    s->is_built = 0;
    memset(s->m, 0, model_state_size());
    if (!model_build(s)) return 0;
    s->built_with = s->v;
    s->is_built = 1;
    return 1;
}

/* --- FMU states ------------------------------------------------------------- */

struct SavedState {
    Values v;
    enum Phase phase;
    double time, start;
    int is_built;
    size_t n;          /* bytes of the model's state */
    unsigned char m[]; /* the model's state (model_save) */
};

SavedState *save_state(Instance *s, SavedState *into) {
    size_t n = 0;
    unsigned char *m = model_save(s, &n);
    SavedState *w = m ? realloc(into, sizeof *w + n) : NULL;
    if (!w) {
        if (m) log_error(s, "GetFMUstate: out of memory (%zu bytes)", sizeof *w + n);
        free(m);
        return NULL;
    }
    w->v = s->v;
    w->phase = s->phase;
    w->time = s->time;
    w->start = s->start;
    w->is_built = s->is_built;
    w->n = n;
    memcpy(w->m, m, n);
    free(m);
    return w;
}

int restore_state(Instance *s, const SavedState *w) {
    s->v = w->v;
    if (w->is_built && (!s->is_built || !parameters_equal(&s->built_with, &w->v))) {
        if (!build_instance(s)) return 0; /* logged by the model */
        s->v = w->v;
    }
    s->is_built = w->is_built;
    s->phase = w->phase;
    s->time = w->time;
    s->start = w->start;
    return model_load(s, w->m, w->n);
}

size_t state_bytes(const SavedState *w) { return HEADER + sizeof(SavedState) + w->n; }

void serialize_state(const SavedState *w, unsigned char *bytes) {
    write_header(bytes, w->time, w->phase);
    memcpy(bytes + HEADER, w, sizeof *w + w->n);
}

SavedState *deserialize_state(Instance *s, const unsigned char *bytes, size_t size, const char *fn) {
    double time;
    enum Phase phase;
    SavedState head;
    int ok = size >= HEADER + sizeof head && read_header(bytes, size, &time, &phase);
    if (ok) memcpy(&head, bytes + HEADER, sizeof head);
    if (!ok || size != HEADER + sizeof head + head.n) {
        log_status(s, ST_ERROR, "%s: not a state serialized by this FMU (%zu bytes, not one of %s's)", fn, size,
                   MODEL_NAME);
        return NULL;
    }
    SavedState *w = malloc(sizeof *w + head.n);
    if (w) memcpy(w, bytes + HEADER, sizeof *w + head.n);
    return w;
}
