/* cli.c: command-line helpers shared by skelcal's programs (tools/cli.h). */
#define _XOPEN_SOURCE 700 /* posix_openpt, grantpt, unlockpt, ptsname; cfmakeraw below */
#define _DEFAULT_SOURCE
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

static const char *missing;

int skc_cli_opt(int argc, char **argv, int *i, const char *name, const char **value)
{
    const char *a = argv[*i];
    size_t n = strlen(name);
    if (strncmp(a, name, n) != 0)
        return 0;
    if (a[n] == '=') {
        *value = a + n + 1;
        return 1;
    }
    if (a[n] != '\0')
        return 0;
    if (*i + 1 >= argc) {
        if (!missing)
            missing = name;
        *value = NULL;
        return 1;
    }
    *value = argv[++*i];
    return 1;
}

const char *skc_cli_missing_value(void)
{
    return missing;
}

int skc_cli_usage(const char *prog, const char *usage, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s: ", prog);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n\n%s", usage);
    return 2;
}

int skc_cli_number(const char *s, double *out)
{
    char *end;
    if (!s || !*s)
        return 0;
    errno = 0;
    *out = strtod(s, &end);
    return *end == '\0' && errno == 0 && isfinite(*out);
}

int skc_cli_slurp(const char *path, char *buf, size_t cap, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot open %s: %s\n", path, strerror(errno));
        return -1;
    }
    size_t n = fread(buf, 1, cap - 1, f);
    int bad = ferror(f), more = !feof(f) && fgetc(f) != EOF;
    fclose(f);
    if (bad || more) {
        fprintf(stderr, "%s: %s\n", path, bad ? "read error" : "file too large");
        return -1;
    }
    buf[n] = '\0';
    *len = n;
    return 0;
}

int skc_cli_split(const char *list, char *buf, size_t cap, const char **out, int max)
{
    if (!list)
        return 0;
    size_t n = strlen(list);
    if (n + 1 > cap)
        return -1;
    memcpy(buf, list, n + 1);
    int k = 0;
    char *p = buf;
    for (;;) {
        if (k >= max)
            return -1;
        out[k++] = p;
        char *c = strchr(p, ',');
        if (!c)
            break;
        *c = '\0';
        p = c + 1;
    }
    return k;
}

extern char **environ;

int skc_cli_run_sibling(const char *argv0, const char *name, char *const *args)
{
    char path[4096];
    const char *slash = argv0 ? strrchr(argv0, '/') : NULL;
    if (slash && (size_t)(slash - argv0) + strlen(name) + 2 < sizeof path) {
        memcpy(path, argv0, (size_t)(slash - argv0) + 1);
        strcpy(path + (slash - argv0) + 1, name);
        if (access(path, X_OK) != 0)
            snprintf(path, sizeof path, "%s", name);
    } else {
        snprintf(path, sizeof path, "%s", name);
    }
    char *argv[32];
    int n = 0;
    argv[n++] = path;
    for (int i = 1; args[i] && n < 31; i++)
        argv[n++] = args[i];
    argv[n] = NULL;
    pid_t pid;
    int rc = posix_spawnp(&pid, path, NULL, NULL, argv, environ);
    if (rc != 0) {
        fprintf(stderr, "cannot run %s: %s\n", path, strerror(rc));
        return -1;
    }
    int status;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int skc_cli_pty_open(int *master, int *slave, char *path, size_t cap, const char **what)
{
    *master = *slave = -1;
    *what = "posix_openpt";
    *master = posix_openpt(O_RDWR | O_NOCTTY);
    if (*master < 0 || grantpt(*master) != 0 || unlockpt(*master) != 0)
        return -1;
    *what = "ptsname";
    const char *name = ptsname(*master);
    if (!name || strlen(name) >= cap) {
        errno = name ? ENAMETOOLONG : errno;
        return -1;
    }
    snprintf(path, cap, "%s", name);
    *what = "the pty's slave";
    *slave = open(path, O_RDWR | O_NOCTTY);
    struct termios t;
    if (*slave < 0 || tcgetattr(*slave, &t) != 0)
        return -1;
    cfmakeraw(&t);
    if (tcsetattr(*slave, TCSANOW, &t) != 0)
        return -1;
    *what = "fcntl";
    int fl = fcntl(*master, F_GETFL);
    if (fl < 0 || fcntl(*master, F_SETFL, fl | O_NONBLOCK) != 0)
        return -1;
    return 0;
}
