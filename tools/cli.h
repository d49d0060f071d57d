/* cli.h: command-line helpers shared by skelcal's programs. */
#ifndef SKELCAL_TOOLS_CLI_H
#define SKELCAL_TOOLS_CLI_H

#include <signal.h>
#include <stddef.h>
#include <stdio.h>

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

/* ---- settings, validated by the same code in every program ------------- */

/* --scale: a Flock of Birds full scale, 36, 72 or 144 (inches). 1 if valid. */
int skc_cli_scale(const char *s, double *out);

/* n sensors on tracker (fob, fastrak, liberty; anything else: no limit but
** SKC_MAX_SENSORS): 0, or 2 after one line "prog: what: N sensors; a <tracker>
** has at most M <stations>". */
int skc_cli_sensor_count(const char *prog, const char *what, const char *tracker, int n);

/* --sensors: split the comma list into buf and check the names: none empty,
** none named twice, none too long, no more than max and than the tracker
** (when not NULL: fob, fastrak, liberty) can have. Returns the count (0 for a
** NULL list), or -1 after one line "prog: --sensors: <what is wrong>". */
int skc_cli_sensor_names(const char *prog, const char *list, const char *tracker, char *buf,
                         size_t cap, const char **out, int max);

struct skc_stream;
struct skc_unused;
/* What of the take's input reached no frame, by reason (the reader's bad
** records, the framer's backward times, duplicates, sensors out of range). */
void skc_cli_unused(const struct skc_stream *s, struct skc_unused *u);

/* ---- paths, checked before anything is read or written ----------------- */

struct skc_cli_path {
    const char *opt;  /* "--report", or "INPUT" */
    const char *path; /* NULL: not given */
};

/* Refuse, with one line "prog: ..." and 2: an output that is one of the
** inputs or another output (the same file, by device and inode, also under
** another name), an output that is a directory, an output whose directory is
** missing or not writable. */
int skc_cli_check_paths(const char *prog, const struct skc_cli_path *in, int n_in,
                        const struct skc_cli_path *out, int n_out);

/* An output directory (--plots DIR): an existing directory that can be
** written, or a name that can be made (its parent writable). 0, or 2 after
** one line "prog: opt DIR: ...". */
int skc_cli_check_out_dir(const char *prog, const char *opt, const char *dir);

/* A serial port must be a character device (a tty, a pty, a USB adapter):
** anything else (a regular file, a directory) is refused with one line and 2
** before a byte is written. A port that does not exist yet is accepted (a
** USB adapter plugged in later: the daemon retries). */
int skc_cli_check_port(const char *prog, const char *opt, const char *path);

/* ---- outputs: a temporary file beside the target, renamed when complete - */

struct skc_cli_out {
    FILE *f;          /* write here */
    const char *path; /* the target */
    char tmp[4200];   /* PATH.tmp, or "" when written in place */
};

/* Open path for writing through a temporary file (in place when path is not
** a regular file, e.g. /dev/stdout: renaming over a device node would
** replace the node). NULL with one line on stderr. */
FILE *skc_cli_out_open(struct skc_cli_out *o, const char *prog, const char *path);

/* Flush, fsync, close and rename into place. 0, or -1 with one line on stderr
** (the old file is left as it was). */
int skc_cli_out_commit(struct skc_cli_out *o, const char *prog);

/* Close and remove the temporary file: the old file is left as it was. */
void skc_cli_out_abort(struct skc_cli_out *o);

/* Seconds on CLOCK_MONOTONIC: the programs' pacing and timeouts (never a take's
** time, which the stream keeps). */
double skc_cli_mono_s(void);

/* A program's stop: SIGINT and SIGTERM (and SIGHUP when hangup) set
** skc_cli_stop to the signal's number, for its loops to end at the next
** turn; SIGPIPE is ignored (a reader gone is a failed write, not an end). */
extern volatile sig_atomic_t skc_cli_stop;
void skc_cli_catch_stop(int hangup);

#endif
