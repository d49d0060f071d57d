/*
** fob.c: Ascension Flock of Birds over RS-232 (also laserBIRD and MotionStar,
** which speak the same command set: docs/protocols.md 1.10, S5, S7).
**
** Wire (docs/protocols.md 1.4, 1.5; S7 p.45 and p.66-69, S1, S2, S4):
**
**   a record is 2 bytes per 16-bit word, low byte first:
**
**     byte   7   6   5   4   3   2   1   0
**     LSB  [ P | w8  w7  w6  w5  w4  w3  w2 ]   P = 1 in a record's first byte only
**     MSB  [ 0 | w15 w14 w13 w12 w11 w10 w9 ]   word bits 1..0 are not sent
**
**   POSITION/ANGLES     ('Y')  X Y Z  Zang Yang Xang                 12 bytes
**   POSITION/MATRIX     ('Z')  X Y Z  M11 M21 M31 M12 M22 M32 M13 M23 M33   24
**   POSITION/QUATERNION (']')  X Y Z  q0 q1 q2 q3                     14 bytes
**   [button byte, if BUTTON MODE 1 (never set here)]
**   [FBB address byte, in group mode: 0..126, phasing bit 0]
**
**   position = word * full scale / 32768 inches: 36 or 72 in (EXAMINE VALUE 3
**   = 0 / 1) for a standard transmitter, 144 in with an extended range
**   controller (ERC / ERT, S1 S4 S6); angles = word * 180 / 32768 degrees;
**   matrix elements and quaternion components = word / 32768.
**
** Orientation conventions, as concluded from the sources:
**   ANGLES: azimuth A (about Z), elevation E (about Y), roll R (about X); the
**     sensor-to-world rotation is R = Rz(A) Ry(E) Rx(R). Vrui's
**     AscensionFlockOfBirds.cpp builds exactly this (after a handedness hack of
**     its own), VESS's vsAscensionSerialTrackingSystem uses it unchanged
**     (ZYX_R Euler, no conjugation), and it equals M^T for the matrix formula of
**     docs/protocols.md 1.4 (S2 MatrixFromAngles).
**   MATRIX: M's rows are the sensor's axes in transmitter coordinates
**     (M11 = cosE cosA, M12 = cosE sinA, M13 = -sinE: the sensor x axis), so M
**     maps transmitter to sensor coordinates and R = M^T. VESS: "the flock's
**     matrix is the transpose of what VESS expects". The wire sends M column by
**     column, so the 9 words in wire order ARE R in row-major order.
**   QUATERNION: the laserBIRD guide (S7 p.69) says q is extracted from the
**     MATRIX output (Shepperd's method), i.e. q is the rotation of M, the
**     inverse of ours. VESS ("the flock's quaternion is the conjugate of what
**     VESS expects") and vrjuggler (S3) conjugate; VRPN's vrpn_Flock.C once
**     did ("the flock reports ... the inverse of the quat needed for
**     xfSrcFromSensor") but its current default (invertQuaternion false)
**     does not, saying the manual has the Flock report as other trackers do.
**     We follow the guide and conjugate: q_sensor_to_world = (q0, -q1, -q2,
**     -q3). tests/unit/test_fob.c holds the three forms to the manual's formulas
**     and to each other; on hardware, comparing a bird's MATRIX and
**     QUATERNION output would settle it (not yet done).
**   Frame: the transmitter's; +Z points down (docs/protocols.md 1.7). Hemisphere
**     commands choose the half-space; src/pose.c unflips what crosses it.
**
** Start-up (docs/protocols.md 1.7 and VRPN reset(), VESS enumerateTrackers(); see
** start() for the steps): B, EXAMINE bird status, EXAMINE flock status (which
** units answer; is there an ERC), auto-config P 0x32 N, flock status again
** (every unit accessible and running), EXAMINE 3 per bird for 36/72 in (144
** with an ERC; opts.scale_in overrides), per bird [F0+a] format and
** [F0+a] L hemisphere, EXAMINE 2 and 6 (rate), EXAMINE 10 (error code),
** P 0x23 1 (group mode) in a flock, '@'. The flock status is read before
** auto-config as VESS does, to learn the number of units (an ERC is one, with
** no receiver), and after it as VRPN does, to check them; group mode comes
** last so that no EXAMINE answer is mixed with group-mode records. A single
** bird that gives no flock status is taken as standalone. Birds are
** addressed with the RS232-TO-FBB prefix 0xF0+a (a = 1..15) or 0xE0+(a-16)
** (a = 16..30); super-expanded addressing (0xA0 a, 126 units) is emulated by
** the device side but not used by the host side.
** RTS must stay low (high holds the bird in reset): the transport does that.
**
** Sensor index: the rank of the bird among the FBB units that have a receiver,
** in address order. Without an ERC that is FBB address - 1; with an ERC at
** address 1 (no receiver) the bird at address 2 is sensor 0.
**
** Parser: byte at a time; a set bit 7 starts a record, a set bit 7 inside a
** record is a phase error (the partial record is dropped and counted), bytes
** before the first set bit 7 are skipped. A record length is at most 25 bytes.
*/
#include "fob.h"

#include <math.h>
#include <string.h>

#include "skelcal/pose.h"
#include "wire.h"

#define MAX_RECORD 32        /* longest record: 12 words + button + address */
#define STATUS_NORMAL 14     /* flock status bytes, normal addressing */
#define STATUS_EXPANDED 30   /* expanded addressing */

/* ---- protocol tables ------------------------------------------------------ */

enum orient { OR_NONE = 0, OR_ANGLES, OR_MATRIX, OR_QUAT };

/* Record formats (docs/protocols.md 1.4; S2 ComputeRecordSize, S3, S5). code is the
** bird status word's B4..B1 value (S7 p.52). */
struct format {
    uint8_t cmd;
    uint8_t code;
    uint8_t words;
    uint8_t has_pos;
    uint8_t orient;
    const char *name;
};
static const struct format formats[] = {
    {'V', 1, 3, 1, OR_NONE, "POSITION"},
    {'W', 2, 3, 0, OR_ANGLES, "ANGLES"},
    {'X', 3, 9, 0, OR_MATRIX, "MATRIX"},
    {'Y', 4, 6, 1, OR_ANGLES, "POSITION/ANGLES"},
    {'Z', 5, 12, 1, OR_MATRIX, "POSITION/MATRIX"},
    {'\\', 7, 4, 0, OR_QUAT, "QUATERNION"},
    {']', 8, 7, 1, OR_QUAT, "POSITION/QUATERNION"},
};
#define N_FORMATS (sizeof formats / sizeof formats[0])
enum { FMT_POS_ANGLES = 3, FMT_POS_MATRIX = 4, FMT_POS_QUAT = 6 };

/* Position full scales, inches (docs/protocols.md 1.6). Index = scale code:
** EXAMINE VALUE 3 gives 0 or 1; 2 is the ERC's range. */
static const double scales_in[] = {36.0, 72.0, 144.0};
#define N_SCALES (sizeof scales_in / sizeof scales_in[0])

/* HEMISPHERE 'L' data bytes per enum skc_hemisphere (docs/protocols.md 1.7; S6,
** S2, S5): axis 0x00 X, 0x06 Y, 0x0C Z; sign 0 +, 1 -. */
static const uint8_t hemispheres[][2] = {
    {0x00, 0x00}, /* default: forward (+X) */
    {0x00, 0x00}, {0x00, 0x01}, {0x06, 0x00}, {0x06, 0x01}, {0x0C, 0x00}, {0x0C, 0x01},
};
#define N_HEMIS (sizeof hemispheres / sizeof hemispheres[0])

/* EXAMINE / CHANGE VALUE parameters (docs/protocols.md 1.3; sizes from S2, S6).
** LEN_BY_MODE: 14 / 30 bytes by addressing mode (36), or 5 / 7 (50). */
#define LEN_BY_MODE 0xFF
struct param {
    uint8_t num;
    uint8_t examine_len; /* bytes EXAMINE returns */
    uint8_t change_len;  /* value bytes CHANGE takes; 0 = read-only */
};
static const struct param params[] = {
    {0, 2, 0},   {1, 2, 0},   {2, 2, 0},   {3, 2, 2},   {4, 2, 2},   {5, 14, 14}, {6, 2, 2},
    {7, 2, 2},   {8, 1, 1},   {9, 1, 1},   {10, 1, 0},  {11, 1, 1},  {12, 14, 14}, {13, 14, 14},
    {14, 1, 1},  {15, 10, 0}, {16, 2, 0},  {17, 1, 1},  {18, 1, 1},  {19, 1, 1},  {20, 1, 1},
    {21, 1, 0},  {22, 2, 2},  {23, 6, 6},  {24, 6, 6},  {25, 2, 0},  {26, 2, 0},  {27, 2, 0},
    {32, 2, 2},  {33, 5, 5},  {35, 1, 1},  {36, LEN_BY_MODE, 0}, {50, LEN_BY_MODE, 1},
};
#define N_PARAMS (sizeof params / sizeof params[0])
enum {
    P_STATUS = 0, P_REVISION = 1, P_CRYSTAL = 2, P_SCALE = 3, P_RATE_COUNT = 6,
    P_ERROR = 10, P_MODEL = 15, P_ERROR_EXP = 16, P_ADDR_MODE = 19, P_FBB_ADDR = 21,
    P_GROUP = 35, P_FLOCK_STATUS = 36, P_AUTOCONFIG = 50
};

/* Flock status byte bits, one byte per FBB address (docs/protocols.md 1.3; S2, S3). */
#define FS_ACCESSIBLE 0x80
#define FS_RUNNING 0x40
#define FS_RECEIVER 0x20
#define FS_ERT 0x10
#define FS_XMTR 0x01 /* a transmitter; with FS_ERT, ERT #0 (S2's ERT0; 0x02-0x08 ERT #1-#3) */

/* Bird status word bits (S7 p.52, S2). */
#define BS_MASTER (1u << 15)
#define BS_INIT (1u << 14)
#define BS_ERROR (1u << 13)
#define BS_RUNNING (1u << 12)
#define BS_EXPANDED (1u << 10)
#define BS_SLEEP (1u << 5)
#define BS_STREAM 1u

/* Error codes (docs/protocols.md 1.9; S1 printError, S5). fatal: start-up gives
** up (hardware or configuration broken), else it is only a warning. */
struct fob_error {
    uint8_t code;
    uint8_t fatal;
    const char *text;
};
static const struct fob_error errors[] = {
    {0, 0, "no error"},
    {1, 1, "system RAM test error"},
    {2, 1, "non-volatile storage write failure"},
    {3, 1, "system EEPROM configuration corrupt"},
    {4, 1, "transmitter EEPROM configuration corrupt"},
    {5, 1, "receiver EEPROM configuration corrupt"},
    {6, 0, "invalid RS232 command"},
    {7, 1, "not an FBB master"},
    {8, 1, "no birds active"},
    {9, 1, "bird not initialized"},
    {10, 0, "FBB receive error (intra bird bus)"},
    {11, 0, "RS232 overrun and/or framing error"},
    {12, 0, "FBB receive error (FBB host bus)"},
    {13, 1, "no FBB command response"},
    {14, 0, "invalid FBB host command"},
    {15, 0, "FBB run time error"},
    {16, 1, "invalid CPU speed"},
    {17, 0, "slave no data"},
    {18, 1, "illegal baud rate"},
    {19, 0, "slave acknowledge error"},
    {20, 1, "CPU overflow error (call factory)"},
    {21, 1, "array bounds error (call factory)"},
    {22, 1, "unused opcode error (call factory)"},
    {23, 1, "escape opcode error (call factory)"},
    {24, 1, "reserved int 9 (call factory)"},
    {25, 1, "reserved int 10 (call factory)"},
    {26, 1, "reserved int 11 (call factory)"},
    {27, 1, "numeric CPU error (call factory)"},
    {28, 0, "CRT synchronization error"},
    {29, 1, "transmitter not active"},
    {30, 1, "ERC extended range transmitter not attached"},
    {31, 0, "CPU time overflow"},
    {32, 0, "receiver saturated"},
    {33, 1, "slave configuration error"},
    {34, 1, "ERC watchdog error"},
    {35, 1, "ERC over-temperature"},
};
#define N_ERRORS (sizeof errors / sizeof errors[0])

/* Device (rig) command bytes and the data bytes that follow them (docs/protocols.md
** 1.2). CHANGE VALUE's count is its parameter byte; the value bytes follow
** from params[]. */
enum op {
    OP_FORMAT = 0, OP_POINT, OP_STREAM, OP_STOP, OP_RUN, OP_SLEEP, OP_CHANGE, OP_EXAMINE,
    OP_HEMI, OP_FBB_RESET, OP_SYNC, OP_BUTTON_READ, OP_IGNORE
};
struct command {
    uint8_t byte;
    uint8_t ndata;
    uint8_t op;
};
static const struct command commands[] = {
    {'V', 0, OP_FORMAT}, {'W', 0, OP_FORMAT}, {'X', 0, OP_FORMAT}, {'Y', 0, OP_FORMAT},
    {'Z', 0, OP_FORMAT}, {'\\', 0, OP_FORMAT}, {']', 0, OP_FORMAT},
    {'B', 0, OP_POINT},  {'@', 0, OP_STREAM},  {'?', 0, OP_STOP},   {'F', 0, OP_RUN},
    {'G', 0, OP_SLEEP},  {'P', 1, OP_CHANGE},  {'O', 1, OP_EXAMINE}, {'L', 2, OP_HEMI},
    {'/', 0, OP_FBB_RESET}, {'0', 1, OP_IGNORE}, /* NEXT TRANSMITTER */
    {'Q', 0, OP_IGNORE}, {'R', 0, OP_IGNORE}, {'S', 0, OP_IGNORE}, {'T', 0, OP_IGNORE},
    {'A', 1, OP_SYNC},   {'M', 1, OP_IGNORE},  {'N', 0, OP_BUTTON_READ},
    {'J', 12, OP_IGNORE}, {'q', 6, OP_IGNORE}, {'H', 12, OP_IGNORE}, {'r', 6, OP_IGNORE},
    {'K', 6, OP_IGNORE}, {0x11, 0, OP_IGNORE}, {0x13, 0, OP_IGNORE},
};
#define N_COMMANDS (sizeof commands / sizeof commands[0])
#define CMD_RS232_TO_FBB 0xF0   /* + a, a = 1..15 */
#define CMD_RS232_TO_FBB_E 0xE0 /* + (a - 16), a = 16..30 */
#define CMD_RS232_TO_FBB_SE 0xA0 /* then 1 byte: address */

/* ---- little helpers --------------------------------------------------------- */

void skc_fob_pack_word(int16_t w, int first, uint8_t out[2])
{
    uint16_t u = (uint16_t)w;
    out[0] = (uint8_t)(((u >> 2) & 0x7Fu) | (first ? 0x80u : 0u));
    out[1] = (uint8_t)((u >> 9) & 0x7Fu);
}

int16_t skc_fob_unpack_word(uint8_t lsb, uint8_t msb)
{
    unsigned u = ((unsigned)(msb & 0x7Fu) << 9) | ((unsigned)(lsb & 0x7Fu) << 2);
    int v = (int)u;
    return (int16_t)(v >= 32768 ? v - 65536 : v);
}

/* The largest word the packing carries (bits 0-1 dropped): INT16_MAX & ~3. */
#define FOB_WORD_MAX 32764

/* Metres per position word at each scale code: scales_in[c] * INCH_M / 32768,
** folded by the compiler (the same IEEE operations, once). */
static const double word_m[] = {36.0 * INCH_M / 32768.0, 72.0 * INCH_M / 32768.0,
                                144.0 * INCH_M / 32768.0};
_Static_assert(sizeof word_m == sizeof scales_in, "a position scale per scale code");

/* x / 32768 as a double, exactly, for |x| < 2^24 (a word, or a word times 180):
** x is exact in a float and 2^-15 scales it exactly, so the float multiply
** gives the double division's value; on an FPU without double (the M4F) that
** is one instruction and a widening instead of two soft-double calls. */
static double unit_word(int x)
{
    return (double)((float)x * (1.0f / 32768.0f));
}

/* value / full_scale as a 16-bit word, rounded and saturated (what the bird
** would send before the packing drops 2 bits; matches docs/protocols.md 1.11). */
static int16_t to_word(double value, double full_scale)
{
    double x = value / full_scale * 32768.0;
    if (isnan(x))
        return 0;
    if (x <= -32768.0)
        return INT16_MIN;
    if (x >= 32767.0)
        return INT16_MAX;
    return (int16_t)lround(x);
}

/* Angle in degrees as a word: +180 wraps to 0x8000 = -180 (S7 p.46). */
static int16_t angle_word(double deg)
{
    long w = lround(deg / 180.0 * 32768.0);
    w = ((w + 32768) % 65536 + 65536) % 65536 - 32768;
    return (int16_t)w;
}

static unsigned format_of(const struct skc_driver_opts *o)
{
    return o->euler ? FMT_POS_ANGLES : o->matrix ? FMT_POS_MATRIX : FMT_POS_QUAT;
}

static int scale_code_of(double in)
{
    for (unsigned i = 0; i < N_SCALES; i++)
        if (in == scales_in[i])
            return (int)i;
    return -1;
}

static const struct param *param_of(unsigned num)
{
    for (unsigned i = 0; i < N_PARAMS; i++)
        if (params[i].num == num)
            return &params[i];
    return NULL;
}

const char *skc_fob_error_str(unsigned code)
{
    for (unsigned i = 0; i < N_ERRORS; i++)
        if (errors[i].code == code)
            return errors[i].text;
    return "unknown error code";
}

int skc_fob_error_fatal(unsigned code)
{
    for (unsigned i = 0; i < N_ERRORS; i++)
        if (errors[i].code == code)
            return errors[i].fatal;
    return 1;
}

/* ---- host side ---------------------------------------------------------------- */

enum host_step {
    H_BEGIN = 0, H_POINT, H_STATUS, H_FLOCK1, H_AUTOCONF, H_FLOCK2, H_SCALE, H_FORMAT,
    H_CRYSTAL, H_COUNT, H_ERROR, H_GROUP, H_STREAM, H_DONE
};

struct host {
    /* how records are decoded */
    uint8_t format;                          /* index into formats[] */
    uint8_t group;                           /* an FBB address byte ends each record */
    uint8_t n_addr;                          /* FBB units 1..n_addr */
    uint8_t n_sensors;
    uint8_t sensor_of[SKC_FOB_MAX_ADDR + 1]; /* address -> sensor + 1; 0: not in use */
    uint8_t addr_of[SKC_FOB_MAX_ADDR];       /* sensor -> address */
    uint8_t scale[SKC_FOB_MAX_ADDR + 1];     /* per address: scale code */
    uint8_t buf[MAX_RECORD];
    uint8_t len;
    /* start-up */
    uint8_t step;
    uint8_t cursor;     /* sensor being configured */
    uint8_t expanded;   /* expanded addressing: 30 status bytes */
    uint8_t standalone; /* no FBB: no group mode, no prefixes */
    uint8_t erc;        /* an extended range controller is on the bus */
    unsigned crystal;
    struct skc_driver_opts opts;
    struct skc_driver_stats stats;
    uint64_t unused;    /* records of birds not asked for */
    char err[160];
};
_Static_assert(sizeof(struct host) <= SKC_DRIVER_STATE_MAX, "fob host state too big");

/* The first error wins (wire.h). */
#define set_error(h, ...) skc_wire_error((h)->err, sizeof (h)->err, __VA_ARGS__)

/* Sensors 0..n-1 at the FBB addresses want[] gives (all 0: 1..n), none past
** top: into addr_of[] and taken[address] = sensor + 1. A bad or repeated
** address takes the first free one, so the map stays whole; the first such
** sensor + 1 is returned (0: every address as wanted). Highest in *high. */
static unsigned place_birds(const uint8_t want[SKC_MAX_SENSORS], unsigned n, unsigned top,
                            uint8_t *addr_of, uint8_t *taken, unsigned *high)
{
    unsigned given = 0, bad = 0;
    *high = 0;
    for (unsigned i = 0; i < SKC_MAX_SENSORS; i++)
        given |= want[i];
    for (unsigned i = 0; i < n; i++) {
        unsigned a = given ? want[i] : i + 1;
        if (a < 1 || a > top || taken[a]) {
            bad = bad ? bad : i + 1;
            for (a = 1; taken[a]; a++)
                ;
        }
        taken[a] = (uint8_t)(i + 1);
        addr_of[i] = (uint8_t)a;
        *high = a > *high ? a : *high;
    }
    return bad;
}

/* Sensors 0..n-1 at the addresses opts.fob_address gives, or 1..n (what a
** capture replay without start-up assumes when its .meta has none). */
static void map_plain(struct host *h, unsigned n)
{
    memset(h->sensor_of, 0, sizeof h->sensor_of);
    unsigned top, bad = place_birds(h->opts.fob_address, n, SKC_FOB_MAX_ADDR, h->addr_of,
                                    h->sensor_of, &top);
    if (bad)
        set_error(h, "fob: sensor %u's FBB address %u: each sensor needs its own, 1 to %d", bad,
                  h->opts.fob_address[bad - 1], SKC_FOB_MAX_ADDR);
    h->n_sensors = (uint8_t)n;
    h->n_addr = (uint8_t)top;
}

static void host_init(void *st, const struct skc_driver_opts *opts)
{
    struct host *h = st;
    memset(h, 0, sizeof *h);
    if (opts)
        h->opts = *opts;
    unsigned n = h->opts.n_sensors;
    if (n > SKC_FOB_MAX_ADDR) {
        set_error(h, "fob: %u birds asked for; at most %d (expanded addressing)", n,
                  SKC_FOB_MAX_ADDR);
        n = SKC_FOB_MAX_ADDR;
    }
    map_plain(h, n ? n : 1);
    /* 144 in means an ERC, and so a flock (group mode) even with one bird */
    h->group = n > 1 || h->opts.scale_in == 144.0;
    h->standalone = !h->group;
    h->format = (uint8_t)format_of(&h->opts);
    int sc = 0;
    if (h->opts.scale_in != 0.0) {
        sc = scale_code_of(h->opts.scale_in);
        if (sc < 0) {
            set_error(h, "fob: full-scale position %g in: must be 36, 72 or 144",
                      h->opts.scale_in);
            sc = 0;
        }
    }
    memset(h->scale, sc, sizeof h->scale);
    if ((unsigned)h->opts.hemisphere >= N_HEMIS)
        set_error(h, "fob: unknown hemisphere %d", (int)h->opts.hemisphere);
}

/* ---- start-up dialogue ---- */

/* RS232 TO FBB: the next command goes to the bird at addr. */
static void cmd_prefix(const struct host *h, struct skc_cmd *c, unsigned addr)
{
    if (h->standalone)
        return;
    if (addr <= 15)
        skc_cmd_put(c, (uint8_t)(CMD_RS232_TO_FBB + addr));
    else
        skc_cmd_put(c, (uint8_t)(CMD_RS232_TO_FBB_E + (addr - 16)));
}

static enum skc_step send(struct host *h, enum host_step step)
{
    h->step = (uint8_t)step;
    return SKC_STEP_SEND;
}

/* EXAMINE VALUE param of the bird at addr (0: the one we talk to); the reply
** is len bytes of plain little-endian words, no phasing (S7 p.51). */
static enum skc_step examine(struct host *h, struct skc_cmd *c, enum host_step step,
                             unsigned addr, unsigned param, size_t len)
{
    skc_cmd_begin(c, 500, len);
    if (addr)
        cmd_prefix(h, c, addr);
    skc_cmd_put(c, 'O');
    skc_cmd_put(c, (uint8_t)param);
    return send(h, step);
}

/* Decide the FBB layout from the first flock status (VESS enumerateTrackers):
** units answer at consecutive addresses from 1; which have receivers; an ERC. */
static int read_layout(struct host *h, const uint8_t *r, size_t n)
{
    unsigned units = 0, receivers = 0, max = h->expanded ? SKC_FOB_MAX_ADDR : 14;
    h->erc = 0;
    while (units < n && units < max && (r[units] & FS_ACCESSIBLE))
        units++;
    for (unsigned i = 0; i < units; i++) {
        if (r[i] & FS_RECEIVER)
            receivers++;
        if (r[i] & FS_ERT)
            h->erc = 1;
    }
    h->standalone = units <= 1 && !h->erc;
    memset(h->sensor_of, 0, sizeof h->sensor_of);
    if (h->standalone) {
        if (h->opts.n_sensors > 1) {
            set_error(h, "fob: %u birds asked for but the flock status shows %u accessible "
                         "unit(s): check the FBB cables, the birds' FLY switches and "
                         "addresses", h->opts.n_sensors, units);
            return 0;
        }
        map_plain(h, 1);
        return 1;
    }
    unsigned want = h->opts.n_sensors ? h->opts.n_sensors : receivers;
    if (receivers < want || want == 0) {
        set_error(h, "fob: %u birds asked for but the flock status shows %u unit(s) with "
                     "a receiver", want, receivers);
        return 0;
    }
    unsigned k = 0;
    for (unsigned i = 0; i < units && k < want; i++)
        if (r[i] & FS_RECEIVER) {
            h->addr_of[k] = (uint8_t)(i + 1);
            h->sensor_of[i + 1] = (uint8_t)(k + 1);
            k++;
        }
    h->n_sensors = (uint8_t)want;
    h->n_addr = (uint8_t)units;
    return 1;
}

static int check_running(struct host *h, const uint8_t *r, size_t n)
{
    for (unsigned a = 1; a <= h->n_addr; a++) {
        uint8_t b = a <= n ? r[a - 1] : 0;
        if (!(b & FS_ACCESSIBLE)) {
            set_error(h, "fob: the unit at FBB address %u is not accessible after "
                         "auto-configuration (flock status 0x%02X): check its cable, power "
                         "and address switches", a, b);
            return 0;
        }
        if (!(b & FS_RUNNING)) {
            set_error(h, "fob: the unit at FBB address %u is not running after "
                         "auto-configuration (flock status 0x%02X): check its FLY/STANDBY "
                         "switch and its error code", a, b);
            return 0;
        }
    }
    return 1;
}

/* The steps after the scale: per-bird format and hemisphere, from sensor 0. */
static enum skc_step to_format(struct host *h, struct skc_cmd *c)
{
    unsigned a = h->addr_of[h->cursor];
    const uint8_t *hemi = hemispheres[h->opts.hemisphere];
    skc_cmd_begin(c, 100, 0);
    cmd_prefix(h, c, a);
    skc_cmd_put(c, formats[h->format].cmd);
    cmd_prefix(h, c, a);
    skc_cmd_put(c, 'L');
    skc_cmd_put(c, hemi[0]);
    skc_cmd_put(c, hemi[1]);
    return send(h, H_FORMAT);
}

/* Scale: the override, the ERC's 144 in, or EXAMINE VALUE 3 of each bird. */
static enum skc_step to_scale(struct host *h, struct skc_cmd *c)
{
    h->cursor = 0;
    if (h->opts.scale_in != 0.0 || h->erc) {
        int sc = h->opts.scale_in != 0.0 ? scale_code_of(h->opts.scale_in) : 2;
        memset(h->scale, sc, sizeof h->scale);
        return to_format(h, c);
    }
    return examine(h, c, H_SCALE, h->addr_of[0], P_SCALE, 2);
}

static enum skc_step host_start(void *st, const uint8_t *r, size_t n, struct skc_cmd *c)
{
    struct host *h = st;
    if (h->err[0])
        return SKC_STEP_FAIL;
    if (!r)
        n = 0;
    switch ((enum host_step)h->step) {
    case H_BEGIN:
        /* POINT: stops a stream left running; its records are flushed. The
        ** wait is the >= 300 ms pause auto-config wants before it (S1). */
        skc_cmd_begin(c, 400, 0);
        skc_cmd_put(c, 'B');
        return send(h, H_POINT);
    case H_POINT:
        return examine(h, c, H_STATUS, 0, P_STATUS, 2);
    case H_STATUS:
        if (n < 2) {
            set_error(h, "fob: no answer to EXAMINE VALUE bird status (got %zu of 2 bytes): "
                         "check the cable, baud rate, the FLY switch and that RTS is low", n);
            return SKC_STEP_FAIL;
        }
        h->expanded = (skc_wire_u16(r) & BS_EXPANDED) != 0;
        return examine(h, c, H_FLOCK1, 0, P_FLOCK_STATUS,
                       h->expanded ? STATUS_EXPANDED : STATUS_NORMAL);
    case H_FLOCK1: {
        size_t want = h->expanded ? STATUS_EXPANDED : STATUS_NORMAL;
        if (n < want && h->opts.n_sensors <= 1) {
            /* one bird asked for and no flock status: take it as standalone */
            h->standalone = 1;
            map_plain(h, 1);
        } else if (n < want) {
            set_error(h, "fob: short answer to EXAMINE VALUE flock status (%zu of %zu bytes)",
                      n, want);
            return SKC_STEP_FAIL;
        } else if (!read_layout(h, r, n)) {
            return SKC_STEP_FAIL;
        }
        h->group = !h->standalone;
        if (h->standalone)
            return to_scale(h, c);
        /* FBB AUTO-CONFIG with the number of units; >= 300 ms after (S1, S2). */
        skc_cmd_begin(c, 1000, 0);
        skc_cmd_put(c, 'P');
        skc_cmd_put(c, P_AUTOCONFIG);
        skc_cmd_put(c, h->n_addr);
        return send(h, H_AUTOCONF);
    }
    case H_AUTOCONF:
        return examine(h, c, H_FLOCK2, 0, P_FLOCK_STATUS,
                       h->expanded ? STATUS_EXPANDED : STATUS_NORMAL);
    case H_FLOCK2:
        if (!check_running(h, r, n))
            return SKC_STEP_FAIL;
        return to_scale(h, c);
    case H_SCALE: {
        unsigned a = h->addr_of[h->cursor];
        unsigned v = n >= 2 ? skc_wire_u16(r) : 0xFFFFu;
        if (v > 1) {
            if (n < 2)
                set_error(h, "fob: no answer to EXAMINE VALUE position scaling from the "
                             "bird at FBB address %u", a);
            else
                set_error(h, "fob: the bird at FBB address %u reports position scaling %u "
                             "(expected 0 = 36 in or 1 = 72 in)", a, v);
            return SKC_STEP_FAIL;
        }
        h->scale[a] = (uint8_t)v;
        if (++h->cursor < h->n_sensors)
            return examine(h, c, H_SCALE, h->addr_of[h->cursor], P_SCALE, 2);
        h->cursor = 0;
        return to_format(h, c);
    }
    case H_FORMAT:
        if (++h->cursor < h->n_sensors)
            return to_format(h, c);
        return examine(h, c, H_CRYSTAL, 0, P_CRYSTAL, 2);
    case H_CRYSTAL:
        h->crystal = n >= 2 ? skc_wire_u16(r) & 0xFFu : 0;
        return examine(h, c, H_COUNT, 0, P_RATE_COUNT, 2);
    case H_COUNT:
        /* rate (Hz) = 1000 / (4 (count (8 / crystal) / 1000) + 0.3) (S1). */
        if (n >= 2 && h->crystal > 0) {
            double count = (double)skc_wire_u16(r);
            h->stats.rate_hz = 1000.0 / (4.0 * (count * (8.0 / h->crystal) / 1000.0) + 0.3);
        }
        return examine(h, c, H_ERROR, 0, P_ERROR, 1);
    case H_ERROR:
        if (n >= 1 && r[0] != 0 && skc_fob_error_fatal(r[0])) {
            set_error(h, "fob: the bird reports error %u: %s", r[0], skc_fob_error_str(r[0]));
            return SKC_STEP_FAIL;
        }
        if (h->standalone) {
            skc_cmd_begin(c, 0, 0);
            skc_cmd_put(c, '@');
            return send(h, H_STREAM);
        }
        skc_cmd_begin(c, 100, 0);
        skc_cmd_put(c, 'P');
        skc_cmd_put(c, P_GROUP);
        skc_cmd_put(c, 1);
        return send(h, H_GROUP);
    case H_GROUP:
        skc_cmd_begin(c, 0, 0);
        skc_cmd_put(c, '@');
        return send(h, H_STREAM);
    case H_STREAM:
        h->step = H_DONE;
        h->len = 0;
        return SKC_STEP_STREAMING;
    case H_DONE:
        return SKC_STEP_STREAMING;
    }
    set_error(h, "fob: start-up in an unknown state");
    return SKC_STEP_FAIL;
}

/* ---- parser ---- */

static size_t record_len(const struct host *h)
{
    return 2u * formats[h->format].words + (h->group ? 1u : 0u);
}

static int decode(struct host *h, struct skc_sample *out)
{
    const struct format *f = &formats[h->format];
    unsigned addr = 1;
    if (h->group) {
        addr = h->buf[2 * f->words];
        if (addr == 0)
            addr = 1; /* a standalone bird may report 0 (S2) */
    }
    if (addr > SKC_FOB_MAX_ADDR || addr > h->n_addr) {
        h->stats.bad_records++;
        return 0;
    }
    if (!h->sensor_of[addr]) {
        h->unused++;
        return 0;
    }
    int w[12];
    for (unsigned i = 0; i < f->words; i++)
        w[i] = skc_fob_unpack_word(h->buf[2 * i], h->buf[2 * i + 1]);
    double fs = word_m[h->scale[addr]];
    memset(out, 0, sizeof *out);
    out->time_s = (double)NAN;
    out->sensor = h->sensor_of[addr] - 1u;
    /* A bird out of range clips its position at full scale (S2 "receiver
    ** saturated"): the largest word the 14-bit packing can carry either way. */
    for (int i = 0; i < 3; i++) {
        out->t_m[i] = (double)w[i] * fs;
        out->saturated |= w[i] >= FOB_WORD_MAX || w[i] <= -32768;
    }
    const int *o = w + 3;
    if (f->orient == OR_QUAT) {
        out->form = SKC_ROT_QUAT;
        out->q[0] = unit_word(o[0]);
        for (int i = 1; i < 4; i++)
            out->q[i] = unit_word(-o[i]); /* the FOB sends the inverse */
    } else if (f->orient == OR_MATRIX) {
        out->form = SKC_ROT_MATRIX;
        for (int i = 0; i < 9; i++)
            out->R[i] = unit_word(o[i]); /* column-major M = row-major M^T */
    } else {
        double deg[3] = {unit_word(o[0] * 180), unit_word(o[1] * 180), unit_word(o[2] * 180)};
        out->form = SKC_ROT_MATRIX;
        skc_euler_deg_to_matrix(deg, out->R);
    }
    h->stats.records++;
    return 1;
}

/* The bytes of buf in turn, up to the one that completes a sample (the
** driver table's feed_many): the record's length once, not per byte. */
static size_t host_feed_many(void *st, const uint8_t *buf, size_t len, struct skc_sample *out,
                             enum skc_feed *got)
{
    struct host *h = st;
    const size_t need = record_len(h);
    size_t i = 0;
    *got = SKC_FEED_NONE;
    while (i < len) {
        uint8_t b = buf[i++];
        if (b & 0x80) {
            if (h->len > 0) { /* phase error: bytes were lost */
                h->stats.bad_records++;
                h->stats.skipped += h->len;
            }
            h->buf[0] = b;
            h->len = 1;
        } else if (h->len == 0) {
            h->stats.skipped++; /* hunting for a phasing bit */
            continue;
        } else {
            h->buf[h->len++] = b;
        }
        if (h->len < need)
            continue;
        h->len = 0;
        if (decode(h, out)) {
            *got = SKC_FEED_SAMPLE;
            break;
        }
    }
    h->stats.bytes += i;
    return i;
}

static enum skc_feed host_feed(void *st, uint8_t b, struct skc_sample *out)
{
    enum skc_feed got;
    (void)host_feed_many(st, &b, 1, out, &got);
    return got;
}

static void host_stats(const void *st, struct skc_driver_stats *out)
{
    const struct host *h = st;
    *out = h->stats;
    out->sensors = h->n_sensors;
    out->scale_in = scales_in[h->scale[h->addr_of[0]]];
}

static const char *host_error(const void *st)
{
    const struct host *h = st;
    return h->err[0] ? h->err : NULL;
}

double skc_fob_parser_scale_in(const struct skc_parser *p, unsigned sensor)
{
    if (!p || p->drv != &skc_driver_fob)
        return 0.0;
    const struct host *h = (const void *)p->st.bytes;
    if (sensor >= h->n_sensors)
        return 0.0;
    return scales_in[h->scale[h->addr_of[sensor]]];
}

void skc_fob_parser_addresses(const struct skc_parser *p, uint8_t out[SKC_MAX_SENSORS])
{
    memset(out, 0, SKC_MAX_SENSORS);
    if (!p || p->drv != &skc_driver_fob)
        return;
    const struct host *h = (const void *)p->st.bytes;
    for (unsigned i = 0; i < h->n_sensors && i < SKC_MAX_SENSORS; i++)
        out[i] = h->addr_of[i];
}

static void host_learned(const void *st, struct skc_driver_opts *opts)
{
    const struct host *h = st;
    memset(opts->fob_address, 0, sizeof opts->fob_address);
    for (unsigned i = 0; i < h->n_sensors && i < SKC_MAX_SENSORS; i++)
        opts->fob_address[i] = h->addr_of[i];
    double fs = h->n_sensors > 0 ? scales_in[h->scale[h->addr_of[0]]] : 0.0;
    if (fs > 0)
        opts->scale_in = fs;
}

/* ---- device side (the rig's emulated flock) ---------------------------------- */

struct unit {
    uint8_t receiver; /* a bird with a sensor (else the ERC) */
    uint8_t standby;  /* FLY/STANDBY switch at STANDBY: never runs */
    uint8_t running;
    uint8_t format;   /* index into formats[] */
    uint8_t scale;    /* scale code */
    uint8_t hemi[2];
};

struct dev {
    uint8_t n_units;    /* FBB addresses 1..n_units */
    uint8_t n_sensors;  /* units with a receiver */
    uint8_t addr_of[SKC_FOB_MAX_ADDR]; /* sensor -> address */
    uint8_t standalone;
    uint8_t expanded;
    uint8_t group;
    uint8_t stream;
    uint8_t asleep;
    uint8_t error;
    uint8_t initialized; /* auto-configured (or standalone) */
    struct unit unit[SKC_FOB_MAX_ADDR + 1];
    /* command parser */
    uint8_t target;      /* RS232 TO FBB address for the next command; 0 = master */
    uint8_t await_sa;    /* 0xA0 seen: the next byte is an address */
    uint8_t cmd;         /* command collecting data bytes; 0 = none */
    uint8_t op;
    uint8_t need;        /* data bytes still to come */
    uint8_t have;
    uint8_t data[16];
};
_Static_assert(sizeof(struct dev) <= SKC_DRIVER_STATE_MAX, "fob device state too big");

static void dev_init(void *st, const struct skc_driver_opts *opts)
{
    struct dev *d = st;
    struct skc_driver_opts o = {0};
    if (opts)
        o = *opts;
    memset(d, 0, sizeof *d);
    unsigned n = o.n_sensors ? o.n_sensors : 1;
    int sc = scale_code_of(o.scale_in);
    if (sc < 0)
        sc = 0;
    /* The birds at 1..n, or where opts.fob_address puts them; with 144 in an
    ** ERC at the first address left (after the birds unless one is free). A
    ** unit without a bird is an ERC, so leave no other gaps. */
    unsigned units, top = SKC_FOB_MAX_ADDR - (sc == 2);
    uint8_t bird_at[SKC_FOB_MAX_ADDR + 2] = {0};
    if (n > top)
        n = top;
    (void)place_birds(o.fob_address, n, top, d->addr_of, bird_at, &units); /* bad: first free */
    if (sc == 2) {
        unsigned erc = 1;
        while (bird_at[erc])
            erc++;
        units = erc > units ? erc : units;
    }
    d->n_units = (uint8_t)units;
    d->n_sensors = (uint8_t)n;
    d->standalone = units == 1;
    d->expanded = units > 14;
    d->initialized = d->standalone;
    /* Records as a host with the same options would have configured them, so a
    ** stream encoded without a dialogue decodes with those options. */
    d->group = !d->standalone;
    unsigned fmt = format_of(&o);
    const uint8_t *hemi = hemispheres[(unsigned)o.hemisphere < N_HEMIS ? o.hemisphere : 0];
    for (unsigned a = 1; a <= units; a++) {
        struct unit *u = &d->unit[a];
        u->receiver = bird_at[a] != 0;
        u->running = d->standalone;
        u->format = (uint8_t)fmt;
        u->scale = (uint8_t)sc;
        u->hemi[0] = hemi[0];
        u->hemi[1] = hemi[1];
    }
}

/* Power-on: POINT mode, group mode off, every bird in POSITION/ANGLES and
** the forward (+X) hemisphere [U: the bird's factory defaults as commonly
** described; the sources at hand do not list them]. The layout (addresses,
** ERC, scale switches) is hardware and stays; a flock still needs its
** auto-config. */
static void dev_power_on(void *st)
{
    struct dev *d = st;
    d->group = 0;
    d->stream = 0;
    d->asleep = 0;
    d->cmd = 0;
    d->target = 0;
    d->await_sa = 0;
    for (unsigned a = 1; a <= d->n_units; a++) {
        d->unit[a].format = FMT_POS_ANGLES;
        d->unit[a].hemi[0] = hemispheres[0][0];
        d->unit[a].hemi[1] = hemispheres[0][1];
    }
}

static struct dev *fob_dev(struct skc_device *d)
{
    return d && d->drv == &skc_driver_fob ? (struct dev *)(void *)d->st.bytes : NULL;
}

void skc_fob_dev_set_standby(struct skc_device *d, unsigned addr)
{
    struct dev *v = fob_dev(d);
    if (v && addr >= 1 && addr <= v->n_units) {
        v->unit[addr].standby = 1;
        v->unit[addr].running = 0;
    }
}

void skc_fob_dev_set_error(struct skc_device *d, unsigned code)
{
    struct dev *v = fob_dev(d);
    if (v)
        v->error = (uint8_t)code;
}

static uint8_t flock_status_byte(const struct dev *d, unsigned a)
{
    if (a < 1 || a > d->n_units)
        return 0;
    const struct unit *u = &d->unit[a];
    uint8_t b = FS_ACCESSIBLE;
    if (u->running)
        b |= FS_RUNNING;
    if (u->receiver)
        b |= FS_RECEIVER;
    else
        b |= FS_ERT | FS_XMTR; /* the ERC, driving one extended-range transmitter */
    if (a == 1 && u->receiver && d->unit[d->n_units].receiver)
        b |= FS_XMTR; /* no ERC: the master has the transmitter */
    return b;
}

static unsigned status_word(const struct dev *d, unsigned a)
{
    const struct unit *u = &d->unit[a];
    unsigned w = (unsigned)formats[u->format].code << 1;
    if (a == 1)
        w |= BS_MASTER;
    if (d->initialized)
        w |= BS_INIT;
    if (d->error)
        w |= BS_ERROR;
    if (u->running)
        w |= BS_RUNNING;
    if (d->expanded)
        w |= BS_EXPANDED;
    if (d->asleep)
        w |= BS_SLEEP;
    if (d->stream)
        w |= BS_STREAM;
    return w;
}

/* The reply to EXAMINE VALUE param of the unit at addr, into out; its length. */
static size_t examine_reply(struct dev *d, unsigned addr, unsigned param, uint8_t *out,
                            size_t cap)
{
    const struct param *p = param_of(param);
    uint8_t r[STATUS_EXPANDED];
    size_t len;
    if (!p) {
        d->error = 6; /* invalid RS232 command */
        return 0;
    }
    len = p->examine_len;
    if (len == LEN_BY_MODE)
        len = param == P_FLOCK_STATUS ? (d->expanded ? STATUS_EXPANDED : STATUS_NORMAL)
                                      : (d->expanded ? 7u : 5u);
    memset(r, 0, sizeof r);
    const struct unit *u = &d->unit[addr];
    switch (param) {
    case P_STATUS:
        skc_wire_put_u16(r, status_word(d, addr));
        break;
    case P_REVISION:
        r[0] = 3;  /* integer part first (S7 p.52): 3.67 */
        r[1] = 67;
        break;
    case P_CRYSTAL:
        skc_wire_put_u16(r, 25);
        break;
    case P_SCALE:
        skc_wire_put_u16(r, u->scale == 1 ? 1u : 0u);
        break;
    case P_RATE_COUNT:
        /* about 100 Hz at 25 MHz by S1's formula */
        skc_wire_put_u16(r, 7578);
        break;
    case P_ERROR:
        r[0] = d->error;
        break;
    case P_MODEL:
        memcpy(r, u->receiver ? "6DFOB     " : "6DERC     ", 10); /* S5 */
        break;
    case P_ERROR_EXP:
        r[0] = d->error;
        break;
    case P_ADDR_MODE:
        r[0] = d->expanded;
        break;
    case P_FBB_ADDR:
        r[0] = (uint8_t)addr; /* a lone bird too sits at address 1 (see P_GROUP) */
        break;
    case P_GROUP:
        r[0] = d->group;
        break;
    case P_FLOCK_STATUS:
        for (unsigned a = 1; a <= len; a++)
            r[a - 1] = flock_status_byte(d, a);
        break;
    default:
        break; /* zeros of the right size */
    }
    if (len > cap)
        return 0;
    memcpy(out, r, len);
    return len;
}

static void change_value(struct dev *d, unsigned addr, const uint8_t *v)
{
    unsigned param = d->data[0];
    struct unit *u = &d->unit[addr];
    switch (param) {
    case P_SCALE:
        if (u->scale != 2)
            u->scale = skc_wire_u16(v) ? 1 : 0;
        break;
    case P_GROUP:
        /* A single bird takes group mode too and then ends each record with
        ** its address: VRPN always turns group mode on, also for one sensor,
        ** reads 15-byte records and takes the sensor from the address byte
        ** (S1 vrpn_Flock.C reset(), get_report()), and its sample vrpn.cfg
        ** has the address switches of even a lone unit set to 1 (S1
        ** server_src/vrpn.cfg). The emulated lone bird is at address 1. */
        d->group = v[0] != 0;
        break;
    case P_AUTOCONFIG:
        if (v[0] < 1 || v[0] > d->n_units) {
            d->error = 13; /* no FBB command response */
            break;
        }
        for (unsigned a = 1; a <= d->n_units; a++)
            d->unit[a].running = a <= v[0] && !d->unit[a].standby;
        d->initialized = 1;
        break;
    default:
        break;
    }
}

/* Run the complete command d->cmd for the unit at addr. */
static enum skc_dev_event execute(struct dev *d, unsigned addr, uint8_t *out, size_t cap,
                                  size_t *out_len)
{
    enum skc_dev_event ev = SKC_DEV_NONE;
    int was_streaming = d->stream;
    switch ((enum op)d->op) {
    case OP_FORMAT:
        for (unsigned i = 0; i < N_FORMATS; i++)
            if (formats[i].cmd == d->cmd && d->unit[addr].receiver)
                d->unit[addr].format = (uint8_t)i;
        d->stream = 0; /* a format command ends STREAM (S7 p.75) */
        break;
    case OP_POINT:
        d->stream = 0;
        return SKC_DEV_POINT;
    case OP_STREAM:
        d->stream = 1;
        d->asleep = 0;
        return SKC_DEV_STREAM_ON;
    case OP_STOP:
        d->stream = 0;
        break;
    case OP_RUN:
        d->asleep = 0;
        break;
    case OP_SLEEP:
        d->asleep = 1;
        d->stream = 0;
        break;
    case OP_CHANGE:
        change_value(d, addr, d->data + 1);
        break;
    case OP_EXAMINE:
        d->stream = 0; /* cannot examine while streaming (S7 p.52) */
        *out_len = examine_reply(d, addr, d->data[0], out, cap);
        break;
    case OP_HEMI:
        d->unit[addr].hemi[0] = d->data[0];
        d->unit[addr].hemi[1] = d->data[1];
        break;
    case OP_FBB_RESET:
        for (unsigned a = 2; a <= d->n_units; a++)
            d->unit[a].running = 0;
        d->initialized = d->standalone;
        break;
    case OP_SYNC:
        if (d->data[0] == 255 && cap >= 4) { /* replies with 4 bytes (S6) */
            memset(out, 0, 4);
            *out_len = 4;
        }
        break;
    case OP_BUTTON_READ:
        if (cap >= 1) {
            out[0] = 0;
            *out_len = 1;
        }
        break;
    case OP_IGNORE:
        break;
    }
    if (was_streaming && !d->stream)
        ev = SKC_DEV_STREAM_OFF;
    return ev;
}

static enum skc_dev_event dev_host_byte(void *st, uint8_t b, uint8_t *out, size_t cap,
                                        size_t *out_len)
{
    struct dev *d = st;
    *out_len = 0;
    if (d->await_sa) { /* super-expanded RS232 TO FBB: its address byte */
        d->await_sa = 0;
        d->target = b >= 1 && b <= d->n_units ? b : 0;
        return SKC_DEV_NONE;
    }
    if (d->cmd) { /* collecting the data bytes of d->cmd */
        d->data[d->have++] = b;
        if (d->op == OP_CHANGE && d->have == 1) {
            const struct param *p = param_of(b);
            if (!p || !p->change_len) {
                d->error = 6;
                d->cmd = 0;
                d->target = 0;
                return SKC_DEV_NONE;
            }
            d->need = p->change_len;
            return SKC_DEV_NONE;
        }
        if (--d->need > 0)
            return SKC_DEV_NONE;
    } else {
        if (b >= CMD_RS232_TO_FBB + 1) {
            d->target = (uint8_t)(b - CMD_RS232_TO_FBB);
            return SKC_DEV_NONE;
        }
        if (b >= CMD_RS232_TO_FBB_E && b < CMD_RS232_TO_FBB) {
            d->target = (uint8_t)(b - CMD_RS232_TO_FBB_E + 16);
            return SKC_DEV_NONE;
        }
        if (b == CMD_RS232_TO_FBB_SE) {
            d->await_sa = 1;
            return SKC_DEV_NONE;
        }
        const struct command *c = NULL;
        for (unsigned i = 0; i < N_COMMANDS; i++)
            if (commands[i].byte == b)
                c = &commands[i];
        if (!c) {
            d->error = 6; /* invalid RS232 command */
            d->target = 0;
            return SKC_DEV_NONE;
        }
        d->cmd = b;
        d->op = c->op;
        d->need = c->ndata;
        d->have = 0;
        if (d->need > 0)
            return SKC_DEV_NONE;
    }
    unsigned addr = d->target ? d->target : 1;
    d->target = 0;
    if (addr > d->n_units) {
        d->cmd = 0;
        d->error = 13; /* no FBB command response */
        return SKC_DEV_NONE;
    }
    enum skc_dev_event ev = execute(d, addr, out, cap, out_len);
    d->cmd = 0;
    return ev;
}

static size_t dev_encode(void *st, const struct skc_sample *s, uint8_t *out, size_t cap)
{
    struct dev *d = st;
    if (!s || s->sensor >= d->n_sensors)
        return 0;
    unsigned addr = d->addr_of[s->sensor];
    const struct unit *u = &d->unit[addr];
    const struct format *f = &formats[u->format];
    size_t len = 2u * f->words + (d->group ? 1u : 0u);
    if (cap < len)
        return 0;
    int16_t w[12];
    unsigned k = 0;
    double fs_in = scales_in[u->scale];
    if (f->has_pos) {
        /* the half the host chose with HEMISPHERE: axis byte 0, 6 or 12 is
        ** X, Y or Z, sign byte 0 its + half, 1 its - half (protocols.md 1.7) */
        double zen[3] = {0, 0, 0}, t[3];
        unsigned axis = u->hemi[0] / 6u;
        zen[axis < 3 ? axis : 0] = u->hemi[1] ? -1.0 : 1.0;
        skc_wire_hemisphere(s->t_m, zen, t);
        for (int i = 0; i < 3; i++)
            w[k++] = to_word(t[i] / INCH_M, fs_in);
    }
    double R[9], q[4];
    skc_sample_rotation(s, R, q);
    if (f->orient == OR_QUAT) {
        w[k++] = to_word(q[0], 1.0);
        for (int i = 1; i < 4; i++)
            w[k++] = to_word(-q[i], 1.0); /* the inverse goes on the wire */
    } else if (f->orient == OR_MATRIX) {
        for (int i = 0; i < 9; i++)
            w[k++] = to_word(R[i], 1.0);
    } else if (f->orient == OR_ANGLES) {
        double deg[3];
        skc_matrix_to_euler_deg(R, deg);
        for (int i = 0; i < 3; i++)
            w[k++] = angle_word(deg[i]);
    }
    for (unsigned i = 0; i < k; i++)
        skc_fob_pack_word(w[i], i == 0, out + 2 * i);
    if (d->group)
        out[2 * k] = (uint8_t)addr;
    return len;
}

const struct skc_driver skc_driver_fob = {
    .name = "fob",
    .title = "Ascension Flock of Birds",
    .default_baud = 38400, /* VRPN's default (S1 vrpn_Flock.h) */
    .default_rate_hz = 100.0, /* S2: "a maximum rate of 100Hz" */
    .max_sensors = SKC_FOB_MAX_ADDR,
    .sensor_word = "birds",
    .init = host_init,
    .start = host_start,
    .feed = host_feed,
    .feed_many = host_feed_many,
    .stats = host_stats,
    .error = host_error,
    .learned = host_learned,
    .dev_init = dev_init,
    .dev_power_on = dev_power_on,
    .dev_host_byte = dev_host_byte,
    .dev_encode = dev_encode,
};
