/*
** skelcal/capture.h: the description that travels with a raw capture.
**
** skelcald --capture OUT records the tracker's byte stream, exactly as read
** from the port once streaming, into OUT (so the rig can replay it byte for
** byte), and writes OUT.meta beside it: what is needed to parse those bytes
** again offline, as `key=value` lines (`#` comments):
**
**   tracker=fob
**   sensors=pelvis,r_thigh,r_shank
**   scale_in=72
**   rate_hz=100
**   started=2026-12-14T10:00:00Z
**   port=/dev/ttyUSB0
**   fob_addresses=2,3,4     (FOB only: each sensor's FBB address, in sensor
**                            order; an ERC at 1 moves the birds up)
**   restarts=40960,81920    (byte offsets where the live parser started
**                            afresh: a hang-up, a resume; a replay restarts
**                            there too, so it frames the bytes alike)
**   gap_frames=0,212        (one per restart: the frames a tracker without a
**                            counter of its own sent across that gap, the
**                            wall-clock gap x rate measured live once; a
**                            replay counts them into the take's clock too)
*/
#ifndef SKELCAL_CAPTURE_H
#define SKELCAL_CAPTURE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "skelcal/config.h"
#include "skelcal/error.h"

struct skc_capture_meta {
    char tracker[16];
    char sensors[1024];  /* comma-separated names, may be empty */
    double scale_in;     /* FOB position scale in use (0 = unknown) */
    double rate_hz;      /* frames per second (0 = unknown) */
    char started[32];
    char port[256];
    uint8_t fob_address[SKC_MAX_SENSORS]; /* FOB: each sensor's FBB address as
                         ** start-up found it; all 0 = none written (1..n) */
    uint64_t restart[SKC_CAPTURE_RESTARTS]; /* ascending byte offsets */
    uint64_t gap_frames[SKC_CAPTURE_RESTARTS]; /* per restart: frames across it
                         ** the clock counts (skc_stream_gap); 0 = none */
    int n_restarts;
};

/* Write m as OUT.meta text. SKC_ERR_IO if the stream failed. */
skc_status skc_capture_meta_write(FILE *f, const struct skc_capture_meta *m) SKC_CHECK;

/* Parse OUT.meta text. Unknown keys are ignored (newer writers); a line
** without '=' or a bad number is SKC_ERR_PROTO; a missing tracker too, and a
** gap_frames list whose count is not the restarts'. */
skc_status skc_capture_meta_parse(const char *text, size_t len,
                                  struct skc_capture_meta *m) SKC_CHECK;

/* "2,3,4" (n bytes, no NUL needed): numbers 1..255, at most SKC_MAX_SENSORS,
** into out[0..]: how many, 0 if the list is malformed (then out is partly
** written). The form of fob_addresses, also for skelcal-rig --fob-addresses. */
int skc_capture_addresses(const char *s, size_t n, uint8_t out[SKC_MAX_SENSORS]);

#endif
