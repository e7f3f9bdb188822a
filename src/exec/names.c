/* Texts that name objects of several layers (the frame layer knows no body
 * or model by name): how a transform is computed, for `gms check`. */
#include "exec/exec.h"
#include <stdio.h>

int gms_sim_default_earth(const gms_sim *sim) { return sim->ex->default_geo; }

void gms_xform_describe(const gms_sim *sim, int x, char *buf, size_t n)
{
    const gms_xform_cfg *r = &sim->fr->xc[x];
    size_t k = 0;
    buf[0] = 0;
#define OUT(...) do { if (k < n) k += (size_t)snprintf(buf + k, n - k, __VA_ARGS__); } while (0)
    switch (r->cls) {
    case GMS_XF_CONSTANT: OUT("constant"); break;
    case GMS_XF_ATTITUDE: OUT("attitude of body \"%s\"", gms_body_name(sim, r->body)); break;
    case GMS_XF_CG: OUT("constant rotation, translation = CG of body \"%s\"", gms_body_name(sim, r->body)); break;
    case GMS_XF_MODEL:
        if (r->model < 0) OUT("default Earth rotation about z (7.2921151467e-5 rad/s, zero angle at TimeIC)");
        else OUT("updated by model \"%s\"", r->model < sim->nmodel ? gms_model_name(sim->model[r->model]) : "?");
        break;
    case GMS_XF_UNBOUND: OUT("unbound"); break;
    default:
        OUT("%s", r->auto_chain ? "automatic chain: " : "");
        for (int i = 0; i < r->ncomp; i++) {
            const char *nm = gms_xform_name(sim, r->comp[i]);
            OUT("%s\"%s\"%s", i ? " * " : "", nm ? nm : "(generated)", r->inv[i] ? "^-1" : "");
        }
    }
    if (r->corrected > 0) OUT(" (matrix corrected to the nearest rotation by %.2g)", r->corrected);
#undef OUT
}
