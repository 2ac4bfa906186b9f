/* FMI 2.0 co-simulation of a native slosh FMU over its model hooks
 * (model.h): the calling rules of fmus/strict (fmi_rules.h), answered as the
 * Python FMUs answer them, then the model. A refused call is fmi2Error with
 * one log line, and nothing reaches the model. */

#include "fmi2Functions.h"
#include "native_layer.h"

static const Names NAMES = {"fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate"};
static const char *TYPE_NAMES[4] = {"Real", "Integer", "Boolean", "String"};

static void fmi2_log(Instance *s, int status, const char *category, const char *msg) {
    const fmi2CallbackFunctions *cb = s->host;
    char own[4096];
    as_format(own, sizeof own, msg);
    if (cb && cb->logger) cb->logger(cb->componentEnvironment, s->name, (fmi2Status)status, category, own);
}

RULE_HELPERS(fmi2ValueReference) /* fmi_rules.h: in_phase, refs_allowed, step_allowed */

static void set_time(Instance *s, double t) { s->time = t; }

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)visible, (void)logging;
    Instance *s = new_instance(name, TYPE_NAMES);
    fmi2CallbackFunctions *own = malloc(sizeof *own);
    if (!s || !own) {
        free_instance(s);
        free(own);
        return NULL;
    }
    if (cb) *own = *cb;
    else memset(own, 0, sizeof *own);
    s->host = own;
    s->logger = fmi2_log;
    set_resources(s, location);
    const char *why = type != fmi2CoSimulation ? "this FMU is for co-simulation only"
                      : !guid || strcmp(guid, INSTANTIATION_TOKEN) != 0 ? "the GUID is not this FMU's" : NULL;
    if (why) {
        log_error(s, "fmi2Instantiate: %s (%s)", why, MODEL_NAME);
        free(own);
        s->host = NULL;
        free_instance(s);
        return NULL;
    }
    if (!model_instantiate(s)) { /* logged by the model */
        fmi2FreeInstance(s);
        return NULL;
    }
    return s;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *s = c;
    if (!s) return;
    void *host = s->host; /* the model may log while it is freed */
    free_instance(s);
    free(host);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]) {
    (void)c, (void)on, (void)n, (void)categories;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDefined, fmi2Real stop) {
    Instance *s = c;
    (void)tolDefined, (void)tol, (void)stopDefined, (void)stop;
    if (!in_phase(s, "fmi2SetupExperiment", INSTANTIATED)) return fmi2Error;
    s->start = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *s = c;
    if (!in_phase(s, "fmi2EnterInitializationMode", INSTANTIATED)) return fmi2Error;
    s->phase = INITIALIZATION;
    return fmi2OK;
}

NATIVE_TRANSITIONS(fmi2, fmi2Component) /* native_layer.h: ExitInitializationMode, Terminate, Reset */

/* --- values ------------------------------------------------------------------ */

#define GET_SET(T, TYPE, FIELD)                                                                             \
    fmi2Status fmi2Get##T(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2##T value[]) {   \
        Instance *s = c;                                                                                    \
        if (!refs_allowed(s, "fmi2Get" #T, #T, vr, nvr, 0)) return fmi2Error;                              \
        for (size_t i = 0; i < nvr; i++) value[i] = *(FIELD *)value_at(s, variable_info(vr[i], TYPE));       \
        return fmi2OK;                                                                                      \
    }                                                                                                       \
    fmi2Status fmi2Set##T(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2##T value[]) { \
        Instance *s = c;                                                                                    \
        if (!refs_allowed(s, "fmi2Set" #T, #T, vr, nvr, 1)) return fmi2Error;                              \
        for (size_t i = 0; i < nvr; i++) *(FIELD *)value_at(s, variable_info(vr[i], TYPE)) = value[i];       \
        return fmi2OK;                                                                                      \
    }
GET_SET(Real, T_REAL, double)
GET_SET(Integer, T_INT, int)
GET_SET(Boolean, T_BOOL, int)
#undef GET_SET

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
    Instance *s = c;
    if (!refs_allowed(s, "fmi2GetString", "String", vr, nvr, 0)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) value[i] = value_at(s, variable_info(vr[i], T_STRING));
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
    Instance *s = c;
    if (!refs_allowed(s, "fmi2SetString", "String", vr, nvr, 1)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        if (!value[i] || strlen(value[i]) >= STRING_SIZE) {
            log_error(s, "fmi2SetString: the value of %s is %s", variable_info(vr[i], T_STRING)->name,
                      value[i] ? "longer than 4095 bytes" : "NULL");
            return fmi2Error;
        }
    }
    for (size_t i = 0; i < nvr; i++) snprintf(value_at(s, variable_info(vr[i], T_STRING)), STRING_SIZE, "%s", value[i]);
    return fmi2OK;
}

/* --- stepping ---------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Instance *s = c;
    (void)noSetPrior;
    if (!step_allowed(s, "fmi2DoStep", t, h)) return fmi2Error;
    fmi2Status st = (fmi2Status)model_step(s, t, h);
    if (st <= fmi2Warning) set_time(s, t + h);
    return st;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    log_error(c, "fmi2CancelStep: the steps of this FMU are synchronous");
    return fmi2Error;
}

/* --- FMU states -------------------------------------------------------------- */

NATIVE_STATE_FUNCTIONS(fmi2, fmi2Component, FMUstate, DeSerialize) /* native_layer.h */

/* --- what these FMUs do not offer (the model description says so) ------------- */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real du[], fmi2Real dz[]) {
    (void)u, (void)nu, (void)z, (void)nz, (void)du, (void)dz;
    log_error(c, "fmi2GetDirectionalDerivative: not provided by this FMU");
    return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    log_error(c, "fmi2SetRealInputDerivatives: not provided by this FMU (canInterpolateInputs is false)");
    return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    (void)vr, (void)nvr, (void)order, (void)value;
    log_error(c, "fmi2GetRealOutputDerivatives: not provided by this FMU (maxOutputDerivativeOrder is 0)");
    return fmi2Error;
}
#define STATUS(T, CT)                                                                      \
    fmi2Status fmi2Get##T##Status(fmi2Component c, const fmi2StatusKind k, CT *v) {        \
        (void)k, (void)v;                                                                  \
        log_error(c, "fmi2Get" #T "Status: the steps of this FMU are synchronous");        \
        return fmi2Discard;                                                                \
    }
STATUS(, fmi2Status)
STATUS(Real, fmi2Real)
STATUS(Integer, fmi2Integer)
STATUS(Boolean, fmi2Boolean)
STATUS(String, fmi2String)
#undef STATUS
