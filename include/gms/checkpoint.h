/* The engine's state in a checkpoint (src/exec/ckpt.c).  The configuration
 * is not saved: a restart rebuilds it from the scenario and checks the
 * configuration hash (gms/ckpt.h); these functions carry everything a step
 * changes, every model's run state included (gms_model_class save and
 * restore). */
#ifndef GMS_CHECKPOINT_H
#define GMS_CHECKPOINT_H
#include "gms/ckpt.h"
#include "gms/gms.h"

/* Appends the state of a linked simulation to w as one section ("SIM ").
 * 0, or GMS_EINPUT when the state cannot be saved (a model with run state
 * whose class declares no save), GMS_ENOMEM; the message is in
 * gms_sim_error.  The simulation is not changed. */
int gms_sim_save(gms_sim *sim, gms_ckpt_writer *w);
/* Reads that section into sim, which must have been built and linked from
 * the same configuration.  0, or GMS_EINPUT with the message in
 * gms_sim_error (a section that does not fit this configuration, a model
 * that refuses its state, a reader error); after a failure the state of sim
 * is unspecified and it must not be run. */
int gms_sim_restore(gms_sim *sim, gms_ckpt_reader *r);
#endif
