/* The run driver: cycles until the stop time, sampling states at TimeIC,
 * every LogDT and at the final time, printing at PrintDT, stopping cleanly
 * on a fault or a signal with every output complete up to the last
 * finished cycle. */
#include "gms/run.h"
#include "gms/io.h"
#include "internal.h"
#include <errno.h>
#include <stddef.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

typedef struct state_rec {
    int32_t kind, body;   /* kind 1 */
    int32_t valid, pad;
    double t;
    double v[13];
} state_rec;

#define MAX_OUT 480
typedef struct out_rec {
    int32_t kind, n;      /* kind 2 */
    double t;
    double v[MAX_OUT];
} out_rec;

typedef struct run_ctx {
    gms_sim *sim;
    gms_io *io;
    int ch_states, ch_print, ch_events, ch_outputs;
    int nout;
    const double *outv[MAX_OUT];
    const gms_run_opts *o;
    char *pbuf;
    size_t pcap;
} run_ctx;

/* RFC 4180: quote a field that holds a comma, a quote or a line break */
static int csv_name(char *out, size_t cap, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) return snprintf(out, cap, "%s", s);
    size_t k = 0;
    if (k < cap) out[k++] = '"';
    for (; *s && k + 2 < cap; s++) {
        if (*s == '"') out[k++] = '"';
        out[k++] = *s;
    }
    if (k < cap) out[k++] = '"';
    if (k < cap) out[k] = 0;
    return (int)k;
}

static int fmt_outputs(const out_rec *r, char *out, size_t cap)
{
    int k = snprintf(out, cap, "%.17g", r->t);
    for (int i = 0; i < r->n && k < (int)cap; i++) k += snprintf(out + k, cap - (size_t)k, ",%.17g", r->v[i]);
    if (k < (int)cap) k += snprintf(out + k, cap - (size_t)k, "\n");
    return k < (int)cap ? k : -1;
}

static int fmt_state(void *ctx, const void *rec, size_t n, char *out, size_t cap)
{
    run_ctx *rc = ctx;
    const state_rec *r = rec;
    if (n >= sizeof(int32_t) && *(const int32_t *)rec == 2) return fmt_outputs(rec, out, cap);
    if (n != sizeof *r) return -1;
    int k = snprintf(out, cap, "%.17g,", r->t);
    k += csv_name(out + k, cap - (size_t)k, gms_body_name(rc->sim, r->body));
    for (int i = 0; i < 13; i++) {
        int on = (i < 6) ? (r->valid & 1) : (r->valid & 2);
        if (on) k += snprintf(out + k, cap - (size_t)k, ",%.17g", r->v[i] == 0 ? 0.0 : r->v[i]);
        else k += snprintf(out + k, cap - (size_t)k, ",");
    }
    k += snprintf(out + k, cap - (size_t)k, "\n");
    return k < (int)cap ? k : -1;
}

static int sample(run_ctx *c)
{
    gms_sim *sim = c->sim;
    double t = gms_sim_time(sim);
    for (int b = 0; b < sim->nbody; b++) {
        state_rec r;
        gms_state st;
        memset(&r, 0, sizeof r);
        r.kind = 1;
        r.t = t;
        r.body = b;
        r.valid = gms_body_state(sim, b, &st);
        if (r.valid & 1) {
            memcpy(r.v, st.r, sizeof st.r);
            memcpy(r.v + 3, st.v, sizeof st.v);
        }
        if (r.valid & 2) {
            memcpy(r.v + 6, st.q, sizeof st.q);
            memcpy(r.v + 10, st.w, sizeof st.w);
        }
        if (gms_io_record(c->io, c->ch_states, &r, sizeof r)) return -1;
    }
    if (c->nout) {
        out_rec o;
        o.kind = 2;
        o.n = c->nout;
        o.t = t;
        for (int i = 0; i < c->nout; i++) o.v[i] = *c->outv[i];
        size_t n = offsetof(out_rec, v) + (size_t)c->nout * sizeof(double);
        if (gms_io_record(c->io, c->ch_outputs, &o, n)) return -1;
    }
    return 0;
}

/* outputs.csv: every model output, one column each ("model.field") */
static int outputs_header(run_ctx *c, char *buf, size_t cap)
{
    gms_sim *sim = c->sim;
    size_t k = (size_t)snprintf(buf, cap, "time");
    for (int i = 0; i < sim->nmodel; i++) {
        gms_model *m = sim->model[i];
        if (!m->cls->outputs) continue;
        const char *names[128];
        const double *vals[128];
        int n = m->cls->outputs(m, names, vals, 128);
        for (int j = 0; j < n && c->nout < MAX_OUT; j++) {
            char col[600], q[1300];
            snprintf(col, sizeof col, "%s.%s", gms_model_name(m), names[j]);
            csv_name(q, sizeof q, col);
            if (k < cap) k += (size_t)snprintf(buf + k, cap - k, ",%s", q);
            c->outv[c->nout++] = vals[j];
        }
    }
    if (k < cap) k += (size_t)snprintf(buf + k, cap - k, "\n");
    return k < cap ? (int)k : -1;
}

static const char *len_unit(const gms_sim *sim) { return sim->units == GMS_UNITS_SI ? "m" : "ft"; }

static int print_all(run_ctx *c)
{
    gms_sim *sim = c->sim;
    FILE *f = fmemopen(c->pbuf, c->pcap, "w");
    if (!f) return -1;
    fprintf(f, "==== t = %.6f s (elapsed %.3f s) ====\n", gms_sim_time(sim), gms_sim_time(sim) - sim->t0);
    for (int b = 0; b < sim->nbody; b++) {
        gms_state st;
        int v = gms_body_state(sim, b, &st);
        fprintf(f, "body \"%s\"%s\n", gms_body_name(sim, b), sim->body[b].composite >= 0 ? " (docked)" : "");
        if (v & 1)
            fprintf(f, "  r = (%.6f, %.6f, %.6f) %s  v = (%.6f, %.6f, %.6f) %s/s in \"%s\"\n", st.r[0], st.r[1],
                    st.r[2], len_unit(sim), st.v[0], st.v[1], st.v[2], len_unit(sim),
                    gms_frame_name(sim, sim->body[b].tframe));
        if (v & 2)
            fprintf(f, "  q = (%.9f, %.9f, %.9f, %.9f)  w = (%.6e, %.6e, %.6e) rad/s\n", st.q[0], st.q[1], st.q[2],
                    st.q[3], st.w[0], st.w[1], st.w[2]);
        if (sim->body[b].mass > 0) fprintf(f, "  mass = %.6f\n", sim->body[b].mass);
    }
    for (int i = 0; i < sim->nmodel; i++) {
        gms_model *m = sim->model[i];
        if (!m->cls->print) continue;
        fprintf(f, "model \"%s\" (%s)\n", gms_model_name(m), m->cls->keyword);
        m->cls->print(m, f);
    }
    fputc('\n', f);
    long n = ftell(f);
    fclose(f);
    if (n < 0) return -1;
    if ((size_t)n >= c->pcap - 1) {
        static const char cut[] = "[print output truncated: more than the print buffer holds]\n";
        if (gms_io_text(c->io, c->ch_print, c->pbuf, c->pcap - 1)) return -1;
        return gms_io_text(c->io, c->ch_print, cut, sizeof cut - 1);
    }
    return gms_io_text(c->io, c->ch_print, c->pbuf, (size_t)n);
}

static void on_log(void *ctx, double t, const char *msg)
{
    run_ctx *c = ctx;
    char line[1400];
    int n = snprintf(line, sizeof line, "%.6f %s\n", t, msg);
    if (n > 0) gms_io_text(c->io, c->ch_events, line, (size_t)n < sizeof line ? (size_t)n : sizeof line - 1);
    if (c->o->log) c->o->log(c->o->log_ctx, t, msg);
}

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int mkdir_p(const char *dir)
{
    char buf[4096];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof buf) return -1;
    memcpy(buf, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] == '/' || buf[i] == 0) {
            char ch = buf[i];
            buf[i] = 0;
            if (mkdir(buf, 0777) && errno != EEXIST) return -1;
            buf[i] = ch;
        }
    }
    struct stat st;
    return (stat(dir, &st) == 0 && S_ISDIR(st.st_mode)) ? 0 : -1;
}

int gms_run(gms_sim *sim, const gms_run_opts *o, gms_run_result *res)
{
    memset(res, 0, sizeof *res);
    run_ctx c;
    memset(&c, 0, sizeof c);
    c.sim = sim;
    c.o = o;
    char path[4200];
    if (mkdir_p(o->outdir)) {
        snprintf(res->msg, sizeof res->msg, "%s: cannot create output directory: %s", o->outdir, strerror(errno));
        return res->status = GMS_EIO;
    }
    c.io = gms_io_open(fmt_state, &c);
    c.pcap = 1 << 20;
    c.pbuf = malloc(c.pcap);
    if (!c.io || !c.pbuf) {
        free(c.pbuf);
        gms_io_close(c.io, NULL, 0);
        snprintf(res->msg, sizeof res->msg, "out of memory");
        return res->status = GMS_ENOMEM;
    }
    snprintf(path, sizeof path, "%s/states.csv", o->outdir);
    c.ch_states = gms_io_add_file(c.io, path, 8u << 20);
    snprintf(path, sizeof path, "%s/print.txt", o->outdir);
    c.ch_print = c.ch_states < 0 ? -1 : gms_io_add_file(c.io, path, 4u << 20);
    snprintf(path, sizeof path, "%s/events.log", o->outdir);
    c.ch_events = c.ch_print < 0 ? -1 : gms_io_add_file(c.io, path, 1u << 20);
    snprintf(path, sizeof path, "%s/outputs.csv", o->outdir);
    c.ch_outputs = c.ch_events < 0 ? -1 : gms_io_add_file(c.io, path, 8u << 20);
    if (c.ch_outputs < 0 || gms_io_start(c.io)) {
        snprintf(res->msg, sizeof res->msg, "%s", gms_io_error(c.io));
        gms_io_close(c.io, NULL, 0);
        free(c.pbuf);
        return res->status = GMS_EIO;
    }
    gms_log_fn old_log = sim->log_fn;
    void *old_ctx = sim->log_ctx;
    gms_sim_set_log(sim, on_log, &c);

    static const char header[] = "time,body,x,y,z,vx,vy,vz,q0,q1,q2,q3,wx,wy,wz\n";
    int rc = gms_io_text(c.io, c.ch_states, header, sizeof header - 1);
    char line[512];
    int n = snprintf(line, sizeof line, "%s\n", o->title ? o->title : "gms run");
    if (!rc) rc = gms_io_text(c.io, c.ch_print, line, (size_t)n);
    int64_t nstop = (int64_t)llround((o->tstop - sim->t0) / sim->h);
    int64_t logk = o->log_dt > 0 ? (int64_t)llround(o->log_dt / sim->h) : 1;
    int64_t prtk = o->print_dt > 0 ? (int64_t)llround(o->print_dt / sim->h) : 1;
    if (logk < 1) logk = 1;
    if (prtk < 1) prtk = 1;
    if (!rc) {
        char *hb = malloc(1 << 16);
        int hn = hb ? outputs_header(&c, hb, 1 << 16) : -1;
        rc = hn < 0 ? -1 : gms_io_text(c.io, c.ch_outputs, hb, (size_t)hn);
        free(hb);
    }
    if (!rc) rc = sample(&c);
    if (!rc) rc = print_all(&c);
    if (rc) {
        snprintf(res->msg, sizeof res->msg, "%s", gms_io_error(c.io));
        res->status = GMS_EIO;
    }
    double w0 = wall_now(), wlast = w0;
    int64_t step0 = sim->step;
    while (!res->status && sim->step < nstop) {
        int src = gms_sim_step(sim);
        if (src) {
            snprintf(res->msg, sizeof res->msg, "%s", gms_sim_error(sim));
            res->status = src == GMS_EINPUT ? GMS_ERUN : src;
            break;
        }
        int last = sim->step == nstop || sim->stop_requested || (o->interrupt && *o->interrupt);
        if ((sim->step % logk == 0 || last) && sample(&c)) {
            snprintf(res->msg, sizeof res->msg, "%s", gms_io_error(c.io));
            res->status = GMS_EIO;
            break;
        }
        if ((sim->step % prtk == 0 || last) && print_all(&c)) {
            snprintf(res->msg, sizeof res->msg, "%s", gms_io_error(c.io));
            res->status = GMS_EIO;
            break;
        }
        if (o->interrupt && *o->interrupt) {
            res->signal = (int)*o->interrupt;
            break;
        }
        if (sim->stop_requested) break;
        if (o->progress && (sim->step & 255) == 0) {
            double w = wall_now();
            if (w - wlast >= 0.25) {
                wlast = w;
                double el = gms_sim_time(sim) - sim->t0;
                o->progress(o->progress_ctx, gms_sim_time(sim), nstop > 0 ? (double)sim->step / (double)nstop : 1,
                            w > w0 ? el / (w - w0) : 0);
            }
        }
    }
    res->wall = wall_now() - w0;
    res->steps = sim->step - step0;
    res->t_end = gms_sim_time(sim);
    if (res->status == GMS_ERUN) {
        char msg[1200];
        int k = snprintf(msg, sizeof msg, "%.6f run-time fault: %s\n", res->t_end, res->msg);
        gms_io_text(c.io, c.ch_events, msg, (size_t)k < sizeof msg ? (size_t)k : sizeof msg - 1);
    }
    gms_sim_set_log(sim, old_log, old_ctx);
    char iomsg[512] = "";
    if (gms_io_close(c.io, iomsg, sizeof iomsg) && !res->status) {
        res->status = GMS_EIO;
        snprintf(res->msg, sizeof res->msg, "output could not be written completely: %s", iomsg);
    }
    free(c.pbuf);
    return res->status;
}
