/* gms initialization processor (paper, section 7): a scenario file read
 * through the preprocessor, the executive commands, the model table and
 * the syntax scanner, then linked into a gms_sim ready to run. */
#ifndef GMS_INIT_H
#define GMS_INIT_H
#include <stdio.h>
#include "gms/gms.h"
#include "gms/scan.h"

typedef struct gms_scenario gms_scenario;

/* Run parameters read from symbols (language.md), after the command line
 * overrides them. */
typedef struct gms_params {
    double t0, h;
    double tstop;          /* absolute */
    double log_dt, print_dt;
    char title[256];
} gms_params;

gms_scenario *gms_scenario_new(void);
void gms_scenario_free(gms_scenario *sc);
/* -D NAME[=VALUE], before loading; 0 or -1 (error recorded) */
int  gms_scenario_define(gms_scenario *sc, const char *arg);
/* Read and link a scenario from a file or from memory.  0 = ready to run;
 * -1 = errors (gms_scenario_diags). */
int  gms_scenario_load(gms_scenario *sc, const char *path);
int  gms_scenario_load_string(gms_scenario *sc, const char *name, const char *text, size_t len);
gms_sim   *gms_scenario_sim(gms_scenario *sc);
gms_diags *gms_scenario_diags(gms_scenario *sc);
const gms_params *gms_scenario_params(const gms_scenario *sc);
/* overrides from the command line (before or after load) */
void gms_scenario_set_duration(gms_scenario *sc, double duration);
void gms_scenario_set_log_dt(gms_scenario *sc, double dt);
/* `gms check`: the configuration the file builds */
void gms_scenario_describe(gms_scenario *sc, FILE *out);

#endif
