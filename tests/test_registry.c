/* The model registry (issue 9, item 4): a class the program registers gets
 * a scenario keyword; duplicates, executive keywords and malformed keywords
 * are refused; an unknown keyword's hint covers the registered keywords. */
#include "gms/init.h"
#include "gms/models.h"
#include "t.h"
#include <stdlib.h>
#include <string.h>

/* ---------------------------------------------------------- a tiny class */
typedef struct probe {
    double gain;
    int inits;
} probe;

static int probe_init(gms_model *m, gms_scan *s, int first)
{
    probe *p = gms_model_data(m);
    p->inits += first ? 1 : 100;
    if (gms_scan_keyword(s, "Gain")) {
        if (gms_scan_number(s, &p->gain) <= 0) return gms_scan_error(s, "expected a number after Gain");
    }
    return 0;
}

static const gms_model_class probe_class = {
    .keyword = "Probe",
    .kind = GMS_MODEL_SENSOR,
    .size = sizeof(probe),
    .summary = "test probe",
    .init = probe_init,
};

static char *load_errors(gms_scenario *sc, const char *text)
{
    static char buf[4096];
    buf[0] = 0;
    if (gms_scenario_load_string(sc, "reg.sim", text, strlen(text)))
        gms_diags_render_str(gms_scenario_diags(sc), buf, sizeof buf);
    return buf;
}

static void custom_keyword(void)
{
    gms_scenario *sc = gms_scenario_new();
    T_OK(sc != NULL);
    if (!sc) return;
    T_CHECK(gms_scenario_register_model(sc, &probe_class) == 0, "register Probe");
    T_CHECK(gms_models_register_builtin(sc) == 0, "built-ins beside it");
    T_CHECK(gms_scenario_model_class_count(sc) == 6, "6 classes (%d)", gms_scenario_model_class_count(sc));
    T_CHECK(gms_scenario_model_class(sc, 0) == &probe_class, "registration order");
    T_CHECK(gms_scenario_model_class(sc, 6) == NULL && gms_scenario_model_class(sc, -1) == NULL, "past the end");
    T_CHECK(gms_scenario_find_model_class(sc, "pRoBe") == &probe_class, "case-insensitive lookup");
    const char *err = load_errors(sc, "Body \"B\"\nPos 1e7, 0, 0\nVel 0, 1, 0\nTstate \"inertial\" Integ \"RK4\"\n"
                                      "probe \"p1\" Gain 2.5\nPROBE\n");
    T_CHECK(!*err, "a registered keyword loads: %s", err);
    gms_sim *sim = gms_scenario_sim(sc);
    int id = gms_model_find(sim, "p1");
    T_CHECK(id >= 0, "instance p1 exists");
    if (id >= 0) {
        gms_model *m = gms_model_get(sim, id);
        probe *p = gms_model_data(m);
        T_CHECK(gms_model_class_of(m) == &probe_class, "its class is the registered one");
        T_CHECK(p->gain == 2.5 && p->inits == 101, "init saw the line and the continuation (%g, %d)", p->gain, p->inits);
    }
    /* after a load the keywords are fixed */
    static const gms_model_class late = {.keyword = "Late", .kind = GMS_MODEL_ENV};
    T_CHECK(gms_scenario_register_model(sc, &late) == GMS_EINPUT, "registering after a load is refused");
    gms_scenario_free(sc);
}

static void refusals(void)
{
    gms_scenario *sc = gms_scenario_new();
    T_OK(sc != NULL);
    if (!sc) return;
    T_CHECK(gms_scenario_register_model(sc, &probe_class) == 0, "register Probe");
    static const gms_model_class dup = {.keyword = "PROBE", .kind = GMS_MODEL_ENV};
    T_CHECK(gms_scenario_register_model(sc, &dup) == GMS_EINPUT, "a keyword registered twice (any case) is refused");
    T_CHECK(gms_scenario_register_model(sc, &probe_class) == GMS_EINPUT, "the same class twice is refused");
    static const char *const bad[] = {"body", "WHEN", "Gravity", "Tstate", "", "1abc", "a b", "x-y",
                                      "K123456789012345678901234567890123456789012345678901234567890123"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        gms_model_class c = {.keyword = bad[i], .kind = GMS_MODEL_ENV};
        T_CHECK(gms_scenario_register_model(sc, &c) == GMS_EINPUT, "keyword \"%s\" refused", bad[i]);
    }
    gms_model_class nokw = {.keyword = NULL, .kind = GMS_MODEL_ENV};
    T_CHECK(gms_scenario_register_model(sc, &nokw) == GMS_EINPUT, "no keyword refused");
    T_CHECK(gms_scenario_register_model(sc, NULL) == GMS_EINPUT, "NULL class refused");
    T_CHECK(gms_scenario_register_model(NULL, &probe_class) == GMS_EINPUT, "NULL scenario refused");
    gms_model_class ok63 = {.keyword = "K12345678901234567890123456789012345678901234567890123456789012",
                            .kind = GMS_MODEL_ENV};
    T_CHECK(strlen(ok63.keyword) == 63 && gms_scenario_register_model(sc, &ok63) == 0, "63 characters accepted");
    T_CHECK(gms_scenario_model_class_count(sc) == 2, "only the two accepted (%d)", gms_scenario_model_class_count(sc));
    gms_scenario_free(sc);
}

static void hints(void)
{
    /* the hint names a registered keyword */
    gms_scenario *sc = gms_scenario_new();
    T_OK(sc && gms_scenario_register_model(sc, &probe_class) == 0 && gms_models_register_builtin(sc) == 0);
    const char *err = load_errors(sc, "Prob \"p\"\n");
    T_CHECK(strstr(err, "reg.sim:1:1") && strstr(err, "unknown command \"Prob\"; did you mean \"Probe\"?"),
            "hint over registered keywords: %s", err);
    gms_scenario_free(sc);
    sc = gms_scenario_new();
    T_OK(sc && gms_models_register_builtin(sc) == 0);
    err = load_errors(sc, "OrbRSC \"p\"\n");
    T_CHECK(strstr(err, "did you mean \"OrbRCS\"?"), "hint over built-in keywords: %s", err);
    gms_scenario_free(sc);
    /* a scenario nobody registered anything with knows no model keyword */
    sc = gms_scenario_new();
    T_OK(sc != NULL);
    err = load_errors(sc, "OrbRCS \"Shuttle RCS\"\n");
    T_CHECK(strstr(err, "reg.sim:1:1") && strstr(err, "unknown command \"OrbRCS\" (no model class is registered)"),
            "unregistered built-in: %s", err);
    gms_scenario_free(sc);
}

int main(void)
{
    T_RUN(custom_keyword);
    T_RUN(refusals);
    T_RUN(hints);
    T_END();
}
