/* The functions of native_layer.c that the FMI 2.0 and 3.0 layers call. */

#ifndef SLOSH_NATIVE_LAYER_H
#define SLOSH_NATIVE_LAYER_H

#include <stdarg.h>

#include "model.h"

const VarInfo *variable_info(unsigned vr, enum VarType type); /* NULL: no variable of that type has vr */
void *value_at(Instance *s, const VarInfo *info);

/* An instance at its start values; type_names: the FMI version's names of T_REAL .. T_STRING (the rules' log). */
Instance *new_instance(const char *name, const char *type_names[4]);
void set_resources(Instance *s, const char *location);
void free_instance(Instance *s);
int reset_instance(Instance *s);  /* start values, model_free then model_instantiate; 0: refused (logged) */
int build_instance(Instance *s); /* model_build from the current values; 0: refused (logged) */

/* FMU states: the values, the phase and time, the model's state; serialized behind fmi_rules.h's header. */
typedef struct SavedState SavedState;
SavedState *save_state(Instance *s, SavedState *into); /* into: a state to overwrite, or NULL for a new one */
int restore_state(Instance *s, const SavedState *w);   /* 0: the rebuild of its parameters was refused */
size_t state_bytes(const SavedState *w);
void serialize_state(const SavedState *w, unsigned char *bytes);
SavedState *deserialize_state(Instance *s, const unsigned char *bytes, size_t size, const char *fn);

/* fmiXExitInitializationMode, fmiXTerminate and fmiXReset of both versions: the phase changes, the build at the
 * end of initialization. The including file defines set_time (the FMU's time, and FMI 3.0's variable `time`). */
#define NATIVE_TRANSITIONS(P, I)                                                                            \
    P##Status P##ExitInitializationMode(I c) {                                                              \
        Instance *s = c;                                                                                    \
        if (!in_phase(s, #P "ExitInitializationMode", INITIALIZATION)) return P##Error;                    \
        set_time(s, s->start);                                                                              \
        if (!build_instance(s)) return P##Error; /* the model logged which parameter and its range */       \
        s->phase = STEPPING;                                                                                \
        return P##OK;                                                                                       \
    }                                                                                                       \
    P##Status P##Terminate(I c) {                                                                           \
        Instance *s = c;                                                                                    \
        if (!in_phase(s, #P "Terminate", STEPPING)) return P##Error;                                        \
        s->phase = TERMINATED;                                                                              \
        return P##OK;                                                                                       \
    }                                                                                                       \
    P##Status P##Reset(I c) {                                                                               \
        return reset_instance(c) ? P##OK : P##Error;                                                        \
    }

/* The FMU-state functions of both versions (fmi2GetFMUstate ... fmi3DeserializeFMUState) over save_state and
 * its kin. P: fmi2 or fmi3; I: the instance type; S: FMUstate or FMUState; D: DeSerialize or Deserialize (the
 * standards' spellings). The including file defines log_error. */
#define NATIVE_STATE_FUNCTIONS(P, I, S, D)                                                                  \
    P##Status P##Get##S(I c, P##S *state) {                                                                 \
        SavedState *w = save_state(c, *state);                                                              \
        if (!w) return P##Error;                                                                            \
        *state = w;                                                                                         \
        return P##OK;                                                                                       \
    }                                                                                                       \
    P##Status P##Set##S(I c, P##S state) {                                                                  \
        if (!state) {                                                                                       \
            log_error(c, #P "Set" #S ": no state given");                                                   \
            return P##Error;                                                                                \
        }                                                                                                   \
        return restore_state(c, state) ? P##OK : P##Error;                                                  \
    }                                                                                                       \
    P##Status P##Free##S(I c, P##S *state) {                                                                \
        (void)c;                                                                                            \
        free(*state);                                                                                       \
        *state = NULL;                                                                                      \
        return P##OK;                                                                                       \
    }                                                                                                       \
    P##Status P##Serialized##S##Size(I c, P##S state, size_t *size) {                                       \
        if (!state) {                                                                                       \
            log_error(c, #P "Serialized" #S "Size: no state given");                                        \
            return P##Error;                                                                                \
        }                                                                                                   \
        *size = state_bytes(state);                                                                         \
        return P##OK;                                                                                       \
    }                                                                                                       \
    P##Status P##Serialize##S(I c, P##S state, P##Byte bytes[], size_t size) {                              \
        if (size < state_bytes(state)) {                                                                    \
            log_error(c, #P "Serialize" #S ": %zu bytes given, the state takes %zu", size, state_bytes(state)); \
            return P##Error;                                                                                \
        }                                                                                                   \
        serialize_state(state, (unsigned char *)bytes);                                                     \
        return P##OK;                                                                                       \
    }                                                                                                       \
    P##Status P##D##S(I c, const P##Byte bytes[], size_t size, P##S *state) {                               \
        SavedState *w = deserialize_state(c, (const unsigned char *)bytes, size, #P #D #S);                 \
        if (!w) return P##Error;                                                                            \
        *state = w;                                                                                         \
        return P##OK;                                                                                       \
    }

#endif
