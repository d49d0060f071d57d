/* options.c: command lines and --help from one table (tools/options.h). */
#include "options.h"

#include <string.h>

/* The help column: after the widest option up to this, longer ones put
** their text two spaces after them. */
#define COL_MAX 26

static size_t label(char *buf, size_t cap, const struct skc_opt *o)
{
    int k = o->short_name ? snprintf(buf, cap, "-%c, %s", o->short_name, o->name)
                          : snprintf(buf, cap, "%s", o->name);
    if (o->arg && k >= 0 && (size_t)k < cap)
        k += snprintf(buf + k, cap - (size_t)k, " %s", o->arg);
    return k < 0 ? 0 : (size_t)k;
}

struct sink {
    FILE *f;
    char *buf;
    size_t cap, len;
};

static void put(struct sink *s, const char *text, size_t n)
{
    if (s->f) {
        fwrite(text, 1, n, s->f);
        return;
    }
    if (s->len + 1 >= s->cap)
        return;
    size_t room = s->cap - 1 - s->len;
    if (n > room)
        n = room;
    memcpy(s->buf + s->len, text, n);
    s->len += n;
    s->buf[s->len] = '\0';
}

static void puts_s(struct sink *s, const char *text)
{
    put(s, text, strlen(text));
}

static void pad(struct sink *s, size_t n)
{
    static const char sp[] = "                                        ";
    while (n > 0) {
        size_t k = n < sizeof sp - 1 ? n : sizeof sp - 1;
        put(s, sp, k);
        n -= k;
    }
}

static void help(struct sink *s, const char *head, const struct skc_opt *t, int n,
                 const char *tail)
{
    char lab[128];
    size_t col = 0;
    for (int k = 0; k < n; k++) {
        if (!t[k].name)
            continue;
        size_t w = 2 + label(lab, sizeof lab, &t[k]) + 2;
        if (w <= COL_MAX && w > col)
            col = w;
    }
    if (head)
        puts_s(s, head);
    for (int k = 0; k < n; k++) {
        const char *h = t[k].help ? t[k].help : "";
        if (!t[k].name) { /* a heading */
            puts_s(s, h);
            puts_s(s, "\n");
            continue;
        }
        size_t w = label(lab, sizeof lab, &t[k]);
        pad(s, 2);
        puts_s(s, lab);
        pad(s, 2 + w + 2 <= col ? col - 2 - w : 2);
        for (;;) {
            const char *nl = strchr(h, '\n');
            put(s, h, nl ? (size_t)(nl - h) : strlen(h));
            puts_s(s, "\n");
            if (!nl)
                break;
            h = nl + 1;
            pad(s, col);
        }
    }
    if (tail)
        puts_s(s, tail);
}

void skc_opt_help(FILE *f, const char *head, const struct skc_opt *t, int n, const char *tail)
{
    struct sink s = {f, NULL, 0, 0};
    help(&s, head, t, n, tail);
}

void skc_opt_help_text(char *buf, size_t cap, const char *head, const struct skc_opt *t, int n,
                       const char *tail)
{
    struct sink s = {NULL, buf, cap, 0};
    if (cap)
        buf[0] = '\0';
    help(&s, head, t, n, tail);
}

void skc_opt_list(FILE *f, const struct skc_opt *t, int n)
{
    for (int k = 0; k < n; k++)
        if (t[k].name)
            fprintf(f, "%s\n", t[k].name);
}

const struct skc_opt *skc_opt_find(const struct skc_opt *t, int n, const char *arg)
{
    for (int k = 0; k < n; k++) {
        if (!t[k].name)
            continue;
        size_t len = strlen(t[k].name);
        if (strncmp(arg, t[k].name, len) == 0 && (arg[len] == '\0' || arg[len] == '='))
            return &t[k];
        if (t[k].short_name && arg[0] == '-' && arg[1] == t[k].short_name && arg[2] == '\0')
            return &t[k];
    }
    return NULL;
}

int skc_opt_next(int argc, char **argv, int *i, const struct skc_opt *t, int n,
                 const struct skc_opt **hit, const char **value, char *err, size_t errlen)
{
    const char *a = argv[*i];
    *hit = NULL;
    *value = NULL;
    if (a[0] != '-' || a[1] == '\0')
        return 0;
    const struct skc_opt *o = skc_opt_find(t, n, a);
    if (!o) {
        snprintf(err, errlen, "unknown option %s", a);
        return -1;
    }
    const char *eq = a[1] == '-' ? strchr(a, '=') : NULL;
    if (!o->arg) {
        if (eq) {
            snprintf(err, errlen, "%s takes no value", o->name);
            return -1;
        }
    } else if (eq) {
        *value = eq + 1;
    } else if (*i + 1 < argc) {
        *value = argv[++*i];
    } else {
        snprintf(err, errlen, "%s needs a value", o->name);
        return -1;
    }
    *hit = o;
    return 1;
}

int skc_opt_parse(const struct skc_opt_prog *p, const struct skc_opt *t, int n, int argc,
                  char **argv, const char **pos, int max_pos, int *n_pos)
{
    char err[256];
    skc_opt_help_text(p->usage, p->cap, p->head, t, n, p->tail);
    *n_pos = 0;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--list-options") == 0) {
            skc_opt_list(stdout, t, n);
            return 0;
        }
        const struct skc_opt *o;
        const char *v;
        int r = skc_opt_next(argc, argv, &i, t, n, &o, &v, err, sizeof err);
        if (r < 0) {
            fprintf(stderr, "%s: %s\n\n%s", p->name, err, p->usage);
            return 2;
        }
        if (r == 0) {
            if (*n_pos >= max_pos) {
                fprintf(stderr, "%s: %s: %s\n\n%s", p->name, p->too_many, argv[i], p->usage);
                return 2;
            }
            pos[(*n_pos)++] = argv[i];
            continue;
        }
        if (strcmp(o->name, "--help") == 0) {
            fputs(p->usage, stdout);
            return 0;
        }
        if (o->value)
            *o->value = v;
        if (o->set)
            *o->set = 1;
    }
    return SKC_OPT_GO;
}
