/* The calling rules of FMI 2.0 co-simulation, enforced in front of the
 * pythonfmu library of a slosh FMU (fmus/strict builds and bundles it;
 * docs/fmus.md, "What a host may call").
 *
 * This library is binaries/linux64/<id>.so; pythonfmu's own library sits
 * beside it as <id>.pythonfmu.so and receives every call that the rules let
 * through. A refused call is answered fmi2Error with one log line naming the
 * rule and the values, and nothing reaches the model: the instance stays as
 * it was. */

#include "strict_common.h"

#include "fmi2Functions.h"

typedef struct {
    fmi2Component real;
    enum Phase phase;
    double time, start;
    fmi2CallbackFunctions cb;
    char name[128];
    Variables vars;
} Instance;

static const Names NAMES = {"fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate"};

#define REAL_FUNCTIONS(X) X(SetDebugLogging) X(Instantiate) X(FreeInstance) X(SetupExperiment) \
    X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate) X(Reset) X(GetReal) X(GetInteger) \
    X(GetBoolean) X(GetString) X(SetReal) X(SetInteger) X(SetBoolean) X(SetString) X(GetFMUstate) X(SetFMUstate) \
    X(FreeFMUstate) X(SerializedFMUstateSize) X(SerializeFMUstate) X(DeSerializeFMUstate) \
    X(GetDirectionalDerivative) X(SetRealInputDerivatives) X(GetRealOutputDerivatives) X(DoStep) X(CancelStep) \
    X(GetStatus) X(GetRealStatus) X(GetIntegerStatus) X(GetBooleanStatus) X(GetStringStatus)

static struct {
#define FIELD(f) fmi2##f##TYPE *f;
    REAL_FUNCTIONS(FIELD)
#undef FIELD
} R;

static int load_real(void) {
    if (R.Instantiate) return 1;
    void *lib = load_pythonfmu((void *)&load_real);
    if (!lib) return 0;
#define LOAD(f) R.f = (fmi2##f##TYPE *)dlsym(lib, "fmi2" #f);
    REAL_FUNCTIONS(LOAD)
#undef LOAD
    return R.Instantiate != NULL;
}

static void log_error(Instance *s, const char *fmt, ...) {
    char msg[1024], own[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    as_format(own, sizeof own, msg);
    if (s->cb.logger) s->cb.logger(s->cb.componentEnvironment, s->name, fmi2Error, "logStatusError", own);
    echo(s->name, msg);
}

RULE_HELPERS(fmi2ValueReference) /* strict_common.h: in_phase, refs_allowed, step_allowed */

/* --- the functions ---------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Instance *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    if (cb) s->cb = *cb;
    snprintf(s->name, sizeof s->name, "%s", name ? name : "");
    if (!load_real()) {
        log_error(s, "fmi2Instantiate: %s", load_error);
    } else if (!location || !read_variables(&s->vars, location)) {
        log_error(s, "fmi2Instantiate: cannot read slosh_variables.txt in %s", location ? location : "(none)");
    } else if ((s->real = R.Instantiate(name, type, guid, location, cb, visible, logging))) {
        live_instances++;
        return s;
    }
    free(s->vars.v);
    free(s);
    return NULL;
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String categories[]) {
    return R.SetDebugLogging(((Instance *)c)->real, on, n, categories);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDefined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDefined, fmi2Real stop) {
    Instance *s = c;
    if (!in_phase(s, "fmi2SetupExperiment", INSTANTIATED)) return fmi2Error;
    fmi2Status st = R.SetupExperiment(s->real, tolDefined, tol, start, stopDefined, stop);
    if (st <= fmi2Warning) s->start = start;
    return st;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *s = c;
    if (!in_phase(s, "fmi2EnterInitializationMode", INSTANTIATED)) return fmi2Error;
    fmi2Status st = R.EnterInitializationMode(s->real);
    if (st <= fmi2Warning) s->phase = INITIALIZATION;
    return st;
}

TRANSITIONS(fmi2, fmi2Component) /* strict_common.h: ExitInitializationMode, Terminate, Reset, FreeInstance */



#define GET_SET(T, CT)                                                                                      \
    fmi2Status fmi2Get##T(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, CT value[]) {         \
        Instance *s = c;                                                                                    \
        if (!refs_allowed(s, "fmi2Get" #T, #T, vr, nvr, 0)) return fmi2Error;                              \
        return R.Get##T(s->real, vr, nvr, value);                                                           \
    }                                                                                                       \
    fmi2Status fmi2Set##T(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const CT value[]) {   \
        Instance *s = c;                                                                                    \
        if (!refs_allowed(s, "fmi2Set" #T, #T, vr, nvr, 1)) return fmi2Error;                              \
        return R.Set##T(s->real, vr, nvr, value);                                                           \
    }
GET_SET(Real, fmi2Real)
GET_SET(Integer, fmi2Integer)
GET_SET(Boolean, fmi2Boolean)
GET_SET(String, fmi2String)
#undef GET_SET

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    Instance *s = c;
    if (!step_allowed(s, "fmi2DoStep", t, h)) return fmi2Error;
    fmi2Status st = R.DoStep(s->real, t, h, noSetPrior);
    if (st <= fmi2Warning) s->time = t + h;
    return st;
}

STATE_FUNCTIONS(fmi2, fmi2Component, FMUstate, DeSerialize) /* strict_common.h */

/* --- passed through unchanged -------------------------------------------------- */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real du[], fmi2Real dz[]) {
    return R.GetDirectionalDerivative(((Instance *)c)->real, u, nu, z, nz, du, dz);
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    return R.SetRealInputDerivatives(((Instance *)c)->real, vr, nvr, order, value);
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[]) {
    return R.GetRealOutputDerivatives(((Instance *)c)->real, vr, nvr, order, value);
}
fmi2Status fmi2CancelStep(fmi2Component c) { return R.CancelStep(((Instance *)c)->real); }
#define STATUS(T, CT)                                                                       \
    fmi2Status fmi2Get##T##Status(fmi2Component c, const fmi2StatusKind k, CT *v) {         \
        return R.Get##T##Status(((Instance *)c)->real, k, v);                               \
    }
STATUS(, fmi2Status)
STATUS(Real, fmi2Real)
STATUS(Integer, fmi2Integer)
STATUS(Boolean, fmi2Boolean)
STATUS(String, fmi2String)
#undef STATUS
