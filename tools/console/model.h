/*
** console/model.h: what skelcal-console shows, without a terminal. Status
** lines go in (con_model_line), a screen of text rows comes out (con_render)
** for a given size; the ncurses view and the plain-text fallback only draw
** those rows.
*/
#ifndef SKC_CONSOLE_MODEL_H
#define SKC_CONSOLE_MODEL_H

#include <stddef.h>

#include "skelcal/config.h"

#define CON_NAME 32
#define CON_TEXT 192
#define CON_ALERTS 8
#define CON_LOG 8
#define CON_NODES (SKC_MAX_SENSORS + 1)
#define CON_COLS_MIN 40
#define CON_COLS_MAX 256
#define CON_ROWS_MIN 8
#define CON_ROWS_MAX (CON_NODES + CON_ALERTS + CON_LOG + 12)

/* One body of the skeleton; a joint is named after its child body. */
struct con_node {
    char name[CON_NAME];
    char parent[CON_NAME]; /* "" for a root */
    char type[16];         /* ball, hinge, undetermined; "" until told */
    char state[16];        /* guide state: done, weak, one_axis, more_motion, no_data */
    char advice[128];
    double rms_mm, sigma_mm, progress; /* NAN until told */
    double axis[3];
    int has_axis;
    /* a take through a given skeleton (joint_fit): how the take so far fits it */
    int has_fit, fits; /* fits: the line's fits=yes */
    long long fit_frames;
    double fit_rms_mm, fit_max_mm, fit_worst_s, fit_shift_mm, fit_tol_mm; /* NAN until told */
};

struct con_alert {
    char kind[8];   /* SLIP, LOOSE, MOVED, DEVICE */
    char sensor[CON_NAME];
    char text[CON_TEXT];
};

struct con_model {
    char tracker[48], port[64], device[8], hierarchy[16];
    char solved[16], done[16];
    double elapsed_s, rate_hz;
    long long frames, bad_records, bad_bytes, rejected, corrected, slips, exit_code;
    long long slips_told; /* slips with an alert: those the summary counts beyond came unseen */
    int have_summary, stopped;
    struct con_node node[CON_NODES];
    int n_nodes;
    unsigned long nodes_missed; /* bodies beyond CON_NODES */
    struct con_alert alert[CON_ALERTS]; /* oldest first, until acknowledged */
    int n_alerts;
    unsigned long alerts_missed; /* while all CON_ALERTS were unacknowledged */
    char log[CON_LOG][CON_TEXT];   /* the last events, a ring */
    int log_next, n_log;
    unsigned long lines, ignored;  /* lines read; those not status lines */
    char source[96];               /* what the console reads, for the title */
    char link[32];                 /* "", "waiting", "closed": the source's state */
};

void con_model_init(struct con_model *m, const char *source);

/* Apply one line (with or without its "\n"). 1 when it was a status line, 0
** when it was ignored (counted in m->ignored). */
int con_model_line(struct con_model *m, const char *line, size_t len);

/* Acknowledge the oldest alert; 1 if there was one. */
int con_model_ack(struct con_model *m);

enum con_color { CON_PLAIN = 0, CON_TITLE, CON_DONE, CON_WORKING, CON_NEEDS, CON_ALERT, CON_DIM };

struct con_row {
    char text[CON_COLS_MAX + 1];
    enum con_color color;
};

struct con_screen {
    int cols, rows; /* the size drawn for (clamped) */
    int n;          /* rows used */
    struct con_row row[CON_ROWS_MAX];
};

/* Lay the model out for a terminal of cols x rows. rows <= 0: as many rows
** as it takes (the plain-text view). */
void con_render(const struct con_model *m, int cols, int rows, struct con_screen *s);

/* The bar of a joint's progress: width characters, '#' for the part done. */
void con_bar(const struct con_node *j, int width, char *out);

#endif
