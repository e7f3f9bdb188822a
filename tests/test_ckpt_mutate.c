/* A restore never follows a bad index: checkpoints of a small scenario
 * with docking, an event, Radar, Thruster and Cowell histories, mutated at
 * random (values written over item bytes, the length and checksum made
 * right again, so the reader passes them on), are restored into a freshly
 * loaded simulation, which then runs a few cycles.  Either the restore
 * refuses with a message, or the run goes on; under ASan and UBSan nothing
 * may read or write out of bounds, allocate without bound, loop or crash.
 * Deterministic (a fixed seed), so a failure reproduces. */
#include "t.h"
#include "gms/checkpoint.h"
#include "gms/ckpt.h"
#include "gms/init.h"
#include "gms/models.h"
#include <stdint.h>
#include <stdlib.h>

static const char SCENARIO[] =
    "#define deltaT 0.5\n#define Duration 20\nUnits \"SI\"\n"
    "Frame \"a body\"\nFrame \"radar\"\n"
    "Transform \"[R:A]\" To \"radar\" From \"a body\"\nConstruct \"constant\" Matrix 1,0,0, 0,1,0, 0,0,1\n"
    "Body \"A\"\nPos 7000000, 0, 0\nVel 0, 7546, 0\nTstate \"inertial\" Integ \"Cowell\"\n"
    "Rstate \"a body\" Integ \"RK4\"\nAngVel 0, 0, 0.001\nQuat \"inertial\" Integ \"Cowell\"\n"
    "Mprop \"A mass\" Frame \"a body\"\nMass 1000, CG 0, 0, 0, \"a body\"\nInertia 100, 200, 300, 0, 0, 0\n"
    "Fvect \"A force\" Frame \"a body\"\nMvect \"A moment\" Frame \"a body\"\n"
    "Body \"B\"\nPos 7000000, 30, 0\nVel 0, 7546, 0\nTstate \"inertial\" Integ \"trapezoidal\"\n"
    "Body \"C\"\nPos 7100000, 0, 0\nVel 0, 7400, 0\nTstate \"inertial\" Integ \"Cowell\"\n"
    "Thruster \"T\" Vehicle \"A\" Force 10, 0, 0 Frame \"a body\"\n"
    "Radar \"R\" Vehicle \"A\" Target \"B\"\nRadar Frame \"radar\"\n"
    "After 2 Attach \"B\" To \"A\"\nAfter 6 Detach \"B\"\nAfter 4 Switch \"C\" Tstate \"RK4\"\n"
    "When \"B\".x > 7000010 Print \"moved\"\n";

/* the scenario mutated: the small one above, or a file (section 8) */
static const char *g_file;

static gms_scenario *load(void)
{
    gms_scenario *sc = gms_scenario_new();
    if (!sc || gms_models_register_builtin(sc)) {
        gms_scenario_free(sc);
        return NULL;
    }
    if (g_file ? gms_scenario_load(sc, g_file) : gms_scenario_load_string(sc, "mutate.sim", SCENARIO, sizeof SCENARIO - 1)) {
        gms_diags_render(gms_scenario_diags(sc), stderr);
        gms_scenario_free(sc);
        return NULL;
    }
    return sc;
}

static uint64_t rnd(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* the checkpoint of the scenario after n cycles, as a complete file */
static uint8_t *checkpoint(int n, size_t *size, uint8_t hash[GMS_HASH_SIZE])
{
    gms_scenario *sc = load();
    T_CHECK(sc != NULL, "load");
    if (!sc) return NULL;
    gms_sim *sim = gms_scenario_sim(sc);
    int rc = 0;
    for (int i = 0; i < n && !rc; i++) rc = gms_sim_step(sim);
    T_CHECK(rc == 0, "stepping to %d: %s", n, gms_sim_error(sim));
    gms_scenario_config_hash(sc, hash);
    gms_ckpt_writer *w = gms_ckpt_writer_new();
    memcpy(gms_ckpt_writer_header(w)->config_hash, hash, GMS_HASH_SIZE);
    gms_ckpt_writer_header(w)->step = (uint64_t)n;
    T_CHECK(gms_sim_save(sim, w) == 0, "save: %s", gms_sim_error(sim));
    const uint8_t *d;
    gms_ckpt_writer_finish(w, &d, size);
    uint8_t *copy = malloc(*size);
    if (copy) memcpy(copy, d, *size);
    gms_ckpt_writer_free(w);
    gms_scenario_free(sc);
    return copy;
}

/* the trailer made right for the (mutated) contents */
static void reseal(uint8_t *f, size_t n) { gms_hash_bytes(f, n - GMS_HASH_SIZE, f + n - GMS_HASH_SIZE); }

static const int64_t interesting[] = {-1, -2, -3, 0, 1, 2, 7, 8, 9, 63, 64, 100, 1000, 1 << 20, INT32_MAX, INT32_MIN,
                                      INT64_MAX, INT64_MIN};

static void mutate(const int *at, size_t nat, int iters0)
{
    /* GMS_MUTATE_SEED, GMS_MUTATE_ITERS: a longer soak by hand */
    const char *es = getenv("GMS_MUTATE_SEED"), *ei = getenv("GMS_MUTATE_ITERS");
    uint64_t seed = es ? strtoull(es, NULL, 0) : 0x67d5;
    int iters = ei ? atoi(ei) : iters0;
    int refused = 0, ran = 0;
    for (size_t a = 0; a < nat; a++) {
        size_t n = 0;
        uint8_t hash[GMS_HASH_SIZE];
        uint8_t *orig = checkpoint(at[a], &n, hash);
        if (!orig) return;
        /* unmutated: restores */
        gms_scenario *sc = load();
        gms_ckpt_reader *r = gms_ckpt_reader_open(orig, n);
        T_CHECK(gms_sim_restore(gms_scenario_sim(sc), r) == 0, "restore at %d: %s", at[a],
                gms_sim_error(gms_scenario_sim(sc)));
        gms_ckpt_reader_free(r);
        gms_scenario_free(sc);
        uint8_t *f = malloc(n);
        for (int it = 0; f && it < iters; it++) {
            memcpy(f, orig, n);
            int k = 1 + (int)(rnd(&seed) % 3);
            for (int j = 0; j < k; j++) {
                /* past the header and metadata; width 1, 4 or 8 */
                size_t body0 = 200, span = n - GMS_HASH_SIZE - body0;
                size_t off = body0 + (size_t)(rnd(&seed) % span);
                int64_t v = interesting[rnd(&seed) % (sizeof interesting / sizeof interesting[0])];
                size_t wdt = (rnd(&seed) & 1) ? 4 : (rnd(&seed) & 1) ? 8 : 1;
                if (off + wdt > n - GMS_HASH_SIZE) continue;
                for (size_t b = 0; b < wdt; b++) f[off + b] = (uint8_t)((uint64_t)v >> (8 * b));
            }
            reseal(f, n);
            sc = load();
            if (!sc) break;
            gms_sim *sim = gms_scenario_sim(sc);
            r = gms_ckpt_reader_open(f, n);
            int rc = r && !gms_ckpt_reader_error(r) ? gms_sim_restore(sim, r) : -1;
            if (rc) {
                refused++;
                T_CHECK(r && (gms_ckpt_reader_error(r) || gms_sim_error(sim)[0]), "a refusal without a message");
            } else {
                ran++;
                for (int i = 0; i < 12; i++)
                    if (gms_sim_step(sim)) break;
            }
            gms_ckpt_reader_free(r);
            gms_scenario_free(sc);
        }
        free(f);
        free(orig);
    }
    /* both outcomes occur: the mutations reach the checks and the values */
    T_CHECK(refused > 50 && ran > 50, "refused %d, ran %d", refused, ran);
    fprintf(stderr, "mutated restores of %s: %d refused, %d ran\n", g_file ? g_file : "the small scenario", refused,
            ran);
}

static void mutated_restores(void)
{
    static const int at[] = {0, 3, 5, 9, 13, 30};
    g_file = NULL;
    mutate(at, sizeof at / sizeof at[0], 600);
}

/* section 8: the models' sections (OrbRCS, OrbDAP, OrbGuid, Radar) */
static void mutated_section8(void)
{
    static char path[1024];
    const char *root = getenv("GMS_ROOT");
    if (!root) {
        fprintf(stderr, "test_ckpt_mutate: SKIPPED section 8 (GMS_ROOT not set)\n");
        return;
    }
    snprintf(path, sizeof path, "%s/examples/rendezvous.sim", root);
    g_file = path;
    static const int at[] = {4100, 125765};
    mutate(at, 2, 150);
    g_file = NULL;
}

/* Found by review: the propagation order read with the count of an item
 * of another kind (bytes) overflowed the order array.  Each targeted
 * change is refused with a message. */
static void targeted(void)
{
    size_t n = 0;
    uint8_t hash[GMS_HASH_SIZE];
    uint8_t *orig = checkpoint(7, &n, hash);
    if (!orig) return;
    size_t p = 0;
    for (size_t i = 0; i + 4 < n; i++)
        if (!memcmp(orig + i, "SCHD", 4)) {
            p = i - 1;   /* the section item's kind byte */
            break;
        }
    T_CHECK(p > 0, "no SCHD section");
    /* the first item of SCHD: kind byte, then its u64 count (section item:
     * kind 1, tag 4, version 4, length 8) */
    size_t it = p + 17;
    T_CHECK(orig[it] == GMS_CKPT_I32S, "first SCHD item is kind %d", orig[it]);
    uint64_t cnt = 0;
    for (int k = 0; k < 8; k++) cnt |= (uint64_t)orig[it + 1 + k] << (8 * k);
    uint8_t *f = malloc(n);
    for (int v = 0; f && v < 2; v++) {
        memcpy(f, orig, n);
        /* v 0: the same bytes as a byte string; v 1: a longer list of ints
         * is impossible without moving bytes, so a count past the section */
        f[it] = v == 0 ? GMS_CKPT_BYTES : GMS_CKPT_I32S;
        uint64_t m = v == 0 ? 4 * cnt : cnt + 1000;
        for (int k = 0; k < 8; k++) f[it + 1 + k] = (uint8_t)(m >> (8 * k));
        reseal(f, n);
        gms_scenario *sc = load();
        if (!sc) break;
        gms_ckpt_reader *r = gms_ckpt_reader_open(f, n);
        int rc = r && !gms_ckpt_reader_error(r) ? gms_sim_restore(gms_scenario_sim(sc), r) : -1;
        T_CHECK(rc != 0, "variant %d restored", v);
        T_CHECK(r && (gms_ckpt_reader_error(r) || gms_sim_error(gms_scenario_sim(sc))[0]), "variant %d: no message", v);
        gms_ckpt_reader_free(r);
        gms_scenario_free(sc);
    }
    free(f);
    free(orig);
}

int main(void)
{
    T_RUN(targeted);
    T_RUN(mutated_restores);
    T_RUN(mutated_section8);
    T_END();
}
