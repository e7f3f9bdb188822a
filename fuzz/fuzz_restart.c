/* libFuzzer target: the whole restore path (gms_sim_restore and every
 * model's restore) on checkpoints no gms wrote.  A valid checkpoint of a
 * small scenario (docking, events, Radar, Thruster, Cowell and RK4 histories)
 * is made once; each input is a list of patches written over its bytes
 * (4-byte offset, 1-byte length 1..8, the bytes), after which the length
 * and the SHA-256 trailer are made right again so the reader hands the
 * patched items on.  The restore must refuse with a message or give a
 * simulation that runs; nothing may crash, read out of bounds, allocate
 * without bound or loop. */
#include "gms/checkpoint.h"
#include "gms/ckpt.h"
#include "gms/init.h"
#include "gms/models.h"
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static const char SCENARIO[] =
    "#define deltaT 0.5\nUnits \"SI\"\n"
    "Frame \"a body\"\nFrame \"radar\"\n"
    "Transform \"[R:A]\" To \"radar\" From \"a body\"\nConstruct \"constant\" Matrix 1,0,0, 0,1,0, 0,0,1\n"
    "Body \"A\"\nPos 7000000, 0, 0\nVel 0, 7546, 0\nTstate \"inertial\" Integ \"Cowell\"\n"
    "Rstate \"a body\" Integ \"RK4\"\nAngVel 0, 0, 0.001\nQuat \"inertial\" Integ \"Cowell\"\n"
    "Mprop \"A mass\" Frame \"a body\"\nMass 1000, CG 0, 0, 0, \"a body\"\nInertia 100, 200, 300, 0, 0, 0\n"
    "Fvect \"A force\" Frame \"a body\"\nMvect \"A moment\" Frame \"a body\"\n"
    "Body \"B\"\nPos 7000000, 30, 0\nVel 0, 7546, 0\nTstate \"inertial\" Integ \"trapezoidal\"\n"
    "Thruster \"T\" Vehicle \"A\" Force 10, 0, 0 Frame \"a body\"\n"
    "Radar \"R\" Vehicle \"A\" Target \"B\"\nRadar Frame \"radar\"\n"
    "After 2 Attach \"B\" To \"A\"\nAfter 6 Detach \"B\"\n"
    "When \"B\".x > 7000010 Print \"moved\"\n";

static uint8_t *base;
static size_t base_n;

static gms_scenario *load(void)
{
    gms_scenario *sc = gms_scenario_new();
    if (!sc || gms_models_register_builtin(sc) ||
        gms_scenario_load_string(sc, "restart.sim", SCENARIO, sizeof SCENARIO - 1)) {
        gms_scenario_free(sc);
        return NULL;
    }
    return sc;
}

/* the checkpoint after 7 cycles (docked, histories full) */
static void make_base(void)
{
    gms_scenario *sc = load();
    if (!sc) abort();
    gms_sim *sim = gms_scenario_sim(sc);
    for (int i = 0; i < 7; i++)
        if (gms_sim_step(sim)) abort();
    gms_ckpt_writer *w = gms_ckpt_writer_new();
    if (!w) abort();
    gms_scenario_config_hash(sc, gms_ckpt_writer_header(w)->config_hash);
    gms_ckpt_writer_header(w)->step = 7;
    const uint8_t *d;
    if (gms_sim_save(sim, w) || gms_ckpt_writer_finish(w, &d, &base_n)) abort();
    base = malloc(base_n);
    if (!base) abort();
    memcpy(base, d, base_n);
    gms_ckpt_writer_free(w);
    gms_scenario_free(sc);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!base) make_base();
    uint8_t *f = malloc(base_n);
    if (!f) return 0;
    memcpy(f, base, base_n);
    /* patches past the fixed header (magic, version, length: 20 bytes) and
     * before the trailer */
    size_t lo = 20, hi = base_n - GMS_HASH_SIZE;
    for (size_t i = 0; i + 5 <= size;) {
        uint32_t off = (uint32_t)data[i] | (uint32_t)data[i + 1] << 8 | (uint32_t)data[i + 2] << 16 |
                       (uint32_t)data[i + 3] << 24;
        size_t len = 1 + data[i + 4] % 8;
        i += 5;
        size_t at = lo + off % (hi - lo);
        for (size_t k = 0; k < len && i < size && at + k < hi; k++, i++) f[at + k] = data[i];
    }
    gms_hash_bytes(f, base_n - GMS_HASH_SIZE, f + base_n - GMS_HASH_SIZE);
    gms_scenario *sc = load();
    if (sc) {
        gms_sim *sim = gms_scenario_sim(sc);
        gms_ckpt_reader *r = gms_ckpt_reader_open(f, base_n);
        int rc = r && !gms_ckpt_reader_error(r) ? gms_sim_restore(sim, r) : -1;
        if (rc == 0) {
            for (int i = 0; i < 8; i++)
                if (gms_sim_step(sim)) break;
        } else if (r && !gms_ckpt_reader_error(r) && !gms_sim_error(sim)[0]) {
            abort();   /* a refusal without a message */
        }
        gms_ckpt_reader_free(r);
        gms_scenario_free(sc);
    }
    free(f);
    return 0;
}
