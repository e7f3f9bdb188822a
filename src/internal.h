/* Transitional: the run driver (src/exec/run.c) still includes this name.
 * The engine's private headers are per layer now (docs/architecture.md):
 * base/base.h < frame/frame.h < body/body.h < integ/integ.h < exec/exec.h.
 * This file goes when run.c uses the public API only. */
#ifndef GMS_INTERNAL_H
#define GMS_INTERNAL_H
#include "exec/exec.h"
#endif
