/* The calling rules of FMI 3.0 co-simulation, enforced in front of the
 * pythonfmu3 library of a slosh FMU (fmus/strict builds and bundles it;
 * docs/fmus.md, "What a host may call"). As fmi2_strict.c: this library is
 * binaries/x86_64-linux/<id>.so, pythonfmu3's sits beside it as
 * <id>.pythonfmu.so; a refused call is answered fmi3Error with one log line,
 * and nothing reaches the model. The functions this file does not define are
 * passed through, with the rules of the variables for every get and set:
 * fmus/strict writes them from fmpy's fmi3FunctionTypes.h (fmi3_table.h: the
 * table of pythonfmu3's functions; fmi3_forward.h: the forwarders). */

#include "strict_common.h"

#include "fmi3Functions.h"

typedef struct {
    fmi3Instance real;
    enum Phase phase;
    double time, start;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
    char name[128];
    Variables vars;
} Instance;

static const Names NAMES = {"fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate"};

#include "fmi3_table.h" /* struct R of pythonfmu3's functions, load_real() */

static void log_error(Instance *s, const char *fmt, ...) {
    char msg[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (s->logger) s->logger(s->env, fmi3Error, "logStatusError", msg);
    echo(s->name, msg);
}

RULE_HELPERS(fmi3ValueReference) /* strict_common.h: in_phase, refs_allowed, step_allowed */

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean eventMode, fmi3Boolean earlyReturn,
                                         const fmi3ValueReference required[], size_t nRequired,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback logger,
                                         fmi3IntermediateUpdateCallback update) {
    Instance *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    s->env = env;
    s->logger = logger;
    snprintf(s->name, sizeof s->name, "%s", name ? name : "");
    if (!load_real()) {
        log_error(s, "fmi3InstantiateCoSimulation: %s", load_error);
    } else if (!resources || !read_variables(&s->vars, resources)) {
        log_error(s, "fmi3InstantiateCoSimulation: cannot read slosh_variables.txt in %s",
                  resources ? resources : "(none)");
    } else if ((s->real = R.InstantiateCoSimulation(name, token, resources, visible, logging, eventMode, earlyReturn,
                                                    required, nRequired, env, logger, update))) {
        live_instances++;
        return s;
    }
    free(s->vars.v);
    free(s);
    return NULL;
}

/* slosh's FMUs are co-simulation FMUs only (the model description says so). */
fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env,
                                          fmi3LogMessageCallback logger) {
    return NULL;
}
fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean logging, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback logger, fmi3ClockUpdateCallback clock,
                                               fmi3LockPreemptionCallback lock, fmi3UnlockPreemptionCallback unlock) {
    return NULL;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tolDefined, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stopDefined, fmi3Float64 stop) {
    Instance *s = c;
    if (!in_phase(s, "fmi3EnterInitializationMode", INSTANTIATED)) return fmi3Error;
    fmi3Status st = R.EnterInitializationMode(s->real, tolDefined, tol, start, stopDefined, stop);
    if (st <= fmi3Warning) {
        s->phase = INITIALIZATION;
        s->start = start;
    }
    return st;
}

TRANSITIONS(fmi3, fmi3Instance) /* strict_common.h: ExitInitializationMode, Terminate, Reset, FreeInstance */



fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean noSetPrior, fmi3Boolean *eventNeeded,
                      fmi3Boolean *terminate, fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    Instance *s = c;
    if (!step_allowed(s, "fmi3DoStep", t, h)) return fmi3Error;
    fmi3Status st = R.DoStep(s->real, t, h, noSetPrior, eventNeeded, terminate, earlyReturn, lastSuccessfulTime);
    if (st <= fmi3Warning) s->time = (earlyReturn && *earlyReturn && lastSuccessfulTime) ? *lastSuccessfulTime : t + h;
    return st;
}

STATE_FUNCTIONS(fmi3, fmi3Instance, FMUState, Deserialize) /* strict_common.h */

#include "fmi3_forward.h" /* every other function, passed through (gets and sets checked) */
