/* A co-simulation host in C for FMI 2.0 FMUs, with no Python in its process:
 * it loads each FMU's library with dlopen, sets its parameters, steps the
 * instances in order with Gauss-Seidel or Jacobi exchange as cosim/master.py
 * does, and writes the recorded outputs as CSV. At the end it reads
 * /proc/self/maps and fails if a libpython was ever mapped into it.
 * cosim/c_host.py writes its plan from a scene and compiles it.
 *
 * Plan (one directive a line; values as %.17g):
 *   steps N        communication steps of size h
 *   step H         [s]
 *   coupling gauss-seidel|jacobi
 *   fmu NAME DIR LIBRARY TOKEN   an instance of the FMU unzipped in DIR
 *   real|int|string NAME VR VALUE   a parameter (a string: the rest of the line)
 *   link FROM VR TO VR           an output of FROM to an input of TO (Real)
 *   record NAME VR COLUMN        a Real output written to the CSV
 * Usage: fmi2_host PLAN OUT.csv; exit 0, or 1 with one line on stderr. */

#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define MAX 16
#define LINKS 64

typedef struct {
    char name[64], dir[2048], token[128];
    void *lib;
    fmi2Component c;
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2SetRealTYPE *set_real;
    fmi2SetIntegerTYPE *set_int;
    fmi2SetStringTYPE *set_string;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
    fmi2TerminateTYPE *terminate;
} Unit;

typedef struct { int from, to; fmi2ValueReference out, in; } Link;

static Unit units[MAX];
static int nunits;
static Link links[LINKS];
static int nlinks;
static struct { int unit; fmi2ValueReference vr; char column[96]; } records[256];
static int nrecords;

static void fail(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    fputs("fmi2_host: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    exit(1);
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    fprintf(stderr, "[%s] %s (%d): %s\n", name, category, (int)status, message);
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static int unit_of(const char *name) {
    for (int i = 0; i < nunits; i++)
        if (strcmp(units[i].name, name) == 0) return i;
    fail("no fmu named %s", name);
    return -1;
}

static void *symbol(Unit *u, const char *name) {
    void *f = dlsym(u->lib, name);
    if (!f) fail("%s: no %s in its library", u->name, name);
    return f;
}

static void open_unit(Unit *u, const char *library) {
    u->lib = dlopen(library, RTLD_NOW | RTLD_LOCAL);
    if (!u->lib) fail("cannot load %s: %s", library, dlerror());
    u->instantiate = symbol(u, "fmi2Instantiate");
    u->free_instance = symbol(u, "fmi2FreeInstance");
    u->setup = symbol(u, "fmi2SetupExperiment");
    u->enter = symbol(u, "fmi2EnterInitializationMode");
    u->exit_init = symbol(u, "fmi2ExitInitializationMode");
    u->set_real = symbol(u, "fmi2SetReal");
    u->set_int = symbol(u, "fmi2SetInteger");
    u->set_string = symbol(u, "fmi2SetString");
    u->get_real = symbol(u, "fmi2GetReal");
    u->do_step = symbol(u, "fmi2DoStep");
    u->terminate = symbol(u, "fmi2Terminate");
    char location[2100];
    snprintf(location, sizeof location, "file://%s/resources", u->dir);
    u->c = u->instantiate(u->name, fmi2CoSimulation, u->token, location, &CALLBACKS, fmi2False, fmi2False);
    if (!u->c) fail("%s: fmi2Instantiate failed", u->name);
    if (u->setup(u->c, fmi2False, 0.0, 0.0, fmi2False, 0.0) > fmi2Warning) fail("%s: fmi2SetupExperiment", u->name);
}

static void check(fmi2Status st, const Unit *u, const char *what) {
    if (st > fmi2Warning) fail("%s: %s answered status %d", u->name, what, (int)st);
}

/* Set the inputs of the units in `which` from the current outputs of their sources, all read first. */
static void feed(const int *which, int n) {
    double values[LINKS];
    for (int k = 0; k < nlinks; k++) {
        for (int i = 0; i < n; i++)
            if (links[k].to == which[i]) check(units[links[k].from].get_real(units[links[k].from].c, &links[k].out, 1,
                                                                               &values[k]), &units[links[k].from], "fmi2GetReal");
    }
    for (int k = 0; k < nlinks; k++)
        for (int i = 0; i < n; i++)
            if (links[k].to == which[i]) check(units[links[k].to].set_real(units[links[k].to].c, &links[k].in, 1,
                                                                            &values[k]), &units[links[k].to], "fmi2SetReal");
}

static int python_mapped(void) {
    FILE *f = fopen("/proc/self/maps", "r");
    char line[4096];
    int found = 0;
    while (f && fgets(line, sizeof line, f))
        if (strstr(line, "libpython")) found = 1;
    if (f) fclose(f);
    return found;
}

int main(int argc, char **argv) {
    if (argc != 3) fail("usage: fmi2_host PLAN OUT.csv");
    FILE *plan = fopen(argv[1], "r");
    if (!plan) fail("cannot read %s", argv[1]);
    long steps = 0;
    double h = 0.0;
    int jacobi = 0, initialized = 0;
    char line[8192], kind[32], a[64], b[64], library[2048];
    while (fgets(line, sizeof line, plan)) {
        line[strcspn(line, "\n")] = 0;
        if (sscanf(line, "%31s", kind) != 1) continue;
        if (!strcmp(kind, "steps")) sscanf(line, "%*s %ld", &steps);
        else if (!strcmp(kind, "step")) sscanf(line, "%*s %lf", &h);
        else if (!strcmp(kind, "coupling")) jacobi = strstr(line, "jacobi") != NULL;
        else if (!strcmp(kind, "fmu")) {
            if (nunits == MAX) fail("more than %d FMUs", MAX);
            Unit *u = &units[nunits++];
            if (sscanf(line, "%*s %63s %2047s %2047s %127s", u->name, u->dir, library, u->token) != 4)
                fail("bad: %s", line);
            open_unit(u, library);
        } else if (!strcmp(kind, "real") || !strcmp(kind, "int") || !strcmp(kind, "string")) {
            unsigned vr;
            int n = 0;
            if (sscanf(line, "%*s %63s %u %n", a, &vr, &n) != 2) fail("bad: %s", line);
            Unit *u = &units[unit_of(a)];
            fmi2ValueReference ref = vr;
            if (kind[0] == 'r') {
                fmi2Real x = strtod(line + n, NULL);
                check(u->set_real(u->c, &ref, 1, &x), u, "fmi2SetReal");
            } else if (kind[0] == 'i') {
                fmi2Integer x = (fmi2Integer)strtol(line + n, NULL, 10);
                check(u->set_int(u->c, &ref, 1, &x), u, "fmi2SetInteger");
            } else {
                fmi2String x = line + n;
                check(u->set_string(u->c, &ref, 1, &x), u, "fmi2SetString");
            }
        } else if (!strcmp(kind, "link")) {
            unsigned o, i;
            if (nlinks == LINKS || sscanf(line, "%*s %63s %u %63s %u", a, &o, b, &i) != 4) fail("bad: %s", line);
            links[nlinks++] = (Link){unit_of(a), unit_of(b), o, i};
        } else if (!strcmp(kind, "record")) {
            unsigned vr;
            if (nrecords == 256 || sscanf(line, "%*s %63s %u %95s", a, &vr, records[nrecords].column) != 3)
                fail("bad: %s", line);
            records[nrecords].unit = unit_of(a);
            records[nrecords++].vr = vr;
        } else {
            fail("unknown directive: %s", line);
        }
    }
    fclose(plan);
    FILE *out = fopen(argv[2], "w");
    if (!out) fail("cannot write %s", argv[2]);
    for (int i = 0; i < nunits; i++) {
        check(units[i].enter(units[i].c), &units[i], "fmi2EnterInitializationMode");
        check(units[i].exit_init(units[i].c), &units[i], "fmi2ExitInitializationMode");
    }
    initialized = 1;
    fprintf(out, "time");
    for (int r = 0; r < nrecords; r++) fprintf(out, ",%s", records[r].column);
    fputc('\n', out);
    int all[MAX];
    for (int i = 0; i < nunits; i++) all[i] = i;
    for (long k = 0; k <= steps && initialized; k++) {
        double t = k * h;
        feed(all, nunits); /* Jacobi's inputs; under Gauss-Seidel the first unit's */
        fprintf(out, "%.17g", t);
        for (int r = 0; r < nrecords; r++) {
            double x;
            check(units[records[r].unit].get_real(units[records[r].unit].c, &records[r].vr, 1, &x),
                  &units[records[r].unit], "fmi2GetReal");
            fprintf(out, ",%.17g", x);
        }
        fputc('\n', out);
        if (k == steps) break;
        for (int i = 0; i < nunits; i++) {
            if (!jacobi) feed(&i, 1);
            check(units[i].do_step(units[i].c, t, h, fmi2True), &units[i], "fmi2DoStep");
        }
    }
    fclose(out);
    for (int i = 0; i < nunits; i++) {
        units[i].terminate(units[i].c);
        units[i].free_instance(units[i].c);
    }
    if (python_mapped()) fail("a libpython was mapped into this process");
    if (getenv("PYTHONHOME")) fail("PYTHONHOME is set");
    printf("%d FMUs, %ld steps, no libpython in the process\n", nunits, steps);
    return 0;
}
