/*
** skelcal-console: the operator's live view of a calibration. Reads the
** daemon's status lines (skelcald --status) from its socket, a file being
** written, or stdin, and shows the take, one row per joint in hierarchy
** order with its progress towards done and the advice, slip alerts until
** acknowledged, and the last events. Full screen (ncurses) on a terminal;
** plain text when there is none (TERM=dumb, not a tty, --plain).
**
** Only reads: the daemon drops a reader that goes away or falls behind and
** carries on, so consoles may come and go, several at once.
**
** Exit status: 0 quit (q) or the input ended (plain text), 1 the input
** cannot be opened or read, 2 usage. A terminal the view cannot use gets
** plain text.
*/
#include <errno.h>
#include <fcntl.h>
#include <locale.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "options.h"
#include "console/model.h"
#include "console/view.h"
#include "skelcal/console.h"

static const char usage_head[] =
    "usage: skelcal-console [--plain] [--interval S] [--width N] [SOURCE]\n"
    "\n"
    "Shows skelcald's status lines as a live view of the calibration.\n"
    "\n"
    "  SOURCE        unix:PATH (the daemon's --status socket; waits for it and\n"
    "                reconnects), a file (read, then followed as it grows), or\n"
    "                '-' (stdin, the default)\n";
static const char usage_tail[] =
    "\n"
    "Keys: q quits, a (or space) acknowledges the oldest alert.\n"
    "NO_COLOR set: no colour. Exit status: 0 done, 1 the input cannot be opened\n"
    "or read, 2 usage.\n";
static char usage[4096]; /* usage_head, the option table, usage_tail */
static const struct skc_opt_prog cmdline = {
    "skelcal-console", usage_head, usage_tail, "one SOURCE only", usage, sizeof usage};


/* ---- the input ------------------------------------------------------------ */

enum kind { SRC_STDIN, SRC_FILE, SRC_SOCKET };

struct source {
    enum kind kind;
    const char *path;
    int fd;             /* -1 while not open */
    int ended;          /* stdin or the socket said EOF (a file never ends) */
    double next_try;    /* the socket: when to connect again */
    off_t offset;       /* the file: how far read */
    char line[SKC_LINE_MAX + 2];
    size_t len;
    int overlong;       /* discarding the rest of a line too long */
};

static struct source src;
static struct con_model model;

static int socket_connect(const char *path)
{
    struct sockaddr_un a;
    memset(&a, 0, sizeof a);
    a.sun_family = AF_UNIX;
    snprintf(a.sun_path, sizeof a.sun_path, "%s", path);
    int fd = socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0)
        return -1;
    if (connect(fd, (struct sockaddr *)&a, sizeof a) != 0) {
        close(fd);
        return -1;
    }
    return fd;
}

/* Open what is not open yet: 1 when the socket's state changed (the view
** shows it), 0, or -1 with a message when it never will be. */
static int source_open(double now)
{
    if (src.fd >= 0 || src.ended)
        return 0;
    if (src.kind == SRC_STDIN) {
        src.fd = 0;
    } else if (src.kind == SRC_FILE) {
        src.fd = open(src.path, O_RDONLY);
        if (src.fd < 0) {
            fprintf(stderr, "skelcal-console: %s: %s\n", src.path, strerror(errno));
            return -1;
        }
    } else if (now >= src.next_try) {
        src.fd = socket_connect(src.path);
        src.next_try = now + 0.5;
        /* once closed, the last take stays on screen until a daemon is back */
        char was[sizeof model.link];
        memcpy(was, model.link, sizeof was);
        if (src.fd >= 0)
            model.link[0] = '\0';
        else if (strcmp(model.link, "closed") != 0)
            snprintf(model.link, sizeof model.link, "waiting");
        return strcmp(was, model.link) != 0;
    }
    return 0;
}

static void line_done(void)
{
    if (src.overlong) {
        model.lines++;
        model.ignored++;
    } else {
        con_model_line(&model, src.line, src.len);
    }
    src.len = 0;
    src.overlong = 0;
}

/* Read what is there; 1 if anything was read. -1 on a read error. */
static int source_read(void)
{
    static char buf[8192];
    if (src.fd < 0)
        return 0;
    if (src.kind == SRC_FILE) {
        struct stat st;
        /* cut short or replaced (a new take in the same file): from the start */
        if (fstat(src.fd, &st) == 0 && st.st_size < src.offset) {
            lseek(src.fd, 0, SEEK_SET);
            src.offset = 0;
            src.len = 0;
        }
    }
    ssize_t n = read(src.fd, buf, sizeof buf);
    if (n < 0) {
        if (errno == EINTR || errno == EAGAIN)
            return 0;
        /* the daemon going away may reset the connection: a close like any other */
        if (src.kind != SRC_SOCKET) {
            fprintf(stderr, "skelcal-console: %s: %s\n", src.path, strerror(errno));
            return -1;
        }
        n = 0;
    }
    if (n == 0) {
        if (src.kind == SRC_FILE)
            return 0; /* followed: more may come */
        if (src.len)  /* a last line without its newline */
            line_done();
        if (src.kind == SRC_SOCKET) {
            close(src.fd);
            src.fd = -1;
            snprintf(model.link, sizeof model.link, "closed");
        } else {
            src.ended = 1;
            src.fd = -1;
        }
        return 1;
    }
    src.offset += n;
    for (ssize_t i = 0; i < n; i++) {
        if (buf[i] == '\n') {
            line_done();
        } else if (src.len < SKC_LINE_MAX) {
            src.line[src.len++] = buf[i];
        } else {
            src.overlong = 1;
        }
    }
    return 1;
}

/* ---- the plain-text view ------------------------------------------------- */

static void plain_print(int cols)
{
    static struct con_screen s;
    con_render(&model, cols, 0, &s);
    for (int i = 0; i < s.n; i++)
        printf("%s\n", s.row[i].text);
    printf("\n");
    fflush(stdout);
}

int main(int argc, char **argv)
{
    const char *interval_s = NULL, *width_s = NULL, *in = NULL;
    int plain = 0;
    const struct skc_opt options[] = {
        {"--plain", 0, NULL,
         "plain text even on a terminal: the view printed every\n"
         "interval while it changes, and once more when the input ends",
         NULL, &plain},
        {"--interval", 0, "S", "seconds between redraws (default 0.25; plain text 1)",
         &interval_s, NULL},
        {"--width", 0, "N", "plain text: columns (default $COLUMNS, else 80)", &width_s, NULL},
        {"--help", 'h', NULL, "this text", NULL, NULL},
    };
    int n_pos = 0;
    int rc_opt = skc_opt_parse(&cmdline, options, SKC_OPT_N(options), argc, argv, &in, 1, &n_pos);
    if (rc_opt != SKC_OPT_GO)
        return rc_opt;
    double interval = -1, width = -1;
    if (interval_s && (!skc_cli_number(interval_s, &interval) || interval < 0.05 ||
                       interval > 60))
        return skc_cli_usage("skelcal-console", usage, "--interval %s: 0.05 to 60 s",
                             interval_s);
    if (width_s && (!skc_cli_number(width_s, &width) || width < CON_COLS_MIN ||
                    width > CON_COLS_MAX || width != (int)width))
        return skc_cli_usage("skelcal-console", usage, "--width %s: %d to %d columns", width_s,
                             CON_COLS_MIN, CON_COLS_MAX);
    if (!in || strcmp(in, "-") == 0) {
        src.kind = SRC_STDIN;
        src.path = "stdin";
    } else if (strncmp(in, "unix:", 5) == 0) {
        src.kind = SRC_SOCKET;
        src.path = in + 5;
        if (!*src.path || strlen(src.path) >= sizeof((struct sockaddr_un *)0)->sun_path)
            return skc_cli_usage("skelcal-console", usage, "%s: an empty or too long path",
                                 in);
    } else {
        src.kind = SRC_FILE;
        src.path = in;
    }
    src.fd = -1;
    con_model_init(&model, in ? in : "stdin");

    setlocale(LC_ALL, "");
    skc_cli_catch_stop(1);

    const char *term = getenv("TERM"), *no_color = getenv("NO_COLOR");
    if (!plain && (!isatty(1) || !term || !*term || strcmp(term, "dumb") == 0))
        plain = 1;
    /* keys come from the terminal, whatever the status lines come from */
    if (!plain && con_view_open(src.kind != SRC_STDIN && isatty(0) ? "/dev/stdin" : "/dev/tty",
                                no_color && *no_color) != 0)
        plain = 1;
    if (interval < 0)
        interval = plain ? 1.0 : 0.25;
    int cols = width > 0 ? (int)width : 80;
    if (plain && width < 0 && getenv("COLUMNS")) {
        double c;
        if (skc_cli_number(getenv("COLUMNS"), &c) && c >= CON_COLS_MIN && c <= CON_COLS_MAX)
            cols = (int)c;
    }

    int rc = 0, dirty = 1;
    double last_draw = 0;
    while (!skc_cli_stop) {
        double now = skc_cli_mono_s();
        int opened = source_open(now);
        if (opened < 0) {
            rc = 1;
            break;
        }
        dirty |= opened;
        struct pollfd pf[2];
        int n = 0, src_i = -1, key_i = -1;
        /* a regular file always polls readable: it is read on the clock */
        if (src.fd >= 0 && src.kind != SRC_FILE) {
            pf[n] = (struct pollfd){src.fd, POLLIN, 0};
            src_i = n++;
        }
        if (!plain) {
            pf[n] = (struct pollfd){con_view_key_fd(), POLLIN, 0};
            key_i = n++;
        }
        int wait_ms = src.kind == SRC_FILE ? 100 : (int)(1000 * interval);
        int r = poll(pf, (nfds_t)n, wait_ms);
        if (r < 0 && errno != EINTR) {
            perror("skelcal-console: poll");
            rc = 1;
            break;
        }
        if ((src_i >= 0 && r > 0 && pf[src_i].revents) || src.kind == SRC_FILE) {
            /* a bounded number of reads a turn, so a fast writer cannot starve
            ** the keys; a file's backlog (a long take) in bigger helpings */
            int turns = src.kind == SRC_FILE ? 256 : 16;
            for (int k = 0; k < turns; k++) {
                int got = source_read();
                if (got < 0) {
                    rc = 1;
                    skc_cli_stop = 1;
                    break;
                }
                if (!got)
                    break;
                dirty = 1;
                if (src.fd < 0 || src.kind != SRC_FILE)
                    break;
            }
        }
        if (!plain && key_i >= 0) {
            int c;
            while ((c = con_view_key()) >= 0) {
                if (c == 'q' || c == 'Q')
                    skc_cli_stop = 1;
                else if (c == 'a' || c == 'A' || c == ' ')
                    dirty |= con_model_ack(&model);
                else if (c == 'R')
                    dirty = 1;
            }
        }
        int finished = plain && (src.ended || strcmp(model.link, "closed") == 0);
        now = skc_cli_mono_s();
        if (dirty && (now - last_draw >= interval || finished)) {
            if (plain) {
                plain_print(cols);
            } else {
                static struct con_screen s;
                int w, h;
                con_view_size(&w, &h);
                con_render(&model, w, h, &s);
                con_view_draw(&s);
            }
            dirty = 0;
            last_draw = now;
        }
        if (finished)
            break;
        if (src.ended && !*model.link) {
            snprintf(model.link, sizeof model.link, "ended");
            dirty = 1;
        }
    }
    if (!plain)
        con_view_close();
    return rc;
}
