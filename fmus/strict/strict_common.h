/* What the FMI 2.0 and 3.0 calling-rule layers share (fmi2_strict.c,
 * fmi3_strict.c): the phases of an instance, the variable table read from
 * resources/slosh_variables.txt, the path of pythonfmu's library beside this
 * one, and the header that FMU states carry. */

#define _GNU_SOURCE /* dladdr */
#include <dlfcn.h>
#include <wchar.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi_rules.h"


static char load_error[4608];
static void *pythonfmu_library;

/* When the host unloads this library (fmpy does after fmiXFreeInstance), pythonfmu's goes too, while the
 * host's Python still runs: left to the process's exit, its destructors ran after Python had finalized
 * and corrupted the heap ("corrupted double-linked list" at the exit of some pytest sessions). */
__attribute__((destructor)) static void unload_pythonfmu(void) {
    if (pythonfmu_library) dlclose(pythonfmu_library);
    pythonfmu_library = NULL;
}

/* pythonfmu (0.7.0; pythonfmu3 0.3.4 alike) keeps its PyState in a namespace-scope shared_ptr and empties it again
 * in the library's destructor function. At process exit the C++ static destructor runs first (an atexit handler),
 * freeing the PyState, and the library's destructor (run by _dl_fini) then releases the destroyed shared_ptr again:
 * a reference count decremented in freed memory, which corrupted the heap ("corrupted double-linked list" in
 * libgfortran's close_units, found with valgrind). Emptying the shared_ptr through pythonfmu's own
 * finalizePythonInterpreter when the last instance of this library is freed leaves both exit paths an empty
 * pointer to release. A host that exits with instances alive keeps pythonfmu's behaviour. */
static int live_instances;

static void instance_freed(void) {
    if (--live_instances > 0 || !pythonfmu_library) return;
    void (*finalize)(void) = (void (*)(void))dlsym(pythonfmu_library, "finalizePythonInterpreter");
    if (finalize) finalize(); /* in a running Python it ends nothing: pythonfmu did not start that interpreter */
}

/* In a host that is not Python (a C/C++ host: ecos, libcosim), start the interpreter here, before pythonfmu's
 * first instance, and release its lock. pythonfmu then finds it running and never finalizes it: each FMU
 * library's pythonfmu finalizes the interpreter it started when that library is unloaded, and with two FMUs in
 * one process the first to unload finalized the interpreter under the other's live objects, which corrupted
 * the heap ("corrupted double-linked list" at ecos's exit, in libgfortran's finalizer). The interpreter ends
 * with the process, as a host's memory does. In a Python host (fmpy) it is running already: nothing changes. */
static void *python_symbol(void *lib, const char *name) {
    void *f = dlsym(RTLD_DEFAULT, name); /* libpython, loaded before the FMU (slosh host-env), or the host's */
    return f ? f : dlsym(lib, name);
}

static void start_python(void *lib) {
    int (*is_initialized)(void) = (int (*)(void))python_symbol(lib, "Py_IsInitialized");
    void (*set_program_name)(const wchar_t *) = (void (*)(const wchar_t *))python_symbol(lib, "Py_SetProgramName");
    void (*initialize)(int) = (void (*)(int))python_symbol(lib, "Py_InitializeEx");
    void *(*save_thread)(void) = (void *(*)(void))python_symbol(lib, "PyEval_SaveThread");
    if (!is_initialized || !initialize || !save_thread || is_initialized()) return;
    if (set_program_name) set_program_name(L"./PythonFMU"); /* pythonfmu's own, for the same sys.prefix */
    initialize(0); /* 0: the host keeps its signal handlers */
    save_thread();
}

/* <this library>.so -> <this library>.pythonfmu.so, loaded; NULL (load_error says why) if it cannot be. */
static void *load_pythonfmu(void *anchor) {
    Dl_info info;
    if (!dladdr(anchor, &info) || !info.dli_fname) {
        snprintf(load_error, sizeof load_error, "cannot locate this library");
        return NULL;
    }
    char path[4096];
    size_t n = strlen(info.dli_fname);
    if (n < 3 || n + 16 > sizeof path || strcmp(info.dli_fname + n - 3, ".so") != 0) {
        snprintf(load_error, sizeof load_error, "unexpected library name %s", info.dli_fname);
        return NULL;
    }
    memcpy(path, info.dli_fname, n - 3);
    strcpy(path + n - 3, ".pythonfmu.so");
    void *lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) snprintf(load_error, sizeof load_error, "cannot load %s: %s", path, dlerror());
    pythonfmu_library = lib;
    if (lib) start_python(lib);
    return lib;
}

/* The variables from <resources>/slosh_variables.txt, one a line: "<vr> <type> <causality> <variability> <name>";
 * resources: a path or a file: URI (percent-encoded). 0 if the file cannot be read. */
static int read_variables(Variables *out, const char *resources) {
    char path[4096];
    folder_path(resources, path, sizeof path - 32);
    strncat(path, "slosh_variables.txt", sizeof path - strlen(path) - 1);
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    size_t cap = 64;
    out->v = malloc(cap * sizeof *out->v);
    out->n = 0;
    Variable v;
    char causality[32], variability[32];
    while (out->v && fscanf(f, "%u %15s %31s %31s %95s", &v.vr, v.type, causality, variability, v.name) == 5) {
        v.causality = strcmp(causality, "independent") == 0 ? 'x' : causality[0];
        v.variability = variability[0];
        if (out->n == cap) out->v = realloc(out->v, (cap *= 2) * sizeof *out->v);
        out->v[out->n++] = v;
    }
    fclose(f);
    return out->n > 0;
}





/* The FMU-state functions of both versions (fmi2GetFMUstate ... fmi3DeserializeFMUState): a state is the
 * model's state (in R) with the layer's time and phase beside it. P: fmi2 or fmi3; I: the instance type;
 * S: FMUstate or FMUState; D: DeSerialize or Deserialize (the standards' spellings). The including file defines
 * Instance, R and log_error. */
#define STATE_FUNCTIONS(P, I, S, D)                                                                         \
    typedef struct { P##S real; double time; enum Phase phase; } State;                                     \
    P##Status P##Get##S(I c, P##S *state) {                                                                 \
        Instance *s = c;                                                                                    \
        State *w = *state ? (State *)*state : calloc(1, sizeof *w);                                         \
        if (!w) return P##Error;                                                                            \
        P##Status st = R.Get##S(s->real, &w->real);                                                         \
        if (st > P##Warning) {                                                                              \
            if (!*state) free(w);                                                                           \
            return st;                                                                                      \
        }                                                                                                   \
        w->time = s->time;                                                                                  \
        w->phase = s->phase;                                                                                \
        *state = w;                                                                                         \
        return st;                                                                                          \
    }                                                                                                       \
    P##Status P##Set##S(I c, P##S state) {                                                                  \
        Instance *s = c;                                                                                    \
        State *w = state;                                                                                   \
        P##Status st = R.Set##S(s->real, w->real);                                                          \
        if (st <= P##Warning) {                                                                             \
            s->time = w->time;                                                                              \
            s->phase = w->phase;                                                                            \
        }                                                                                                   \
        return st;                                                                                          \
    }                                                                                                       \
    P##Status P##Free##S(I c, P##S *state) {                                                                \
        State *w = *state;                                                                                  \
        if (!w) return P##OK;                                                                               \
        P##Status st = R.Free##S(((Instance *)c)->real, &w->real);                                          \
        free(w);                                                                                            \
        *state = NULL;                                                                                      \
        return st;                                                                                          \
    }                                                                                                       \
    P##Status P##Serialized##S##Size(I c, P##S state, size_t *size) {                                       \
        P##Status st = R.Serialized##S##Size(((Instance *)c)->real, ((State *)state)->real, size);          \
        *size += HEADER;                                                                                    \
        return st;                                                                                          \
    }                                                                                                       \
    P##Status P##Serialize##S(I c, P##S state, P##Byte bytes[], size_t size) {                              \
        State *w = state;                                                                                   \
        if (size < HEADER) return P##Error;                                                                 \
        write_header((unsigned char *)bytes, w->time, w->phase);                                            \
        return R.Serialize##S(((Instance *)c)->real, w->real, bytes + HEADER, size - HEADER);               \
    }                                                                                                       \
    P##Status P##D##S(I c, const P##Byte bytes[], size_t size, P##S *state) {                               \
        Instance *s = c;                                                                                    \
        State *w = calloc(1, sizeof *w);                                                                    \
        if (!w) return P##Error;                                                                            \
        if (!read_header((const unsigned char *)bytes, size, &w->time, &w->phase)) {                        \
            free(w);                                                                                        \
            log_error(s, #P #D #S ": not a state serialized by this FMU (%zu bytes)", size);                \
            return P##Error;                                                                                \
        }                                                                                                   \
        P##Status st = R.D##S(s->real, bytes + HEADER, size - HEADER, &w->real);                            \
        if (st > P##Warning) {                                                                              \
            free(w);                                                                                        \
            return st;                                                                                      \
        }                                                                                                   \
        *state = w;                                                                                         \
        return st;                                                                                          \
    }


/* fmiXExitInitializationMode, fmiXTerminate and fmiXReset of both versions: the phase changes they make;
 * fmiXFreeInstance: frees the instance, and pythonfmu's interpreter state after the last one (instance_freed). */
#define TRANSITIONS(P, I)                                                                                   \
    P##Status P##ExitInitializationMode(I c) {                                                              \
        Instance *s = c;                                                                                    \
        if (!in_phase(s, #P "ExitInitializationMode", INITIALIZATION)) return P##Error;                    \
        P##Status st = R.ExitInitializationMode(s->real);                                                   \
        if (st <= P##Warning) {                                                                             \
            s->phase = STEPPING;                                                                            \
            s->time = s->start;                                                                             \
        }                                                                                                   \
        return st;                                                                                          \
    }                                                                                                       \
    P##Status P##Terminate(I c) {                                                                           \
        Instance *s = c;                                                                                    \
        if (!in_phase(s, #P "Terminate", STEPPING)) return P##Error;                                        \
        P##Status st = R.Terminate(s->real);                                                                \
        if (st <= P##Warning) s->phase = TERMINATED;                                                        \
        return st;                                                                                          \
    }                                                                                                       \
    P##Status P##Reset(I c) {                                                                               \
        Instance *s = c;                                                                                    \
        P##Status st = R.Reset(s->real);                                                                    \
        if (st <= P##Warning) {                                                                             \
            s->phase = INSTANTIATED;                                                                        \
            s->time = s->start = 0.0;                                                                       \
        }                                                                                                   \
        return st;                                                                                          \
    }                                                                                                       \
    void P##FreeInstance(I c) {                                                                             \
        Instance *s = c;                                                                                    \
        if (!s) return;                                                                                     \
        R.FreeInstance(s->real);                                                                            \
        free(s->vars.v);                                                                                    \
        free(s);                                                                                            \
        instance_freed();                                                                                   \
    }
