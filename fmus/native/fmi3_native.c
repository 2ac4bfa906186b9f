/* FMI 3.0 co-simulation of a native slosh FMU over its model hooks
 * (model.h), as fmi2_native.c for FMI 2.0: the calling rules of fmus/strict
 * (fmi_rules.h), then the model; arrays (eta_profile) take their values in
 * order. The functions of other interface types and of value types without
 * variables are in fmi3_refused.h (written by fmus/native from
 * fmi3FunctionTypes.h: a get or set checks its value references, every other
 * one answers fmi3Error with a log line). */

#include "fmi3Functions.h"
#include "native_layer.h"

static const Names NAMES = {"fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate"};
static const char *TYPE_NAMES[4] = {"Float64", "Int32", "Boolean", "String"};

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
} Host;

static void fmi3_log(Instance *s, int status, const char *category, const char *msg) {
    const Host *h = s->host;
    if (h && h->logger) h->logger(h->env, (fmi3Status)status, category, msg);
}

RULE_HELPERS(fmi3ValueReference) /* fmi_rules.h: in_phase, refs_allowed, step_allowed */

/* The independent variable `time` of the model description follows the FMU's time. */
static void set_time(Instance *s, double t) {
    s->time = t;
    s->v.time = t;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String categories[]) {
    (void)c, (void)on, (void)n, (void)categories;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean eventMode, fmi3Boolean earlyReturn,
                                         const fmi3ValueReference required[], size_t nRequired,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
                                         fmi3IntermediateUpdateCallback update) {
    (void)visible, (void)logging, (void)eventMode, (void)earlyReturn, (void)required, (void)nRequired, (void)update;
    Instance *s = new_instance(name, TYPE_NAMES);
    Host *h = malloc(sizeof *h);
    if (!s || !h) {
        free_instance(s);
        free(h);
        return NULL;
    }
    h->env = env, h->logger = logger;
    s->host = h;
    s->logger = fmi3_log;
    set_resources(s, resources);
    if (!token || strcmp(token, INSTANTIATION_TOKEN) != 0) {
        log_error(s, "fmi3InstantiateCoSimulation: the instantiation token is not this FMU's (%s)", MODEL_NAME);
        fmi3FreeInstance(s);
        return NULL;
    }
    if (!model_instantiate(s)) { /* logged by the model */
        fmi3FreeInstance(s);
        return NULL;
    }
    return s;
}

/* slosh's FMUs are co-simulation FMUs only (the model description says so). */
fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback logger) {
    (void)name, (void)token, (void)resources, (void)visible, (void)logging, (void)env, (void)logger;
    return NULL;
}
fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean logging, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback logger, fmi3ClockUpdateCallback clock,
                                               fmi3LockPreemptionCallback lock, fmi3UnlockPreemptionCallback unlock) {
    (void)name, (void)token, (void)resources, (void)visible, (void)logging, (void)env, (void)logger, (void)clock;
    (void)lock, (void)unlock;
    return NULL;
}

void fmi3FreeInstance(fmi3Instance c) {
    Instance *s = c;
    if (!s) return;
    void *host = s->host; /* the model may log while it is freed */
    free_instance(s);
    free(host);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDefined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stopDefined, fmi3Float64 stop) {
    Instance *s = c;
    (void)tolDefined, (void)tol, (void)stopDefined, (void)stop;
    if (!in_phase(s, "fmi3EnterInitializationMode", INSTANTIATED)) return fmi3Error;
    s->phase = INITIALIZATION;
    s->start = start;
    set_time(s, start);
    return fmi3OK;
}

NATIVE_TRANSITIONS(fmi3, fmi3Instance) /* native_layer.h: ExitInitializationMode, Terminate, Reset */

/* --- values: each value reference gives its variable's size values in order ----------------- */

static int values_fit(Instance *s, const char *fn, const fmi3ValueReference vr[], size_t nvr, enum VarType type,
                      size_t nValues) {
    size_t n = 0;
    for (size_t i = 0; i < nvr; i++) n += variable_info(vr[i], type)->size;
    if (n == nValues) return 1;
    log_error(s, "%s: the value references take %zu values, nValues is %zu", fn, n, nValues);
    return 0;
}

#define GET_SET(T, TYPE, CT, FIELD)                                                                         \
    fmi3Status fmi3Get##T(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, CT values[],          \
                          size_t nValues) {                                                                 \
        Instance *s = c;                                                                                    \
        if (!refs_allowed(s, "fmi3Get" #T, #T, vr, nvr, 0) || !values_fit(s, "fmi3Get" #T, vr, nvr, TYPE, nValues)) \
            return fmi3Error;                                                                               \
        for (size_t i = 0, k = 0; i < nvr; i++) {                                                           \
            const VarInfo *x = variable_info(vr[i], TYPE);                                                  \
            const FIELD *at = value_at(s, x);                                                               \
            for (size_t j = 0; j < x->size; j++) values[k++] = (CT)at[j];                                  \
        }                                                                                                   \
        return fmi3OK;                                                                                      \
    }                                                                                                       \
    fmi3Status fmi3Set##T(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const CT values[],    \
                          size_t nValues) {                                                                 \
        Instance *s = c;                                                                                    \
        if (!refs_allowed(s, "fmi3Set" #T, #T, vr, nvr, 1) || !values_fit(s, "fmi3Set" #T, vr, nvr, TYPE, nValues)) \
            return fmi3Error;                                                                               \
        for (size_t i = 0, k = 0; i < nvr; i++) {                                                           \
            const VarInfo *x = variable_info(vr[i], TYPE);                                                  \
            FIELD *at = value_at(s, x);                                                                     \
            for (size_t j = 0; j < x->size; j++) at[j] = (FIELD)values[k++];                               \
        }                                                                                                   \
        return fmi3OK;                                                                                      \
    }
GET_SET(Float64, T_REAL, fmi3Float64, double)
GET_SET(Int32, T_INT, fmi3Int32, int)
GET_SET(Boolean, T_BOOL, fmi3Boolean, int)
#undef GET_SET

fmi3Status fmi3GetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3String values[],
                         size_t nValues) {
    Instance *s = c;
    if (!refs_allowed(s, "fmi3GetString", "String", vr, nvr, 0)
        || !values_fit(s, "fmi3GetString", vr, nvr, T_STRING, nValues))
        return fmi3Error;
    for (size_t i = 0; i < nvr; i++) values[i] = value_at(s, variable_info(vr[i], T_STRING));
    return fmi3OK;
}

fmi3Status fmi3SetString(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3String values[],
                         size_t nValues) {
    Instance *s = c;
    if (!refs_allowed(s, "fmi3SetString", "String", vr, nvr, 1)
        || !values_fit(s, "fmi3SetString", vr, nvr, T_STRING, nValues))
        return fmi3Error;
    for (size_t i = 0; i < nvr; i++) {
        if (!values[i] || strlen(values[i]) >= STRING_SIZE) {
            log_error(s, "fmi3SetString: the value of %s is %s", variable_info(vr[i], T_STRING)->name,
                      values[i] ? "longer than 4095 bytes" : "NULL");
            return fmi3Error;
        }
    }
    for (size_t i = 0; i < nvr; i++) snprintf(value_at(s, variable_info(vr[i], T_STRING)), STRING_SIZE, "%s", values[i]);
    return fmi3OK;
}

/* --- stepping ---------------------------------------------------------------- */

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior, fmi3Boolean *eventNeeded,
                      fmi3Boolean *terminate, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    Instance *s = c;
    (void)noSetPrior;
    if (eventNeeded) *eventNeeded = fmi3False;
    if (terminate) *terminate = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    if (!step_allowed(s, "fmi3DoStep", t, h)) return fmi3Error;
    fmi3Status st = (fmi3Status)model_step(s, t, h);
    if (st <= fmi3Warning) set_time(s, t + h);
    if (lastSuccessfulTime) *lastSuccessfulTime = s->time;
    return st;
}

/* --- FMU states -------------------------------------------------------------- */

NATIVE_STATE_FUNCTIONS(fmi3, fmi3Instance, FMUState, Deserialize) /* native_layer.h */

#include "fmi3_refused.h" /* every other function of FMI 3.0 */
