/* The interface between the FMI layers of a native slosh FMU (fmi2_native.c,
 * fmi3_native.c) and its model (tank_motion.c, modal_sloshing.c,
 * ship_roll.c), in the manner of the Modelica Reference-FMUs: one file of
 * model hooks per model over one shared layer.
 *
 * Every FMU variable is a field of `Values`, generated with the variable
 * table VARIABLES from the Python FMU's model description
 * (model_variables.h, written by fmus/native/generate.py): a model reads
 * s->v.fluid_depth and writes s->v.eta_100. A model's evolving state is plain
 * data of model_state_size() bytes at s->m, which the FMU-state functions
 * copy as bytes (model_save, model_load; PLAIN_MODEL defines them for plain
 * data); what it derives from its parameters and allocates (a motion table,
 * the components of a sea) hangs at s->built and is rebuilt by model_build;
 * what lives as long as the instance (SPHSloshing's child process) hangs at
 * s->own (model_instantiate, model_free). */

#ifndef SLOSH_MODEL_H
#define SLOSH_MODEL_H

#include <stddef.h>

#include "fmi_rules.h"

#define STRING_SIZE 4096 /* bytes of a String variable (a path), the terminating zero included */
#define PATH_SIZE (2 * STRING_SIZE) /* a file parameter in the resources folder (resource_path) */

enum VarType { T_REAL, T_INT, T_BOOL, T_STRING };

typedef struct {
    unsigned vr;
    const char *name;
    enum VarType type;
    char causality, variability; /* as fmi_rules.h's Variable */
    size_t offset;               /* of the field in Values */
    size_t size;                 /* values: 1, or the array's length */
    double start;                /* Real, Integer and Boolean start values */
    const char *start_string;    /* String start values */
} VarInfo;

#include "model_variables.h" /* generated: MODEL_NAME, Values, VARIABLES, the output offsets of the model */

/* FMI status values, the same numbers in both versions */
enum { ST_OK = 0, ST_WARNING = 1, ST_DISCARD = 2, ST_ERROR = 3, ST_FATAL = 4 };

typedef struct Instance Instance;
struct Instance {
    Values v;          /* every variable */
    Values built_with; /* v when the model was last built (its parameters decide a rebuild of a state) */
    void *m;           /* the model's evolving state: model_state_size() bytes of plain data */
    void *built;       /* the model's data derived from the parameters (model_build, model_release) */
    void *own;         /* the model's data of the instance's lifetime (model_instantiate, model_free) */
    int is_built;
    enum Phase phase;
    double time, start;
    char name[128];
    char resources[STRING_SIZE];                            /* the FMU's resources folder, a path ending in '/' */
    Variables vars;                                   /* for fmi_rules.h's checks */
    void (*logger)(Instance *, int status, const char *category, const char *msg); /* the FMI version's */
    void *host;                                       /* the FMI version's callbacks */
};

/* --- hooks each model defines ----------------------------------------------- */
size_t model_state_size(void);
/* At instantiation, after the logger and the resources are set: 0 if refused (logged). */
int model_instantiate(Instance *s);
/* At fmiXFreeInstance and fmiXReset (then model_instantiate again): free s->own. */
void model_free(Instance *s);
/* The model's evolving state as *size bytes (malloc'd; the caller frees), or NULL (logged). */
unsigned char *model_save(Instance *s, size_t *size);
/* The state back from model_save's bytes; 0 if refused (logged). */
int model_load(Instance *s, const unsigned char *bytes, size_t size);
/* At exitInitializationMode: check the parameters (each refusal one log line naming the parameter and its
 * range), build, set the outputs; 0 if refused. */
int model_build(Instance *s);
/* One communication step from t to t + h: ST_OK, ST_DISCARD (logged) with the state unchanged, or ST_ERROR
 * (logged) where the model can no longer step. */
int model_step(Instance *s, double t, double h);
/* Free s->built (NULL after). */
void model_release(Instance *s);

/* The hooks of a model whose state is the plain data T at s->m and that owns nothing beyond its build. */
#define PLAIN_MODEL(T)                                                                                      \
    size_t model_state_size(void) { return sizeof(T); }                                                     \
    int model_instantiate(Instance *s) { return (void)s, 1; }                                               \
    void model_free(Instance *s) { (void)s; }                                                               \
    unsigned char *model_save(Instance *s, size_t *size) {                                                  \
        unsigned char *bytes = malloc(sizeof(T));                                                           \
        if (bytes) memcpy(bytes, s->m, sizeof(T));                                                          \
        *size = sizeof(T);                                                                                  \
        return bytes;                                                                                       \
    }                                                                                                       \
    int model_load(Instance *s, const unsigned char *bytes, size_t size) {                                  \
        if (size != sizeof(T)) return 0;                                                                    \
        memcpy(s->m, bytes, sizeof(T));                                                                     \
        return 1;                                                                                           \
    }

/* --- what the layer offers the models (native_layer.c) --------------------- */
void log_status(Instance *s, int status, const char *fmt, ...);
void log_error(Instance *s, const char *fmt, ...); /* log_status at ST_ERROR (fmi_rules.h's checks call it) */
/* 1 if v lies in the range, else 0 with one error line "parameter <name>: <field>: = v is out of range:
 * allowed <range>" (the scene's wording, scene/fields.py). */
int check_range(Instance *s, const char *parameter, const char *field, double v, double lo, double hi, int lo_open,
                int hi_open, const char *range);
/* The path of a file parameter: absolute as given, or relative to the FMU's resources folder. */
void resource_path(const Instance *s, const char *given, char *out, size_t size);

#endif
