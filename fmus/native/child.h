/* A child process that answers framed requests on its standard input and
 * output (child.c): how the native SPHSloshing FMU runs its solver in a
 * Python beside the host (sph_proxy.c). POSIX (fork, a socket pair) and
 * Windows (CreateProcess, two pipes). The child's standard error goes to a
 * temporary file whose last lines are reported when the child dies. */

#ifndef SLOSH_CHILD_H
#define SLOSH_CHILD_H

#include <stddef.h>

/* A growable byte buffer: a request or a reply. */
typedef struct {
    unsigned char *data;
    size_t size, cap, at; /* at: the read position */
} Buffer;

int buf_put(Buffer *b, const void *bytes, size_t n); /* 0: out of memory */
int buf_get(Buffer *b, void *bytes, size_t n);       /* 0: fewer than n bytes left */
void buf_clear(Buffer *b);
void buf_free(Buffer *b);

typedef struct Child Child;

/* The executable `program` found as given (a path) or on PATH, in out; 0 with why[] otherwise. */
int find_program(const char *program, char *out, size_t size, char *why, size_t nwhy);
/* Start `argv[0] argv[1] ...` (argv[0] a path, NULL-terminated). NULL with why[] if it cannot be started. */
Child *child_start(const char *const argv[], char *why, size_t nwhy);
/* One frame out (the request; NULL: none) and one frame back (the reply). 0 with why[] if the child is gone
 * (how it ended, its last lines of standard error); the child is then reaped. */
int child_call(Child *c, const Buffer *request, Buffer *reply, char *why, size_t nwhy);
long host_pid(void);        /* this process's id */
double clock_seconds(void); /* a monotonic clock [s] */
/* Close its input (the child exits at end of input), wait up to wait_s seconds, then kill it; reap it and remove
 * its standard-error file. */
void child_stop(Child *c, double wait_s);

#endif
