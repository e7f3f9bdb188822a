/* gms plot DIR: PNG plots of a run's outputs, drawn by gnuplot.
 *
 *   approach.png    the vehicle relative to the target in the target's LVLH
 *                   frame (V-bar horizontal, R-bar vertical, Earth down)
 *   range.png       range and range rate against time
 *   profile.png     range rate against range, with the guidance profile
 *   attitude.png    attitude errors against the deadband
 *   jets.png        jets firing against time
 *
 * The vehicle and target are the two translating bodies of states.csv with
 * the most rows (the vehicle: the one with a rotational state); override
 * with PLOT_VEHICLE / PLOT_TARGET in the environment.  Series that the run
 * did not produce (no guidance, no DAP) are skipped with a note. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int gms_plot_main(const char *dir);

/* ---- a minimal RFC 4180 reader: one record into fields ---- */
static int csv_fields(char *line, char **f, int max)
{
    int n = 0;
    char *p = line, *w;
    while (n < max) {
        if (*p == '"') {
            w = ++p;
            f[n++] = w;
            for (;;) {
                if (!*p) break;
                if (*p == '"' && p[1] == '"') {
                    *w++ = '"';
                    p += 2;
                } else if (*p == '"') {
                    p++;
                    break;
                } else {
                    *w++ = *p++;
                }
            }
            *w = 0;
            if (*p == ',') p++;
            else break;
        } else {
            f[n++] = p;
            char *c = strchr(p, ',');
            if (!c) {
                char *e = p + strcspn(p, "\r\n");
                *e = 0;
                break;
            }
            *c = 0;
            p = c + 1;
        }
    }
    return n;
}

typedef struct series {
    char name[256];
    int rot, n, cap;
    double *t, *s;   /* s: 13 values per row */
} series;

static int load_states(const char *path, series **out, int *nout)
{
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char line[8192];
    series *S = NULL;
    int ns = 0;
    if (!fgets(line, sizeof line, f)) {
        fclose(f);
        return -1;
    }
    while (fgets(line, sizeof line, f)) {
        char *fl[16];
        if (csv_fields(line, fl, 16) < 15) continue;
        int k = 0;
        while (k < ns && strcmp(S[k].name, fl[1])) k++;
        if (k == ns) {
            series *T = realloc(S, (size_t)(ns + 1) * sizeof *S);
            if (!T) break;
            S = T;
            memset(&S[ns], 0, sizeof S[ns]);
            snprintf(S[ns].name, sizeof S[ns].name, "%s", fl[1]);
            ns++;
        }
        series *s = &S[k];
        if (!*fl[2]) continue;   /* no translational state */
        if (s->n == s->cap) {
            s->cap = s->cap ? 2 * s->cap : 1024;
            double *t = realloc(s->t, (size_t)s->cap * sizeof *t), *v = realloc(s->s, (size_t)s->cap * 13 * sizeof *v);
            if (!t || !v) {
                free(t ? t : s->t);
                free(v ? v : s->s);
                s->t = s->s = NULL;
                s->n = s->cap = 0;
                continue;
            }
            s->t = t;
            s->s = v;
        }
        s->t[s->n] = atof(fl[0]);
        for (int i = 0; i < 13; i++) s->s[13 * s->n + i] = *fl[2 + i] ? atof(fl[2 + i]) : NAN;
        if (*fl[8]) s->rot = 1;
        s->n++;
    }
    fclose(f);
    *out = S;
    *nout = ns;
    return 0;
}

static void cross(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
static double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void unit(double *a)
{
    double n = sqrt(dot(a, a));
    if (n > 0) a[0] /= n, a[1] /= n, a[2] /= n;
}

/* outputs.csv columns whose name ends with suffix */
typedef struct cols {
    char **name;
    int n;
} cols;

static int find_col(const cols *c, const char *suffix)
{
    size_t k = strlen(suffix);
    for (int i = 0; i < c->n; i++) {
        size_t m = strlen(c->name[i]);
        if (m >= k && !strcmp(c->name[i] + m - k, suffix)) return i;
    }
    return -1;
}

static int gnuplot(const char *dir, const char *script)
{
    char cmd[4300];
    snprintf(cmd, sizeof cmd, "cd '%s' && gnuplot", dir);
    FILE *g = popen(cmd, "w");
    if (!g) return -1;
    fputs("set terminal pngcairo size 1000,700 font ',11'\nset grid\n", g);
    fputs(script, g);
    return pclose(g) == 0 ? 0 : -1;
}

int gms_plot_main(const char *dir)
{
    if (system("command -v gnuplot >/dev/null 2>&1") != 0) {
        fprintf(stderr, "gms plot: gnuplot is not installed (Debian: apt-get install gnuplot-nox); no plots drawn\n");
        return 1;
    }
    char path[4200];
    snprintf(path, sizeof path, "%s/states.csv", dir);
    series *S = NULL;
    int ns = 0;
    if (load_states(path, &S, &ns)) {
        fprintf(stderr, "gms plot: cannot read %s\n", path);
        return 1;
    }
    /* vehicle: a translating body with rotation; target: another translating body */
    int iv = -1, it = -1;
    const char *ev = getenv("PLOT_VEHICLE"), *et = getenv("PLOT_TARGET");
    for (int i = 0; i < ns; i++) {
        if (ev ? !strcmp(S[i].name, ev) : (S[i].n && S[i].rot && iv < 0)) iv = i;
    }
    for (int i = 0; i < ns; i++) {
        if (i == iv) continue;
        if (et ? !strcmp(S[i].name, et) : (S[i].n && it < 0)) it = i;
    }
    int drawn = 0, rc = 0;
    if (iv >= 0 && it >= 0 && S[iv].n == S[it].n) {
        snprintf(path, sizeof path, "%s/plot_rel.dat", dir);
        FILE *f = fopen(path, "w");
        if (!f) {
            fprintf(stderr, "gms plot: cannot write %s\n", path);
            return 1;
        }
        fprintf(f, "# t vbar rbar_up cross range range_rate\n");
        for (int k = 0; k < S[iv].n; k++) {
            const double *a = &S[iv].s[13 * k], *b = &S[it].s[13 * k];
            double r[3] = {b[0], b[1], b[2]}, v[3] = {b[3], b[4], b[5]};
            double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]}, dv[3] = {a[3] - b[3], a[4] - b[4], a[5] - b[5]};
            /* target LVLH: Z = -r, Y = (v x r)/|v x r|, X = Y x Z */
            double Z[3] = {-r[0], -r[1], -r[2]}, Y[3], X[3];
            unit(Z);
            cross(v, r, Y);
            unit(Y);
            cross(Y, Z, X);
            double rho = sqrt(dot(d, d));
            double rdot = rho > 0 ? dot(d, dv) / rho : 0;
            fprintf(f, "%.9g %.9g %.9g %.9g %.9g %.9g\n", S[iv].t[k] - S[iv].t[0], dot(d, X), -dot(d, Z), dot(d, Y), rho,
                    rdot);
        }
        fclose(f);
        char sc[4096];
        snprintf(sc, sizeof sc,
                 "set output 'approach.png'\nset title 'Approach of \"%s\" in the LVLH frame of \"%s\"'\n"
                 "set xlabel 'V-bar (+ ahead of the target; length unit of the scenario)'\n"
                 "set ylabel 'R-bar up (+ away from Earth; scale differs from V-bar)'\nset key bottom right\n"
                 "plot 'plot_rel.dat' u 2:3 w l lw 2 t 'vehicle CG', '< echo 0 0' u 1:2 w p pt 7 ps 2 t 'target'\n"
                 "set key top right\nset output 'range.png'\nset title 'Range and range rate'\nset xlabel 'time (s)'\n"
                 "set ylabel 'range (CG to CG)'\nset y2label 'range rate'\nset y2tics\nset ytics nomirror\n"
                 "plot 'plot_rel.dat' u 1:5 w l lw 2 t 'range', '' u 1:6 axes x1y2 w l t 'range rate'\n"
                 "unset y2tics\nunset y2label\nset ytics mirror\n"
                 "set output 'profile.png'\nset title 'Closing rate against range (log-log)'\nset xlabel 'range (CG to CG)'\n"
                 "set ylabel 'closing rate (-range rate)'\nset logscale xy\nset xrange [1:*]\nset yrange [0.01:20]\n"
                 "plot 'plot_rel.dat' u 5:(-$6 > 0 ? -$6 : 1/0) w l lw 2 t 'flown', "
                 "[1:*] (x/1000 > 0.1 ? x/1000 : 0.1) w l dt 2 lw 2 t 'profile: range/1000, floor 0.1'\n"
                 "unset logscale\nset xrange [*:*]\nset yrange [*:*]\n",
                 S[iv].name, S[it].name);
        if (gnuplot(dir, sc)) rc = 1;
        else drawn += 3;
    } else {
        fprintf(stderr, "gms plot: no vehicle/target pair in states.csv: approach, range and profile plots skipped\n");
    }
    /* model outputs */
    snprintf(path, sizeof path, "%s/outputs.csv", dir);
    FILE *f = fopen(path, "r");
    char *line = malloc(1 << 20);
    if (f && line && fgets(line, 1 << 20, f)) {
        char *fl[512];
        int n = csv_fields(line, fl, 512);
        cols c;
        c.n = n;
        c.name = fl;
        int ex = find_col(&c, ".att_err_x"), ey = find_col(&c, ".att_err_y"), ez = find_col(&c, ".att_err_z"),
            db = find_col(&c, ".deadband");
        int pj = find_col(&c, ".primary_on"), vj = find_col(&c, ".vernier_on");
        char sc[4096];
        if (ex > 0 && ey > 0 && ez > 0 && db > 0) {
            snprintf(sc, sizeof sc,
                     "set datafile separator ','\nset output 'attitude.png'\nset title 'Attitude errors and deadband'\n"
                     "set xlabel 'time (s)'\nset ylabel 'error (as logged by the DAP)'\nstats 'outputs.csv' u 1 nooutput\nt0 = STATS_min\n"
                     "plot 'outputs.csv' u ($1-t0):%d w l t 'roll', '' u ($1-t0):%d w l t 'pitch', '' u ($1-t0):%d w l t 'yaw', "
                     "'' u ($1-t0):%d w l lc 'black' dt 2 t 'deadband', '' u ($1-t0):(-$%d) w l lc 'black' dt 2 notitle\n",
                     ex + 1, ey + 1, ez + 1, db + 1, db + 1);
            if (gnuplot(dir, sc)) rc = 1;
            else drawn++;
        } else {
            fprintf(stderr, "gms plot: no DAP attitude errors in outputs.csv: attitude plot skipped\n");
        }
        if (pj > 0 || vj > 0) {
            /* build the plot line explicitly (two optional series) */
            char pl[512];
            int k = 0;
            if (pj > 0) k += snprintf(pl + k, sizeof pl - (size_t)k, "'outputs.csv' u ($1-t0):%d w steps t 'primary'", pj + 1);
            if (vj > 0)
                k += snprintf(pl + k, sizeof pl - (size_t)k, "%s'outputs.csv' u ($1-t0):%d w steps t 'vernier'",
                              k ? ", " : "", vj + 1);
            snprintf(sc, sizeof sc,
                     "set datafile separator ','\nset output 'jets.png'\nset title 'RCS jets firing'\n"
                     "set xlabel 'time (s)'\nset ylabel 'jets on'\nstats 'outputs.csv' u 1 nooutput\nt0 = STATS_min\n"
                     "plot %s\n",
                     pl);
            if (gnuplot(dir, sc)) rc = 1;
            else drawn++;
        } else {
            fprintf(stderr, "gms plot: no RCS firing columns in outputs.csv: jets plot skipped\n");
        }
    } else {
        fprintf(stderr, "gms plot: no model outputs (%s): attitude and jets plots skipped\n", path);
    }
    if (f) fclose(f);
    free(line);
    for (int i = 0; i < ns; i++) {
        free(S[i].t);
        free(S[i].s);
    }
    free(S);
    printf("gms plot: %d plot%s in %s/\n", drawn, drawn == 1 ? "" : "s", dir);
    return rc ? 2 : 0;
}
