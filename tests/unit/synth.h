/*
** synth.h: exact synthetic skeletons for the core tests: a random tree of
** rigid bodies joined by ball joints (or hinges), sensors at random places on
** their bones, smooth rich motion, poses computed by forward kinematics.
** With no noise the joints stay together to rounding (~1e-15 m).
*/
#ifndef SKELCAL_TESTS_SYNTH_H
#define SKELCAL_TESTS_SYNTH_H

#include <stdint.h>

#include "skelcal/config.h"
#include "skelcal/error.h"
#include "skelcal/pair.h"
#include "skelcal/pose.h"
#include "skelcal/sample.h"

#define SYNTH_MAX 64

struct synth {
    int m;                    /* bodies */
    int parent[SYNTH_MAX];    /* -1 root */
    double c[SYNTH_MAX][3];   /* joint centre in the body's own sensor frame */
    double l[SYNTH_MAX][3];   /* the same point in the parent's sensor frame */
    int hinge[SYNTH_MAX];     /* 1: rotation about axis[] only */
    double axis[SYNTH_MAX][3];/* hinge axis in the parent's frame */
    double wobble[SYNTH_MAX]; /* hinge: secondary rotation about axes through
                              ** the centre, this fraction of the ball motion
                              ** (a real knee's play; 0: an ideal hinge) */
    int still[SYNTH_MAX];     /* 1: no relative motion at all */
    double amp_rad;           /* joint motion amplitude */
    double freq[SYNTH_MAX][3][2]; /* per joint, per axis: two frequencies */
    double phase[SYNTH_MAX][3][2];
    double noise_pos_m, noise_rot_rad;
    uint64_t rng;
    int slip_body;            /* -1: none; else this sensor slides by slip_d */
    double slip_t;            /* from this time on */
    double slip_until;        /* until then (0: for good): a knock, a loose mount */
    double slip_d[3];         /* in its own frame (its joint points move by -slip_d) */
};

/* Deterministic PRNG in [0, 1) and standard normal. */
double synth_uniform(uint64_t *s);
double synth_normal(uint64_t *s);

/* A random tree of m bodies (each parent a random earlier body; body 0 the
** root), random centres of 5-40 cm in both frames. */
void synth_init(struct synth *s, int m, uint64_t seed);

/* A human-like tree: 15 bodies, fixed parents (pelvis 0; chest 1; head 2;
** l/r upper arm 3, 6; forearm 4, 7; hand 5, 8; l/r thigh 9, 12; shank 10, 13;
** foot 11, 14), random placements. */
void synth_init_human(struct synth *s, uint64_t seed);

/* Poses of every body at time t (seconds). */
void synth_pose(const struct synth *s, double t, struct skc_pose *pose);

/* The same as samples (quaternion form), with the noise set in s (drawn from
** s->rng, which is why s is not const). */
void synth_samples(struct synth *s, double t, struct skc_sample *out);

/* Two-body joints: draw the samples of bodies 0 and 1 at time t, turn them
** into poses (pose[0], pose[1]) and add the frame to pair p with body 1 (the
** child) first. */
void synth_pair_frame(struct synth *s, double t, struct skc_pair *p, struct skc_pose pose[2]);

/* Sensors b0, b1, ... b(m-1) named in a calibrator, in that order. */
struct skc_calib;
void synth_name_all(struct skc_calib *c, int m);

/* frames frames of s at 60 Hz from t = 0 into c, every sensor present;
** frame bad_frame (-1: none) with one bad sample (sensor 1's quaternion NaN).
** SKC_OK, or the first status skc_calib_add_frame returned otherwise. */
skc_status synth_feed(struct synth *s, struct skc_calib *c, int frames, int bad_frame);

#endif
