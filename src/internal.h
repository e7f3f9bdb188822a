/* Internal structures of the simulation object.  Not installed.
 *
 * Layout: configuration (cold) lives in arrays of small structs indexed by
 * id; hot state lives in contiguous arrays indexed by translational or
 * rotational slot, one array per ring position ("a circular queue of
 * pointers to these multiple states", paper section 4). */
#ifndef GMS_INTERNAL_H
#define GMS_INTERNAL_H
#include "gms/gms.h"
#include <stdarg.h>

#define GMS_NAME_MAX   256
#define GMS_RING       8      /* retained states: current + 7 previous */
#define GMS_COWELL_K   6      /* points used by the Cowell predictor/corrector */
#define GMS_XF_DEPTH   64     /* bound on transform composition depth */
#define GMS_CHAIN_MAX  32     /* bound on automatic chain length */
#define GMS_ZONAL_MAX  8

/* sizes of one ring entry */
#define GMS_TS 9   /* r[3] v[3] a[3] */
#define GMS_RS 14  /* q[4] w[3] qd[4] wd[3] */

/* ---- a name table: strings -> ids, open addressing ---- */
typedef struct gms_names {
    char **name;      /* [n] */
    int n, cap;
    int *hash;        /* [hcap] id+1, 0 empty */
    int hcap;
} gms_names;
int  gms_names_add(gms_names *t, const char *s);   /* id or <0 (dup: -2) */
int  gms_names_find(const gms_names *t, const char *s);
void gms_names_free(gms_names *t);

typedef struct gms_frame_rec {
    int body;        /* body whose Rstate frame this is, or -1 */
} gms_frame_rec;

typedef struct gms_xform_rec {
    int name;             /* index in sim->xf_names, -1 for generated */
    int to, from;
    int cls;
    int body;             /* class 2 and 3: the bound body */
    int model;            /* class 4 */
    int ncomp;
    int comp[GMS_CHAIN_MAX];
    unsigned char inv[GMS_CHAIN_MAX];
    int depth;            /* composition depth (derived) */
    gms_xf v;             /* value at time tag t */
    double t;
    uint64_t stamp;       /* bumped whenever a primitive value changes */
    uint64_t dep;         /* derived: dependency stamp of the cached value */
    int bound;            /* has a value (primitive) */
    gms_xf scratch;       /* extrapolated value handed out by eval */
    double scratch_t;     /* time and stamp the scratch value is for */
    uint64_t scratch_stamp;
    double corrected;     /* size of the nearest-rotation correction */
    int auto_chain;       /* composed automatically (no Construct) */
} gms_xform_rec;

typedef struct gms_comp_rec {
    int type, name, frame;
    int next;             /* next in chain, -1 end */
    int root;             /* chain root this is linked under, -1 if unlinked */
    int is_root, body;    /* summation element of body */
    int in_use;
    /* mass */
    double m, cg[3], J[6];
    int cg_frame;
    /* force / moment */
    double v[3], p[3];
    int has_point;
    /* cached transform ids (link time, or at first link) */
    int xf_axes;          /* root frame <- this frame */
    int xf_cg;            /* root's CG frame <- this CG frame */
    int xf_pt;            /* Rstate frame <- this frame (points of application) */
} gms_comp_rec;

typedef struct gms_body_rec {
    int parent, child, sibling, last_child;
    int tframe, tmethod;
    int rframe, wmethod, qframe, qmethod;
    int tslot, rslot;      /* indices into the hot arrays, -1 bypassed */
    /* initial conditions */
    int init_frame;
    double pos0[3], vel0[3], w0[3], q0[4];
    int has_pos, has_vel, has_w, has_att, att_is_q;
    gms_euler_seq seq;
    double euler0[3];
    /* components */
    int mprop, fvect, mvect;
    double mass, cg[3], J[9], Jinv[9];   /* totals, summation axes */
    double Jr[9], Jrinv[9];              /* inertia in Rstate axes */
    double cg_r[3];                      /* CG in Rstate coordinates */
    int cg_frame;                        /* frame of the CG (structural) */
    double F[3], Mo[3];                  /* totals in Fvect / Mvect frames */
    /* transform handles resolved at link */
    int xf_att;       /* class-2 transform To rframe From qframe (bound) */
    int xf_cgx;       /* class-3 transform carrying this body's CG */
    int xf_grav;      /* geographic <- tframe */
    int xf_force;     /* tframe <- Fvect frame (via the attitude) */
    int xf_mom;       /* rframe <- Mvect frame */
    int xf_fmom;      /* rframe <- Fvect frame (induced moments) */
    int xf_tq;        /* qframe <- tframe (CG position for class 2) */
    int xf_cgr;       /* rframe <- cg frame (CG point in body axes) */
    int xf_fs;        /* Mprop frame <- CG frame (rotation for offsets) */
    int xf_rf;        /* rframe <- Mprop frame (inertia into body axes) */
    /* environment models with a stage function bound to this body */
    int nstage, *stage_models;
    /* composite membership */
    int composite;    /* composite index or -1 */
    int fast;         /* particle fast path */
    int64_t hist_base; /* step of the oldest valid ring entry */
    int mass_const;    /* mass chain's transforms are all constant */
    uint64_t mass_seen; /* sim->mass_version at the last summation */
} gms_body_rec;

/* A docked stack: hidden state propagated for all its members. */
#define GMS_COMPOSITE_MEMBERS 8
typedef struct gms_composite {
    int in_use;
    int n, member[GMS_COMPOSITE_MEMBERS];    /* member[0] is the base */
    int parent0[GMS_COMPOSITE_MEMBERS];      /* parent before attaching */
    double rho[GMS_COMPOSITE_MEMBERS][3];    /* member CG in composite axes */
    double qrel[GMS_COMPOSITE_MEMBERS][4];   /* Q_member,composite */
    int lead, carrier;
    int tslot, rslot;
    int tmethod, wmethod, qmethod;
    double mass, J[9], Jinv[9];
    int rot_massive;
    int64_t hist_base;
} gms_composite;

struct gms_model {
    const gms_model_class *cls;
    gms_sim *sim;
    int id, name;
    int every;
    int nbody, body[4];
    uint64_t rng[4];
    void *data;
};

/* method table (src/integ) */
typedef struct gms_method_desc {
    const char *name;
    int order;
    int stages;       /* bitmask of canonical stages S0..S3 */
    int multistep;    /* history points needed */
} gms_method_desc;
extern const gms_method_desc gms_methods_[GMS_INTEG_COUNT];

typedef struct gms_prun {
    int fast, body, slot0, n, tmethod, xf_grav;
    int64_t hist_ready;
} gms_prun;

struct gms_sim {
    char err[1024];
    gms_loc err_loc;
    int err_has_loc;
    int units;
    int max_bodies, max_frames;
    double t0, h;
    int64_t step;
    int linked;
    int paper_start;
    uint64_t clock;           /* transform stamp source */
    uint64_t mass_version;    /* bumped by every mass component change */

    gms_names frame_names, xf_names, body_names, comp_names, model_names;
    gms_frame_rec *frame;     /* [nframe] */
    int frame_cap;

    gms_xform_rec *xf;        /* [nxf] */
    int nxf, xf_cap;
    int *xf_index;            /* hash (to,from) -> id+1, [xf_hcap] */
    int xf_hcap;
    int xf_ident;             /* the identity, made on demand */
    int default_geo;          /* geographic made by default (check says so) */

    gms_body_rec *body;       /* [nbody] */
    int nbody, body_cap;
    int root_child, root_last;

    gms_comp_rec *comp;
    int ncomp, comp_cap, comp_free;

    /* hot state: ring[k] points at slot arrays; ring[0] is current */
    int ntslot, nrslot, tslot_cap, rslot_cap;
    double *tring[GMS_RING];  /* [tslot_cap * GMS_TS] each */
    double *rring[GMS_RING];  /* [rslot_cap * GMS_RS] each */
    int *tslot_owner, *rslot_owner;     /* body index, or -(composite+2) */
    /* propagation order (children before parent) */
    int *order, norder;
    gms_prun *runs;
    int nrun;
    int *mass_body, nmass;   /* bodies with a mass summation */
    int order_dirty;

    gms_composite *comps;
    int ncompo_cap;

    /* gravity */
    int grav_on, grav_degree, grav_user;
    double grav_mu, grav_re, grav_J[GMS_ZONAL_MAX + 1];

    /* models */
    gms_model **model;
    int nmodel, model_cap;

    gms_param_fn param_fn;
    void *param_ctx;


    struct gms_qblock *qblocks;
    double qty_time, qty_elapsed;   /* "sim".time, "sim".elapsed */
    gms_event *events;
    int nevent, event_cap;
    gms_log_fn log_fn;
    void *log_ctx;
    int stop_requested;

    /* scratch buffers for path search (link time) */
    int *bfs_prev, *bfs_queue, *bfs_edge;
};


int  gms_err_(gms_sim *sim, int status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
int  gms_verr_(gms_sim *sim, int status, const char *fmt, va_list ap);
void *gms_grow_(void *p, int *cap, int need, size_t elem);

/* frame/xform internals */
int  gms_xform_init_(gms_sim *sim);
void gms_xform_free_(gms_sim *sim);
int  gms_xform_set_value_(gms_sim *sim, int xf, const gms_xf *v, double t);
int  gms_xform_link_(gms_sim *sim);
int  gms_xform_resolve_using_(gms_sim *sim, int final);
int  gms_xform_resolve_unbound_(gms_sim *sim);

/* bodies */
void gms_body_free_(gms_sim *sim);
int  gms_body_link_(gms_sim *sim);
void gms_body_order_(gms_sim *sim);
void gms_body_push_attitude_(gms_sim *sim, int body, const double *ts, const double *rs, double t);
void gms_body_quantities_(gms_sim *sim);

/* components */
int  gms_comp_link_all_(gms_sim *sim);
int  gms_comp_sum_mass_(gms_sim *sim, int body);
int  gms_comp_sum_forces_(gms_sim *sim, int body, double t, double FT[3], double MR[3]);
void gms_comp_free_all_(gms_sim *sim);

/* propagation */
int  gms_integ_alloc_(gms_sim *sim);
void gms_integ_free_(gms_sim *sim);
int  gms_integ_step_(gms_sim *sim);
typedef int (*gms_deriv_fn)(gms_sim *sim, int id, double t, const double *yT, const double *yR,
                            double *kT, double *kR);
typedef struct gms_prop {
    int tslot, rslot, tmethod, wmethod, qmethod, id;
    int composite;        /* id is a composite (docked stack), not a body */
    gms_deriv_fn deriv;
} gms_prop;
int  gms_integ_advance_(gms_sim *sim, const gms_prop *p, double t, double h, double *outT, double *outR,
                        int use_hist);
int  gms_integ_start_prop_(gms_sim *sim, const gms_prop *p);
int  gms_integ_fault_(gms_sim *sim, double t, int b, const char *what);
int  gms_finite_n_(const double *v, int n);
void gms_gravity_T_(gms_sim *sim, const gms_xf *g, const double r[3], double a[3]);
int  gms_integ_start_(gms_sim *sim, int body);
int  gms_composite_advance_(gms_sim *sim, int body, double t, double h);
static inline int gms_body_hist_(const gms_sim *sim, int b)
{
    int64_t n = sim->step - sim->body[b].hist_base + 1;
    return n > GMS_RING ? GMS_RING : (int)n;
}

int  gms_event_run_(gms_sim *sim);
void gms_quantity_free_(gms_sim *sim);

/* models */
void gms_model_free_all_(gms_sim *sim);
int  gms_model_run_(gms_sim *sim, int kind);

#endif
