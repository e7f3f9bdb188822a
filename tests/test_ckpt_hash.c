/* The configuration hash a checkpoint records (gms_scenario_config_hash):
 * it covers every -D and the bytes of every file the preprocessor reads,
 * the top-level one and each #include, and not their paths. */
#include "t.h"
#include "gms/ckpt.h"
#include "gms/init.h"
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

static char dir[256];

static void put(const char *name, const char *text)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

/* load path (relative to dir) with -D defs (NULL-terminated); 0 ok */
static int hash_of(const char *path, const char *const *defs, uint8_t h[GMS_HASH_SIZE])
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", dir, path);
    gms_scenario *sc = gms_scenario_new();
    for (int i = 0; defs && defs[i]; i++) gms_scenario_define(sc, defs[i]);
    int rc = gms_scenario_load(sc, p);
    if (!rc) rc = gms_scenario_config_hash(sc, h);
    gms_scenario_free(sc);
    return rc;
}

static const char *MAIN = "#define deltaT 1\n#define Duration 10\nUnits \"SI\"\n#include \"body.inc\"\n";
static const char *BODY = "Body \"B\"\nPos 7e6, 0, 0\nVel 0, N, 0\nTstate \"inertial\" Integ \"RK4\"\n";

static void hash_covers_the_configuration(void)
{
    uint8_t a[32], b[32];
    put("main.sim", MAIN);
    put("body.inc", "#define N 7500\n");
    char body[512];
    snprintf(body, sizeof body, "#define N 7500\n%s", BODY);
    put("body.inc", body);
    static const char *const none[] = {NULL}, *const d1[] = {"N=7501", NULL}, *const d2[] = {"N=7500", NULL};
    T_CHECK(hash_of("main.sim", none, a) == 0, "load");
    T_CHECK(hash_of("main.sim", none, b) == 0 && !memcmp(a, b, 32), "the same files hash alike");
    /* a -D, even of the value the file has */
    T_CHECK(hash_of("main.sim", d1, b) == 0 && memcmp(a, b, 32), "a -D changes the hash");
    T_CHECK(hash_of("main.sim", d2, b) == 0 && memcmp(a, b, 32), "a -D of the same value changes the hash");
    uint8_t c[32];
    T_CHECK(hash_of("main.sim", d2, c) == 0 && !memcmp(b, c, 32), "the same -D hashes alike");
    /* an included file's bytes */
    snprintf(body, sizeof body, "#define N 7500 \n%s", BODY);
    put("body.inc", body);
    T_CHECK(hash_of("main.sim", none, b) == 0 && memcmp(a, b, 32), "an include's change changes the hash");
    snprintf(body, sizeof body, "#define N 7500\n%s", BODY);
    put("body.inc", body);
    /* the same files elsewhere, named by another path */
    char p[512];
    snprintf(p, sizeof p, "%s/sub", dir);
    mkdir(p, 0777);
    snprintf(p, sizeof p, "sub/main.sim");
    put(p, MAIN);
    put("sub/body.inc", body);
    T_CHECK(hash_of("sub/main.sim", none, b) == 0 && !memcmp(a, b, 32), "paths do not count");
    /* a file and an in-memory text of the same bytes: here the include
     * is not found (no directory), so the text is the whole scenario */
    char whole[1024];
    snprintf(whole, sizeof whole, "#define deltaT 1\n#define Duration 10\nUnits \"SI\"\n#define N 7500\n%s", BODY);
    put("whole.sim", whole);
    T_CHECK(hash_of("whole.sim", none, a) == 0, "load whole");
    gms_scenario *sc = gms_scenario_new();
    uint8_t z[32];
    memset(z, 1, sizeof z);
    T_CHECK(gms_scenario_config_hash(sc, z) == -1, "no hash before a load");
    T_CHECK(gms_scenario_load_string(sc, "x.sim", whole, strlen(whole)) == 0, "load string");
    T_CHECK(gms_scenario_config_hash(sc, b) == 0 && !memcmp(a, b, 32), "a file and a text of its bytes hash alike");
    gms_scenario_free(sc);
    /* a failed load has no hash */
    put("bad.sim", "Frmae \"x\"\n");
    T_CHECK(hash_of("bad.sim", none, b) != 0, "a failed load gives no hash");
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/gms_hash_XXXXXX");
    T_CHECK(mkdtemp(dir) != NULL, "mkdtemp");
    T_RUN(hash_covers_the_configuration);
    char cmd[512];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd)) fprintf(stderr, "could not remove %s\n", dir);
    T_END();
}
