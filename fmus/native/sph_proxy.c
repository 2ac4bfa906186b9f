/* SPHSloshing as a native FMU: the model hooks (model.h) of a proxy whose
 * delta-SPH runs in a child Python beside the host (child.h), which runs the
 * FMU's own Python FMU class from its resources (sph_child.py; fmus/
 * sph_sloshing.py), so that the host's process loads no libpython and the
 * signals are those of the in-process FMU. The calling rules and the values
 * stay here (native_layer.c): a build sends the parameters and inputs, a
 * step the inputs, and each reply brings every variable back, one exchange
 * a communication step. FMU states are the child's (fmus.archive bytes).
 *
 * The child's Python: $SLOSH_PYTHON, else the Python that built the FMU
 * (resources/python.txt) where it exists, else python3 (python.exe on
 * Windows) on PATH. It needs numpy, numba and scipy (resources/
 * requirements.txt). A child that dies makes every later call fmi2Error with
 * how it ended and its last lines of stderr. Values cross as little-endian
 * bytes (every platform the FMU is built for). */

#include <stdint.h>

#include "child.h"
#include "native_layer.h" /* the values by value reference */

typedef struct {
    Child *child;
    int dead;                 /* the child is gone: every call is refused with `why` */
    char why[2048];
    long steps;               /* communication steps, with the child's time in them and the exchange's */
    double work, exchange;    /* [s] */
    Buffer request, reply;
} Proxy;

typedef struct { int unused; } InChild; /* the evolving state lives in the child */

size_t model_state_size(void) { return sizeof(InChild); }

void model_release(Instance *s) { (void)s; }

static const char *HOW_TO =
    "set SLOSH_PYTHON to a Python 3.11 with numpy, numba and scipy (python -m pip install -r "
    "<the FMU's resources>/requirements.txt)";

/* The child's Python (see the file's comment) in out; 0 if none (logged). */
static int choose_python(Instance *s, char *out, size_t size) {
    char why[PATH_SIZE], built_why[PATH_SIZE] = "", path_why[PATH_SIZE], built[STRING_SIZE] = "";
    const char *env = getenv("SLOSH_PYTHON");
    if (env && *env) {
        if (find_program(env, out, size, why, sizeof why)) return 1;
        log_error(s, "SLOSH_PYTHON: %s; %s", why, HOW_TO);
        return 0;
    }
    char file[PATH_SIZE];
    resource_path(s, "python.txt", file, sizeof file);
    FILE *f = fopen(file, "r");
    if (f) {
        if (fgets(built, sizeof built, f)) built[strcspn(built, "\r\n")] = 0;
        fclose(f);
    }
    if (built[0] && find_program(built, out, size, built_why, sizeof built_why)) return 1;
#if defined(_WIN32)
    const char *fallback = "python.exe";
#else
    const char *fallback = "python3";
#endif
    if (find_program(fallback, out, size, path_why, sizeof path_why)) return 1;
    log_error(s, "no Python for the SPH child process: SLOSH_PYTHON is not set, %s%s, and %s; %s",
              built[0] ? "the Python that built the FMU: " : "the FMU names no Python of its own",
              built[0] ? built_why : "", path_why, HOW_TO);
    return 0;
}

/* --- requests ------------------------------------------------------------------- */

static int put_u8(Buffer *b, unsigned v) {
    unsigned char x = (unsigned char)v;
    return buf_put(b, &x, 1);
}
static int put_u32(Buffer *b, size_t v) {
    uint32_t x = (uint32_t)v;
    return buf_put(b, &x, 4);
}

/* The records of the variables of the given causalities (sph_child.py's format). */
static int put_records(Instance *s, Buffer *b, const char *causalities) {
    size_t n = 0;
    for (size_t i = 0; i < VARIABLE_COUNT; i++) n += strchr(causalities, VARIABLES[i].causality) != NULL;
    int ok = put_u32(b, n);
    for (size_t i = 0; i < VARIABLE_COUNT; i++) {
        const VarInfo *x = &VARIABLES[i];
        if (!strchr(causalities, x->causality)) continue;
        const char *at = value_at(s, x);
        size_t count = x->type == T_STRING ? strlen(at) : x->size;
        size_t bytes = x->type == T_STRING ? count : x->type == T_REAL ? 8 * count : 4 * count;
        ok = ok && put_u32(b, x->vr) && put_u8(b, (unsigned)x->type) && put_u32(b, count) && buf_put(b, at, bytes);
    }
    return ok;
}

/* Every variable's value from a reply into s->v; 0 if the records do not fit the table. */
static int get_records(Instance *s, Buffer *b) {
    uint32_t n, vr, count;
    unsigned char type;
    if (!buf_get(b, &n, 4)) return 0;
    for (uint32_t i = 0; i < n; i++) {
        if (!buf_get(b, &vr, 4) || !buf_get(b, &type, 1) || !buf_get(b, &count, 4) || type > T_STRING) return 0;
        const VarInfo *x = variable_info(vr, (enum VarType)type);
        if (!x || (type == T_STRING ? count >= STRING_SIZE : count != x->size)) return 0;
        char *at = value_at(s, x);
        if (!buf_get(b, at, type == T_STRING ? count : type == T_REAL ? 8 * (size_t)count : 4 * (size_t)count))
            return 0;
        if (type == T_STRING) at[count] = 0;
    }
    return 1;
}

/* One exchange: the request in p->request, the reply's log lines to the host's logger; the reply's status, its
 * body left at p->reply's read position, or ST_ERROR (logged) where the child is gone. */
static int exchange(Instance *s, const char *what, int with_request) {
    Proxy *p = s->own;
    if (p->dead) {
        log_error(s, "%s: the SPH child process is gone (%s)", what, p->why);
        return ST_ERROR;
    }
    if (!child_call(p->child, with_request ? &p->request : NULL, &p->reply, p->why, sizeof p->why)) {
        p->dead = 1;
        log_error(s, "%s: %s", what, p->why);
        return ST_ERROR;
    }
    unsigned char status, level;
    uint32_t nlogs, len;
    int ok = buf_get(&p->reply, &status, 1) && buf_get(&p->reply, &nlogs, 4);
    for (uint32_t i = 0; ok && i < nlogs; i++) {
        ok = buf_get(&p->reply, &level, 1) && buf_get(&p->reply, &len, 4) && p->reply.at + len <= p->reply.size;
        if (ok) log_status(s, level, "%.*s", (int)len, (const char *)p->reply.data + p->reply.at);
        p->reply.at += ok ? len : 0;
    }
    if (!ok) {
        log_error(s, "%s: the SPH child's reply is not in its format (sph_child.py)", what);
        return ST_ERROR;
    }
    return status;
}

static int begin(Instance *s, char op) {
    Proxy *p = s->own;
    buf_clear(&p->request);
    return put_u8(&p->request, (unsigned)op);
}

/* --- hooks ---------------------------------------------------------------------- */

int model_instantiate(Instance *s) {
    char python[PATH_SIZE], script[PATH_SIZE], pid[32];
    Proxy *p = calloc(1, sizeof *p);
    if (!p) return 0;
    s->own = p;
    if (!choose_python(s, python, sizeof python)) return 0;
    resource_path(s, "sph_child.py", script, sizeof script);
    snprintf(pid, sizeof pid, "%ld", host_pid());
    const char *argv[] = {python, script, s->resources, s->name, pid, NULL};
    p->child = child_start(argv, p->why, sizeof p->why);
    if (!p->child) {
        log_error(s, "the SPH child process: %s", p->why);
        return 0;
    }
    int status = exchange(s, "the SPH child process's start", 0); /* the code loaded, or why not */
    if (status >= ST_ERROR && !p->dead)
        log_error(s, "the SPH child process (%s) cannot load the FMU's code: %.*s; %s", python,
                  (int)(p->reply.size - p->reply.at), (const char *)p->reply.data + p->reply.at, HOW_TO);
    return status < ST_ERROR;
}

void model_free(Instance *s) {
    Proxy *p = s->own;
    if (!p) return;
    if (p->steps > 0)
        log_status(s, ST_OK,
                   "%ld steps: the SPH's work in its child process %.4g s, the exchange %.4g s (%.3g%% of the work)",
                   p->steps, p->work, p->exchange, 100.0 * p->exchange / (p->work > 0 ? p->work : 1));
    child_stop(p->child, 2.0);
    buf_free(&p->request);
    buf_free(&p->reply);
    free(p);
    s->own = NULL;
}

int model_build(Instance *s) {
    Proxy *p = s->own;
    if (!begin(s, 'b') || !buf_put(&p->request, &s->start, 8) || !put_records(s, &p->request, "pi")) return 0;
    int status = exchange(s, "exitInitializationMode", 1);
    return status < ST_ERROR && get_records(s, &p->reply);
}

int model_step(Instance *s, double t, double h) {
    Proxy *p = s->own;
    double began = clock_seconds(), work = 0.0;
    if (!begin(s, 's') || !buf_put(&p->request, &t, 8) || !buf_put(&p->request, &h, 8)
        || !put_records(s, &p->request, "i"))
        return ST_ERROR;
    int status = exchange(s, "doStep", 1);
    if (status >= ST_ERROR) return ST_ERROR;
    if (!buf_get(&p->reply, &work, 8) || !get_records(s, &p->reply)) {
        log_error(s, "doStep: the SPH child's reply is not in its format (sph_child.py)");
        return ST_ERROR;
    }
    p->steps++;
    p->work += work;
    p->exchange += clock_seconds() - began - work;
    return status;
}

unsigned char *model_save(Instance *s, size_t *size) {
    Proxy *p = s->own;
    if (!begin(s, 'g') || exchange(s, "GetFMUstate", 1) >= ST_ERROR) return NULL;
    *size = p->reply.size - p->reply.at;
    unsigned char *bytes = malloc(*size ? *size : 1);
    if (bytes) memcpy(bytes, p->reply.data + p->reply.at, *size);
    return bytes;
}

int model_load(Instance *s, const unsigned char *bytes, size_t size) {
    Proxy *p = s->own;
    if (!begin(s, 'l') || !buf_put(&p->request, bytes, size)) return 0;
    return exchange(s, "SetFMUstate", 1) < ST_ERROR && get_records(s, &p->reply);
}
