/* The transformation processor through the public API: constant transforms
 * on points and vectors, automatic inverses and round trips, Using
 * composites (the section-8 [R:B] from [R:OV] and [B:OV]), automatic chains,
 * the attitude (class-2) transform following the body state (time-tag
 * refresh and extrapolation), velocities into rotating frames (transport
 * theorem, against finite differences), the nearest-rotation correction of
 * the section-8 [I:M50] matrix, and the errors for non-rotations and for
 * composites that refer to each other (conventions.md, Transforms).
 * Reference values are computed here from the conventions' formulas. */
#include "gms/gms.h"
#include "t.h"
#include "tmath.h"

#include <stdlib.h>

static const double PI = 3.14159265358979323846;

/* ---- small helpers, independent of the library ---- */









static double mdet(const double m[9])
{
    return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
           m[2] * (m[3] * m[7] - m[4] * m[6]);
}

/* R3(a3) R2(a2) R1(a1): a general rotation for test data */
static void rot321(double m[9], double a1, double a2, double a3)
{
    double A[9], B[9];
    rot(m, 1, a1);
    rot(A, 2, a2);
    mmul(m, A, m);
    rot(B, 3, a3);
    mmul(m, B, m);
}

/* p_A = M (p_B - d) */
static void ref_point(const double M[9], const double d[3], const double pB[3], double pA[3])
{
    double t[3];
    vsub(t, pB, d);
    mvec(pA, M, t);
}

/* nearest rotation by Higham's Newton iteration X <- (X + X^-T)/2 */
static void ref_polar(double r[9], const double m[9])
{
    double X[9];
    memcpy(X, m, sizeof X);
    for (int it = 0; it < 50; it++) {
        double det = mdet(X), C[9];
        /* cofactor matrix / det = X^-T */
        C[0] = (X[4] * X[8] - X[5] * X[7]) / det;
        C[1] = -(X[3] * X[8] - X[5] * X[6]) / det;
        C[2] = (X[3] * X[7] - X[4] * X[6]) / det;
        C[3] = -(X[1] * X[8] - X[2] * X[7]) / det;
        C[4] = (X[0] * X[8] - X[2] * X[6]) / det;
        C[5] = -(X[0] * X[7] - X[1] * X[6]) / det;
        C[6] = (X[1] * X[5] - X[2] * X[4]) / det;
        C[7] = -(X[0] * X[5] - X[2] * X[3]) / det;
        C[8] = (X[0] * X[4] - X[1] * X[3]) / det;
        double ch = 0;
        for (int i = 0; i < 9; i++) {
            double y = 0.5 * (X[i] + C[i]);
            ch = fmax(ch, fabs(y - X[i]));
            X[i] = y;
        }
        if (ch < 1e-17) break;
    }
    memcpy(r, X, sizeof X);
}

static double orth_error(const double m[9])
{
    double T[9], P[9];
    mtrans(T, m);
    mmul(P, T, m);
    double e = 0;
    for (int i = 0; i < 9; i++) e = fmax(e, fabs(P[i] - (i % 4 == 0 ? 1 : 0)));
    return e;
}

/* copy of an evaluated value (the pointer is valid until the next call) */
static int eval_copy(gms_sim *sim, int x, double t, gms_xf *out)
{
    const gms_xf *v = gms_xform_eval(sim, x, t);
    if (!v) return -1;
    *out = *v;
    return 0;
}

static gms_sim *new_sim(void)
{
    gms_sim *sim = gms_sim_create();
    if (sim) gms_gravity_set(sim, 0, 0, 1.0, 1.0);
    return sim;
}

static const double PTS[4][3] = {{0, 0, 0}, {1, 2, 3}, {-4.5, 0.25, 7}, {1e3, -2e3, 5e2}};

/* ======================================================================== */

static void test_constant(void)
{
    gms_sim *sim = new_sim();
    int A = gms_frame_add(sim, "A"), B = gms_frame_add(sim, "B");
    int x = gms_xform_declare(sim, "[A:B]", A, B);
    double M[9];
    rot321(M, 0.3, -1.2, 2.1);
    const double d[3] = {1.5, -2, 0.75};
    T_OK(x >= 0 && gms_xform_set_constant(sim, x, M, d) == 0);
    T_OK(gms_xform_class(sim, x) == GMS_XF_CONSTANT);
    T_OK(gms_xform_to(sim, x) == A && gms_xform_from(sim, x) == B);
    T_OK(gms_xform_find(sim, "[A:B]") == x);
    T_OK(strcmp(gms_xform_name(sim, x), "[A:B]") == 0);
    /* a second constant for the same pair is refused */
    T_OK(gms_xform_declare(sim, "[A:B] again", A, B) < 0);
    T_OK(gms_xform_set_constant(sim, x, M, d) == 0);   /* idempotent re-set */
    T_OK(gms_xform_declare(sim, "self", A, A) < 0);
    T_OK(gms_sim_link(sim) == 0);
    gms_xf v;
    T_OK(eval_copy(sim, x, 0.0, &v) == 0);
    /* the matrix went through the nearest-rotation check: round-off only */
    T_OK(max_diff(v.M, M, 9) < 1e-15 && max_diff(v.d, d, 3) == 0);
    const double zero[3] = {0, 0, 0};
    T_OK(max_diff(v.w, zero, 3) == 0 && max_diff(v.dd, zero, 3) == 0);
    /* a constant does not change with time */
    gms_xf v2;
    T_OK(eval_copy(sim, x, 1e6, &v2) == 0);
    T_OK(memcmp(&v, &v2, sizeof v) == 0);
    double worst = 0;
    for (int i = 0; i < 4; i++) {
        double pa[3], ra[3], va[3], rv[3], pv[3], vv[3];
        gms_xf_point(&v, PTS[i], pa);
        ref_point(M, d, PTS[i], ra);
        worst = fmax(worst, max_diff(pa, ra, 3) / (1 + vnorm(ra)));
        /* a free vector is only rotated */
        gms_xf_vector(&v, PTS[i], va);
        mvec(rv, M, PTS[i]);
        worst = fmax(worst, max_diff(va, rv, 3) / (1 + vnorm(rv)));
        /* a point moving in B: its velocity is only rotated too */
        gms_xf_point_vel(&v, PTS[i], PTS[(i + 1) % 4], pv, vv);
        mvec(rv, M, PTS[(i + 1) % 4]);
        worst = fmax(worst, max_diff(vv, rv, 3) / (1 + vnorm(rv)));
        worst = fmax(worst, max_diff(pv, ra, 3) / (1 + vnorm(ra)));
    }
    T_CHECK(worst < 1e-15, "constant transform on points and vectors: %.3g", worst);
    /* d is A's origin in B coordinates: it maps to A's zero */
    double o[3];
    gms_xf_point(&v, d, o);
    T_CHECK(vnorm(o) < 1e-15, "A's origin maps to (%g, %g, %g)", o[0], o[1], o[2]);
    gms_sim_destroy(sim);
}

static void test_inverse_roundtrip(void)
{
    gms_sim *sim = new_sim();
    int A = gms_frame_add(sim, "A"), B = gms_frame_add(sim, "B");
    int x = gms_xform_declare(sim, "[A:B]", A, B);
    double M[9];
    rot321(M, -0.8, 0.45, 1.3);
    const double d[3] = {10, -20, 30};
    T_OK(gms_xform_set_constant(sim, x, M, d) == 0);
    T_OK(gms_sim_link(sim) == 0);
    int y = gms_xform_lookup(sim, B, A);
    T_OK(y >= 0 && y != x);
    T_OK(gms_xform_class(sim, y) == GMS_XF_INVERSE);
    T_OK(gms_xform_to(sim, y) == B && gms_xform_from(sim, y) == A);
    T_OK(gms_xform_lookup(sim, B, A) == y);   /* generated once */
    T_OK(gms_xform_lookup(sim, A, B) == x);
    gms_xf v, vi;
    T_OK(eval_copy(sim, x, 0.0, &v) == 0 && eval_copy(sim, y, 0.0, &vi) == 0);
    /* M' = M^T, d' = -M d */
    double Mt[9], md[3];
    mtrans(Mt, M);
    mvec(md, M, d);
    for (int i = 0; i < 3; i++) md[i] = -md[i];
    T_CHECK(max_diff(vi.M, Mt, 9) < 1e-15, "inverse matrix %.3g", max_diff(vi.M, Mt, 9));
    T_CHECK(max_diff(vi.d, md, 3) < 1e-14, "inverse origin %.3g", max_diff(vi.d, md, 3));
    /* the same as gms_xf_inverse */
    gms_xf g;
    gms_xf_inverse(&v, &g);
    T_OK(max_diff(g.M, vi.M, 9) == 0 && max_diff(g.d, vi.d, 3) == 0);
    /* round trips A -> B -> A and B -> A -> B */
    double worst = 0;
    for (int i = 0; i < 4; i++) {
        double pa[3], pb[3], back[3];
        gms_xf_point(&v, PTS[i], pa);
        gms_xf_point(&vi, pa, back);
        worst = fmax(worst, max_diff(back, PTS[i], 3) / (1 + vnorm(PTS[i])));
        gms_xf_point(&vi, PTS[i], pb);
        gms_xf_point(&v, pb, back);
        worst = fmax(worst, max_diff(back, PTS[i], 3) / (1 + vnorm(PTS[i])));
    }
    T_CHECK(worst < 1e-14, "round trip error %.3g", worst);
    /* composing a transform with its inverse is the identity */
    gms_xf c;
    gms_xf_compose(&v, &vi, &c);
    gms_xf id;
    gms_xf_identity(&id);
    T_CHECK(max_diff(c.M, id.M, 9) < 1e-15 && vnorm(c.d) < 1e-13, "x * x^-1: %.3g, %.3g", max_diff(c.M, id.M, 9),
            vnorm(c.d));
    /* identity lookup */
    int e = gms_xform_lookup(sim, A, A);
    T_OK(e >= 0);
    const gms_xf *ev = gms_xform_eval(sim, e, 0.0);
    T_OK(ev && max_diff(ev->M, id.M, 9) == 0 && vnorm(ev->d) == 0);
    gms_sim_destroy(sim);
}

/* Using composites: [R:B] from [R:OV] and [B:OV] (section 8), with [B:OV]
 * the "static" (class 3) transform carrying the Shuttle's CG. */
static void test_using_section8(void)
{
    gms_sim *sim = new_sim();
    int fB = gms_frame_add(sim, "orbiter body"), fOV = gms_frame_add(sim, "orbiter vehicle");
    int fR = gms_frame_add(sim, "rendezvous radar");
    const double psi = 67.0 * PI / 180.0;
    const double Mrov[9] = {-cos(psi), sin(psi), 0, sin(psi), cos(psi), 0, 0, 0, -1};
    const double drov[3] = {565.841 / 12, -134.365 / 12, 443.875 / 12};
    const double Mbov[9] = {-1, 0, 0, 0, 1, 0, 0, 0, -1}, dbov0[3] = {0, 0, 0};
    int xrov = gms_xform_declare(sim, "[R:OV]", fR, fOV);
    T_OK(gms_xform_set_constant(sim, xrov, Mrov, drov) == 0);
    int xbov = gms_xform_declare(sim, "[B:OV]", fB, fOV);
    T_OK(gms_xform_set_cg(sim, xbov, Mbov, dbov0) == 0);
    int xrb = gms_xform_declare(sim, "[R:B]", fR, fB);
    T_OK(gms_xform_set_using(sim, xrb, xrov, xbov) == 0);
    /* the same composite named with its components in the other order */
    int fR2 = gms_frame_add(sim, "radar copy");
    int xr2ov = gms_xform_declare(sim, "[R2:OV]", fR2, fOV);
    T_OK(gms_xform_set_constant(sim, xr2ov, Mrov, drov) == 0);
    int xr2b = gms_xform_declare(sim, "[R2:B]", fR2, fB);
    T_OK(gms_xform_set_using(sim, xr2b, xbov, xr2ov) == 0);
    /* a body whose CG (referenced to the vehicle frame) the class 3 carries */
    int b = gms_body_add(sim, "Shuttle", GMS_ROOT);
    T_OK(gms_body_set_rstate(sim, b, fB, GMS_INTEG_COWELL) == 0);
    T_OK(gms_body_set_quat(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_COWELL) == 0);
    int mp = gms_body_set_mprop(sim, b, "Shuttle Body", fB);
    int mc = gms_comp_alloc(sim, GMS_COMP_MASS, "orbiter", fB);
    const double cg[3] = {92.48, 0, 31.6}, J[6] = {1005670., 7419840., 7760100., -3545., 1030., -260180.};
    T_OK(gms_comp_set_mass(sim, mc, 7000., cg, fOV, J) == 0 && gms_comp_link(sim, mp, mc) == 0);
    T_OK(gms_sim_link(sim) == 0);
    T_OK(gms_xform_class(sim, xrb) == GMS_XF_USING && gms_xform_class(sim, xbov) == GMS_XF_CG);
    gms_xf vrov, vbov, vrb, vr2b;
    T_OK(eval_copy(sim, xrov, 0, &vrov) == 0 && eval_copy(sim, xbov, 0, &vbov) == 0);
    T_OK(eval_copy(sim, xrb, 0, &vrb) == 0 && eval_copy(sim, xr2b, 0, &vr2b) == 0);
    /* the CG was forwarded to [B:OV] */
    T_CHECK(max_diff(vbov.d, cg, 3) < 1e-13, "[B:OV] d = (%g, %g, %g)", vbov.d[0], vbov.d[1], vbov.d[2]);
    /* the radar origin is at d of [R:OV] (conventions.md example) */
    double o[3];
    gms_xf_point(&vrov, drov, o);
    T_OK(vnorm(o) < 1e-14);
    /* explicit product: M_RB = M_ROV M_BOV^T, d_RB = M_BOV (d_ROV - d_BOV) */
    double Mt[9], Mrb[9], t[3], drb[3];
    mtrans(Mt, Mbov);
    mmul(Mrb, Mrov, Mt);
    vsub(t, drov, cg);
    mvec(drb, Mbov, t);
    T_CHECK(max_diff(vrb.M, Mrb, 9) < 1e-15, "[R:B] matrix %.3g", max_diff(vrb.M, Mrb, 9));
    T_CHECK(max_diff(vrb.d, drb, 3) < 1e-13, "[R:B] d (%g, %g, %g) vs (%g, %g, %g)", vrb.d[0], vrb.d[1], vrb.d[2],
            drb[0], drb[1], drb[2]);
    /* M_RB = [[cos psi, sin psi, 0], [-sin psi, cos psi, 0], [0, 0, 1]] = R3(psi) */
    double R3[9];
    rot(R3, 3, psi);
    T_CHECK(max_diff(vrb.M, R3, 9) < 1e-15, "[R:B] is R3(67 deg): %.3g", max_diff(vrb.M, R3, 9));
    T_CHECK(max_diff(vr2b.M, vrb.M, 9) < 1e-15 && max_diff(vr2b.d, vrb.d, 3) < 1e-13,
            "component order changes the composite");
    /* a structural point seen by the radar directly and through the body */
    double worst = 0;
    for (int i = 0; i < 4; i++) {
        double pr[3], pb[3], pr2[3];
        gms_xf_point(&vrov, PTS[i], pr);
        gms_xf_point(&vbov, PTS[i], pb);
        gms_xf_point(&vrb, pb, pr2);
        worst = fmax(worst, max_diff(pr, pr2, 3) / (1 + vnorm(pr)));
    }
    T_CHECK(worst < 1e-15, "radar point via body: %.3g", worst);
    char buf[256];
    gms_xform_describe(sim, xrb, buf, sizeof buf);
    T_CHECK(strstr(buf, "[R:OV]") && strstr(buf, "\"[B:OV]\"^-1"), "describe: %s", buf);
    gms_sim_destroy(sim);
}

/* Using with inverted components on both sides: [C:A] from [A:B] and
 * [B:C] is [B:C]^-1 [A:B]^-1. */
static void test_using_inverses(void)
{
    gms_sim *sim = new_sim();
    int A = gms_frame_add(sim, "A"), B = gms_frame_add(sim, "B"), C = gms_frame_add(sim, "C");
    double M1[9], M2[9];
    rot321(M1, 0.1, 0.2, 0.3);
    rot321(M2, -1.1, 0.7, 2.5);
    const double d1[3] = {1, 2, 3}, d2[3] = {-3, 0.5, 4};
    int xab = gms_xform_declare(sim, "[A:B]", A, B);
    int xbc = gms_xform_declare(sim, "[B:C]", B, C);
    int xca = gms_xform_declare(sim, "[C:A]", C, A);
    int xac = gms_xform_declare(sim, "[A:C]", A, C);
    T_OK(gms_xform_set_constant(sim, xab, M1, d1) == 0 && gms_xform_set_constant(sim, xbc, M2, d2) == 0);
    T_OK(gms_xform_set_using(sim, xca, xab, xbc) == 0);
    T_OK(gms_xform_set_using(sim, xac, xbc, xab) == 0);
    T_OK(gms_sim_link(sim) == 0);
    gms_xf vab, vbc, vca, vac;
    T_OK(eval_copy(sim, xab, 0, &vab) == 0 && eval_copy(sim, xbc, 0, &vbc) == 0);
    T_OK(eval_copy(sim, xca, 0, &vca) == 0 && eval_copy(sim, xac, 0, &vac) == 0);
    double worst = 0;
    for (int i = 0; i < 4; i++) {
        double pb[3], pa[3], pa2[3], back[3];
        /* C -> B -> A explicitly */
        ref_point(M2, d2, PTS[i], pb);
        ref_point(M1, d1, pb, pa);
        gms_xf_point(&vac, PTS[i], pa2);
        worst = fmax(worst, max_diff(pa, pa2, 3) / (1 + vnorm(pa)));
        /* and back with [C:A] */
        gms_xf_point(&vca, pa, back);
        worst = fmax(worst, max_diff(back, PTS[i], 3) / (1 + vnorm(PTS[i])));
    }
    T_CHECK(worst < 1e-14, "Using with inverses: %.3g", worst);
    double P[9];
    mmul(P, M1, M2);
    T_CHECK(max_diff(vac.M, P, 9) < 1e-15, "M_AC = M_AB M_BC: %.3g", max_diff(vac.M, P, 9));
    gms_sim_destroy(sim);
}

/* Automatic chains: a lookup across three transforms, and a declared
 * transform nothing constructs. */
static void test_chain(void)
{
    gms_sim *sim = new_sim();
    int A = gms_frame_add(sim, "A"), B = gms_frame_add(sim, "B"), C = gms_frame_add(sim, "C");
    int D = gms_frame_add(sim, "D"), E = gms_frame_add(sim, "E");
    double M1[9], M2[9], M3[9];
    rot321(M1, 0.5, -0.25, 1.0);
    rot321(M2, 2.0, 0.1, -0.7);
    rot321(M3, -0.3, 1.2, 0.4);
    const double d1[3] = {1, 0, 0}, d2[3] = {0, 2, 0}, d3[3] = {0.5, 0.5, -3};
    int x1 = gms_xform_declare(sim, "[A:B]", A, B);
    int x2 = gms_xform_declare(sim, "[C:B]", C, B);
    int x3 = gms_xform_declare(sim, "[D:C]", D, C);
    T_OK(gms_xform_set_constant(sim, x1, M1, d1) == 0);
    T_OK(gms_xform_set_constant(sim, x2, M2, d2) == 0);
    T_OK(gms_xform_set_constant(sim, x3, M3, d3) == 0);
    /* declared, never constructed: composed automatically at link */
    int xda = gms_xform_declare(sim, "[D:A]", D, A);
    T_OK(xda >= 0);
    T_OK(gms_sim_link(sim) == 0);
    T_OK(gms_xform_class(sim, xda) == GMS_XF_CHAIN);
    int xad = gms_xform_lookup(sim, A, D);
    T_OK(xad >= 0 && (gms_xform_class(sim, xad) == GMS_XF_CHAIN || gms_xform_class(sim, xad) == GMS_XF_INVERSE));
    gms_xf vad, vda;
    T_OK(eval_copy(sim, xad, 0, &vad) == 0 && eval_copy(sim, xda, 0, &vda) == 0);
    double worst = 0;
    for (int i = 0; i < 4; i++) {
        /* D -> C -> B -> A: invert [D:C], invert [C:B], apply [A:B] */
        double pc[3], pb[3], pa[3], t[3], Mt[9], got[3], back[3];
        mtvec(t, M3, PTS[i]);
        for (int k = 0; k < 3; k++) pc[k] = t[k] + d3[k];
        mtrans(Mt, M2);
        mvec(t, Mt, pc);
        for (int k = 0; k < 3; k++) pb[k] = t[k] + d2[k];
        ref_point(M1, d1, pb, pa);
        gms_xf_point(&vad, PTS[i], got);
        worst = fmax(worst, max_diff(got, pa, 3) / (1 + vnorm(pa)));
        gms_xf_point(&vda, pa, back);
        worst = fmax(worst, max_diff(back, PTS[i], 3) / (1 + vnorm(PTS[i])));
    }
    T_CHECK(worst < 1e-15, "chain of three against explicit steps: %.3g", worst);
    double P[9], M2t[9], M3t[9];
    mtrans(M2t, M2);
    mtrans(M3t, M3);
    mmul(P, M1, M2t);
    mmul(P, P, M3t);
    T_CHECK(max_diff(vad.M, P, 9) < 1e-15, "M_AD = M_AB M_CB^T M_DC^T: %.3g", max_diff(vad.M, P, 9));
    char buf[256];
    gms_xform_describe(sim, xda, buf, sizeof buf);
    T_CHECK(strstr(buf, "automatic chain") != NULL, "describe: %s", buf);
    /* an unconnected frame: no chain, an error */
    T_OK(gms_xform_lookup(sim, A, E) < 0);
    T_OK(strstr(gms_sim_error(sim), "no transform relates") != NULL);
    gms_sim_destroy(sim);
    /* a declared transform with no way to compute it fails the link */
    sim = new_sim();
    A = gms_frame_add(sim, "A");
    B = gms_frame_add(sim, "B");
    T_OK(gms_xform_declare(sim, "[A:B]", A, B) >= 0);
    T_OK(gms_sim_link(sim) < 0);
    T_CHECK(strstr(gms_sim_error(sim), "nothing computes") != NULL, "%s", gms_sim_error(sim));
    gms_sim_destroy(sim);
}

/* The attitude transform follows the state; a composite depending on it is
 * refreshed by time tag after each step, and extrapolated between steps. */
static void test_attitude_refresh(void)
{
    const double h = 0.01;
    gms_sim *sim = new_sim();
    T_OK(gms_sim_set_time(sim, 100.0, h) == 0);
    int S = gms_frame_add(sim, "spinner"), N = gms_frame_add(sim, "sensor");
    int xbi = gms_xform_declare(sim, "[S:I]", S, GMS_FRAME_INERTIAL);
    int xns = gms_xform_declare(sim, "[N:S]", N, S);
    double Mns[9];
    rot321(Mns, 0.2, 0.4, -0.6);
    const double dns[3] = {0.3, -0.1, 0.2};
    T_OK(gms_xform_set_constant(sim, xns, Mns, dns) == 0);
    int xni = gms_xform_declare(sim, "[N:I]", N, GMS_FRAME_INERTIAL);
    T_OK(gms_xform_set_using(sim, xni, xns, xbi) == 0);
    int b = gms_body_add(sim, "spinner", GMS_ROOT);
    const double r0[3] = {10, 20, 30}, v0[3] = {1, -2, 0.5}, w0[3] = {0.2, -0.1, 0.5};
    T_OK(gms_body_set_tstate(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_pos(sim, b, r0) == 0 && gms_body_set_vel(sim, b, v0) == 0);
    T_OK(gms_body_set_rstate(sim, b, S, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_quat(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_angvel(sim, b, w0) == 0);
    gms_euler_seq seq;
    gms_euler_parse(&seq, "3-1-3");
    const double ang[3] = {0.3, 1.0, -0.5};
    T_OK(gms_body_set_euler(sim, b, &seq, ang) == 0);
    T_OK(gms_sim_link(sim) == 0);
    T_OK(gms_xform_class(sim, xbi) == GMS_XF_ATTITUDE);
    double worst = 0, worst_x = 0, change = 0;
    gms_xf prev;
    T_OK(eval_copy(sim, xni, gms_sim_time(sim), &prev) == 0);
    int nbad = 0;
    double min_change = INFINITY;
    for (int k = 0; k < 20; k++) {
        double t = gms_sim_time(sim);
        gms_xf va, vn;
        nbad += eval_copy(sim, xbi, t, &va) != 0 || eval_copy(sim, xni, t, &vn) != 0;
        gms_state st;
        nbad += gms_body_state(sim, b, &st) != 3;
        double Mq[9];
        q_matrix(Mq, st.q);
        /* class 2: rotation of Q_FR, origin at the CG, rates w and v */
        worst = fmax(worst, max_diff(va.M, Mq, 9));
        worst = fmax(worst, max_diff(va.d, st.r, 3) / vnorm(st.r));
        worst = fmax(worst, max_diff(va.dd, st.v, 3));
        worst = fmax(worst, max_diff(va.w, st.w, 3));
        /* the composite is the explicit product, and maps points so */
        double P[9];
        mmul(P, Mns, Mq);
        worst = fmax(worst, max_diff(vn.M, P, 9));
        for (int i = 0; i < 4; i++) {
            double ps[3], pn[3], got[3];
            ref_point(Mq, st.r, PTS[i], ps);
            ref_point(Mns, dns, ps, pn);
            gms_xf_point(&vn, PTS[i], got);
            worst = fmax(worst, max_diff(got, pn, 3) / (1 + vnorm(pn)));
        }
        if (k > 0) {
            change = fmax(change, max_diff(vn.M, prev.M, 9));
            min_change = fmin(min_change, max_diff(vn.M, prev.M, 9));
        }
        prev = vn;
        /* extrapolation to t + h with the carried rates against the state
         * after the step (constant rate: the rotation is exact, the
         * integration error of RK4 is ~1e-13) */
        gms_xf ex;
        nbad += eval_copy(sim, xbi, t + h, &ex) != 0;
        nbad += gms_sim_step(sim) != 0;
        nbad += gms_body_state(sim, b, &st) != 3;
        q_matrix(Mq, st.q);
        worst_x = fmax(worst_x, max_diff(ex.M, Mq, 9));
        worst_x = fmax(worst_x, max_diff(ex.d, st.r, 3) / vnorm(st.r));
    }
    T_CHECK(nbad == 0, "%s", gms_sim_error(sim));
    /* time-tag refresh: the composite changed after every step */
    T_CHECK(min_change > 1e-4, "the composite did not change after a step (%.3g)", min_change);
    printf("attitude transform: max deviation from state %.3g, extrapolation to t+h %.3g, change per step %.3g\n",
           worst, worst_x, change);
    T_CHECK(worst < 1e-14, "class-2 / composite vs state: %.3g", worst);
    T_CHECK(worst_x < 1e-12, "extrapolation vs state after the step: %.3g", worst_x);
    /* repeated evaluation at the same time is stable */
    gms_xf a1, a2;
    T_OK(eval_copy(sim, xni, gms_sim_time(sim), &a1) == 0 && eval_copy(sim, xni, gms_sim_time(sim), &a2) == 0);
    T_OK(memcmp(&a1, &a2, sizeof a1) == 0);
    gms_sim_destroy(sim);
}

/* Velocities into and out of a rotating frame (transport theorem): a body
 * translating and rotating at constant w about z; a point moving in
 * inertial space, and a point fixed in the body. */
static void test_transport_theorem(void)
{
    const double h = 1e-3;
    gms_sim *sim = new_sim();
    T_OK(gms_sim_set_time(sim, 0.0, h) == 0);
    int S = gms_frame_add(sim, "rotor"), N = gms_frame_add(sim, "sensor");
    int xsi = gms_xform_declare(sim, "[S:I]", S, GMS_FRAME_INERTIAL);
    int xns = gms_xform_declare(sim, "[N:S]", N, S);
    double Mns[9];
    rot321(Mns, 1.0, -0.5, 0.25);
    const double dns[3] = {2, 1, -1};
    T_OK(gms_xform_set_constant(sim, xns, Mns, dns) == 0);
    int xni = gms_xform_declare(sim, "[N:I]", N, GMS_FRAME_INERTIAL);
    T_OK(gms_xform_set_using(sim, xni, xns, xsi) == 0);
    int b = gms_body_add(sim, "rotor", GMS_ROOT);
    const double r0[3] = {5, -3, 2}, v0[3] = {0.4, 0.3, -0.2}, w0[3] = {0, 0, 0.7};
    T_OK(gms_body_set_tstate(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_pos(sim, b, r0) == 0 && gms_body_set_vel(sim, b, v0) == 0);
    T_OK(gms_body_set_rstate(sim, b, S, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_quat(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_angvel(sim, b, w0) == 0);
    T_OK(gms_sim_link(sim) == 0);
    int xis = gms_xform_lookup(sim, GMS_FRAME_INERTIAL, S);
    T_OK(xis >= 0 && gms_xform_class(sim, xis) == GMS_XF_INVERSE);
    const double p0[3] = {-1, 4, 2.5}, u[3] = {0.6, -0.2, 0.9};   /* p(t) = p0 + u t */
    const double pfix[3] = {1.5, -0.5, 0.8};                       /* fixed in the rotor */
    const int xs[2] = {xsi, xni};
    /* states at three consecutive steps for central differences */
    double pS[3][2][3], vS[2][3] = {{0}}, pI[3][3], vI[3] = {0};
    double worst_ext = 0;
    T_OK(gms_sim_step(sim) == 0);   /* start away from t0 */
    for (int k = 0; k < 3; k++) {
        double t = gms_sim_time(sim), p[3];
        for (int i = 0; i < 3; i++) p[i] = p0[i] + u[i] * t;
        for (int j = 0; j < 2; j++) {
            gms_xf v;
            T_OK(eval_copy(sim, xs[j], t, &v) == 0);
            double vv[3];
            gms_xf_point_vel(&v, p, u, pS[k][j], vv);
            if (k == 1) memcpy(vS[j], vv, sizeof vv);
            if (k == 1) {
                /* differences through the extrapolated transform at t +- e */
                const double e = 1e-4;
                double pp[3], pm[3], q[3], dummy[3], fd[3];
                gms_xf vp, vm;
                T_OK(eval_copy(sim, xs[j], t + e, &vp) == 0 && eval_copy(sim, xs[j], t - e, &vm) == 0);
                for (int i = 0; i < 3; i++) q[i] = p[i] + u[i] * e;
                gms_xf_point_vel(&vp, q, u, pp, dummy);
                for (int i = 0; i < 3; i++) q[i] = p[i] - u[i] * e;
                gms_xf_point_vel(&vm, q, u, pm, dummy);
                for (int i = 0; i < 3; i++) fd[i] = (pp[i] - pm[i]) / (2 * e);
                worst_ext = fmax(worst_ext, max_diff(fd, vv, 3) / vnorm(vv));
            }
        }
        gms_xf vi;
        T_OK(eval_copy(sim, xis, t, &vi) == 0);
        const double zero[3] = {0, 0, 0};
        double vv[3];
        gms_xf_point_vel(&vi, pfix, zero, pI[k], vv);
        if (k == 1) {
            memcpy(vI, vv, sizeof vv);
            /* v_I = v_cg + w_I x (p_I - r_cg) */
            gms_state st;
            gms_body_state(sim, b, &st);
            double Mq[9], wI[3], rel[3], wxr[3], expect[3];
            q_matrix(Mq, st.q);
            mtvec(wI, Mq, st.w);
            vsub(rel, pI[k], st.r);
            vcross(wxr, wI, rel);
            for (int i = 0; i < 3; i++) expect[i] = st.v[i] + wxr[i];
            T_CHECK(max_diff(vv, expect, 3) < 1e-14, "body-fixed point velocity: %.3g", max_diff(vv, expect, 3));
        }
        if (k < 2) T_OK(gms_sim_step(sim) == 0);
    }
    double worst = 0;
    for (int j = 0; j < 2; j++) {
        double fd[3];
        for (int i = 0; i < 3; i++) fd[i] = (pS[2][j][i] - pS[0][j][i]) / (2 * h);
        double e = max_diff(fd, vS[j], 3) / vnorm(vS[j]);
        worst = fmax(worst, e);
        /* the rotation matters: without -w x p the velocity is far off */
        T_CHECK(vnorm(vS[j]) > 0.1, "velocity too small to test: %g", vnorm(vS[j]));
    }
    double fdi[3];
    for (int i = 0; i < 3; i++) fdi[i] = (pI[2][i] - pI[0][i]) / (2 * h);
    double ei = max_diff(fdi, vI, 3) / vnorm(vI);
    printf("transport theorem: |v - dp/dt| / |v| = %.3g (steps, h=1e-3), %.3g (extrapolated, 1e-4); inverse %.3g\n",
           worst, worst_ext, ei);
    /* central differences: O(h^2 w^2) = 5e-7 relative */
    T_CHECK(worst < 2e-6, "velocity in the rotating frame vs finite differences: %.3g", worst);
    T_CHECK(worst_ext < 1e-8, "velocity vs differences of the extrapolated transform: %.3g", worst_ext);
    T_CHECK(ei < 2e-6, "inverse transform velocity vs finite differences: %.3g", ei);
    gms_sim_destroy(sim);
}

/* The section-8 [I:M50] matrix is orthonormal only to ~4e-8: corrected to
 * the nearest rotation; a non-rotation is an error. */
static void test_nearest_rotation(void)
{
    const double M50[9] = {0.683481810691, -.729963786754, -.00233360053191, 0.729959452662, 0.683485794199,
                           -.00251551851639, 0.003431220390, 0.000015877300, 0.999994113200};
    gms_sim *sim = new_sim();
    int f = gms_frame_add(sim, "mean 1950");
    int x = gms_xform_declare(sim, "[I:M50]", GMS_FRAME_INERTIAL, f);
    double e0 = orth_error(M50);
    T_CHECK(e0 > 1e-9 && e0 < 1e-6, "raw orthogonality error %.3g", e0);
    T_OK(gms_xform_set_constant(sim, x, M50, NULL) == 0);
    T_OK(gms_sim_link(sim) == 0);
    gms_xf v;
    T_OK(eval_copy(sim, x, 0, &v) == 0);
    double R[9];
    ref_polar(R, M50);
    double e1 = orth_error(v.M), corr = max_diff(v.M, M50, 9), dpol = max_diff(v.M, R, 9);
    printf("[I:M50]: raw |M'M - I| = %.3g, corrected %.3g, correction %.3g, vs independent polar %.3g\n", e0, e1, corr,
           dpol);
    T_CHECK(e1 < 1e-15, "corrected matrix not orthonormal: %.3g", e1);
    T_NEAR(mdet(v.M), 1.0, 1e-15);
    T_CHECK(corr > 1e-9 && corr < 1e-7, "correction size %.3g", corr);
    T_CHECK(dpol < 1e-15, "nearest rotation vs polar decomposition: %.3g", dpol);
    char buf[256];
    gms_xform_describe(sim, x, buf, sizeof buf);
    T_CHECK(strstr(buf, "corrected") != NULL, "describe: %s", buf);
    gms_sim_destroy(sim);
    /* non-rotations are refused, and the transform stays unconstructed */
    sim = new_sim();
    int A = gms_frame_add(sim, "A"), B = gms_frame_add(sim, "B");
    x = gms_xform_declare(sim, "[A:B]", A, B);
    const double scaled[9] = {1.01, 0, 0, 0, 1.01, 0, 0, 0, 1.01};
    const double mirror[9] = {1, 0, 0, 0, 1, 0, 0, 0, -1};
    const double sheared[9] = {1, 1e-5, 0, 0, 1, 0, 0, 0, 1};
    const double zero[9] = {0};
    T_OK(gms_xform_set_constant(sim, x, scaled, NULL) < 0);
    T_OK(strstr(gms_sim_error(sim), "not a rotation") != NULL);
    T_OK(gms_xform_set_constant(sim, x, mirror, NULL) < 0);
    T_OK(gms_xform_set_constant(sim, x, sheared, NULL) < 0);
    T_OK(gms_xform_set_constant(sim, x, zero, NULL) < 0);
    T_OK(gms_xform_set_cg(sim, x, mirror, NULL) < 0);
    T_OK(gms_xform_class(sim, x) == GMS_XF_UNBOUND);
    gms_sim_destroy(sim);
}

/* A body whose Quat frame is not its Tstate frame (section 8's "mean 1950"
 * related to "inertial" by [I:M50]): the class-2 transform's origin is the
 * CG in Quat-frame coordinates, and chains through it (built at link after
 * the identity transform exists) map the CG to the body origin.  Initial
 * conditions given in another frame are converted. */
static void test_attitude_quat_frame(void)
{
    const double M50[9] = {0.683481810691, -.729963786754, -.00233360053191, 0.729959452662, 0.683485794199,
                           -.00251551851639, 0.003431220390, 0.000015877300, 0.999994113200};
    gms_sim *sim = new_sim();
    T_OK(gms_sim_set_time(sim, 0.0, 0.04) == 0);
    int fm = gms_frame_add(sim, "mean 1950"), fb = gms_frame_add(sim, "orbiter body");
    int fov = gms_frame_add(sim, "orbiter vehicle"), ft = gms_frame_add(sim, "target body");
    int xm = gms_xform_declare(sim, "[I:M50]", GMS_FRAME_INERTIAL, fm);
    T_OK(gms_xform_set_constant(sim, xm, M50, NULL) == 0);
    int xbov = gms_xform_declare(sim, "[B:OV]", fb, fov);
    const double Mbov[9] = {-1, 0, 0, 0, 1, 0, 0, 0, -1}, dbov[3] = {1, 0, 0.5};
    T_OK(gms_xform_set_constant(sim, xbov, Mbov, dbov) == 0);
    /* the Shuttle: Tstate inertial, Quat mean 1950, forces in the
     * structural frame (a chain inertial <- M50 <- body <- vehicle) */
    int b = gms_body_add(sim, "Shuttle", GMS_ROOT);
    const double r0[3] = {11915001.5369, 8086863.11685, -16878413.7981};
    const double v0[3] = {-12956.2421875, 21558.2304687, 1171.98974609}, w0[3] = {0.01, -0.02, 0.03};
    T_OK(gms_body_set_tstate(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_pos(sim, b, r0) == 0 && gms_body_set_vel(sim, b, v0) == 0);
    T_OK(gms_body_set_rstate(sim, b, fb, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_quat(sim, b, fm, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_angvel(sim, b, w0) == 0);
    gms_euler_seq seq;
    gms_euler_parse(&seq, "Pitch-Yaw-Roll");
    const double ang[3] = {1.43620392, 0.69847930, 0.27676572};
    T_OK(gms_body_set_euler(sim, b, &seq, ang) == 0);
    int fr = gms_body_set_fvect(sim, b, "total body force", fov);
    T_OK(fr >= 0);
    /* the target: initial conditions given in mean 1950, attitude too */
    int tb = gms_body_add(sim, "Target", GMS_ROOT);
    T_OK(gms_body_set_tstate(sim, tb, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_rstate(sim, tb, ft, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_quat(sim, tb, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_init_frame(sim, tb, fm) == 0);
    T_OK(gms_body_set_pos(sim, tb, r0) == 0 && gms_body_set_vel(sim, tb, v0) == 0);
    T_OK(gms_body_set_euler(sim, tb, &seq, ang) == 0);
    T_OK(gms_sim_link(sim) == 0);
    gms_xf vm;
    T_OK(eval_copy(sim, xm, 0, &vm) == 0);   /* corrected M50 */
    int xa = gms_xform_lookup(sim, fb, fm);
    T_OK(xa >= 0 && gms_xform_class(sim, xa) == GMS_XF_ATTITUDE);
    int xbi = gms_xform_lookup(sim, fb, GMS_FRAME_INERTIAL);
    int xovi = gms_xform_lookup(sim, fov, GMS_FRAME_INERTIAL);
    T_OK(xbi >= 0 && xovi >= 0);
    double worst = 0;
    for (int k = 0; k < 3; k++) {
        double t = gms_sim_time(sim);
        gms_state st;
        T_OK(gms_body_state(sim, b, &st) == 3);
        gms_xf va, vb, vo;
        T_OK(eval_copy(sim, xa, t, &va) == 0 && eval_copy(sim, xbi, t, &vb) == 0 && eval_copy(sim, xovi, t, &vo) == 0);
        /* origin: CG in M50 coordinates, M_M50,I r = M50^T r */
        double rm[3], vmv[3];
        mtvec(rm, vm.M, st.r);
        mtvec(vmv, vm.M, st.v);
        worst = fmax(worst, max_diff(va.d, rm, 3) / vnorm(rm));
        worst = fmax(worst, max_diff(va.dd, vmv, 3) / vnorm(vmv));
        /* the CG is the body origin; in the vehicle frame it is d of [B:OV] */
        double pb[3], po[3];
        gms_xf_point(&vb, st.r, pb);
        gms_xf_point(&vo, st.r, po);
        worst = fmax(worst, vnorm(pb) / vnorm(st.r));
        worst = fmax(worst, max_diff(po, dbov, 3) / vnorm(st.r));
        /* rotation body <- inertial = Q_F,M50 M_M50,I */
        double Mq[9], Mt[9], P[9];
        q_matrix(Mq, st.q);
        mtrans(Mt, vm.M);
        mmul(P, Mq, Mt);
        worst = fmax(worst, max_diff(vb.M, P, 9));
        T_OK(gms_sim_step(sim) == 0);
    }
    T_CHECK(worst < 1e-14, "attitude transform with Quat frame mean 1950: %.3g", worst);
    /* the target's initial state was converted from mean 1950 */
    {
        gms_state st;
        T_OK(gms_body_state(sim, tb, &st) == 3);
        double q0[4], Me[9], Mt[9], P[9], Mq[9];
        gms_euler_to_q(q0, &seq, ang);
        q_matrix(Me, q0);
        mtrans(Mt, vm.M);
        mmul(P, Me, Mt);   /* F <- M50 <- I */
        q_matrix(Mq, st.q);
        T_CHECK(max_diff(Mq, P, 9) < 1e-14, "initial attitude relative to mean 1950: %.3g", max_diff(Mq, P, 9));
    }
    gms_sim_destroy(sim);
    sim = new_sim();
    fm = gms_frame_add(sim, "mean 1950");
    xm = gms_xform_declare(sim, "[I:M50]", GMS_FRAME_INERTIAL, fm);
    T_OK(gms_xform_set_constant(sim, xm, M50, NULL) == 0);
    tb = gms_body_add(sim, "Target", GMS_ROOT);
    T_OK(gms_body_set_tstate(sim, tb, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_init_frame(sim, tb, fm) == 0);
    T_OK(gms_body_set_pos(sim, tb, r0) == 0 && gms_body_set_vel(sim, tb, v0) == 0);
    T_OK(gms_sim_link(sim) == 0);
    {
        gms_state st;
        T_OK(gms_body_state(sim, tb, &st) == 1);
        T_OK(eval_copy(sim, xm, 0, &vm) == 0);
        double ri[3], vi[3];
        mvec(ri, vm.M, r0);
        mvec(vi, vm.M, v0);
        T_CHECK(max_diff(st.r, ri, 3) < 1e-15 * vnorm(r0) && max_diff(st.v, vi, 3) < 1e-15 * vnorm(v0),
                "initial position from mean 1950: %.3g", max_diff(st.r, ri, 3));
    }
    gms_sim_destroy(sim);
}

/* Composites that refer to each other cannot be resolved: a link error. */
static void test_using_errors(void)
{
    gms_sim *sim = new_sim();
    int P = gms_frame_add(sim, "P"), Q = gms_frame_add(sim, "Q"), R = gms_frame_add(sim, "R");
    int z = gms_xform_declare(sim, "[Q:R]", Q, R);
    const double I9[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    T_OK(gms_xform_set_constant(sim, z, I9, NULL) == 0);
    int x = gms_xform_declare(sim, "[P:R]", P, R);
    int y = gms_xform_declare(sim, "[P:Q]", P, Q);
    T_OK(gms_xform_set_using(sim, x, y, z) == 0);
    T_OK(gms_xform_set_using(sim, y, x, z) == 0);
    T_OK(gms_xform_set_using(sim, x, y, z) < 0);   /* already constructed */
    T_OK(gms_sim_link(sim) < 0);
    T_CHECK(strstr(gms_sim_error(sim), "cannot be resolved") != NULL, "%s", gms_sim_error(sim));
    gms_sim_destroy(sim);
    /* a composite using itself is refused at once */
    sim = new_sim();
    P = gms_frame_add(sim, "P");
    Q = gms_frame_add(sim, "Q");
    x = gms_xform_declare(sim, "[P:Q]", P, Q);
    z = gms_xform_declare(sim, "[Q:P]", Q, P);
    T_OK(gms_xform_set_using(sim, x, x, z) < 0);
    gms_sim_destroy(sim);
    /* components that do not relate the frames */
    sim = new_sim();
    P = gms_frame_add(sim, "P");
    Q = gms_frame_add(sim, "Q");
    R = gms_frame_add(sim, "R");
    int S = gms_frame_add(sim, "S");
    int a = gms_xform_declare(sim, "[P:Q]", P, Q), c = gms_xform_declare(sim, "[R:S]", R, S);
    T_OK(gms_xform_set_constant(sim, a, I9, NULL) == 0 && gms_xform_set_constant(sim, c, I9, NULL) == 0);
    x = gms_xform_declare(sim, "[P:S]", P, S);
    T_OK(gms_xform_set_using(sim, x, a, c) == 0);
    T_OK(gms_sim_link(sim) < 0);
    T_CHECK(strstr(gms_sim_error(sim), "cannot be made") != NULL, "%s", gms_sim_error(sim));
    gms_sim_destroy(sim);
}

int main(void)
{
    T_RUN(test_constant);
    T_RUN(test_inverse_roundtrip);
    T_RUN(test_using_section8);
    T_RUN(test_using_inverses);
    T_RUN(test_chain);
    T_RUN(test_attitude_refresh);
    T_RUN(test_transport_theorem);
    T_RUN(test_attitude_quat_frame);
    T_RUN(test_nearest_rotation);
    T_RUN(test_using_errors);
    T_END();
}
