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

/* skelcal-sim's options, --stream (the program's own) among them. */
extern const struct skc_opt skc_sim_options[];
extern const int skc_sim_n_options;

/* The --help text. */
void skc_sim_cli_usage(FILE *f);

#endif
