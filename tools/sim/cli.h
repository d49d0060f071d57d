/*
** sim_cli.h: skelcal-sim's command line, parsed into a configuration (so the
** tests can check it without running the program).
*/
#ifndef SKELCAL_SIM_CLI_H
#define SKELCAL_SIM_CLI_H

#include <stdio.h>

#include "skelcal/error.h"
#include "gen.h"
#include "options.h"

/* Parse argv into cfg (defaults first, then the options, then the preset
** for whatever the options left unset) and the output prefix. *help is set
** for --help / -h (nothing else is checked then). SKC_ERR_ARG with a message
** for any usage error. */
skc_status skc_sim_cli_parse(int argc, char **argv, struct skc_sim_config *cfg, char *out,
                             size_t outlen, int *help, char *err, size_t errlen) SKC_CHECK;

/* skelcal-sim's options, --stream (the program's own) among them: an entry
** is skc_sim_options[SKC_SIM_OPT_...], and the parser dispatches by it. */
enum skc_sim_opt {
    SKC_SIM_OPT_H_MOTION, /* headings and gaps of the help */
    SKC_SIM_OPT_MODEL,
    SKC_SIM_OPT_MOTION,
    SKC_SIM_OPT_FRAMES,
    SKC_SIM_OPT_RATE,
    SKC_SIM_OPT_SEED,
    SKC_SIM_OPT_NO_HINGES,
    SKC_SIM_OPT_PLACEMENT,
    SKC_SIM_OPT_MOUNT,
    SKC_SIM_OPT_BONES,
    SKC_SIM_OPT_SCALE,
    SKC_SIM_OPT_FILE_RATE,
    SKC_SIM_OPT_GAP_1,
    SKC_SIM_OPT_H_TRACKER,
    SKC_SIM_OPT_PRESET,
    SKC_SIM_OPT_NOISE_POS,
    SKC_SIM_OPT_NOISE_ROT,
    SKC_SIM_OPT_QUANTIZE,
    SKC_SIM_OPT_SKIN,
    SKC_SIM_OPT_LOOSE,
    SKC_SIM_OPT_HEMISPHERE,
    SKC_SIM_OPT_TRANSMITTER,
    SKC_SIM_OPT_SLIP,
    SKC_SIM_OPT_DROPOUT,
    SKC_SIM_OPT_GAP_2,
    SKC_SIM_OPT_STREAM,
    SKC_SIM_OPT_OUT,
    SKC_SIM_OPT_HELP,
    SKC_SIM_N_OPTIONS
};
extern const struct skc_opt skc_sim_options[SKC_SIM_N_OPTIONS];
extern const int skc_sim_n_options;

/* The --help text. */
void skc_sim_cli_usage(FILE *f);

#endif
