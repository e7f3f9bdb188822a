/* Test helper: step a simulation, reporting the first failure. */
#ifndef GMS_TEST_TSIM_H
#define GMS_TEST_TSIM_H
#include "gms/gms.h"
#include <stdio.h>

static inline int run_steps(gms_sim *sim, long n)
{
    for (long i = 0; i < n; i++) {
        int rc = gms_sim_step(sim);
        if (rc) {
            fprintf(stderr, "step: %s\n", gms_sim_error(sim));
            return rc;
        }
    }
    return 0;
}

#endif
