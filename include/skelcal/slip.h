/*
** skelcal/slip.h: online detection of a sensor slipping on the skin, which
** sensor it was, by how much, and the restart of the joints it moved.
**
** The idea. Let joint j join child c and parent p, fitted so far at c (in c's
** frame) and l (in p's). Its residual in frame k is
**     e_k = R_c c + t_c - (R_p l + t_p)              (world frame)
** If c's sensor slips on its bone, the joint point moves in c's frame from c
** to c' = c + D (every point of that body moves by the same D there, for a
** sliding sensor), and from then on e_k = -R_c D: seen in c's own frame,
** R_c^T e_k = -D is constant, while seen in p's frame, R_p^T e_k turns with the
** joint and averages smaller. A slip of p gives R_p^T e_k = +D on each of p's
** joints (with the sign of the side: +D where p is the parent, -D where it is
** the child). So:
**
**   detect    per joint, the mean residual over a short window (a ring of
**             SKC_SLIP_BLOCKS blocks of SKC_SLIP_BLOCK_FRAMES frames: block
**             sums, fixed memory) expressed in the child's and in the
**             parent's frame; a joint is flagged when the larger of the two
**             exceeds max(SKC_SLIP_MIN_M, SKC_SLIP_K x its own quiet level)
**             for SKC_SLIP_PERSIST windows in a row. The quiet level is an
**             exponential average of the same statistic while nothing is
**             flagged (skin motion and model error make it a few mm, and it
**             differs per joint). A joint is only watched once its fit is
**             good (armed: solved, sigma < SKC_SLIP_ARM_SIGMA_M, at least
**             SKC_SLIP_ARM_FRAMES frames), and learns its quiet level for a
**             full window before it may flag.
**   name      for each end b of a flagged joint, the displacements D_j its
**             joints show on b's side are averaged; score(b) = |mean D| *
**             sqrt(joints of b). The body that slipped shows one D on every
**             joint; the neighbour shows it, rotated, on one joint only.
**   measure   onset = the start of the earliest block of the trailing run
**             whose block mean is above half the window's shift; shift =
**             |mean D| over the blocks since the onset (m, sensor frame).
**   confirm   the slip is only suspected at first (reported at once); for
**             SKC_SLIP_CONFIRM_S the affected joints are also accumulated
**             afresh from the onset (shadow sums), and the windows are
**             checked: if at least SKC_SLIP_CONFIRM_FRAC of them still show
**             the shift the slip is confirmed, else it was transient (a
**             loose sensor swinging on a battery pack, a knock) and nothing
**             is restarted: the main sums carried on meanwhile. A sensor
**             found transient SKC_SLIP_LOOSE_AFTER times is loose: its
**             suspicions are still reported but never restart anything (a
**             loose mount would otherwise restart its joints again and
**             again; re-tape it).
**   restart   a confirmed slip replaces the affected joints' accumulators by
**             their shadow sums (the calibration converges to the new
**             placement; what was fitted before is kept in the event as the
**             segment that ended); in the inferred mode every other pair of
**             the slipped sensor starts from zero.
**
** Cost per frame and joint: one more pair update and two 3x3 products.
** Memory per joint: (SKC_SLIP_BLOCKS + 1) block sums of 36 doubles.
** With SKC_PAIR_FLOAT_BLOCK (an FPU without double) the block being filled
** and the shadow sums are summed in float (skelcal/pair_block.h), folded
** into their double sums when the block completes (every
** SKC_SLIP_BLOCK_FRAMES frames; the shadows every SKC_PAIR_BLOCK_FRAMES):
** what a block holds then differs from the double path's by the float
** bounds of pair_block.h, which no threshold here comes near.
*/
#ifndef SKELCAL_SLIP_H
#define SKELCAL_SLIP_H

#include <stdint.h>

#include "skelcal/config.h"
#include "skelcal/joint.h"
#include "skelcal/pair.h"
#include "skelcal/pair_block.h"

/* One block of a joint's ring: sums over up to SKC_SLIP_BLOCK_FRAMES frames. */
struct skc_slip_block {
    struct skc_pair pair; /* the block's share of the joint's normal equations,
                          ** child first */
    double m_c[3];        /* sum of R_c^T e_k (residual in the child's frame) */
    double m_p[3];        /* sum of R_p^T e_k (in the parent's frame) */
    uint32_t n;           /* frames with a residual (joint armed) */
    double t0_s;          /* time of the block's first frame */
};

/* A joint's watch, kept under the child's index. */
struct skc_slip_joint {
    int parent;                                /* -1: not watching */
    struct skc_slip_block cur;                 /* the block being filled */
    struct skc_slip_block ring[SKC_SLIP_BLOCKS];
    int head;                                  /* next ring slot to write */
    int filled;                                /* complete blocks in the ring */
    double base2;                              /* quiet level: EWMA of the
                                               ** window statistic squared, m^2 */
    int quiet;                                 /* windows that fed base2 */
    int over;                                  /* consecutive windows over */
    int flagged;                               /* over for SKC_SLIP_PERSIST */
    double win_c[3], win_p[3];                 /* the last window's means, m */
#if SKC_PAIR_FLOAT_BLOCK
    struct skc_pair_fone fcur;                 /* cur's pair terms so far (cur.pair
                                               ** gets them when the block completes) */
    float fm_c[3], fm_p[3];                    /* cur's m_c, m_p so far */
#endif
};

/* What a segment that ended (a joint before its restart) had fitted. */
struct skc_slip_segment {
    int child, parent;
    enum skc_joint_type type;
    double c[3], l[3]; /* centres in the child's / parent's frame, m */
    double rms_m, sigma_m;
    uint64_t frames;
};

struct skc_slip_event {
    int sensor;          /* the sensor that slipped */
    double time_s;       /* estimated onset (time of the frames) */
    double detect_s;     /* when it was detected (suspected) */
    double confirm_s;    /* when it was confirmed (or found transient) */
    double shift_m;      /* size of the shift */
    double shift[3];     /* displacement of the body's joint points in the
                         ** sensor's frame, m (the sensor moved by -shift) */
    int side_moved;      /* 1 */
    int found_at_end;    /* 1: by the look-back over the whole take, not live */
    int transient;       /* 1: moved and came back at end_s (found at the end) */
    double end_s;        /* a transient's end (time of the frames) */
    int n_joints;        /* joints restarted (children indices in joint[]) */
    int joint[SKC_SLIP_SEG_MAX];
    struct skc_slip_segment before[SKC_SLIP_SEG_MAX];
};

/* A suspected slip waiting for confirmation. */
struct skc_slip_pending {
    int active;
    struct skc_slip_event ev;                   /* as detected; ev.joint[] affected */
    double deadline_s;
    int windows, agree;                         /* windows checked, still shifted */
    struct skc_pair shadow[SKC_SLIP_SEG_MAX];   /* ev.joint[k] since the onset,
                                                ** child first */
#if SKC_PAIR_FLOAT_BLOCK
    struct skc_pair_fone fshadow[SKC_SLIP_SEG_MAX]; /* the frames not yet in shadow[] */
#endif
};

struct skc_slip {
    int enabled;                               /* 1 unless switched off */
    struct skc_slip_joint j[SKC_MAX_SENSORS];  /* by child index */
    struct skc_slip_pending pending;
    struct skc_slip_event ev[SKC_MAX_SLIPS];   /* confirmed slips */
    int n_events;                              /* stored in ev[] */
    uint64_t events;                           /* confirmed (also past capacity) */
    uint64_t suspected;                        /* suspected, confirmed or not */
    uint64_t transient;                        /* suspected, then not confirmed */
    uint16_t transients_of[SKC_MAX_SENSORS];   /* the same per sensor */
    struct skc_slip_event last_transient;      /* the latest of those */
};

void skc_slip_init(struct skc_slip *s);

/* Stop watching a joint (its tree edge changed, or it restarted). */
void skc_slip_forget(struct skc_slip *s, int child);

/* What one observed frame did. */
#define SKC_SLIP_BLOCK 1 /* completed a block (the window was evaluated) */
#define SKC_SLIP_FLAG 2  /* and the joint is flagged */

/* One frame of the joint child-parent (both sensors accepted). j: the joint's
** last solution (NULL or not good enough: only the pair sums are kept).
** Returns SKC_SLIP_BLOCK / SKC_SLIP_FLAG bits. */
int skc_slip_observe(struct skc_slip *s, int child, int parent, const struct skc_pose *c,
                     const struct skc_pose *p, const struct skc_joint *j, double time_s);

/* After all joints of a frame were observed: the tree (parent[i], i < n, -1
** for roots), which sensors were accepted, their poses, which joints
** completed a block (bit i: child i), whether any is flagged. May suspect a
** slip (s->suspected grows, s->pending), and when a suspicion's time is up,
** decides: returns 1 with *confirmed filled (the caller restarts the joints:
** skc_calib_restart), else 0. */
int skc_slip_frame(struct skc_slip *s, int n, const int *parent, uint64_t accepted,
                   const struct skc_pose *pose, uint64_t blocks, int flagged, double now_s,
                   struct skc_slip_event *confirmed);

/* The restarted accumulators of affected joint child (child first): its
** shadow sums if it has them, else its ring blocks since onset_s. */
void skc_slip_since(const struct skc_slip *s, int child, double onset_s, struct skc_pair *out);

/* Whether a joint's fit is good enough to watch. */
int skc_slip_armed(const struct skc_joint *j);

#endif
