/* The outputs of the built-in section-8 run and of every example, byte for
 * byte: their SHA-256 must equal tests/golden/outputs.sha256, recorded
 * before the architecture work began (issue 9).  tools/golden.sh makes the
 * listing; an intended change of results re-records it (see that script). */
#include "t.h"
#include <stdlib.h>

static char *slurp(FILE *f)
{
    size_t n = 0, cap = 4096;
    char *b = malloc(cap);
    int c;
    while (b && (c = fgetc(f)) != EOF) {
        if (n + 1 >= cap) {
            char *nb = realloc(b, cap *= 2);
            if (!nb) { free(b); return NULL; }
            b = nb;
        }
        b[n++] = (char)c;
    }
    if (b) b[n] = 0;
    return b;
}

static void outputs_unchanged(void)
{
    const char *bin = getenv("GMS_BIN"), *root = getenv("GMS_ROOT");
    T_CHECK(bin && root, "GMS_BIN and GMS_ROOT must be set (tests/run.sh sets them)");
    if (!bin || !root) return;
    char cmd[2048], path[1024];
    snprintf(cmd, sizeof cmd, "sh '%s/tools/golden.sh' '%s'", root, bin);
    snprintf(path, sizeof path, "%s/tests/golden/outputs.sha256", root);
    FILE *p = popen(cmd, "r"), *f = fopen(path, "r");
    T_CHECK(p && f, "cannot run %s or read %s", cmd, path);
    char *got = p ? slurp(p) : NULL, *want = f ? slurp(f) : NULL;
    int rc = p ? pclose(p) : -1;
    if (f) fclose(f);
    T_CHECK(rc == 0, "tools/golden.sh failed (%d)", rc);
    T_CHECK(want && strlen(want) > 64 * 24, "reference listing is incomplete");
    /* line by line, so a failure names the file that changed */
    for (char *w = want, *g = got; w && g && *w;) {
        char *we = strchr(w, '\n'), *ge = strchr(g, '\n');
        size_t wn = we ? (size_t)(we - w) : strlen(w), gn = ge ? (size_t)(ge - g) : strlen(g);
        T_CHECK(wn == gn && memcmp(w, g, wn) == 0, "output differs: want %.*s, got %.*s", (int)wn, w, (int)gn, g);
        w += wn + (we ? 1 : 0);
        g += gn + (ge ? 1 : 0);
        if (!*g && *w) { T_CHECK(0, "missing: %s", w); break; }
    }
    T_CHECK(got && want && strcmp(got, want) == 0, "listings differ");
    free(got);
    free(want);
}

int main(void)
{
    T_RUN(outputs_unchanged);
    T_END();
}
