/*
** bench_pose: what skc_pose_check costs per sample, alone: 16 sensors moving
** smoothly at 240 Hz for 4000 frames (position noise 1.5 mm, rotation noise
** 0.09 deg), the samples made beforehand and kept in memory, every one
** validated on fresh tracks; the thread's CPU time, best of 20 passes, in ns
** per sample, with the quaternions the Liberty and Fastrak send, and with
** 14-bit matrices as the Flock of Birds sends them. The peer: the exact check
** skc_pose_check replaced (pose_ref.h), on the same samples in the same run;
** every decision and pose of the two is compared too. The calibrator's own
** per-sample work (frames, the outlier and slip watches) is not in these
** figures: bench_peers' "validation / sample" row measures all of it.
** Printed, never asserted.
*/
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bench/measure.h"
#include "bench/pose_ref.h"
#include "sim/rng.h"
#include "skelcal/pose.h"

#define SENSORS 16
#define FRAMES 4000
#define PASSES 20

static struct skc_sample take[FRAMES][SENSORS];

static void make_take(int matrix)
{
    struct skc_sim_rng rng;
    skc_sim_rng_seed(&rng, 7, 0, 0);
    static const double axis[3] = {0.6, 0.0, 0.8};
    for (int f = 0; f < FRAMES; f++) {
        double t = f / 240.0;
        for (int k = 0; k < SENSORS; k++) {
            struct skc_sample *s = &take[f][k];
            memset(s, 0, sizeof *s);
            s->time_s = t;
            s->sensor = (unsigned)k;
            double ph = 0.3 * k;
            s->t_m[0] = 0.5 + 0.3 * sin(2.1 * t + ph) + 0.0015 * skc_sim_rng_gauss(&rng);
            s->t_m[1] = 0.2 * cos(1.7 * t + ph) + 0.0015 * skc_sim_rng_gauss(&rng);
            s->t_m[2] = 0.1 * k + 0.0015 * skc_sim_rng_gauss(&rng);
            double R[9];
            skc_axis_angle_to_matrix(axis, 0.8 * sin(3.0 * t + ph) + 0.0015 * skc_sim_rng_gauss(&rng),
                                     R);
            if (matrix) {
                s->form = SKC_ROT_MATRIX;
                for (int i = 0; i < 9; i++)
                    s->R[i] = round(R[i] * 8192.0) / 8192.0;
            } else {
                s->form = SKC_ROT_QUAT;
                skc_matrix_to_quat(R, s->q);
            }
        }
    }
}

typedef enum skc_pose_verdict (*check_fn)(struct skc_pose_track *, const struct skc_sample *,
                                          struct skc_pose *, enum skc_pose_reason *);

static struct skc_pose out[2][FRAMES][SENSORS];
static enum skc_pose_verdict verdict[2][FRAMES][SENSORS];

static double ns_per_sample(check_fn check, int which, unsigned long *refused)
{
    double best = 1e30;
    for (int pass = 0; pass < PASSES; pass++) {
        struct skc_pose_track tr[SENSORS];
        for (int k = 0; k < SENSORS; k++)
            skc_pose_track_init(&tr[k]);
        unsigned long bad = 0;
        double t0 = skc_measure_cpu_s();
        for (int f = 0; f < FRAMES; f++)
            for (int k = 0; k < SENSORS; k++) {
                enum skc_pose_reason why;
                verdict[which][f][k] = check(&tr[k], &take[f][k], &out[which][f][k], &why);
                bad += verdict[which][f][k] == SKC_POSE_REJECT;
            }
        double ns = (skc_measure_cpu_s() - t0) * 1e9 / (FRAMES * SENSORS);
        best = ns < best ? ns : best;
        *refused = bad;
    }
    return best;
}

int main(void)
{
    char load[128];
    skc_measure_load(load, sizeof load);
    printf("bench_pose: skc_pose_check alone, %d sensors x %d frames at 240 Hz, best of %d "
           "(SKC_POSE_FLOAT=%d)\n  load average at the start: %s",
           SENSORS, FRAMES, PASSES, SKC_POSE_FLOAT, load);
    if (!strchr(load, '\n'))
        printf("\n");
    for (int matrix = 0; matrix < 2; matrix++) {
        unsigned long refused, refused_ref;
        make_take(matrix);
        double ns = ns_per_sample(skc_pose_check, 0, &refused);
        double ns_ref = ns_per_sample(ref_pose_check, 1, &refused_ref);
        int same = memcmp(verdict[0], verdict[1], sizeof verdict[0]) == 0;
        for (int f = 0; same && f < FRAMES; f++)
            for (int k = 0; k < SENSORS; k++)
                if (verdict[0][f][k] != SKC_POSE_REJECT &&
                    memcmp(&out[0][f][k], &out[1][f][k], sizeof out[0][f][k]) != 0)
                    same = 0;
        printf("  %s (%lu of %d refused)\n", matrix ? "14-bit matrices" : "quaternions", refused,
               FRAMES * SENSORS);
        printf("    %-40s %8.1f ns\n", "skc_pose_check", ns);
        printf("    %-40s %8.1f ns   %.1f x slower (%lu refused; decisions and poses %s)\n",
               "peer: the exact check (pose_ref.h)", ns_ref, ns_ref / ns, refused_ref,
               same ? "the same" : "DIFFER");
    }
    return 0;
}
