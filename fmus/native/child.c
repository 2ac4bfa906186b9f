/* A child process behind framed requests (child.h). A frame is a 4-byte
 * little-endian length and that many bytes. POSIX: a socket pair is the
 * child's standard input and output (a write to a dead child fails with
 * EPIPE, never SIGPIPE: MSG_NOSIGNAL or SO_NOSIGPIPE); every descriptor of
 * the host is closed in the child. Windows: two anonymous pipes. */

#if !defined(_WIN32)
#define _POSIX_C_SOURCE 200809L
#if defined(__APPLE__)
#define _DARWIN_C_SOURCE /* SO_NOSIGPIPE */
#endif
#endif

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "child.h"

/* --- buffers ------------------------------------------------------------------ */

int buf_put(Buffer *b, const void *bytes, size_t n) {
    if (b->size + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->size + n) cap *= 2;
        unsigned char *d = realloc(b->data, cap);
        if (!d) return 0;
        b->data = d, b->cap = cap;
    }
    if (n) memcpy(b->data + b->size, bytes, n);
    b->size += n;
    return 1;
}

int buf_get(Buffer *b, void *bytes, size_t n) {
    if (b->at + n > b->size) return 0;
    if (n) memcpy(bytes, b->data + b->at, n);
    b->at += n;
    return 1;
}

void buf_clear(Buffer *b) { b->size = b->at = 0; }

void buf_free(Buffer *b) {
    free(b->data);
    memset(b, 0, sizeof *b);
}

static void put_length(unsigned char out[4], size_t n) {
    for (int i = 0; i < 4; i++) out[i] = (unsigned char)((uint32_t)n >> (8 * i));
}

static size_t get_length(const unsigned char in[4]) {
    uint32_t n = 0;
    for (int i = 0; i < 4; i++) n |= (uint32_t)in[i] << (8 * i);
    return n;
}

/* The last lines of a child's standard-error file, on one line ("a | b | c"). */
static void error_tail(const char *path, char *out, size_t size) {
    char text[2048];
    size_t n = 0;
    FILE *f = fopen(path, "rb");
    out[0] = 0;
    if (!f) return;
    if (fseek(f, 0, SEEK_END) == 0) {
        long end = ftell(f);
        long from = end > (long)sizeof text - 1 ? end - (long)sizeof text + 1 : 0;
        if (fseek(f, from, SEEK_SET) == 0) n = fread(text, 1, sizeof text - 1, f);
    }
    fclose(f);
    text[n] = 0;
    while (n && (text[n - 1] == '\n' || text[n - 1] == '\r')) text[--n] = 0;
    const char *start = text;
    int lines = 0;
    for (size_t i = n; i-- > 0;)
        if (text[i] == '\n' && ++lines == 8) {
            start = text + i + 1;
            break;
        }
    size_t k = 0;
    for (const char *p = start; *p && k + 4 < size; p++) {
        if (*p == '\r') continue;
        if (*p == '\n') out[k++] = ' ', out[k++] = '|', out[k++] = ' ';
        else out[k++] = *p;
    }
    out[k] = 0;
}

#if defined(_WIN32)
/* --- Windows ------------------------------------------------------------------ */
#include <windows.h>

struct Child {
    HANDLE process, to_child, from_child;
    DWORD pid;
    char errpath[MAX_PATH];
};

int find_program(const char *program, char *out, size_t size, char *why, size_t nwhy) {
    DWORD n = SearchPathA(NULL, program, ".exe", (DWORD)size, out, NULL);
    if (n == 0 || n >= size) {
        snprintf(why, nwhy, "'%s' was not found (as a path, nor on PATH)", program);
        return 0;
    }
    return 1;
}

/* One argument quoted for CreateProcess's command line (backslashes before a quote doubled). */
static void quote(const char *arg, Buffer *line) {
    buf_put(line, "\"", 1);
    for (const char *p = arg;; p++) {
        size_t slashes = 0;
        while (*p == '\\') p++, slashes++;
        size_t twice = (*p == '"' || *p == 0) ? 2 * slashes : slashes;
        for (size_t i = 0; i < twice; i++) buf_put(line, "\\", 1);
        if (*p == 0) break;
        if (*p == '"') buf_put(line, "\\", 1);
        buf_put(line, p, 1);
    }
    buf_put(line, "\" ", 2);
}

Child *child_start(const char *const argv[], char *why, size_t nwhy) {
    Child *c = calloc(1, sizeof *c);
    Buffer line = {0};
    SECURITY_ATTRIBUTES inherit = {sizeof inherit, NULL, TRUE};
    HANDLE in_r = NULL, in_w = NULL, out_r = NULL, out_w = NULL, err = INVALID_HANDLE_VALUE;
    char folder[MAX_PATH];
    if (!c) return NULL;
    if (!GetTempPathA(sizeof folder, folder) || !GetTempFileNameA(folder, "slo", 0, c->errpath)
        || (err = CreateFileA(c->errpath, GENERIC_WRITE, FILE_SHARE_READ | FILE_SHARE_WRITE, &inherit, CREATE_ALWAYS,
                              FILE_ATTRIBUTE_TEMPORARY, NULL)) == INVALID_HANDLE_VALUE
        || !CreatePipe(&in_r, &in_w, &inherit, 0) || !CreatePipe(&out_r, &out_w, &inherit, 0)
        || !SetHandleInformation(in_w, HANDLE_FLAG_INHERIT, 0)
        || !SetHandleInformation(out_r, HANDLE_FLAG_INHERIT, 0)) {
        snprintf(why, nwhy, "cannot make its pipes (Windows error %lu)", (unsigned long)GetLastError());
        goto fail;
    }
    for (int i = 0; argv[i]; i++) quote(argv[i], &line);
    buf_put(&line, "", 1);
    STARTUPINFOA si;
    PROCESS_INFORMATION pi;
    memset(&si, 0, sizeof si);
    si.cb = sizeof si;
    si.dwFlags = STARTF_USESTDHANDLES;
    si.hStdInput = in_r, si.hStdOutput = out_w, si.hStdError = err;
    if (!CreateProcessA(NULL, (char *)line.data, NULL, NULL, TRUE, CREATE_NO_WINDOW, NULL, NULL, &si, &pi)) {
        snprintf(why, nwhy, "cannot start %s (Windows error %lu)", argv[0], (unsigned long)GetLastError());
        goto fail;
    }
    CloseHandle(pi.hThread);
    CloseHandle(in_r), CloseHandle(out_w), CloseHandle(err);
    c->process = pi.hProcess, c->pid = pi.dwProcessId, c->to_child = in_w, c->from_child = out_r;
    buf_free(&line);
    return c;
fail:
    if (in_r) CloseHandle(in_r), CloseHandle(in_w);
    if (out_r) CloseHandle(out_r), CloseHandle(out_w);
    if (err != INVALID_HANDLE_VALUE) CloseHandle(err);
    if (c->errpath[0]) DeleteFileA(c->errpath);
    buf_free(&line);
    free(c);
    return NULL;
}

static int write_all(Child *c, const unsigned char *p, size_t n) {
    while (n) {
        DWORD done = 0;
        if (!WriteFile(c->to_child, p, n > 1u << 30 ? 1u << 30 : (DWORD)n, &done, NULL)) return 0;
        p += done, n -= done;
    }
    return 1;
}

static int read_all(Child *c, unsigned char *p, size_t n) {
    while (n) {
        DWORD done = 0;
        if (!ReadFile(c->from_child, p, n > 1u << 30 ? 1u << 30 : (DWORD)n, &done, NULL) || done == 0) return 0;
        p += done, n -= done;
    }
    return 1;
}

static void how_it_ended(Child *c, char *why, size_t nwhy) {
    DWORD code = 0;
    char tail[1024];
    if (WaitForSingleObject(c->process, 1000) != WAIT_OBJECT_0) TerminateProcess(c->process, 1);
    WaitForSingleObject(c->process, INFINITE);
    GetExitCodeProcess(c->process, &code);
    error_tail(c->errpath, tail, sizeof tail);
    snprintf(why, nwhy, "the child process (pid %lu) exited with code %lu; its last lines on stderr: %s",
             (unsigned long)c->pid, (unsigned long)code, tail[0] ? tail : "(none)");
}

long host_pid(void) { return (long)GetCurrentProcessId(); }

double clock_seconds(void) {
    LARGE_INTEGER t, f;
    QueryPerformanceCounter(&t), QueryPerformanceFrequency(&f);
    return (double)t.QuadPart / (double)f.QuadPart;
}

void child_stop(Child *c, double wait_s) {
    if (!c) return;
    CloseHandle(c->to_child);
    if (WaitForSingleObject(c->process, (DWORD)(wait_s * 1000)) != WAIT_OBJECT_0) TerminateProcess(c->process, 1);
    WaitForSingleObject(c->process, INFINITE);
    CloseHandle(c->from_child);
    CloseHandle(c->process);
    DeleteFileA(c->errpath);
    free(c);
}

#else
/* --- POSIX -------------------------------------------------------------------- */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#ifndef MSG_NOSIGNAL
#define MSG_NOSIGNAL 0 /* macOS: SO_NOSIGPIPE on the socket instead */
#endif

struct Child {
    pid_t pid;
    int fd;  /* the host's end of the socket pair */
    int gone; /* reaped */
    char errpath[512];
};

static int executable(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode) && access(path, X_OK) == 0;
}

int find_program(const char *program, char *out, size_t size, char *why, size_t nwhy) {
    if (strchr(program, '/')) {
        struct stat st;
        if (stat(program, &st) != 0) snprintf(why, nwhy, "'%s' does not exist", program);
        else if (!executable(program)) snprintf(why, nwhy, "'%s' is not an executable file", program);
        else return snprintf(out, size, "%s", program), 1;
        return 0;
    }
    const char *path = getenv("PATH");
    for (const char *p = path ? path : ""; *p;) {
        const char *end = strchr(p, ':');
        size_t n = end ? (size_t)(end - p) : strlen(p);
        snprintf(out, size, "%.*s/%s", (int)n, p, program);
        if (n && executable(out)) return 1;
        p += n + (end != NULL);
    }
    snprintf(why, nwhy, "'%s' was not found on PATH", program);
    return 0;
}

static void no_inherit(int fd) { fcntl(fd, F_SETFD, fcntl(fd, F_GETFD) | FD_CLOEXEC); }

Child *child_start(const char *const argv[], char *why, size_t nwhy) {
    Child *c = calloc(1, sizeof *c);
    int sv[2] = {-1, -1}, err = -1;
    if (!c) return NULL;
    const char *tmp = getenv("TMPDIR");
    snprintf(c->errpath, sizeof c->errpath, "%s/slosh_child_XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if ((err = mkstemp(c->errpath)) < 0 || socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) {
        snprintf(why, nwhy, "cannot make its socket or its stderr file %s (%s)", c->errpath, strerror(errno));
        goto fail;
    }
    no_inherit(err), no_inherit(sv[0]), no_inherit(sv[1]);
#if defined(SO_NOSIGPIPE)
    int one = 1;
    setsockopt(sv[0], SOL_SOCKET, SO_NOSIGPIPE, &one, sizeof one);
#endif
    long max_fd = sysconf(_SC_OPEN_MAX);
    if (max_fd < 0 || max_fd > 65536) max_fd = 65536;
    c->pid = fork();
    if (c->pid < 0) {
        snprintf(why, nwhy, "cannot fork (%s)", strerror(errno));
        goto fail;
    }
    if (c->pid == 0) { /* the child: only async-signal-safe calls until exec */
        dup2(sv[1], 0), dup2(sv[1], 1), dup2(err, 2);
        for (long fd = 3; fd < max_fd; fd++) close((int)fd);
        execv(argv[0], (char *const *)argv);
        static const char msg[] = "exec of the child's program failed\n";
        ssize_t ignored = write(2, msg, sizeof msg - 1);
        (void)ignored;
        _exit(127);
    }
    close(sv[1]), close(err);
    c->fd = sv[0];
    return c;
fail:
    if (err >= 0) close(err), unlink(c->errpath);
    if (sv[0] >= 0) close(sv[0]), close(sv[1]);
    free(c);
    return NULL;
}

static int write_all(Child *c, const unsigned char *p, size_t n) {
    while (n) {
        ssize_t done = send(c->fd, p, n, MSG_NOSIGNAL);
        if (done < 0 && errno == EINTR) continue;
        if (done <= 0) return 0;
        p += done, n -= (size_t)done;
    }
    return 1;
}

static int read_all(Child *c, unsigned char *p, size_t n) {
    while (n) {
        ssize_t done = recv(c->fd, p, n, 0);
        if (done < 0 && errno == EINTR) continue;
        if (done <= 0) return 0;
        p += done, n -= (size_t)done;
    }
    return 1;
}

static void sleep_ms(long ms) {
    struct timespec t = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&t, NULL);
}

/* Wait for the child up to wait_s seconds, then kill it; reap it; its wait status. */
static int reap(Child *c, double wait_s) {
    int status = 0;
    for (long waited = 0;; waited += 10) {
        pid_t r = waitpid(c->pid, &status, WNOHANG);
        if (r == c->pid || (r < 0 && errno != EINTR)) break;
        if (waited >= wait_s * 1000) {
            kill(c->pid, SIGKILL);
            while (waitpid(c->pid, &status, 0) < 0 && errno == EINTR) {
            }
            break;
        }
        sleep_ms(10);
    }
    c->gone = 1;
    return status;
}

static void how_it_ended(Child *c, char *why, size_t nwhy) {
    char tail[1024], ended[64];
    int status = c->gone ? 0 : reap(c, 1.0);
    if (WIFSIGNALED(status)) snprintf(ended, sizeof ended, "was killed by signal %d", WTERMSIG(status));
    else snprintf(ended, sizeof ended, "exited with status %d", WEXITSTATUS(status));
    error_tail(c->errpath, tail, sizeof tail);
    snprintf(why, nwhy, "the child process (pid %ld) %s; its last lines on stderr: %s", (long)c->pid, ended,
             tail[0] ? tail : "(none)");
}

long host_pid(void) { return (long)getpid(); }

double clock_seconds(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void child_stop(Child *c, double wait_s) {
    if (!c) return;
    close(c->fd); /* the child reads the end of its input and exits */
    if (!c->gone) reap(c, wait_s);
    unlink(c->errpath);
    free(c);
}
#endif

/* --- requests (both systems) ----------------------------------------------------- */

int child_call(Child *c, const Buffer *request, Buffer *reply, char *why, size_t nwhy) {
    unsigned char head[4];
    buf_clear(reply);
    if (request) put_length(head, request->size);
    if ((!request || (write_all(c, head, 4) && write_all(c, request->data, request->size))) && read_all(c, head, 4)) {
        size_t n = get_length(head);
        if (reply->cap < n) {
            unsigned char *d = realloc(reply->data, n);
            if (!d) {
                snprintf(why, nwhy, "out of memory for a reply of %zu bytes", n);
                return 0;
            }
            reply->data = d, reply->cap = n;
        }
        if (read_all(c, reply->data, n)) {
            reply->size = n;
            return 1;
        }
    }
    how_it_ended(c, why, nwhy);
    return 0;
}
