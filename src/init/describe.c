/* `gms check`: print the configuration a scenario builds: frames, each
 * transform with its class and how it is computed, the body tree,
 * components, model instances, events. */
#include "gms/init.h"
#include "internal.h"
#include <string.h>

static int public_class(int cls)
{
    return (cls == GMS_XF_USING || cls == GMS_XF_INVERSE || cls == GMS_XF_CHAIN) ? 5 : cls;
}

static void tree(gms_sim *sim, FILE *o, int b, const char *indent, int last)
{
    const gms_body_rec *br = &sim->body[b];
    fprintf(o, "%s%s\"%s\"", indent, last ? "`-- " : "|-- ", gms_body_name(sim, b));
    const char *sep = ": ";
    if (br->tframe >= 0) {
        fprintf(o, "%stranslation in \"%s\" (%s)", sep, gms_frame_name(sim, br->tframe), gms_integ_name(br->tmethod));
        sep = "; ";
    }
    if (br->rframe >= 0) {
        fprintf(o, "%srotation \"%s\" (%s) from \"%s\" (quaternion %s)", sep, gms_frame_name(sim, br->rframe),
                gms_integ_name(br->wmethod), gms_frame_name(sim, br->qframe), gms_integ_name(br->qmethod));
        sep = "; ";
    }
    if (br->tframe < 0 && br->rframe < 0) fprintf(o, "%sno propagated state", sep);
    if (br->mass > 0) fprintf(o, "; mass %.9g", br->mass);
    else if (br->tframe >= 0 || br->rframe >= 0) fprintf(o, "; particle dynamics (no mass)");
    fputc('\n', o);
    char sub[1024];
    snprintf(sub, sizeof sub, "%s%s", indent, last ? "    " : "|   ");
    for (int c = br->child; c >= 0; c = sim->body[c].sibling) tree(sim, o, c, sub, sim->body[c].sibling < 0);
}

static const char *type_word(int t)
{
    return t == GMS_COMP_MASS ? "mass" : t == GMS_COMP_FORCE ? "force" : "moment";
}

void gms_scenario_describe(gms_scenario *sc, FILE *o)
{
    gms_sim *sim = gms_scenario_sim(sc);
    const gms_params *p = gms_scenario_params(sc);
    fprintf(o, "scenario \"%s\"\n", p->title);
    fprintf(o, "units: %s\n", sim->units == GMS_UNITS_SI ? "SI (m, kg, s, N, rad)" : "English (ft, slug, s, lbf, rad)");
    fprintf(o, "time: TimeIC %.15g s, step %.15g s, stop %.15g s (duration %.15g s, %lld steps), ", p->t0, p->h,
            p->tstop, p->tstop - p->t0, (long long)p->nsteps);
    /* an interval longer than the run: only the samples at the start and the end */
    if (p->log_every == INT64_MAX) fprintf(o, "states at the start and the end only, ");
    else fprintf(o, "states every %g s, ", p->log_dt);
    if (p->print_every == INT64_MAX) fprintf(o, "print at the start and the end only\n");
    else fprintf(o, "print every %g s\n", p->print_dt);
    if (sim->grav_on)
        fprintf(o, "gravity: Earth, point mass%s (degree %d), mu = %.11g, radius = %.12g\n",
                sim->grav_degree >= 2 ? " + zonal terms" : "", sim->grav_degree, sim->grav_mu, sim->grav_re);
    else
        fprintf(o, "gravity: off\n");
    if (sim->default_geo)
        fprintf(o, "note: nothing relates \"geographic\" to \"inertial\": the default Earth rotation about z "
                   "(7.2921151467e-5 rad/s, zero angle at TimeIC) is used\n");

    fprintf(o, "\nframes (%d):\n", gms_frame_count(sim));
    for (int f = 0; f < gms_frame_count(sim); f++) {
        fprintf(o, "  \"%s\"", gms_frame_name(sim, f));
        if (f < 2) fprintf(o, " (predefined)");
        if (sim->frame[f].body >= 0) fprintf(o, " -- rotational frame of body \"%s\"", gms_body_name(sim, sim->frame[f].body));
        fputc('\n', o);
    }
    int ndecl = 0;
    for (int i = 0; i < sim->nxf; i++)
        if (sim->xf[i].name >= 0) ndecl++;
    fprintf(o, "\ntransforms (%d declared):\n", ndecl);
    char buf[1024];
    for (int i = 0; i < sim->nxf; i++) {
        if (sim->xf[i].name < 0) continue;
        gms_xform_describe(sim, i, buf, sizeof buf);
        fprintf(o, "  \"%s\" To \"%s\" From \"%s\": class %d, %s\n", gms_xform_name(sim, i),
                gms_frame_name(sim, sim->xf[i].to), gms_frame_name(sim, sim->xf[i].from),
                public_class(sim->xf[i].cls), buf);
    }
    int ngen = 0;
    for (int i = 0; i < sim->nxf; i++)
        if (sim->xf[i].name < 0 && sim->xf[i].to >= 0) ngen++;
    if (ngen) {
        fprintf(o, "  generated (%d):\n", ngen);
        for (int i = 0; i < sim->nxf; i++) {
            if (sim->xf[i].name >= 0 || sim->xf[i].to < 0) continue;
            gms_xform_describe(sim, i, buf, sizeof buf);
            const char *what = sim->xf[i].cls == GMS_XF_INVERSE ? "inverse" : sim->xf[i].cls == GMS_XF_CHAIN ? "chain" : "";
            fprintf(o, "    To \"%s\" From \"%s\": class %d%s%s, %s\n", gms_frame_name(sim, sim->xf[i].to),
                    gms_frame_name(sim, sim->xf[i].from), public_class(sim->xf[i].cls), *what ? " " : "", what, buf);
        }
    }

    fprintf(o, "\nbodies (%d):\n  Root\n", gms_body_count(sim));
    for (int c = sim->root_child; c >= 0; c = sim->body[c].sibling) tree(sim, o, c, "  ", sim->body[c].sibling < 0);

    int any = 0;
    for (int b = 0; b < sim->nbody; b++) {
        const gms_body_rec *br = &sim->body[b];
        int roots[3] = {br->mprop, br->fvect, br->mvect};
        for (int k = 0; k < 3; k++) {
            if (roots[k] < 0) continue;
            if (!any) fprintf(o, "\ncomponents:\n");
            any = 1;
            const gms_comp_rec *r = &sim->comp[roots[k]];
            fprintf(o, "  \"%s\": %s summation \"%s\" in \"%s\"", gms_body_name(sim, b), type_word(r->type),
                    gms_comp_name(sim, roots[k]), gms_frame_name(sim, r->frame));
            if (k == 0)
                fprintf(o, ": total mass %.9g, CG (%.9g, %.9g, %.9g) in \"%s\"", br->mass, br->cg[0], br->cg[1],
                        br->cg[2], gms_frame_name(sim, r->cg_frame));
            fputc('\n', o);
            int n = 0;
            for (int c = r->next; c >= 0; c = sim->comp[c].next) n++;
            if (!n) fprintf(o, "    (no components: the summation element is a constant)\n");
            for (int c = r->next; c >= 0; c = sim->comp[c].next) {
                const gms_comp_rec *cc = &sim->comp[c];
                if (cc->type == GMS_COMP_MASS)
                    fprintf(o, "    mass \"%s\" in \"%s\": %.9g, CG (%.9g, %.9g, %.9g) in \"%s\", inertia (%.9g, %.9g, "
                               "%.9g, %.9g, %.9g, %.9g)\n",
                            gms_comp_name(sim, c), gms_frame_name(sim, cc->frame), cc->m, cc->cg[0], cc->cg[1],
                            cc->cg[2], gms_frame_name(sim, cc->cg_frame), cc->J[0], cc->J[1], cc->J[2], cc->J[3],
                            cc->J[4], cc->J[5]);
                else if (n <= 12 || c == r->next)
                    fprintf(o, "    %s \"%s\" in \"%s\"%s\n", type_word(cc->type), gms_comp_name(sim, c),
                            gms_frame_name(sim, cc->frame), cc->has_point ? " with point of application" : "");
            }
            if (n > 12 && sim->comp[r->next].type != GMS_COMP_MASS)
                fprintf(o, "    ... %d %s components in all\n", n, type_word(r->type));
        }
    }

    fprintf(o, "\nmodels (%d):\n", gms_model_count(sim));
    static const char *const kinds[] = {"environment", "sensor", "controller"};
    for (int i = 0; i < gms_model_count(sim); i++) {
        gms_model *m = gms_model_get(sim, i);
        const gms_model_class *c = gms_model_class_of(m);
        fprintf(o, "  \"%s\": %s (%s)", gms_model_name(m), c->keyword, kinds[c->kind]);
        if (m->every > 1) fprintf(o, ", every %d cycles", m->every);
        if (c->summary) fprintf(o, " -- %s", c->summary);
        fputc('\n', o);
    }
    if (gms_event_count(sim)) {
        fprintf(o, "\nevents (%d):\n", gms_event_count(sim));
        static const char *const acts[] = {"", "switch methods", "attach", "detach", "set parameter", "print", "stop"};
        for (int i = 0; i < gms_event_count(sim); i++) {
            const gms_event *e = gms_event_get(sim, i);
            if (e->kind == GMS_EVENT_AT)
                fprintf(o, "  at t = %.17g (step %lld): %s", e->time, (long long)e->step, acts[e->action.type]);
            else
                fprintf(o, "  when the condition of %s becomes true: %s", e->label, acts[e->action.type]);
            if (e->action.body >= 0) fprintf(o, " \"%s\"", gms_body_name(sim, e->action.body));
            if (e->action.body2 >= 0) fprintf(o, " to \"%s\"", gms_body_name(sim, e->action.body2));
            if (e->action.model >= 0) fprintf(o, " \"%s\" %s = %g", gms_model_name(sim->model[e->action.model]),
                                              e->action.key, e->action.value);
            if (e->action.text[0]) fprintf(o, " \"%s\"", e->action.text);
            fputc('\n', o);
        }
    }
}
