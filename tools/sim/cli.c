/*
** sim_cli.c: skelcal-sim's options. Every option takes "--opt VALUE" or
** "--opt=VALUE"; numbers must be whole and finite.
*/
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "skelcal/rot.h"

/* skelcal-sim's options: its --help and --list-options come from here, and
** the parser knows no other. */
const struct skc_opt skc_sim_options[] = {
    [SKC_SIM_OPT_H_MOTION] = {NULL, 0, NULL, "motion and model:", NULL, NULL},
    [SKC_SIM_OPT_MODEL] = {"--model", 0, "human|linkage", "built-in body (default human; ignored for file motions)",
     NULL, NULL},
    [SKC_SIM_OPT_MOTION] = {"--motion", 0, "M", "exercise (60 s), walk (30 s), a BVH file, or ASF,AMC files", NULL,
     NULL},
    [SKC_SIM_OPT_FRAMES] = {"--frames", 0, "N",
     "frames to write (default: the motion's natural length;\n"
     "the exercise repeats, files cannot be exceeded)",
     NULL, NULL},
    [SKC_SIM_OPT_RATE] = {"--rate", 0, "HZ", "frame rate (default 120, or the file's; files are resampled)", NULL,
     NULL},
    [SKC_SIM_OPT_SEED] = {"--seed", 0, "N", "seed of every random choice (default 1)", NULL, NULL},
    [SKC_SIM_OPT_NO_HINGES] = {"--no-hinges", 0, NULL, "human: elbows and knees become 3-DOF ball joints", NULL, NULL},
    [SKC_SIM_OPT_PLACEMENT] = {"--placement", 0, "random|nominal", "sensor placement on the bones (default random)", NULL,
     NULL},
    [SKC_SIM_OPT_MOUNT] = {"--mount", 0, "S:X,Y,Z[:RX,RY,RZ]",
     "put sensor S at X,Y,Z m in its bone frame, rotated\n"
     "by the rotation vector RX,RY,RZ degrees (repeatable)",
     NULL, NULL},
    [SKC_SIM_OPT_BONES] = {"--bones", 0, "A,B,...",
     "file motions: the bones that carry sensors (the root\n"
     "always does; default: every rotating bone with a child\n"
     "or at least 8 cm long)",
     NULL, NULL},
    [SKC_SIM_OPT_SCALE] = {"--scale", 0, "M",
     "file motions: metres per file unit (BVH default 0.05644,\n"
     "the CMU unit; ASF default from its :units length)",
     NULL, NULL},
    [SKC_SIM_OPT_FILE_RATE] = {"--file-rate", 0, "HZ", "file motions: the file's frame rate (AMC default 120)", NULL,
     NULL},
    [SKC_SIM_OPT_GAP_1] = {NULL, 0, NULL, "", NULL, NULL},
    [SKC_SIM_OPT_H_TRACKER] = {NULL, 0, NULL, "tracker and body effects (default: none, the data are exact):", NULL, NULL},
    [SKC_SIM_OPT_PRESET] = {"--preset", 0, "exact|fob|suit",
     "fob: --noise-pos 0.0018 --noise-rot 0.5 --quantize 36;\n"
     "suit: fob plus --skin 3 and, for the human, --loose pelvis:15",
     NULL, NULL},
    [SKC_SIM_OPT_NOISE_POS] = {"--noise-pos", 0, "M", "Gaussian position noise, per-axis sigma in metres", NULL, NULL},
    [SKC_SIM_OPT_NOISE_ROT] = {"--noise-rot", 0, "DEG", "Gaussian orientation noise, per-axis sigma in degrees", NULL,
     NULL},
    [SKC_SIM_OPT_QUANTIZE] = {"--quantize", 0, "IN",
     "14-bit tracker words: positions in steps of IN inches/8192,\n"
     "quaternion components in steps of 1/8192 (0 = off)",
     NULL, NULL},
    [SKC_SIM_OPT_SKIN] = {"--skin", 0, "MM",
     "skin motion: sensor offsets wobble by up to MM mm with\n"
     "the inboard joint's angles",
     NULL, NULL},
    [SKC_SIM_OPT_LOOSE] = {"--loose", 0, "S:MM[:D]",
     "sensor S sits loosely (a battery pack): it shifts up to MM\n"
     "mm and tilts 0.5 deg/mm as joint D turns (full at 90 deg;\n"
     "default D: r_thigh for the human pelvis, else S's first child)",
     NULL, NULL},
    [SKC_SIM_OPT_HEMISPHERE] = {"--hemisphere", 0, "H",
     "+x|-x|+y|-y|+z|-z: report positions in that hemisphere of\n"
     "the transmitter: a sensor on the far side reads -t",
     NULL, NULL},
    [SKC_SIM_OPT_TRANSMITTER] = {"--transmitter", 0, "X,Y,Z", "transmitter position in the model's world, m (default 0,0,0)",
     NULL, NULL},
    [SKC_SIM_OPT_SLIP] = {"--slip", 0, "S:T:MM[:DX,DY,DZ]",
     "sensor S slips MM mm on its bone at time T s, in\n"
     "direction DX,DY,DZ of its own frame (default random;\n"
     "up to 8 slips)",
     NULL, NULL},
    [SKC_SIM_OPT_DROPOUT] = {"--dropout", 0, "P", "each sample is missing with probability P", NULL, NULL},
    [SKC_SIM_OPT_GAP_2] = {NULL, 0, NULL, "", NULL, NULL},
    [SKC_SIM_OPT_STREAM] = {"--stream", 0, "TRACKER[:SCALE]",
     "also write PREFIX.TRACKER: the take as a fob, fastrak\n"
     "or liberty sends it (a raw capture, with .meta);\n"
     "SCALE: the Flock of Birds' 36, 72 (default) or 144 in",
     NULL, NULL},
    [SKC_SIM_OPT_OUT] = {"--out", 0, "PREFIX", "output prefix (required)", NULL, NULL},
    [SKC_SIM_OPT_HELP] = {"--help", 'h', NULL, "this text", NULL, NULL},
};
const int skc_sim_n_options = SKC_OPT_N(skc_sim_options);

void skc_sim_cli_usage(FILE *f)
{
    skc_opt_help(f, "usage: skelcal-sim --model human|linkage --motion exercise|walk|FILE.bvh|FILE.asf,FILE.amc\n"
                    "                   [options] --out PREFIX\n"
                    "Writes PREFIX.csv (pose CSV v1) and PREFIX.truth.json (ground truth).\n"
                    "\n",
                 skc_sim_options, skc_sim_n_options,
                 "Exit status: 0 done, 1 runtime error (unreadable or bad file, write failure),\n"
                 "2 usage error. See skelcal-sim(1).\n");
}

static int num(const char *s, double *v)
{
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(x))
        return -1;
    *v = x;
    return 0;
}

/* "a,b,c" -> v[3]. */
static int vec3(const char *s, double v[3])
{
    char buf[256];
    if (strlen(s) >= sizeof buf)
        return -1;
    snprintf(buf, sizeof buf, "%s", s);
    char *p = buf;
    for (int k = 0; k < 3; k++) {
        char *c = strchr(p, ',');
        if ((k < 2) != (c != NULL))
            return -1;
        if (c)
            *c = '\0';
        if (num(p, &v[k]))
            return -1;
        p = c ? c + 1 : p;
    }
    return 0;
}

static int name_ok(const char *s, size_t len)
{
    if (len == 0 || len >= SKC_SIM_NAME_MAX)
        return 0;
    for (size_t i = 0; i < len; i++)
        if (s[i] == ',' || s[i] == ' ' || s[i] == ':')
            return 0;
    return 1;
}

/* Split "a:b:c" in place into at most max fields. */
static int fields(char *s, char *f[], int max)
{
    int n = 0;
    f[n++] = s;
    for (char *p = s; *p; p++)
        if (*p == ':') {
            if (n == max)
                return -1;
            *p = '\0';
            f[n++] = p + 1;
        }
    return n;
}

#define USAGE(...) do { snprintf(err, errlen, __VA_ARGS__); return SKC_ERR_ARG; } while (0)

skc_status skc_sim_cli_parse(int argc, char **argv, struct skc_sim_config *cfg, char *out,
                             size_t outlen, int *help, char *err, size_t errlen)
{
    skc_sim_config_default(cfg);
    cfg->motion[0] = '\0';
    out[0] = '\0';
    *help = 0;
    int model_given = 0, pos_given = 0, rot_given = 0, quant_given = 0, skin_given = 0;
    int loose_given = 0;
    char preset[sizeof cfg->preset] = "exact";
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const struct skc_opt *hit;
        const char *val;
        int r = skc_opt_next(argc, argv, &i, skc_sim_options, skc_sim_n_options, &hit, &val, err,
                             errlen);
        if (r < 0)
            return SKC_ERR_ARG;
        if (r == 0)
            USAGE("unexpected argument %s", a);
        double v;
        switch ((enum skc_sim_opt)(hit - skc_sim_options)) {
        case SKC_SIM_OPT_HELP:
            *help = 1;
            return SKC_OK;
        case SKC_SIM_OPT_NO_HINGES:
            cfg->hinges = 0;
            break;
        case SKC_SIM_OPT_MODEL: {
            if (!strcmp(val, "human"))
                cfg->model = SKC_SIM_HUMAN;
            else if (!strcmp(val, "linkage"))
                cfg->model = SKC_SIM_LINKAGE;
            else
                USAGE("--model %s: expected human or linkage", val);
            model_given = 1;
            break;
        }
        case SKC_SIM_OPT_MOTION: {
            if (strlen(val) >= sizeof cfg->motion || !val[0])
                USAGE("--motion: bad value");
            snprintf(cfg->motion, sizeof cfg->motion, "%s", val);
            break;
        }
        case SKC_SIM_OPT_OUT: {
            if (strlen(val) + 1 > outlen || !val[0])
                USAGE("--out: bad prefix");
            snprintf(out, outlen, "%s", val);
            break;
        }
        case SKC_SIM_OPT_SEED: {
            char *end;
            errno = 0;
            unsigned long long s = strtoull(val, &end, 0);
            if (!val[0] || *end || errno == ERANGE || val[0] == '-')
                USAGE("--seed %s: expected a whole number 0 to 2^64-1", val);
            cfg->seed = (uint64_t)s;
            break;
        }
        case SKC_SIM_OPT_FRAMES: {
            if (num(val, &v) || v < 1 || v > 1e9 || v != floor(v))
                USAGE("--frames %s: expected a whole number 1 to 1e9", val);
            cfg->frames = (size_t)v;
            break;
        }
        case SKC_SIM_OPT_RATE: {
            if (num(val, &v) || !(v > 0) || v > 1e5)
                USAGE("--rate %s: expected Hz, above 0 and at most 1e5", val);
            cfg->rate_hz = v;
            break;
        }
        case SKC_SIM_OPT_FILE_RATE: {
            if (num(val, &v) || !(v > 0) || v > 1e5)
                USAGE("--file-rate %s: expected Hz, above 0 and at most 1e5", val);
            cfg->file_rate_hz = v;
            break;
        }
        case SKC_SIM_OPT_SCALE: {
            if (num(val, &v) || !(v > 0))
                USAGE("--scale %s: expected metres per unit, above 0", val);
            cfg->scale = v;
            break;
        }
        case SKC_SIM_OPT_PLACEMENT: {
            if (!strcmp(val, "random"))
                cfg->random_placement = 1;
            else if (!strcmp(val, "nominal"))
                cfg->random_placement = 0;
            else
                USAGE("--placement %s: expected random or nominal", val);
            break;
        }
        case SKC_SIM_OPT_BONES: {
            if (strlen(val) >= sizeof cfg->bones || !val[0])
                USAGE("--bones: bad list");
            snprintf(cfg->bones, sizeof cfg->bones, "%s", val);
            break;
        }
        case SKC_SIM_OPT_PRESET: {
            if (strcmp(val, "exact") && strcmp(val, "fob") && strcmp(val, "suit"))
                USAGE("--preset %s: expected exact, fob or suit", val);
            snprintf(preset, sizeof preset, "%s", val);
            break;
        }
        case SKC_SIM_OPT_NOISE_POS: {
            if (num(val, &v) || v < 0 || v > 1.0)
                USAGE("--noise-pos %s: expected metres, 0 to 1", val);
            cfg->meas.pos_sigma_m = v;
            pos_given = 1;
            break;
        }
        case SKC_SIM_OPT_NOISE_ROT: {
            if (num(val, &v) || v < 0 || v > 90.0)
                USAGE("--noise-rot %s: expected degrees, 0 to 90", val);
            cfg->meas.rot_sigma_deg = v;
            rot_given = 1;
            break;
        }
        case SKC_SIM_OPT_QUANTIZE: {
            if (num(val, &v) || v < 0 || v > 1e4)
                USAGE("--quantize %s: expected full scale in inches (36, 72, 144) or 0", val);
            cfg->meas.quant_in = v;
            quant_given = 1;
            break;
        }
        case SKC_SIM_OPT_SKIN: {
            if (num(val, &v) || v < 0 || v > 100)
                USAGE("--skin %s: expected millimetres, 0 to 100", val);
            cfg->skin_m = v * 1e-3;
            skin_given = 1;
            break;
        }
        case SKC_SIM_OPT_DROPOUT: {
            if (num(val, &v) || v < 0 || v >= 1)
                USAGE("--dropout %s: expected a probability, 0 to below 1", val);
            cfg->meas.dropout = v;
            break;
        }
        case SKC_SIM_OPT_TRANSMITTER: {
            if (vec3(val, cfg->transmitter))
                USAGE("--transmitter %s: expected X,Y,Z in metres", val);
            break;
        }
        case SKC_SIM_OPT_HEMISPHERE: {
            static const char *const hn[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
            int h = -1;
            for (int k = 0; k < 6; k++)
                if (!strcmp(val, hn[k]))
                    h = k;
            if (h < 0 && strcmp(val, "none"))
                USAGE("--hemisphere %s: expected +x, -x, +y, -y, +z, -z or none", val);
            skc_v3_set(cfg->meas.hemi, 0, 0, 0);
            cfg->hemi_name[0] = '\0';
            if (h >= 0) {
                cfg->meas.hemi[h / 2] = (h % 2) ? -1.0 : 1.0;
                snprintf(cfg->hemi_name, sizeof cfg->hemi_name, "%s", hn[h]);
            }
            break;
        }
        case SKC_SIM_OPT_LOOSE: {
            char buf[128], *f[3];
            if (strlen(val) >= sizeof buf)
                USAGE("--loose: too long");
            snprintf(buf, sizeof buf, "%s", val);
            int nf = fields(buf, f, 3);
            if (nf < 2 || !name_ok(f[0], strlen(f[0])) || num(f[1], &v) || v < 0 || v > 200 ||
                (nf == 3 && !name_ok(f[2], strlen(f[2]))))
                USAGE("--loose %s: expected SENSOR:MM[:DRIVER]", val);
            snprintf(cfg->loose_sensor, sizeof cfg->loose_sensor, "%s", f[0]);
            snprintf(cfg->loose_driver, sizeof cfg->loose_driver, "%s", nf == 3 ? f[2] : "");
            cfg->loose_m = v * 1e-3;
            loose_given = 1;
            break;
        }
        case SKC_SIM_OPT_SLIP: {
            char buf[256], *f[4];
            if (cfg->nslips >= SKC_SIM_MAX_SLIPS)
                USAGE("--slip: at most %d slips", SKC_SIM_MAX_SLIPS);
            if (strlen(val) >= sizeof buf)
                USAGE("--slip: too long");
            snprintf(buf, sizeof buf, "%s", val);
            struct skc_sim_slip_spec *sp = &cfg->slips[cfg->nslips];
            memset(sp, 0, sizeof *sp);
            int nf = fields(buf, f, 4);
            double t, mm;
            if (nf < 3 || !name_ok(f[0], strlen(f[0])) || num(f[1], &t) || t < 0 ||
                num(f[2], &mm) || mm < 0 || mm > 1000 || (nf == 4 && vec3(f[3], sp->dir)))
                USAGE("--slip %s: expected SENSOR:T:MM[:DX,DY,DZ] (T s >= 0, MM mm >= 0)", val);
            if (nf == 4 && skc_v3_norm(sp->dir) == 0.0)
                USAGE("--slip %s: the direction is zero", val);
            snprintf(sp->sensor, sizeof sp->sensor, "%s", f[0]);
            sp->time_s = t;
            sp->shift_m = mm * 1e-3;
            sp->has_dir = nf == 4;
            cfg->nslips++;
            break;
        }
        case SKC_SIM_OPT_MOUNT: {
            char buf[256], *f[3];
            if (cfg->nmounts >= SKC_SIM_MAX_BODIES)
                USAGE("--mount: too many");
            if (strlen(val) >= sizeof buf)
                USAGE("--mount: too long");
            snprintf(buf, sizeof buf, "%s", val);
            struct skc_sim_mount_spec *mp = &cfg->mounts[cfg->nmounts];
            memset(mp, 0, sizeof *mp);
            int nf = fields(buf, f, 3);
            if (nf < 2 || !name_ok(f[0], strlen(f[0])) || vec3(f[1], mp->p) ||
                (nf == 3 && vec3(f[2], mp->rotvec_deg)))
                USAGE("--mount %s: expected SENSOR:X,Y,Z[:RX,RY,RZ]", val);
            snprintf(mp->sensor, sizeof mp->sensor, "%s", f[0]);
            mp->has_rot = nf == 3;
            cfg->nmounts++;
            break;
        }
        case SKC_SIM_OPT_STREAM: {
            USAGE("--stream is skelcal-sim's: it writes the configured take as a tracker sends it");
        }
        case SKC_SIM_OPT_H_MOTION:
        case SKC_SIM_OPT_GAP_1:
        case SKC_SIM_OPT_H_TRACKER:
        case SKC_SIM_OPT_GAP_2:
        case SKC_SIM_N_OPTIONS:
            USAGE("%s: an option of the table the parser does not handle", hit->name);
        }
    }
    if (!cfg->motion[0])
        USAGE("--motion is required (exercise, walk, FILE.bvh or FILE.asf,FILE.amc)");
    if (!out[0])
        USAGE("--out PREFIX is required");
    int builtin = !strcmp(cfg->motion, "exercise") || !strcmp(cfg->motion, "walk");
    if (!builtin) {
        if (model_given)
            fprintf(stderr, "skelcal-sim: note: --model is ignored for a file motion; "
                            "the skeleton is the file's\n");
        cfg->model = SKC_SIM_FILE;
    } else if (cfg->bones[0] || cfg->scale > 0 || cfg->file_rate_hz > 0) {
        USAGE("--bones, --scale and --file-rate are for file motions only");
    }

    /* The preset fills what the options left unset. */
    snprintf(cfg->preset, sizeof cfg->preset, "%s", preset);
    if (strcmp(preset, "exact")) {
        if (!pos_given)
            cfg->meas.pos_sigma_m = SKC_SIM_FOB_POS_SIGMA_M;
        if (!rot_given)
            cfg->meas.rot_sigma_deg = SKC_SIM_FOB_ROT_SIGMA_DEG;
        if (!quant_given)
            cfg->meas.quant_in = SKC_SIM_FOB_RANGE_IN;
    }
    if (!strcmp(preset, "suit")) {
        if (!skin_given)
            cfg->skin_m = 0.003;
        if (!loose_given && cfg->model == SKC_SIM_HUMAN) {
            snprintf(cfg->loose_sensor, sizeof cfg->loose_sensor, "pelvis");
            cfg->loose_driver[0] = '\0';
            cfg->loose_m = 0.015;
        }
    }
    return SKC_OK;
}
