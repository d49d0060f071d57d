/*
** skelcal/checkpoint.h: the calibrator's accumulators as a byte image, so a
** daemon killed mid-take resumes where it last saved. The caller owns the
** buffer and the file (the daemon writes it atomically: temporary file,
** fsync, rename, fsync of the directory).
**
** Image v4, every number little-endian, doubles as IEEE-754 binary64,
** floats as binary32:
**
**   0   8   magic "SKCCKPT\n"
**   8   4   version (4)
**   12  4   SKC_MAX_SENSORS of the writer
**   16  8   payload length P
**   24  4   CRC-32 (IEEE 802.3) of the payload
**   28  4   zero
**   32  P   payload:
**           mode, n, root_wanted (u32 each)
**           per sensor: name (SKC_NAME_MAX bytes), given parent (i32),
**                       samples, rejected, corrected (u64), its pose
**                       track and outlier runs (put_track)
**           frames (u64), first and last time (f64), rejected[] and
**           corrected[] by reason (u32 count, then u64 each)
**           pairs: count (u32), then each non-empty one: index (u32),
**                  A (21 f64), b (6 f64), dd (f64), n (u64)
**           slips: events, suspected, transient (u64), transients per
**                  sensor (u16 each), stored events (u32), then each
**                  event field by field
**           outliers (skelcal/outlier.h): joint_frames, held_frames,
**                  held_dropped, late, late_joints (u64); per sensor its
**                  course sums ss_t, ss_r (f64) and n (u64); held frames
**                  (u32, at most SKC_OUTLIER_HOLD of the reader), then each:
**                  frame, ok, judge, held_out, scored_by (u64), score (f64),
**                  parent per sensor (i32), each pose of ok: q[4], t[3] (f32)
**           the last solve: solved, complete, settled, weigh_next, weighed,
**                  tree n, root, components (i32 each); per sensor: tree
**                  parent, order, component, stable (i32), its joint: type,
**                  reason (i32: 0 none, else the library's k-th), c, l,
**                  axis_c, axis_l (f64 x3 each), rule (i32), shift_m,
**                  rms_m, sigma_m (f64), weak_c (3 f64), sv (6 f64),
**                  V (36 f64), rank (i32), n (u64); each pair's weight (f64)
**           slip watch: per sensor its joint's watch: parent (i32), the
**                  open block and SKC_SLIP_BLOCKS ring blocks (each: A, b,
**                  dd, n as a pair, m_c, m_p (3 f64 each), n (u32),
**                  t0_s (f64)), head, filled, quiet, over, flagged (i32),
**                  base2 (f64), win_c, win_p (3 f64 each); the suspicion
**                  pending: active (i32), its event, deadline_s (f64),
**                  windows, agree (i32), SKC_SLIP_SEG_MAX (u32), that many
**                  shadow sums; the latest transient (an event)
**           session: length (u32, at most SKC_CHECKPOINT_SESSION_MAX), then
**                  that many printable ASCII bytes: the writer's tracker
**                  settings, compared as a whole by the reader
**
** An event: sensor (i32), time_s, detect_s, confirm_s, shift_m, shift[3]
** (f64), side_moved, found_at_end, transient (i32), end_s (f64), n_joints
** (i32), then SKC_SLIP_SEG_MAX segments.
**
** Everything the next frames are judged by is saved (the last solve, the
** slip watch, the outlier store): a take resumed from an image written after
** any frame goes on exactly as the uninterrupted take, bit for bit. Not
** saved, as no later frame reads them: the last frame's poses and the
** per-frame outlier marks. Not exact in a build with SKC_TREE_EVIDENCE or
** SKC_PAIR_FLOAT_BLOCK (their evidence blocks and float partial sums are not
** in the image).
*/
#ifndef SKELCAL_CHECKPOINT_H
#define SKELCAL_CHECKPOINT_H

#include <stddef.h>
#include <stdint.h>

#include "skelcal/calib.h"

/* The image's format version: an image of another is refused. */
#define SKC_CHECKPOINT_VERSION 4u

/* The longest session description a checkpoint carries. */
#define SKC_CHECKPOINT_SESSION_MAX 256

/* An upper bound of the image size for any calibrator of this build. */
size_t skc_checkpoint_max_size(void);

/* Encode c into buf (cap bytes): *len bytes. SKC_ERR_FULL if cap is short. */
skc_status skc_checkpoint_encode(const struct skc_calib *c, uint8_t *buf, size_t cap,
                                 size_t *len) SKC_CHECK;

/* The same with the session's description (the tracker settings the image
** belongs to: printable ASCII, at most SKC_CHECKPOINT_SESSION_MAX bytes;
** longer or other bytes: SKC_ERR_ARG). skc_checkpoint_encode writes "". */
skc_status skc_checkpoint_encode_session(const struct skc_calib *c, const char *session,
                                         uint8_t *buf, size_t cap, size_t *len) SKC_CHECK;

/* Decode an image into *out (an initialised calibrator is not needed).
** Refused, with the reason in err, when it is not a skelcal checkpoint, of
** another version or capacity, truncated, its checksum wrong, or its content
** inconsistent: SKC_ERR_PROTO. On failure *out is unspecified: decode into a
** scratch calibrator and copy it on success. */
skc_status skc_checkpoint_decode(const uint8_t *buf, size_t len, struct skc_calib *out,
                                 char *err, size_t errcap) SKC_CHECK;

/* The same, and the session description it carries into session. */
skc_status skc_checkpoint_decode_session(const uint8_t *buf, size_t len, struct skc_calib *out,
                                         char session[SKC_CHECKPOINT_SESSION_MAX + 1],
                                         char *err, size_t errcap) SKC_CHECK;

/* Whether a decoded checkpoint belongs to the session configured in want:
** the same mode, exactly the same sensor names in the same order (a session
** that names none takes a checkpoint of s1, s2, ... only: the names its
** tracker's sensors get), the same given hierarchy. SKC_ERR_ARG with the
** difference in err. */
skc_status skc_checkpoint_match(const struct skc_calib *loaded, const struct skc_calib *want,
                                char *err, size_t errcap) SKC_CHECK;

/* Whether buf (len bytes) begins as a checkpoint image does (its magic):
** what a reader given either a take or a checkpoint tells them apart by. */
int skc_checkpoint_is(const uint8_t *buf, size_t len);

/* CRC-32 (IEEE 802.3, reflected, init and final xor 0xFFFFFFFF). */
uint32_t skc_crc32(const uint8_t *p, size_t n);

#endif
