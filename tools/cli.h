/* cli.h: command-line helpers shared by skelcal's programs. */
#ifndef SKELCAL_TOOLS_CLI_H
#define SKELCAL_TOOLS_CLI_H

#include <stddef.h>

/* If argv[*i] is `name VALUE` or `name=VALUE`: *value = VALUE, *i advanced,
** return 1. A missing VALUE is remembered (skc_cli_missing_value) and still
** returns 1. Otherwise 0. */
int skc_cli_opt(int argc, char **argv, int *i, const char *name, const char **value);

/* The option whose value was missing, or NULL. */
const char *skc_cli_missing_value(void);

/* "prog: <message>" and the usage text on stderr; returns 2 (usage error). */
int skc_cli_usage(const char *prog, const char *usage, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Whole string as a finite double. */
int skc_cli_number(const char *s, double *out);

/* Read a whole file into buf (cap bytes, NUL-terminated). 0 on success, else
** -1 with a message on stderr. */
int skc_cli_slurp(const char *path, char *buf, size_t cap, size_t *len);

/* Split a comma list into buf (cap bytes); out[] points into buf. Returns the
** count, 0 for a NULL list, -1 when it does not fit. */
int skc_cli_split(const char *list, char *buf, size_t cap, const char **out, int max);

/* Run the program `name` that sits beside argv0 (else on PATH) with args
** (NULL-terminated, args[0] ignored and replaced by the path), and wait.
** Returns its exit status, or -1 with a message on stderr. */
int skc_cli_run_sibling(const char *argv0, const char *name, char *const *args);

/* A pseudo-terminal for a tracker played by a program: path names the slave
** (what skelcald opens), the master is non-blocking, and our own slave
** descriptor is raw before any byte (a fresh pty is cooked and would mangle
** records; it also keeps the pty open between readers, and FIONREAD on it
** tells what the reader has not read yet). 0, or -1 with errno and *what
** naming the step that failed. */
int skc_cli_pty_open(int *master, int *slave, char *path, size_t cap, const char **what);

#endif
