/* options.h: one table of options per program, from which its command line
** is parsed and its --help printed, so the two cannot differ (and the man
** page is tested against the table: --list-options). Plain C library only:
** the simulator's command line uses it too. */
#ifndef SKELCAL_TOOLS_OPTIONS_H
#define SKELCAL_TOOLS_OPTIONS_H

#include <stddef.h>
#include <stdio.h>

struct skc_opt {
    const char *name;   /* "--port"; NULL: a line of the help only (a heading) */
    char short_name;    /* 'h' for -h, or 0 */
    const char *arg;    /* the value's name in the help ("PATH"); NULL: a flag */
    const char *help;   /* the help text; '\n' starts a continuation line */
    const char **value; /* where the value goes (options with arg), or NULL */
    int *set;           /* flags: set to 1 here, or NULL */
};

/* The help text on f: head, the table's options (one column, the help
** wrapped at its '\n's), tail; head or tail may be NULL. */
void skc_opt_help(FILE *f, const char *head, const struct skc_opt *t, int n, const char *tail);

/* The same into buf (cap bytes, NUL-terminated, cut if too small). */
void skc_opt_help_text(char *buf, size_t cap, const char *head, const struct skc_opt *t, int n,
                       const char *tail);

/* The table's option names, one a line (--list-options). */
void skc_opt_list(FILE *f, const struct skc_opt *t, int n);

/* The entry arg names (--name, --name=VALUE, or -x for its short name), or
** NULL. */
const struct skc_opt *skc_opt_find(const struct skc_opt *t, int n, const char *arg);

/* One step over argv[*i]: 1 for an option of the table (*hit; its value in
** *value, *i past it), 0 for an argument that is no option ("-" or not
** starting with '-'), -1 with a message in err (an unknown option, a value
** missing or given to a flag). */
int skc_opt_next(int argc, char **argv, int *i, const struct skc_opt *t, int n,
                 const struct skc_opt **hit, const char **value, char *err, size_t errlen);

/* A program's command line: its name, the help's text before and after the
** options (either NULL), where its help text is made (usage, cap bytes: for
** the usage errors found after parsing), and what to say when there are more
** arguments than it takes. */
struct skc_opt_prog {
    const char *name, *head, *tail, *too_many;
    char *usage;
    size_t cap;
};

/* Parse argv by the table: the help text made in p->usage first; values and
** flags into their places, the other arguments into pos[] (at most max_pos;
** one more: "prog: <too_many>: ARG"). Returns SKC_OPT_GO to go on, else the
** program's exit status: 0 after --help (or -h when the table has it) printed
** the help on stdout or --list-options the table's names, 2 after a usage
** error ("prog: <what>" and the help on stderr). */
#define SKC_OPT_GO (-1)
int skc_opt_parse(const struct skc_opt_prog *p, const struct skc_opt *t, int n, int argc,
                  char **argv, const char **pos, int max_pos, int *n_pos);

#define SKC_OPT_N(t) ((int)(sizeof(t) / sizeof((t)[0])))

#endif
