/*
** skelcal/driver.h: the tracker driver model.
**
** A driver is one file in drivers/ plus one row in the table in
** drivers/driver.c. A tracker's driver knows its wire protocol from both
** sides; the pose CSV reader is a row with the host side only (a file has no
** start-up and nothing to emulate):
**
**   host side    what skelcald needs: a start-up dialogue (bytes to send, replies
**                to read) and a byte-at-a-time parser that turns the stream into
**                skc_sample records. It never touches a file descriptor: the
**                daemon reads the port and feeds what it read.
**   device side  what the serial-replay rig and the tests need: the tracker's
**                reaction to host commands, and an encoder from skc_sample to
**                the tracker's records.
**
** All state lives in caller-owned storage of fixed size (struct skc_parser,
** struct skc_device); a driver static-asserts that its state fits.
*/
#ifndef SKELCAL_DRIVER_H
#define SKELCAL_DRIVER_H

#include <stddef.h>
#include <stdint.h>

#include "skelcal/config.h"
#include "skelcal/error.h"
#include "skelcal/sample.h"

/* Which half-space around the transmitter the sensors are in (magnetic trackers
** measure position only up to sign). Axes are the transmitter's. */
enum skc_hemisphere {
    SKC_HEMI_DEFAULT = 0, /* the driver's default: +X (FOB "forward") */
    SKC_HEMI_POS_X,
    SKC_HEMI_NEG_X,
    SKC_HEMI_POS_Y,
    SKC_HEMI_NEG_Y,
    SKC_HEMI_POS_Z,       /* FOB "lower": the bird's +Z points down */
    SKC_HEMI_NEG_Z
};

/* Options the host gives a driver (also the rig's device side). Zero means
** "the driver's default" for every field. A parser fed without running
** start() (a raw capture replayed offline) decodes as these options say;
** start() replaces them with what it read from the tracker. */
struct skc_driver_opts {
    unsigned n_sensors;    /* birds / stations in use, sensor index 0..n-1.
                           ** 0: FOB and Liberty use every sensor the tracker
                           ** reports at start-up, Fastrak stations 1..4 */
    double scale_in;       /* FOB full-scale position in inches: 36, 72 or 144;
                           ** 0 = read it from the tracker at start-up */
    int ascii;             /* Fastrak: 1 = ASCII records, 0 = binary (default) */
    int matrix;            /* FOB: 1 = POSITION/MATRIX, 0 = POSITION/QUATERNION;
                           ** Fastrak: 1 = direction cosines (items 5,6,7) */
    int euler;             /* 1 = Euler angles: FOB POSITION/ANGLES, Fastrak and
                           ** Liberty item 4 (overrides matrix) */
    int metric;            /* Fastrak, Liberty: 1 = centimetres, 0 = inches */
    enum skc_hemisphere hemisphere;
    uint8_t fob_address[SKC_MAX_SENSORS]; /* FOB without start-up (a capture
                           ** replayed): the FBB address of sensor i; all 0 =
                           ** addresses 1..n. Start-up learns the flock's own. */
    int keep_clock;        /* 1: start-up after a reconnect within a take: the
                           ** tracker's own counters (Liberty's timestamp) are
                           ** not zeroed, so the take's clock runs on across
                           ** the gap, the frames nobody read included */
};

/* What one fed byte completed. */
enum skc_feed {
    SKC_FEED_NONE = 0, /* consumed; no record complete */
    SKC_FEED_SAMPLE    /* *out now holds one complete sample */
};

/* One step of the start-up dialogue the host runs before streaming. */
struct skc_cmd {
    uint8_t out[96];   /* bytes to send */
    size_t out_len;
    size_t reply_len;  /* bytes to read back before the next step; 0 = none
                       ** (whatever arrives is not wanted). A reply shorter
                       ** than asked (timeout) is passed on as it is. */
    unsigned wait_ms;  /* pause after sending (and the most to wait for the reply) */
    int flush_input;   /* 1: drop unread input (stale records, answers to earlier
                       ** steps) before sending out[] */
};

enum skc_step {
    SKC_STEP_SEND = 0, /* send *next, collect its reply, call start() again */
    SKC_STEP_STREAMING,/* configured: records flow from now on, feed() them */
    SKC_STEP_FAIL      /* give up: skc_parser_error() says why */
};

/* Counters a parser keeps. Bad records are counted, never fatal. */
struct skc_driver_stats {
    uint64_t bytes;       /* bytes fed */
    uint64_t records;     /* good records delivered */
    uint64_t bad_records; /* records dropped: phase errors, bad headers, NaN ... */
    uint64_t skipped;     /* bytes thrown away while resynchronising */
    uint64_t flagged;     /* delivered records the tracker marked with a warning
                          ** (Fastrak error character, Liberty error byte) */
    unsigned sensors;     /* sensor indices delivered are 0..sensors-1 */
    double rate_hz;       /* records/s per sensor the tracker reports (FOB
                          ** EXAMINE 2 and 6); 0 = unknown */
    double scale_in;      /* FOB: full-scale position (in) records are decoded
                          ** with (sensor 0's; the birds of a flock agree);
                          ** 0 for trackers without one */
};

/* Caller-owned parser (host side) and device (rig side) storage. */
struct skc_parser {
    const struct skc_driver *drv;
    union {
        unsigned char bytes[SKC_DRIVER_STATE_MAX];
        double align_d;
        uint64_t align_u;
        void *align_p;
    } st;
};
struct skc_device {
    const struct skc_driver *drv;
    union {
        unsigned char bytes[SKC_DRIVER_STATE_MAX];
        double align_d;
        uint64_t align_u;
        void *align_p;
    } st;
};

/* What a host byte did to an emulated device. */
enum skc_dev_event {
    SKC_DEV_NONE = 0,    /* nothing visible (yet) */
    SKC_DEV_STREAM_ON,   /* the host started continuous output */
    SKC_DEV_STREAM_OFF,  /* the host stopped it */
    SKC_DEV_POINT        /* the host asked for one frame of records (one per
                         ** bird / station); it also ends continuous output */
};

struct skc_driver {
    const char *name;        /* "fob", "fastrak", "liberty", "csv": the --tracker word */
    const char *title;       /* "Ascension Flock of Birds", for messages */
    unsigned default_baud;   /* 0: not a serial device (the pose CSV) */
    double default_rate_hz;  /* records per second per sensor, nominal; 0 = the
                             ** records carry their own time */
    int timed;               /* 1: records carry their time and a frame is the
                             ** records of one time (pose CSV); 0: a frame is one
                             ** record per sensor in address order */
    unsigned max_sensors;    /* the most birds / stations the tracker can have:
                             ** more names than this can never work */
    const char *sensor_word; /* "birds", "stations": for messages */

    /* host side */
    void (*init)(void *st, const struct skc_driver_opts *opts);
    /* NULL: no start-up dialogue, records flow at once */
    enum skc_step (*start)(void *st, const uint8_t *reply, size_t reply_len,
                           struct skc_cmd *next);
    enum skc_feed (*feed)(void *st, uint8_t byte, struct skc_sample *out);
    /* Optional, the same as feed() on each byte of buf in turn, stopping after
    ** the byte that completes a sample: returns the bytes taken, *got the
    ** last one's result. For a text format, where a loop over whole lines
    ** beats a call per byte; NULL: skc_parser_feed_many calls feed(). */
    size_t (*feed_many)(void *st, const uint8_t *buf, size_t len, struct skc_sample *out,
                        enum skc_feed *got);
    /* End of input: a record the last bytes completed without their
    ** terminator (a CSV line with no newline); NULL when none can be pending. */
    enum skc_feed (*finish)(void *st, struct skc_sample *out);
    /* The name the source itself gives sensor k (a CSV header's), or NULL;
    ** NULL when sources of this kind only number their sensors. */
    const char *(*sensor_name)(const void *st, unsigned k);
    void (*stats)(const void *st, struct skc_driver_stats *out);
    const char *(*error)(const void *st); /* first error, constant; NULL if none */
    /* What start-up learned that a replay of the bytes needs to decode them
    ** alike (FOB: the flock's FBB addresses and scale), written over *opts;
    ** NULL when the records carry all of it. */
    void (*learned)(const void *st, struct skc_driver_opts *opts);

    /* device side (rig, tests); all NULL for a source that is not a device */
    void (*dev_init)(void *st, const struct skc_driver_opts *opts);
    /* Into the state the device's manual gives for power-on (output format,
    ** lists, modes), keeping what opts of dev_init set as hardware (units and
    ** receivers present, DIP switches): a host must configure it all. */
    void (*dev_power_on)(void *st);
    /* One byte from the host. Reply bytes (if any) are written to out (at most
    ** cap) and their count stored in *out_len. */
    enum skc_dev_event (*dev_host_byte)(void *st, uint8_t byte, uint8_t *out,
                                        size_t cap, size_t *out_len);
    /* Encode one sample as the tracker sends it; returns bytes written (0 when
    ** cap is too small or the sample cannot be encoded). */
    size_t (*dev_encode)(void *st, const struct skc_sample *s, uint8_t *out, size_t cap);
};

/* The table: NULL-terminated, in drivers/driver.c. */
extern const struct skc_driver *const skc_drivers[];

/* The driver called name, or NULL. */
const struct skc_driver *skc_driver_find(const char *name);

/* 1 when d is a tracker on a serial line: it has a start-up, an emulation
** and a baud rate (every row but the pose CSV). */
int skc_driver_is_tracker(const struct skc_driver *d);

/* Host side through a caller-owned skc_parser. */
skc_status skc_parser_init(struct skc_parser *p, const char *tracker,
                           const struct skc_driver_opts *opts) SKC_CHECK;
enum skc_step skc_parser_start(struct skc_parser *p, const uint8_t *reply, size_t reply_len,
                               struct skc_cmd *next);
enum skc_feed skc_parser_feed(struct skc_parser *p, uint8_t byte, struct skc_sample *out);
/* skc_parser_feed over buf up to and including the first byte that completes
** a sample: returns the bytes taken (len when none did), *got
** SKC_FEED_SAMPLE (and *out) when one did, else SKC_FEED_NONE. */
size_t skc_parser_feed_many(struct skc_parser *p, const uint8_t *buf, size_t len,
                            struct skc_sample *out, enum skc_feed *got);
void skc_parser_stats(const struct skc_parser *p, struct skc_driver_stats *out);
const char *skc_parser_error(const struct skc_parser *p);
/* End of input (the driver's finish()); SKC_FEED_NONE when nothing was pending. */
enum skc_feed skc_parser_finish(struct skc_parser *p, struct skc_sample *out);
/* The source's own name for sensor k, or NULL (the driver's sensor_name()). */
const char *skc_parser_sensor_name(const struct skc_parser *p, unsigned k);
/* *out = *base with what start-up learned put in (the driver's learned()):
** the options that make a parser fed without start-up (a capture replayed)
** decode the same bytes to the same samples. */
void skc_parser_learned(const struct skc_parser *p, const struct skc_driver_opts *base,
                        struct skc_driver_opts *out);

/* Device side through a caller-owned skc_device. */
skc_status skc_device_init(struct skc_device *d, const char *tracker,
                           const struct skc_driver_opts *opts) SKC_CHECK;
/* The device as just switched on (dev_power_on); dev_init alone leaves it as a
** host with the same options would have configured it. */
void skc_device_power_on(struct skc_device *d);
enum skc_dev_event skc_device_host_byte(struct skc_device *d, uint8_t byte, uint8_t *out,
                                        size_t cap, size_t *out_len);
size_t skc_device_encode(struct skc_device *d, const struct skc_sample *s, uint8_t *out,
                         size_t cap);

#endif
