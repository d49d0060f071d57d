/*
** skelcal-sim: the lab's ground-truth generator. Simulates 6-DOF trackers on
** an articulated body (built-in human or wooden linkage, or a BVH / ASF+AMC
** skeleton) and writes the take (pose CSV v1) and its exact truth (JSON);
** with --stream TRACKER[:SCALE] also the tracker's byte stream, as the
** tracker would send the take (PREFIX.TRACKER, with PREFIX.TRACKER.meta: a raw
** capture that skelcal-solve reads and skelcal-rig --raw replays).
** See skelcal-sim(1). Exit status: 0 done, 1 runtime error, 2 usage error.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "sim/cli.h"
#include "sim/gen.h"
#include "sim/out.h"
#include "skelcal/capture.h"
#include "skelcal/driver.h"

/* The take as the tracker sends it: every present sample through the
** driver's device side (drivers/<tracker>.c), and the capture description. */
static int write_stream(const struct skc_sim *sim, const char *prefix, const char *spec)
{
    char tracker[16];
    double scale = 0.0;
    const char *colon = strchr(spec, ':');
    size_t n = colon ? (size_t)(colon - spec) : strlen(spec);
    if (n == 0 || n >= sizeof tracker) {
        fprintf(stderr, "skelcal-sim: --stream %s: fob, fastrak or liberty[:SCALE]\n", spec);
        return 2;
    }
    memcpy(tracker, spec, n);
    tracker[n] = '\0';
    if (colon && !skc_cli_scale(colon + 1, &scale)) {
        fprintf(stderr, "skelcal-sim: --stream %s: scale %s: 36, 72 or 144\n", spec, colon + 1);
        return 2;
    }
    if (skc_cli_sensor_count("skelcal-sim", "--stream", tracker, sim->rig.n) != 0)
        return 2;
    if (!strcmp(tracker, "fob") && scale == 0.0)
        scale = 72.0;
    static struct skc_device dev;
    struct skc_driver_opts opts = {0};
    opts.n_sensors = (unsigned)sim->rig.n;
    opts.scale_in = scale;
    if (skc_device_init(&dev, tracker, &opts) != SKC_OK) {
        fprintf(stderr, "skelcal-sim: --stream %s: not a tracker this build knows\n", spec);
        return 2;
    }
    char path[SKC_SIM_PATH_MAX + 32], meta_path[SKC_SIM_PATH_MAX + 40];
    snprintf(path, sizeof path, "%s.%s", prefix, tracker);
    snprintf(meta_path, sizeof meta_path, "%s.meta", path);
    FILE *f = fopen(path, "wb");
    if (!f) {
        perror(path);
        return 1;
    }
    static struct skc_sim_frame fr;
    uint8_t rec[512];
    for (size_t k = 0; k < sim->frames; k++) {
        skc_sim_frame(sim, k, &fr);
        for (int i = 0; i < sim->rig.n; i++) {
            if (!fr.s[i].present)
                continue;
            struct skc_sample smp;
            skc_sim_sample(&fr, i, &smp);
            size_t len = skc_device_encode(&dev, &smp, rec, sizeof rec);
            if (len == 0 || fwrite(rec, 1, len, f) != len) {
                fprintf(stderr, "skelcal-sim: %s: cannot encode or write frame %zu\n", path, k);
                fclose(f);
                return 1;
            }
        }
    }
    struct skc_capture_meta m;
    memset(&m, 0, sizeof m);
    snprintf(m.tracker, sizeof m.tracker, "%s", tracker);
    size_t off = 0;
    for (int i = 0; i < sim->rig.n && off < sizeof m.sensors; i++)
        off += (size_t)snprintf(m.sensors + off, sizeof m.sensors - off, "%s%s", i ? "," : "",
                                sim->rig.b[i].name);
    m.scale_in = scale;
    m.rate_hz = sim->rate_hz;
    snprintf(m.port, sizeof m.port, "skelcal-sim");
    FILE *mf = fopen(meta_path, "w");
    int bad = fclose(f) != 0 || !mf;
    if (mf) {
        bad |= skc_capture_meta_write(mf, &m) != SKC_OK;
        bad |= fclose(mf) != 0;
    }
    if (bad) {
        fprintf(stderr, "skelcal-sim: cannot write %s\n", meta_path);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static struct skc_sim_config cfg;
    static struct skc_sim sim;
    static char out[SKC_SIM_PATH_MAX];
    char err[512] = "";
    int help = 0;
    /* --stream is this program's; the rest is the simulator's command line */
    const char *stream = NULL;
    static char *args[256];
    int nargs = 0;
    const struct skc_opt *stream_opt = &skc_sim_options[SKC_SIM_OPT_STREAM];
    for (int i = 0; i < argc && nargs < 255; i++) {
        if (!strcmp(argv[i], "--list-options")) {
            skc_opt_list(stdout, skc_sim_options, skc_sim_n_options);
            return 0;
        }
        if (i > 0 && skc_opt_find(skc_sim_options, skc_sim_n_options, argv[i]) == stream_opt) {
            if (argv[i][strlen(stream_opt->name)] == '=')
                stream = argv[i] + strlen(stream_opt->name) + 1;
            else if (i + 1 < argc)
                stream = argv[++i];
            else {
                fprintf(stderr, "skelcal-sim: --stream needs a value\n");
                return 2;
            }
            continue;
        }
        args[nargs++] = argv[i];
    }
    args[nargs] = NULL;
    if (skc_sim_cli_parse(nargs, args, &cfg, out, sizeof out, &help, err, sizeof err) !=
        SKC_OK) {
        fprintf(stderr, "skelcal-sim: %s\n", err);
        fprintf(stderr, "Try 'skelcal-sim --help'.\n");
        return 2;
    }
    if (help) {
        skc_sim_cli_usage(stdout);
        return 0;
    }
    skc_status st = skc_sim_open(&sim, &cfg, err, sizeof err);
    if (st == SKC_OK)
        st = skc_sim_write_files(&sim, out, err, sizeof err);
    int rc = st == SKC_OK && stream ? write_stream(&sim, out, stream) : 0;
    skc_sim_close(&sim);
    if (st != SKC_OK) {
        fprintf(stderr, "skelcal-sim: %s\n", err);
        return st == SKC_ERR_ARG ? 2 : 1;
    }
    return rc;
}
