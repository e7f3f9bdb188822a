/* Free bodies and the body hierarchy (paper, sections 3 and 4).
 *
 * The hierarchy is a binary tree: each body links its first child and its
 * next sibling.  Propagation visits children before their parent; the
 * visiting order is flattened into sim->order whenever the tree changes, so
 * the step loop walks an array. */
#include "internal.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int valid_body(const gms_sim *sim, int b) { return b >= 0 && b < sim->nbody; }

#define BAD_BODY(sim, b) gms_err_(sim, GMS_EINPUT, "bad body id %d", b)

int gms_body_add(gms_sim *sim, const char *name, int parent)
{
    if (!name || !*name) return gms_err_(sim, GMS_EINPUT, "empty body name");
    if (strlen(name) >= GMS_NAME_MAX) return gms_err_(sim, GMS_EINPUT, "body name too long");
    if (parent != GMS_ROOT && !valid_body(sim, parent)) return BAD_BODY(sim, parent);
    if (sim->nbody >= sim->max_bodies)
        return gms_err_(sim, GMS_EINPUT, "too many bodies (the limit is %d)", sim->max_bodies);
    int id = gms_names_add(&sim->body_names, name);
    if (id == -2) return gms_err_(sim, GMS_EINPUT, "body \"%s\" is already defined", name);
    if (id < 0) return gms_err_(sim, GMS_ENOMEM, "out of memory");
    gms_body_rec *b = gms_grow_(sim->body, &sim->body_cap, id + 1, sizeof *b);
    if (!b) return gms_err_(sim, GMS_ENOMEM, "out of memory");
    sim->body = b;
    sim->nbody = id + 1;
    gms_body_rec *r = &sim->body[id];
    memset(r, 0, sizeof *r);
    r->parent = GMS_ROOT;
    r->child = r->sibling = r->last_child = -1;
    r->tframe = r->rframe = r->qframe = -1;
    r->tmethod = r->wmethod = r->qmethod = GMS_INTEG_RECTANGULAR;
    r->tslot = r->rslot = -1;
    r->init_frame = -1;
    r->mprop = r->fvect = r->mvect = -1;
    r->cg_frame = -1;
    r->xf_att = r->xf_cgx = r->xf_grav = r->xf_force = r->xf_mom = r->xf_fmom = -1;
    r->xf_tq = r->xf_cgr = r->xf_fs = r->xf_rf = -1;
    r->composite = -1;
    r->q0[0] = 1;
    gms_m3_identity(r->J);
    gms_m3_identity(r->Jinv);
    r->parent = -2;   /* not linked yet */
    return gms_body_relink(sim, id, parent) ? -1 : id;
}

int gms_body_find(const gms_sim *sim, const char *name) { return gms_names_find(&sim->body_names, name); }
int gms_body_count(const gms_sim *sim) { return sim->nbody; }
const char *gms_body_name(const gms_sim *sim, int b)
{
    return valid_body(sim, b) ? sim->body_names.name[b] : "(root)";
}
int gms_body_parent(const gms_sim *sim, int b) { return valid_body(sim, b) ? sim->body[b].parent : -1; }
int gms_body_first_child(const gms_sim *sim, int b)
{
    if (b == GMS_ROOT) return sim->root_child;
    return valid_body(sim, b) ? sim->body[b].child : -1;
}
int gms_body_next_sibling(const gms_sim *sim, int b) { return valid_body(sim, b) ? sim->body[b].sibling : -1; }

static void unlink_body(gms_sim *sim, int b)
{
    gms_body_rec *r = &sim->body[b];
    if (r->parent == -2) return;
    int *head = r->parent == GMS_ROOT ? &sim->root_child : &sim->body[r->parent].child;
    int *last = r->parent == GMS_ROOT ? &sim->root_last : &sim->body[r->parent].last_child;
    int prev = -1;
    for (int c = *head; c >= 0; prev = c, c = sim->body[c].sibling) {
        if (c != b) continue;
        if (prev < 0) *head = r->sibling;
        else sim->body[prev].sibling = r->sibling;
        if (*last == b) *last = prev;
        break;
    }
    r->sibling = -1;
    r->parent = -2;
}

int gms_body_relink(gms_sim *sim, int b, int parent)
{
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    if (parent != GMS_ROOT && !valid_body(sim, parent)) return BAD_BODY(sim, parent);
    /* refuse cycles: walk up from the new parent */
    for (int a = parent, n = 0; a != GMS_ROOT && a != -2; a = sim->body[a].parent, n++) {
        if (a == b || n > sim->nbody)
            return gms_err_(sim, GMS_EINPUT, "body \"%s\" would become its own ancestor",
                            gms_body_name(sim, b));
    }
    unlink_body(sim, b);
    gms_body_rec *r = &sim->body[b];
    r->parent = parent;
    /* siblings in declaration order: append at the end */
    int *head = parent == GMS_ROOT ? &sim->root_child : &sim->body[parent].child;
    int *last = parent == GMS_ROOT ? &sim->root_last : &sim->body[parent].last_child;
    if (*last >= 0) sim->body[*last].sibling = b;
    else *head = b;
    *last = b;
    sim->order_dirty = 1;
    return 0;
}

/* Flatten the traversal: recursively down to a body with no children,
 * update it, then its siblings (each after its own children), then back up
 * to the parent.  Iterative, so deep trees cannot overflow the stack. */
void gms_body_order_(gms_sim *sim)
{
    int n = 0;
    int b = sim->root_child;
    if (!sim->order) return;
    while (b >= 0) {
        /* descend to the deepest first child */
        while (sim->body[b].child >= 0) b = sim->body[b].child;
        /* emit b; then go to its sibling subtree, or climb */
        for (;;) {
            sim->order[n++] = b;
            if (sim->body[b].sibling >= 0) {
                b = sim->body[b].sibling;
                break;
            }
            b = sim->body[b].parent;
            if (b < 0) {
                b = -1;
                break;
            }
        }
    }
    sim->norder = n;
    sim->order_dirty = 0;
}

/* ------------------------------------------------------- configuration */
static int check_method(gms_sim *sim, int m)
{
    if (m < 0 || m >= GMS_INTEG_COUNT) return gms_err_(sim, GMS_EINPUT, "unknown integration method %d", m);
    return 0;
}

#define CFG_ONLY(sim)                                                                  \
    do {                                                                               \
        if ((sim)->linked) return gms_err_(sim, GMS_EINPUT, "configuration is fixed after link"); \
    } while (0)

int gms_body_set_tstate(gms_sim *sim, int b, int frame, int method)
{
    CFG_ONLY(sim);
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    if (frame >= gms_frame_count(sim)) return gms_err_(sim, GMS_EINPUT, "bad frame id %d", frame);
    if (frame >= 0 && check_method(sim, method)) return GMS_EINPUT;
    sim->body[b].tframe = frame < 0 ? -1 : frame;
    sim->body[b].tmethod = method;
    return 0;
}

int gms_body_set_rstate(gms_sim *sim, int b, int frame, int wmethod)
{
    CFG_ONLY(sim);
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    if (frame >= gms_frame_count(sim)) return gms_err_(sim, GMS_EINPUT, "bad frame id %d", frame);
    if (frame >= 0 && check_method(sim, wmethod)) return GMS_EINPUT;
    if (frame == GMS_FRAME_INERTIAL)
        return gms_err_(sim, GMS_EINPUT, "the \"inertial\" frame cannot be a body's rotational frame");
    sim->body[b].rframe = frame < 0 ? -1 : frame;
    sim->body[b].wmethod = wmethod;
    return 0;
}

int gms_body_set_quat(gms_sim *sim, int b, int frame, int qmethod)
{
    CFG_ONLY(sim);
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    if (frame < 0 || frame >= gms_frame_count(sim)) return gms_err_(sim, GMS_EINPUT, "bad frame id %d", frame);
    if (check_method(sim, qmethod)) return GMS_EINPUT;
    sim->body[b].qframe = frame;
    sim->body[b].qmethod = qmethod;
    return 0;
}

int gms_body_set_init_frame(gms_sim *sim, int b, int frame)
{
    CFG_ONLY(sim);
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    if (frame >= gms_frame_count(sim)) return gms_err_(sim, GMS_EINPUT, "bad frame id %d", frame);
    sim->body[b].init_frame = frame;
    return 0;
}

static int finite3(const double *v) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

int gms_body_set_pos(gms_sim *sim, int b, const double r[3])
{
    CFG_ONLY(sim);
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    if (!finite3(r)) return gms_err_(sim, GMS_EINPUT, "non-finite position");
    gms_v3_copy(sim->body[b].pos0, r);
    sim->body[b].has_pos = 1;
    return 0;
}

int gms_body_set_vel(gms_sim *sim, int b, const double v[3])
{
    CFG_ONLY(sim);
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    if (!finite3(v)) return gms_err_(sim, GMS_EINPUT, "non-finite velocity");
    gms_v3_copy(sim->body[b].vel0, v);
    sim->body[b].has_vel = 1;
    return 0;
}

int gms_body_set_angvel(gms_sim *sim, int b, const double w[3])
{
    CFG_ONLY(sim);
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    if (!finite3(w)) return gms_err_(sim, GMS_EINPUT, "non-finite angular velocity");
    gms_v3_copy(sim->body[b].w0, w);
    sim->body[b].has_w = 1;
    return 0;
}

int gms_body_set_euler(gms_sim *sim, int b, const gms_euler_seq *seq, const double ang[3])
{
    CFG_ONLY(sim);
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    if (!finite3(ang)) return gms_err_(sim, GMS_EINPUT, "non-finite Euler angles");
    sim->body[b].seq = *seq;
    gms_v3_copy(sim->body[b].euler0, ang);
    sim->body[b].has_att = 1;
    sim->body[b].att_is_q = 0;
    return 0;
}

int gms_body_set_quat_ic(gms_sim *sim, int b, const double q[4])
{
    CFG_ONLY(sim);
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    double n = gms_q_norm(q);
    if (!isfinite(n) || n < 1e-12) return gms_err_(sim, GMS_EINPUT, "quaternion must be non-zero");
    gms_q_normalize(sim->body[b].q0, q);
    sim->body[b].has_att = 1;
    sim->body[b].att_is_q = 1;
    return 0;
}

int gms_body_set_methods(gms_sim *sim, int b, int tm, int wm, int qm)
{
    if (!valid_body(sim, b)) return BAD_BODY(sim, b);
    gms_body_rec *r = &sim->body[b];
    if (tm >= 0 && check_method(sim, tm)) return GMS_EINPUT;
    if (wm >= 0 && check_method(sim, wm)) return GMS_EINPUT;
    if (qm >= 0 && check_method(sim, qm)) return GMS_EINPUT;
    if (tm >= 0) r->tmethod = tm;
    if (wm >= 0) r->wmethod = wm;
    if (qm >= 0) r->qmethod = qm;
    if (r->composite >= 0) {
        gms_composite *c = &sim->comps[r->composite];
        if (tm >= 0) c->tmethod = tm;
        if (wm >= 0) c->wmethod = wm;
        if (qm >= 0) c->qmethod = qm;
    }
    sim->order_dirty = 1;   /* run grouping depends on methods */
    return 0;
}

void gms_body_methods(const gms_sim *sim, int b, int *tm, int *wm, int *qm)
{
    const gms_body_rec *r = &sim->body[b];
    if (tm) *tm = r->tframe >= 0 ? r->tmethod : -1;
    if (wm) *wm = r->rframe >= 0 ? r->wmethod : -1;
    if (qm) *qm = r->rframe >= 0 ? r->qmethod : -1;
}

int gms_body_tframe(const gms_sim *sim, int b) { return valid_body(sim, b) ? sim->body[b].tframe : -1; }
int gms_body_rframe(const gms_sim *sim, int b) { return valid_body(sim, b) ? sim->body[b].rframe : -1; }
int gms_body_qframe(const gms_sim *sim, int b) { return valid_body(sim, b) ? sim->body[b].qframe : -1; }

int gms_body_state(const gms_sim *sim, int b, gms_state *st)
{
    if (!valid_body(sim, b)) return 0;
    const gms_body_rec *r = &sim->body[b];
    int valid = 0;
    if (r->tslot >= 0 && sim->tring[0]) {
        const double *s = sim->tring[0] + (size_t)r->tslot * GMS_TS;
        gms_v3_copy(st->r, s);
        gms_v3_copy(st->v, s + 3);
        valid |= 1;
    }
    if (r->rslot >= 0 && sim->rring[0]) {
        const double *s = sim->rring[0] + (size_t)r->rslot * GMS_RS;
        gms_q_canonical(st->q, s);
        gms_v3_copy(st->w, s + 4);
        valid |= 2;
    }
    return valid;
}

int gms_body_mass(const gms_sim *sim, int b, double *m, double cg[3], double J[9])
{
    if (!valid_body(sim, b)) return -1;
    const gms_body_rec *r = &sim->body[b];
    if (m) *m = r->mass;
    if (cg) gms_v3_copy(cg, r->cg);
    if (J) gms_m3_copy(J, r->J);
    return 0;
}

int gms_body_cg_frame(const gms_sim *sim, int b)
{
    if (!valid_body(sim, b) || sim->body[b].mprop < 0) return -1;
    const gms_comp_rec *root = &sim->comp[sim->body[b].mprop];
    if (root->cg_frame >= 0) return root->cg_frame;
    return root->next >= 0 ? sim->comp[root->next].cg_frame : root->frame;
}

int gms_body_force(const gms_sim *sim, int b, double f[3], double mom[3])
{
    if (!valid_body(sim, b)) return -1;
    if (f) gms_v3_copy(f, sim->body[b].F);
    if (mom) gms_v3_copy(mom, sim->body[b].Mo);
    return 0;
}

void gms_body_free_(gms_sim *sim)
{
    for (int i = 0; i < sim->nbody; i++) free(sim->body[i].stage_models);
    free(sim->body);
    free(sim->order);
    free(sim->comps);
    sim->body = NULL;
    sim->order = NULL;
    sim->comps = NULL;
}

/* Class-2 transform from a state: rotation of Q_FR, rate w, and the CG
 * position (and velocity) in R when the body has a translational state. */
void gms_body_push_attitude_(gms_sim *sim, int b, const double *ts, const double *rs, double t)
{
    gms_body_rec *r = &sim->body[b];
    if (r->xf_att < 0 || !rs) return;
    gms_xf v;
    gms_q_to_m3(v.M, rs);
    gms_v3_copy(v.w, rs + 4);
    memset(v.d, 0, sizeof v.d);
    memset(v.dd, 0, sizeof v.dd);
    if (ts) {
        if (r->xf_tq >= 0) {
            /* Tstate and Quat frames are related by constants; the relation
             * may be a generated inverse or chain, whose stored value is only
             * current once evaluated */
            const gms_xf *c = gms_xform_eval(sim, r->xf_tq, t);
            if (!c) c = &sim->xf[r->xf_tq].v;
            gms_xf_point(c, ts, v.d);
            gms_xf_vector(c, ts + 3, v.dd);
        } else {
            gms_v3_copy(v.d, ts);
            gms_v3_copy(v.dd, ts + 3);
        }
    }
    gms_xform_set_value_(sim, r->xf_att, &v, t);
}
