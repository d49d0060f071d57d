/*
** skelcal/config.h: every capacity and tolerance of skelcal, in one place.
**
** Each value sits under #ifndef so a build can override it with -D, e.g.
** `make CFLAGS=-DSKC_MAX_SENSORS=3` (the tests build the core that way too,
** to give the capacity-full and wrap-around paths a chance to run).
** Units are in the names: _M metres, _S seconds, _DEG degrees.
*/
#ifndef SKELCAL_CONFIG_H
#define SKELCAL_CONFIG_H

/* ---- capacities ------------------------------------------------------- */

/* Sensors (bodies) one calibrator can hold. At most 64: frames carry a 64-bit
** presence mask. */
#ifndef SKC_MAX_SENSORS
#define SKC_MAX_SENSORS 32
#endif

/* Longest sensor name, including the terminating NUL. */
#ifndef SKC_NAME_MAX
#define SKC_NAME_MAX 32
#endif

/* Parser restarts (hang-ups, resumes) one raw capture's .meta can mark. */
#ifndef SKC_CAPTURE_RESTARTS
#define SKC_CAPTURE_RESTARTS 64
#endif

/* Unordered sensor pairs: the all-pairs mode accumulates every one. */
#define SKC_MAX_PAIRS (SKC_MAX_SENSORS * (SKC_MAX_SENSORS - 1) / 2)

/* Joints of a tree over SKC_MAX_SENSORS bodies. */
#define SKC_MAX_JOINTS (SKC_MAX_SENSORS - 1)

/* Bytes of parser state a driver may use (skelcal/driver.h); the pose CSV's
** line and header names are the most. */
#ifndef SKC_DRIVER_STATE_MAX
#define SKC_DRIVER_STATE_MAX 2048
#endif

/* ---- pose validation (src/pose.c) ---------------------------------------- */

/* A quaternion whose norm is off 1 by more than this is rejected; below it the
** quaternion is normalised. 14-bit trackers give norms within ~3e-4. */
#ifndef SKC_QUAT_NORM_TOL
#define SKC_QUAT_NORM_TOL 0.01
#endif

/* A rotation matrix with max |R^T R - I| above this (or det <= 0) is rejected;
** below it the matrix is re-orthonormalised. */
#ifndef SKC_ORTHO_TOL
#define SKC_ORTHO_TOL 0.01
#endif

/* Positions farther than this from the transmitter are rejected as absurd. */
#ifndef SKC_MAX_RANGE_M
#define SKC_MAX_RANGE_M 20.0
#endif

/* How far a sensor can move between accepted samples dt apart: physics, not a
** guess of how fast people move. A point on a limb moves at limb speeds only
** about the trunk, so within reach of it; the trunk itself at running speed:
**   bound = SKC_MAX_BODY_SPEED_M_S dt + min(SKC_MAX_SPEED_M_S dt, SKC_MAX_REACH_M)
**           + SKC_JUMP_SLACK_M (noise and quantisation).
** Farther is an absurd jump (or a hemisphere flip, when the mirrored position
** is within the bound instead). The fastest human motions measured: a
** pitcher's hand releases the ball at up to 45 m/s (100 mph pitches;
** Fleisig et al., J. Biomech. 32, 1999), a soccer kick's foot 20-25 m/s
** (Lees & Nolan, J. Sports Sci. 16, 1998), a tennis serve's hand about
** 15 m/s (Elliott et al., J. Appl. Biomech. 11, 1995); CMU take 11_01 (a
** kick) has its foot at 14.7 m/s. Sprinters peak at 12.3 m/s (Bolt's
** 100 m, Berlin 2009, IAAF biomechanics report). Arm span is at most ~2.3 m. */
#ifndef SKC_MAX_SPEED_M_S
#define SKC_MAX_SPEED_M_S 60.0
#endif
#ifndef SKC_MAX_BODY_SPEED_M_S
#define SKC_MAX_BODY_SPEED_M_S 15.0
#endif
#ifndef SKC_MAX_REACH_M
#define SKC_MAX_REACH_M 2.5
#endif
/* And from the speed v it had: v dt + SKC_MAX_PUSH_M_S2 dt^2 / 2. Muscles
** speed a limb up far more slowly than impacts stop it: a pitcher's hand
** gains its ~40 m/s in ~0.1 s, a kick's foot its 20-25 m/s in ~0.1 s
** (sources above), a few hundred m/s^2. The speed is measured over intervals
** of at least SKC_SPEED_MIN_DT_S (shorter: repeated stamps). */
#ifndef SKC_MAX_PUSH_M_S2
#define SKC_MAX_PUSH_M_S2 800.0
#endif
#ifndef SKC_SPEED_MIN_DT_S
#define SKC_SPEED_MIN_DT_S 0.004
#endif
#ifndef SKC_JUMP_SLACK_M
#define SKC_JUMP_SLACK_M 0.02
#endif

/* A hemisphere flip starts between two samples at most this far apart (a
** mirrored track carries on over longer gaps). */
#ifndef SKC_FLIP_MAX_GAP_S
#define SKC_FLIP_MAX_GAP_S 0.05
#endif

/* t and -t closer than this (a sensor within half of it from the transmitter)
** cannot be told apart: no hemisphere flip is assumed there. */
#ifndef SKC_HEMI_MIN_SEP_M
#define SKC_HEMI_MIN_SEP_M 0.1
#endif

/* A sensor's first sample is taken as mirrored (src/calib.c) only where its
** mirror image is nearer the rest of the suit by more than this (median
** distance to the other sensors). */
#ifndef SKC_HEMI_BODY_MARGIN_M
#define SKC_HEMI_BODY_MARGIN_M 0.25
#endif

/* When rejected jumps keep agreeing with each other for SKC_REACQUIRE_S
** seconds and at least SKC_REACQUIRE_SAMPLES samples, the sensor really is
** somewhere else (it was moved during a dropout): accept the new place and
** follow it from there. Without time stamps, 6x the samples are needed.
** Short runs do not count: a tracker crossing hemispheres reports a few
** samples near the transmitter that agree with each other for ~30 ms. */
#ifndef SKC_REACQUIRE_SAMPLES
#define SKC_REACQUIRE_SAMPLES 5
#endif
#ifndef SKC_REACQUIRE_S
#define SKC_REACQUIRE_S 0.25
#endif

/* Spikes (src/pose.c): a sample off the constant-velocity course of the two
** before it (dt0, dt apart) by more than SKC_SPIKE_M + SKC_MAX_ACCEL_M_S2
** dt (dt + dt0) / 2 in position, or SKC_SPIKE_DEG + SKC_MAX_ANG_ACCEL_DEG_S2
** dt (dt + dt0) / 2 in rotation, is refused: a body cannot leave its course
** faster. SKC_SPIKE_RUN in a row are followed (the motion itself); gaps over
** SKC_SPIKE_GAP_S are not tested. The accelerations are physics, set well
** above the fastest measured: a soccer kick's foot loses ~8 m/s of its speed
** in the ~10 ms of ball contact, ~800 m/s^2 (Lees & Nolan, J. Sports Sci. 16,
** 1998); hand claps and foot strikes stop a limb of a few m/s within a
** sample; a pitcher's arm reaches its 7,000-9,000 deg/s of internal rotation
** in ~30 ms, ~3e5 deg/s^2 (Fleisig et al., Am. J. Sports Med. 23, 1995).
** SKC_SPIKE_M / SKC_SPIKE_DEG cover the noise: with 1.8 mm / 0.5 deg noise
** the prediction errs by ~4.4 mm / 1.2 deg per axis (beyond 4 sigma). At
** 120 Hz the bounds are 16 cm and 41 deg: only gross corruption is caught
** here; the joints catch the rest (src/outlier.c). */
#ifndef SKC_SPIKE_M
#define SKC_SPIKE_M 0.02
#endif
#ifndef SKC_MAX_ACCEL_M_S2
#define SKC_MAX_ACCEL_M_S2 2000.0
#endif
#ifndef SKC_SPIKE_DEG
#define SKC_SPIKE_DEG 6.0
#endif
#ifndef SKC_MAX_ANG_ACCEL_DEG_S2
#define SKC_MAX_ANG_ACCEL_DEG_S2 5.0e5
#endif
#ifndef SKC_SPIKE_RUN
#define SKC_SPIKE_RUN 3
#endif
#ifndef SKC_SPIKE_GAP_S
#define SKC_SPIKE_GAP_S 0.1
#endif

/* ---- corrupted records at the joints (src/outlier.c) ---------------------- */

/* Once settled (src/calib.c), a joint calls a residual beyond k times its
** rms plus SKC_OUTLIER_FLOOR_M off. A sample off by SKC_OUTLIER_K_ALL on
** every settled joint of its sensor and by SKC_OUTLIER_K in all of them
** (root sum of squares), while a neighbour fits another, is a corrupted
** record, refused ("outlier");
** SKC_OUTLIER_RUN in a row are no longer refused (a slip: the slip
** detector's). For Gaussian noise the rms is sqrt(3) sigma per axis: 4 rms
** is 6.9 sigma (a clean sample beyond it: 2e-10), 2 rms 3.5 sigma (7e-3;
** on two joints at once and 4 rms together, ~1e-8): a rotated record can
** move a joint near the sensor little. */
#ifndef SKC_OUTLIER_K
#define SKC_OUTLIER_K 4.0
#endif
#ifndef SKC_OUTLIER_K_ALL
#define SKC_OUTLIER_K_ALL 2.0
#endif
/* A joint off by SKC_OUTLIER_K_JOINT that no refused sample explains is held
** out of the frame's sums (7.8 sigma: never for clean noise). */
#ifndef SKC_OUTLIER_K_JOINT
#define SKC_OUTLIER_K_JOINT 4.5
#endif
/* A joint judges once its centre is known to SKC_OUTLIER_ARM_SIGMA_M from
** SKC_OUTLIER_ARM_FRAMES frames (5 s at 120 Hz) and the last solve moved it
** by less than SKC_OUTLIER_ARM_SIGMA_M in both frames (src/calib.c: the
** first solve after a long rest reads a small sigma_m with its centre
** centimetres off). Its rms is then known well enough to judge by, though
** its centre may still move by a few sigma. */
#ifndef SKC_OUTLIER_ARM_SIGMA_M
#define SKC_OUTLIER_ARM_SIGMA_M 0.003
#endif
#ifndef SKC_OUTLIER_ARM_FRAMES
#define SKC_OUTLIER_ARM_FRAMES 600
#endif
#ifndef SKC_OUTLIER_FLOOR_M
#define SKC_OUTLIER_FLOOR_M 0.001
#endif
#ifndef SKC_OUTLIER_RUN
#define SKC_OUTLIER_RUN 3
#endif
/* Frames accumulated before their joints could judge them that are kept to
** be judged once they can (skelcal/outlier.h): the worst-looking ones. Each
** costs 28 bytes a sensor (a float pose) and 80 more, 1 KiB at 32 sensors:
** 23 KiB of the calibrator at 32, 12 KiB at 16. The fault tests
** (tests/unit/test_wire_faults.c, 1e-3 flips and drops) see up to ~10
** corrupted records in the ~6 s before the joints settle; with 16 held
** frames a few of them are pushed out unjudged, with 24 none over 10 seeds. */
#ifndef SKC_OUTLIER_HOLD
#define SKC_OUTLIER_HOLD 24
#endif
/* Without a fit, a held frame scores by its samples' departures from their
** tracks' courses, each in its sensor's rms of them: known from this many. */
#ifndef SKC_OUTLIER_COURSE_MIN
#define SKC_OUTLIER_COURSE_MIN 8
#endif

/* ---- joint solve (src/joint.c, src/jacobi.c) ----------------------------- */

/* Singular values of Q (square roots of A's eigenvalues) below this fraction of
** the largest are numerically zero: their reciprocals are dropped. */
#ifndef SKC_SV_REL_ZERO
#define SKC_SV_REL_ZERO 1e-7
#endif

/* Hinge rule (docs/method.md "Deciding hinge or ball on real data"): a joint is a
** hinge when s6/s5 < SKC_HINGE_GAP, i.e. one singular value stands clearly
** apart below the other five. Measured: real hinges 0.009-0.067, ball joints
** >= 0.24; 0.12 sits between, near their geometric mean. */
#ifndef SKC_HINGE_GAP
#define SKC_HINGE_GAP 0.12
#endif

/* Placing a hinge's centre on its axis (src/hinge.c, method.md "Placing a
** hinge centre on its axis"). Rule fit: the data's least-squares point of the
** axis when it lowers the sum of squares by at least SKC_HINGE_FIT_GAIN of it
** and the mean square by at least SKC_HINGE_FIT_MIN_M^2 (measured: a real
** knee 0.56, hand-turned Polhemus hinges <= 0.30, ideal hinges with noise
** ~1e-4). The other rules run in passes over the tree's hinges until no
** centre moves by SKC_HINGE_PLACE_TOL_M, at most SKC_HINGE_PLACE_PASSES;
** neighbours closer to the axis than SKC_HINGE_ON_AXIS_M together give no
** line, their midpoint is used. */
#ifndef SKC_HINGE_PLACE_PASSES
#define SKC_HINGE_PLACE_PASSES 16
#endif
#ifndef SKC_HINGE_PLACE_TOL_M
#define SKC_HINGE_PLACE_TOL_M 1e-7
#endif
#ifndef SKC_HINGE_FIT_GAIN
#define SKC_HINGE_FIT_GAIN 0.4
#endif
#ifndef SKC_HINGE_FIT_MIN_M
#define SKC_HINGE_FIT_MIN_M 0.5e-3
#endif
#ifndef SKC_HINGE_ON_AXIS_M
#define SKC_HINGE_ON_AXIS_M 1e-3
#endif

/* A joint is undetermined (no centre reported) when it has fewer than
** SKC_MIN_FRAMES frames, or when its two bodies hardly rotate relative to each
** other: s5/s1 < SKC_MIN_ROTATION_RAD / 2. For rotation about one axis s5/s1
** is half the rms of the relative angle about its mean, so 0.04 rad means
** "less than 2.3 deg rms of relative rotation"; tracker noise alone (0.5 deg)
** gives s5/s1 ~ 0.004, the least-exercised real joint here 0.033. */
#ifndef SKC_MIN_FRAMES
#define SKC_MIN_FRAMES 10
#endif
#ifndef SKC_MIN_ROTATION_RAD
#define SKC_MIN_ROTATION_RAD 0.04
#endif

/* Jacobi sweeps before giving up (SKC_ERR_NUM). 6x6 converges in 6-10. */
#ifndef SKC_JACOBI_MAX_SWEEPS
#define SKC_JACOBI_MAX_SWEEPS 50
#endif

/* ---- slip detection (src/slip.c; the design is in include/skelcal/slip.h) -- */

/* The window: SKC_SLIP_BLOCKS blocks of SKC_SLIP_BLOCK_FRAMES frames (0.5 s at
** 120 Hz). Shorter detects sooner; longer averages skin motion better. */
#ifndef SKC_SLIP_BLOCK_FRAMES
#define SKC_SLIP_BLOCK_FRAMES 12
#endif
#ifndef SKC_SLIP_BLOCKS
#define SKC_SLIP_BLOCKS 5
#endif
/* A shift smaller than this is never reported (skin moves that much). */
#ifndef SKC_SLIP_MIN_M
#define SKC_SLIP_MIN_M 0.005
#endif
/* ... nor one within SKC_SLIP_K times the joint's own quiet level. */
#ifndef SKC_SLIP_K
#define SKC_SLIP_K 3.0
#endif
/* Windows in a row over the threshold before a joint is flagged. */
#ifndef SKC_SLIP_PERSIST
#define SKC_SLIP_PERSIST 2
#endif
/* A suspected slip is confirmed when, over the next SKC_SLIP_CONFIRM_S, at
** least SKC_SLIP_CONFIRM_FRAC of the windows still show it; else it was
** transient (a loose sensor, a knock) and nothing is restarted. */
#ifndef SKC_SLIP_CONFIRM_S
#define SKC_SLIP_CONFIRM_S 3.0
#endif
#ifndef SKC_SLIP_CONFIRM_FRAC
#define SKC_SLIP_CONFIRM_FRAC 0.8
#endif
/* A sensor whose suspicions came out transient this often is loose. */
#ifndef SKC_SLIP_LOOSE_AFTER
#define SKC_SLIP_LOOSE_AFTER 2
#endif
/* A joint is watched once its centre is known this well, from this many frames. */
#ifndef SKC_SLIP_ARM_SIGMA_M
#define SKC_SLIP_ARM_SIGMA_M 0.003
#endif
#ifndef SKC_SLIP_ARM_FRAMES
#define SKC_SLIP_ARM_FRAMES 600
#endif
/* Slip events kept for the report (more are counted), joints kept per event. */
#ifndef SKC_MAX_SLIPS
#define SKC_MAX_SLIPS 16
#endif
#ifndef SKC_SLIP_SEG_MAX
#define SKC_SLIP_SEG_MAX 8
#endif

/* EWMA weight of one window in a joint's quiet level: ~20 windows (2 s at 120 Hz). */
#ifndef SKC_SLIP_QUIET_ALPHA
#define SKC_SLIP_QUIET_ALPHA 0.05
#endif
/* Solves in a row with a good fit and the same parent before a joint is
** watched (src/calib.c says why an inferred tree waits longer). */
#ifndef SKC_SLIP_STABLE_SOLVES
#define SKC_SLIP_STABLE_SOLVES 3
#endif

/* skelcal-rig's --idle-timeout default, s: longer than skelcald's longest
** reconnect backoff (10 s) several times over, so a host that is only
** reconnecting is never given up on. */
#ifndef SKC_RIG_IDLE_TIMEOUT_S
#define SKC_RIG_IDLE_TIMEOUT_S 60.0
#endif

/* The end-of-take look-back (tools/replay.c): blocks of frames kept per joint
** (a longer take merges them in pairs); a segment shorter than MIN_SIDE_S is no
** segment; a step under MIN_M is skin motion; each joint's step within AGREE
** of the mean, and each quarter of each side at least AGREE of it; the body
** named must beat every neighbour's claim at the same time by NAME. */
#ifndef SKC_LOOKBACK_BLOCKS
#define SKC_LOOKBACK_BLOCKS 16384
#endif
#ifndef SKC_LOOKBACK_MIN_SIDE_S
#define SKC_LOOKBACK_MIN_SIDE_S 1.0
#endif
#ifndef SKC_LOOKBACK_MIN_M
#define SKC_LOOKBACK_MIN_M 0.003
#endif
#ifndef SKC_LOOKBACK_AGREE
#define SKC_LOOKBACK_AGREE 0.5
#endif
#ifndef SKC_LOOKBACK_NAME
#define SKC_LOOKBACK_NAME 1.2
#endif
/* Bins of the coarse search for a live slip's onset (then frame by frame
** within two of them): memory SKC_SLIP_SEG_MAX x (BINS + 2) pair sums. */
#ifndef SKC_LOOKBACK_LOCATE_BINS
#define SKC_LOOKBACK_LOCATE_BINS 256
#endif

/* ---- hierarchy (src/tree.c; the rules are in include/skelcal/tree.h) ------- */

/* Block length, seconds; frames per block when frames carry no time. */
#ifndef SKC_TREE_BLOCK_S
#define SKC_TREE_BLOCK_S 1.0
#endif
#ifndef SKC_TREE_BLOCK_FRAMES
#define SKC_TREE_BLOCK_FRAMES 120
#endif
/* src/calib.c keeps the evidence (SKC_HIER_INFER) only when this is 1: it
** costs sizeof(struct skc_tree_evidence) = 472 bytes per pair (234 KiB at 32
** sensors, 57 KiB at 16) and about 1 ms more per all-pairs solve at 32, which
** would break the core's 256 KiB and 1.5 ms targets. So it is off by
** default and the calibrator uses the plain rule above, which the simulated
** suits (pelvis sensor loose by 15 mm) never got wrong (tools/accuracy/ACCURACY.md);
** build with -DSKC_TREE_EVIDENCE=1 for suits with a looser sensor (from
** ~45 mm the plain rule fails: tools/accuracy/ACCURACY.md). `make test` builds and
** tests both. */
#ifndef SKC_TREE_EVIDENCE
#define SKC_TREE_EVIDENCE 0
#endif
/* The share of each endpoint's floor subtracted (rule 2). */
#ifndef SKC_TREE_FLOOR_SHARE
#define SKC_TREE_FLOOR_SHARE 1.0
#endif

/* ---- single-precision pair blocks (src/pair_block.c) ---------------------- */

/* 1: src/calib.c sums each frame's pair terms in float blocks, folded into the
** double totals every SKC_PAIR_BLOCK_FRAMES frames (include/skelcal/pair_block.h).
** For a Cortex-M4F, whose FPU is single precision only: a pair update costs
** ~25x fewer cycles there (tools/mcu/README.md). Off on the host, where
** doubles are as fast. */
#ifndef SKC_PAIR_FLOAT_BLOCK
#define SKC_PAIR_FLOAT_BLOCK 0
#endif
/* Frames per block: the float error grows with it (pair_block.h), the fold
** cost shrinks with it. */
#ifndef SKC_PAIR_BLOCK_FRAMES
#define SKC_PAIR_BLOCK_FRAMES 32
#endif

/* ---- guidance (src/guide.c) ------------------------------------------------ */

/* A joint is "done" when its centre's 1-sigma falls below this. */
#ifndef SKC_DONE_SIGMA_M
#define SKC_DONE_SIGMA_M 0.002
#endif

/* A take played through an earlier skeleton (skelcal-solve --skeleton): a
** joint still fits while re-estimating either side's centre from the take,
** the other side held, moves it less than SKC_RETAPE_MIN_M and less than
** SKC_RETAPE_K times the skeleton's own sigma; a sensor all of whose joints
** do not is taken as re-taped (moved on the body) between the takes. */
#ifndef SKC_RETAPE_MIN_M
#define SKC_RETAPE_MIN_M 0.005
#endif
#ifndef SKC_RETAPE_K
#define SKC_RETAPE_K 3.0
#endif

/* A live take through a skeleton (skelcald --skeleton) names a sensor moved
** once it is found moved in this many solves in a row: the take's centres
** settle over its first seconds, a transient misfit is not a re-taping. */
#ifndef SKC_MOVED_PERSIST
#define SKC_MOVED_PERSIST 3
#endif

#if SKC_MAX_SENSORS < 2 || SKC_MAX_SENSORS > 64
#error "SKC_MAX_SENSORS must be between 2 and 64"
#endif

#endif
