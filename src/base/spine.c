/* What the spine answers by itself: the time base and the last error. */
#include "base/base.h"

/* Simulated time is computed, never accumulated. */
double  gms_sim_time(const gms_sim *sim) { return sim->t0 + (double)sim->step * sim->h; }
int64_t gms_sim_step_count(const gms_sim *sim) { return sim->step; }
double  gms_sim_dt(const gms_sim *sim) { return sim->h; }
int     gms_sim_units(const gms_sim *sim) { return sim->units; }

const char *gms_sim_error(const gms_sim *sim) { return sim ? sim->err : "no simulation"; }

int gms_sim_error_loc(const gms_sim *sim, gms_loc *loc)
{
    if (!sim->err_has_loc) return 0;
    *loc = sim->err_loc;
    return 1;
}

int gms_sim_set_error(gms_sim *sim, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    gms_verr_(sim, status, fmt, ap);
    va_end(ap);
    return status;
}
