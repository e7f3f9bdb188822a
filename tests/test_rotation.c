/* Rotational physics of the core through the public API: the torque-free
 * asymmetric rigid body against its Jacobi-elliptic closed form (both
 * polhode regimes), the inertial angular momentum and kinetic energy, the
 * observed order of RK4 and Cowell on the rotational state, Euler-angle
 * initial conditions, massless bodies, bypassed states, and moments of
 * forces with points of application, including a CG that moves in the
 * structural frame (spec/quality.md, Fidelity; conventions.md). */
#include "gms/gms.h"
#include "closed_forms.h"
#include "t.h"
#include "tmath.h"
#include "tsim.h"

/* ---- small helpers, written from conventions.md ---- */






/* rotation matrix of Q_BA: v_B = q (x) v_A (x) q* = M v_A, expanded from
 * the Hamilton product */
/* |q - p| up to the sign (q and -q are the same attitude) */
static double q_dist(const double q[4], const double p[4])
{
    double s = 0, t = 0;
    for (int i = 0; i < 4; i++) {
        s += (q[i] - p[i]) * (q[i] - p[i]);
        t += (q[i] + p[i]) * (q[i] + p[i]);
    }
    return sqrt(fmin(s, t));
}

static void q_mul(double r[4], const double a[4], const double b[4])
{
    double t[4] = {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                   a[0] * b[1] + b[0] * a[1] + a[2] * b[3] - a[3] * b[2],
                   a[0] * b[2] + b[0] * a[2] + a[3] * b[1] - a[1] * b[3],
                   a[0] * b[3] + b[0] * a[3] + a[1] * b[2] - a[2] * b[1]};
    memcpy(r, t, sizeof t);
}


/* A free rigid body in free space: principal inertia I (mass component in
 * body axes, CG at the origin), rotational state only. */
static gms_sim *rigid_sim(double h, int wm, int qm, const double I[3], const double w0[3], int *body)
{
    gms_sim *sim = gms_sim_create();
    if (!sim || gms_gravity_set(sim, 0, 0, 1, 1) || gms_sim_set_time(sim, 0.0, h)) goto fail;
    int f = gms_frame_add(sim, "body axes");
    int b = gms_body_add(sim, "rigid", GMS_ROOT);
    if (f < 0 || b < 0) goto fail;
    if (gms_body_set_rstate(sim, b, f, wm) || gms_body_set_quat(sim, b, GMS_FRAME_INERTIAL, qm) ||
        gms_body_set_angvel(sim, b, w0))
        goto fail;
    int root = gms_body_set_mprop(sim, b, "mass", f);
    int c = gms_comp_alloc(sim, GMS_COMP_MASS, "structure", f);
    const double J[6] = {I[0], I[1], I[2], 0, 0, 0};
    const double cg[3] = {0, 0, 0};
    if (root < 0 || c < 0 || gms_comp_set_mass(sim, c, 1.0, cg, -1, J) || gms_comp_link(sim, root, c)) goto fail;
    if (gms_sim_link(sim)) goto fail;
    *body = b;
    return sim;
fail:
    if (sim) fprintf(stderr, "rigid_sim: %s\n", gms_sim_error(sim));
    gms_sim_destroy(sim);
    return NULL;
}

/* inertial angular momentum C_IB J w and kinetic energy */
static void invariants(const gms_state *st, const double I[3], double H[3], double *E)
{
    double M[9], Jw[3] = {I[0] * st->w[0], I[1] * st->w[1], I[2] * st->w[2]};
    q_matrix(M, st->q);      /* body <- inertial */
    mtvec(H, M, Jw);         /* inertial components */
    *E = 0.5 * (Jw[0] * st->w[0] + Jw[1] * st->w[1] + Jw[2] * st->w[2]);
}

/* ======================================================================== */
/* Torque-free rigid body                                                    */
/* ======================================================================== */

static void torque_free_case(const double w0[3], int method, double h, long N, int expect_regime,
                             double tol_w, double tol_inv, const char *label)
{
    const double I[3] = {1, 2, 3};
    cf_torque_free tf;
    T_OK(cf_torque_free_init(&tf, I, w0) == 0);
    T_CHECK(tf.regime == (enum cf_tf_regime)expect_regime, "%s: regime %d", label, tf.regime);
    int b;
    gms_sim *sim = rigid_sim(h, method, method, I, w0, &b);
    T_OK(sim != NULL);
    if (!sim) return;
    gms_state st;
    T_OK(gms_body_state(sim, b, &st) == 2);
    double H0[3], E0;
    invariants(&st, I, H0, &E0);
    double ew = 0, eH = 0, eE = 0;
    const long chunk = N / 40 > 0 ? N / 40 : 1;
    int nbad = 0;
    for (long k = chunk; k <= N; k += chunk) {
        nbad += run_steps(sim, chunk) != 0;
        nbad += gms_body_state(sim, b, &st) != 2;
        double w[3], H[3], E;
        cf_torque_free_omega(&tf, (double)k * h, w);
        ew = fmax(ew, vdist(st.w, w));
        invariants(&st, I, H, &E);
        eH = fmax(eH, vdist(H, H0) / vnorm(H0));
        eE = fmax(eE, fabs(E - E0) / E0);
    }
    T_CHECK(nbad == 0, "%s", gms_sim_error(sim));
    printf("torque-free %s %s h=%g: max |w - w_cf| = %.3g, |dH_I|/H = %.3g, |dE|/E = %.3g\n", label,
           gms_integ_name(method), h, ew, eH, eE);
    T_CHECK(ew < tol_w, "%s: omega error %.3g", label, ew);
    T_CHECK(eH < tol_inv, "%s: inertial angular momentum drift %.3g", label, eH);
    T_CHECK(eE < tol_inv, "%s: kinetic energy drift %.3g", label, eE);
    gms_sim_destroy(sim);
}

static void test_torque_free_published(void)
{
    /* spec/quality.md: I = (1,2,3), w0 = (1,0,2): period of omega
     * 3.210300156 s, w(20 s) = (0.1229867328, 0.9924083149, 1.9161702896) */
    const double I[3] = {1, 2, 3}, w0[3] = {1, 0, 2};
    cf_torque_free tf;
    T_OK(cf_torque_free_init(&tf, I, w0) == 0);
    T_NEAR(tf.period, 3.210300156, 1e-9);
    const int methods[2] = {GMS_INTEG_RK4, GMS_INTEG_COWELL};
    for (int i = 0; i < 2; i++) {
        int b;
        gms_sim *sim = rigid_sim(1e-3, methods[i], methods[i], I, w0, &b);
        T_OK(sim != NULL);
        if (!sim) continue;
        T_OK(run_steps(sim, 20000) == 0);
        gms_state st;
        gms_body_state(sim, b, &st);
        const double wb[3] = {0.1229867328, 0.9924083149, 1.9161702896};
        printf("w(20 s) %-6s = (%.10f, %.10f, %.10f), |w - published| = %.3g\n", gms_integ_name(methods[i]), st.w[0],
               st.w[1], st.w[2], vdist(st.w, wb));
        for (int k = 0; k < 3; k++) T_NEAR(st.w[k], wb[k], 2e-10);
        T_NEAR(gms_sim_time(sim), 20.0, 1e-12);
        gms_sim_destroy(sim);
        /* one period of omega brings omega back: step = period / 3210 */
        sim = rigid_sim(tf.period / 3210, methods[i], methods[i], I, w0, &b);
        T_OK(sim != NULL);
        if (!sim) continue;
        T_OK(run_steps(sim, 3210) == 0);
        gms_body_state(sim, b, &st);
        T_CHECK(vdist(st.w, w0) < 1e-10, "%s: w(period) = (%.12f, %.12f, %.12f)", gms_integ_name(methods[i]), st.w[0],
                st.w[1], st.w[2]);
        gms_sim_destroy(sim);
    }
}

static void test_torque_free_regimes(void)
{
    /* L^2 > 2 E I2: polhode about axis 3 */
    const double wa[3] = {1, 0, 2};
    torque_free_case(wa, GMS_INTEG_RK4, 2e-3, 10000, CF_TF_MAJOR, 1e-9, 1e-10, "L2>2EI2");
    torque_free_case(wa, GMS_INTEG_COWELL, 2e-3, 10000, CF_TF_MAJOR, 1e-9, 1e-10, "L2>2EI2");
    /* L^2 < 2 E I2: polhode about axis 1 */
    const double wb[3] = {2, 0.3, 0.5};
    torque_free_case(wb, GMS_INTEG_RK4, 2e-3, 10000, CF_TF_MINOR, 1e-9, 1e-10, "L2<2EI2");
    torque_free_case(wb, GMS_INTEG_COWELL, 2e-3, 10000, CF_TF_MINOR, 1e-9, 1e-10, "L2<2EI2");
    /* the low-order methods are worse, but H_I and E still only drift at
     * their truncation level */
    torque_free_case(wb, GMS_INTEG_TRAPEZOIDAL, 2e-3, 10000, CF_TF_MINOR, 1e-3, 1e-3, "L2<2EI2");
}

/* Observed order of RK4 and Cowell on the rotational state (omega against
 * the closed form, the quaternion against a fine RK4 reference), t = 4 s,
 * N = 100 .. 1600. */
static void test_rotation_orders(void)
{
    const double I[3] = {1, 2, 3}, w0[3] = {1, 0.2, 2};
    const double T = 4.0;
    cf_torque_free tf;
    T_OK(cf_torque_free_init(&tf, I, w0) == 0);
    double wT[3];
    cf_torque_free_omega(&tf, T, wT);
    /* reference attitude: RK4 at 12800 steps (error ~1e-14) */
    int b;
    gms_sim *sim = rigid_sim(T / 12800, GMS_INTEG_RK4, GMS_INTEG_RK4, I, w0, &b);
    T_OK(sim != NULL);
    if (!sim) return;
    T_OK(run_steps(sim, 12800) == 0);
    gms_state ref;
    gms_body_state(sim, b, &ref);
    gms_sim_destroy(sim);
    T_CHECK(vdist(ref.w, wT) < 1e-12, "reference omega error %.3g", vdist(ref.w, wT));
    const int N[5] = {100, 200, 400, 800, 1600};
    const int methods[2] = {GMS_INTEG_RK4, GMS_INTEG_COWELL};
    const double lo[2] = {3.7, 4.0}, hi[2] = {4.4, 7.0};
    for (int m = 0; m < 2; m++) {
        double ew[5], eq[5], fw[5], fq[5];
        int Nw[5], Nq[5], nw = 0, nq = 0;
        for (int i = 0; i < 5; i++) {
            sim = rigid_sim(T / N[i], methods[m], methods[m], I, w0, &b);
            T_OK(sim != NULL);
            if (!sim) return;
            T_OK(run_steps(sim, N[i]) == 0);
            gms_state st;
            gms_body_state(sim, b, &st);
            gms_sim_destroy(sim);
            ew[i] = vdist(st.w, wT);
            eq[i] = q_dist(st.q, ref.q);
            /* round-off floor ~1e-14 (and the reference's error) */
            if (ew[i] > 1e-12) {
                Nw[nw] = N[i];
                fw[nw++] = ew[i];
            }
            if (eq[i] > 1e-12) {
                Nq[nq] = N[i];
                fq[nq++] = eq[i];
            }
        }
        double pw = fit_order(Nw, fw, nw), pq = fit_order(Nq, fq, nq);
        printf("rotation order %-6s: |dw| = %.3g %.3g %.3g %.3g %.3g (order %.3f), |dq| = %.3g %.3g %.3g %.3g %.3g "
               "(order %.3f)\n",
               gms_integ_name(methods[m]), ew[0], ew[1], ew[2], ew[3], ew[4], pw, eq[0], eq[1], eq[2], eq[3], eq[4],
               pq);
        T_CHECK(nw >= 3 && nq >= 3, "%s: too few points above round-off (%d, %d)", gms_integ_name(methods[m]), nw, nq);
        T_CHECK(pw >= lo[m] && pw <= hi[m], "%s: omega order %.3f", gms_integ_name(methods[m]), pw);
        T_CHECK(pq >= lo[m] && pq <= hi[m], "%s: quaternion order %.3f", gms_integ_name(methods[m]), pq);
    }
}

/* Switching the rotational methods between steps: RK4 -> Cowell (rate and
 * quaternion) -> trapezoidal, against the closed form and an RK4 run. */
static void test_rotation_switch(void)
{
    const double I[3] = {1, 2, 3}, w0[3] = {1, 0.2, 2};
    const double h = 0.01;
    cf_torque_free tf;
    T_OK(cf_torque_free_init(&tf, I, w0) == 0);
    int b, r;
    gms_sim *sim = rigid_sim(h, GMS_INTEG_RK4, GMS_INTEG_RK4, I, w0, &b);
    gms_sim *ref = rigid_sim(h, GMS_INTEG_RK4, GMS_INTEG_RK4, I, w0, &r);
    T_OK(sim != NULL && ref != NULL);
    if (!sim || !ref) return;
    double e_rk4 = 0, e_cow = 0, e_trap = 0, dq_cow = 0, jump = 0;
    gms_state prev, prev_ref;
    int nbad = 0;
    for (int k = 0; k < 600; k++) {
        if (k == 100) T_OK(gms_body_set_methods(sim, b, -1, GMS_INTEG_COWELL, GMS_INTEG_COWELL) == 0);
        if (k == 300) T_OK(gms_body_set_methods(sim, b, -1, GMS_INTEG_TRAPEZOIDAL, GMS_INTEG_TRAPEZOIDAL) == 0);
        gms_body_state(sim, b, &prev);
        gms_body_state(ref, r, &prev_ref);
        nbad += gms_sim_step(sim) != 0 || gms_sim_step(ref) != 0;
        gms_state st, sr;
        gms_body_state(sim, b, &st);
        gms_body_state(ref, r, &sr);
        double w[3];
        cf_torque_free_omega(&tf, (k + 1) * h, w);
        double e = vdist(st.w, w);
        if (k < 100) e_rk4 = fmax(e_rk4, e);
        else if (k < 300) {
            e_cow = fmax(e_cow, e);
            dq_cow = fmax(dq_cow, q_dist(st.q, sr.q));
            /* the increments differ only by the methods' local errors */
            double d1[3], d2[3];
            for (int i = 0; i < 3; i++) {
                d1[i] = st.w[i] - prev.w[i];
                d2[i] = sr.w[i] - prev_ref.w[i];
            }
            jump = fmax(jump, vdist(d1, d2));
        } else e_trap = fmax(e_trap, e);
    }
    T_CHECK(nbad == 0, "%s", gms_sim_error(sim));
    printf("rotation switch: |dw| RK4 phase %.3g, Cowell phase %.3g (|q - q_RK4| %.3g, step difference %.3g), "
           "trapezoidal phase %.3g\n",
           e_rk4, e_cow, dq_cow, jump, e_trap);
    /* Cowell after RK4: the history is rebuilt from the switch state; at h = 0.01 Cowell is
     * more accurate than RK4, so the error stays at the RK4 phase's level */
    T_CHECK(e_cow < 3 * e_rk4 + 1e-12, "Cowell phase error %.3g vs RK4 phase %.3g", e_cow, e_rk4);
    T_CHECK(dq_cow < 1e-8, "attitude differs from the RK4 run by %.3g", dq_cow);
    T_CHECK(jump < 1e-9, "jump at the switch: %.3g", jump);
    /* trapezoidal: second order, ~1e-4 at h = 0.01 over 3 s */
    T_CHECK(e_trap > 1e-7 && e_trap < 1e-3, "trapezoidal phase error %.3g", e_trap);
    gms_sim_destroy(sim);
    gms_sim_destroy(ref);
}

/* ======================================================================== */
/* Euler-angle initial conditions                                            */
/* ======================================================================== */

static void test_euler_init(void)
{
    const char *names[] = {"Yaw-Pitch-Roll", "Pitch-Yaw-Roll", "1-2-3", "1-3-2", "2-1-3", "3-1-2",
                           "3-1-3", "ZXZ", "1-2-1", "1-3-1", "2-1-2", "2-3-2", "3-2-3"};
    const int axes[][3] = {{3, 2, 1}, {2, 3, 1}, {1, 2, 3}, {1, 3, 2}, {2, 1, 3}, {3, 1, 2}, {3, 1, 3},
                           {3, 1, 3}, {1, 2, 1}, {1, 3, 1}, {2, 1, 2}, {2, 3, 2}, {3, 2, 3}};
    const int n = (int)(sizeof names / sizeof names[0]);
    const double ang[3] = {0.7, -0.4, 1.9};
    double worst_q = 0, worst_m = 0;
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1, 1) == 0);
    int bodies[16];
    for (int i = 0; i < n; i++) {
        gms_euler_seq seq;
        T_OK(gms_euler_parse(&seq, names[i]) == 0);
        T_CHECK(seq.a[0] == axes[i][0] && seq.a[1] == axes[i][1] && seq.a[2] == axes[i][2], "%s parsed as %d-%d-%d",
                names[i], seq.a[0], seq.a[1], seq.a[2]);
        char bn[32], fn[32];
        snprintf(bn, sizeof bn, "b%d", i);
        snprintf(fn, sizeof fn, "f%d", i);
        int f = gms_frame_add(sim, fn);
        int b = gms_body_add(sim, bn, GMS_ROOT);
        T_OK(f >= 0 && b >= 0);
        T_OK(gms_body_set_rstate(sim, b, f, GMS_INTEG_RK4) == 0);
        T_OK(gms_body_set_quat(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
        T_OK(gms_body_set_euler(sim, b, &seq, ang) == 0);
        bodies[i] = b;
    }
    T_OK(gms_sim_link(sim) == 0);
    for (int i = 0; i < n; i++) {
        gms_euler_seq seq;
        gms_euler_parse(&seq, names[i]);
        gms_state st;
        T_OK(gms_body_state(sim, bodies[i], &st) == 2);
        T_CHECK(st.q[0] >= 0, "%s: q0 = %g < 0", names[i], st.q[0]);
        double qe[4];
        gms_euler_to_q(qe, &seq, ang);
        worst_q = fmax(worst_q, q_dist(st.q, qe));
        /* M_F<-ref = R_a3(t3) R_a2(t2) R_a1(t1) */
        double R1[9], R2[9], R3[9], M[9], Mq[9];
        rot(R1, axes[i][0], ang[0]);
        rot(R2, axes[i][1], ang[1]);
        rot(R3, axes[i][2], ang[2]);
        mmul(M, R2, R1);
        mmul(M, R3, M);
        q_matrix(Mq, st.q);
        double e = max_diff(M, Mq, 9);
        worst_m = fmax(worst_m, e);
        T_CHECK(e < 1e-14, "%s: attitude matrix differs from R%d R%d R%d by %.3g", names[i], axes[i][2], axes[i][1],
                axes[i][0], e);
        /* the class-2 transform carries the same rotation */
        int x = gms_xform_lookup(sim, gms_body_rframe(sim, bodies[i]), GMS_FRAME_INERTIAL);
        T_OK(x >= 0 && gms_xform_class(sim, x) == GMS_XF_ATTITUDE);
        const gms_xf *xv = gms_xform_eval(sim, x, 0.0);
        T_OK(xv != NULL);
        if (xv) T_CHECK(max_diff(xv->M, M, 9) < 1e-14, "%s: class-2 matrix", names[i]);
    }
    printf("Euler init, %d sequences: max |q - euler_to_q| = %.3g, max |M - R R R| = %.3g\n", n, worst_q, worst_m);
    T_CHECK(worst_q < 1e-15, "quaternion vs gms_euler_to_q: %.3g", worst_q);
    gms_sim_destroy(sim);
}

/* ======================================================================== */
/* Massless bodies                                                           */
/* ======================================================================== */

/* A zero-mass body: constant angular velocity (particle dynamics) and
 * gravity-only translation, even with a force and a moment linked. */
static void test_massless(void)
{
    const double r0[3] = {1, 0, 0}, v0[3] = {0, 1.1, 0.1}, w0[3] = {0.3, -0.2, 0.5};
    const double h = 0.01;
    const long N = 300;
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 1, 0, 1.0, 0.1) == 0);
    T_OK(gms_sim_set_time(sim, 0.0, h) == 0);
    int bodies[3];
    for (int v = 0; v < 3; v++) {
        /* 0: no mass properties; 1: a zero-mass component; 2: reference
         * particle without rotation or forces */
        char bn[16], fn[16];
        snprintf(bn, sizeof bn, "m%d", v);
        snprintf(fn, sizeof fn, "F%d", v);
        int b = gms_body_add(sim, bn, GMS_ROOT);
        T_OK(gms_body_set_tstate(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
        T_OK(gms_body_set_pos(sim, b, r0) == 0 && gms_body_set_vel(sim, b, v0) == 0);
        bodies[v] = b;
        if (v == 2) continue;
        int f = gms_frame_add(sim, fn);
        T_OK(gms_body_set_rstate(sim, b, f, GMS_INTEG_RK4) == 0);
        T_OK(gms_body_set_quat(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
        T_OK(gms_body_set_angvel(sim, b, w0) == 0);
        if (v == 1) {
            int root = gms_body_set_mprop(sim, b, "zero mass", f);
            int c = gms_comp_alloc(sim, GMS_COMP_MASS, "nothing", f);
            const double J[6] = {1, 2, 3, 0, 0, 0};
            T_OK(root >= 0 && c >= 0 && gms_comp_set_mass(sim, c, 0.0, NULL, -1, J) == 0);
            T_OK(gms_comp_link(sim, root, c) == 0);
        }
        int fr = gms_body_set_fvect(sim, b, "forces", f);
        int fc = gms_comp_alloc(sim, GMS_COMP_FORCE, "jet", f);
        const double F[3] = {5, -3, 2}, P[3] = {1, 1, 0};
        T_OK(fr >= 0 && fc >= 0 && gms_comp_set_vector(sim, fc, F, P) == 0 && gms_comp_link(sim, fr, fc) == 0);
        int mr = gms_body_set_mvect(sim, b, "moments", f);
        int mc = gms_comp_alloc(sim, GMS_COMP_MOMENT, "torque", f);
        const double Mo[3] = {1, 2, 3};
        T_OK(mr >= 0 && mc >= 0 && gms_comp_set_vector(sim, mc, Mo, NULL) == 0 && gms_comp_link(sim, mr, mc) == 0);
    }
    T_OK(gms_sim_link(sim) == 0);
    gms_state s0;
    gms_body_state(sim, bodies[0], &s0);
    T_OK(run_steps(sim, N) == 0);
    double rk[3], vk[3];
    cf_kepler_propagate(1.0, r0, v0, N * h, rk, vk);
    gms_state sr;
    T_OK(gms_body_state(sim, bodies[2], &sr) == 1);
    /* constant rate: Q(t) = (frame rotation by |w| t about w) (x) Q(0) */
    double wn = vnorm(w0), qrot[4] = {cos(wn * N * h / 2), 0, 0, 0}, qt[4];
    for (int i = 0; i < 3; i++) qrot[i + 1] = -w0[i] / wn * sin(wn * N * h / 2);
    q_mul(qt, qrot, s0.q);
    for (int v = 0; v < 2; v++) {
        gms_state st;
        T_OK(gms_body_state(sim, bodies[v], &st) == 3);
        T_CHECK(max_diff(st.w, w0, 3) == 0.0, "body %d: angular velocity changed by %.3g", v, max_diff(st.w, w0, 3));
        T_CHECK(q_dist(st.q, qt) < 1e-12, "body %d: attitude differs from constant-rate rotation by %.3g", v,
                q_dist(st.q, qt));
        T_CHECK(vdist(st.r, sr.r) < 1e-15 && vdist(st.v, sr.v) < 1e-15,
                "body %d: translation differs from the force-free particle by %.3g", v, vdist(st.r, sr.r));
        T_CHECK(vdist(st.r, rk) < 1e-9, "body %d: translation vs Kepler %.3g", v, vdist(st.r, rk));
    }
    gms_sim_destroy(sim);
}

/* ======================================================================== */
/* Bypassed states                                                           */
/* ======================================================================== */

static void fill(gms_state *st, double x)
{
    for (int i = 0; i < 3; i++) st->r[i] = st->v[i] = st->w[i] = x;
    for (int i = 0; i < 4; i++) st->q[i] = x;
}

static int all_equal(const double *a, int n, double x)
{
    for (int i = 0; i < n; i++)
        if (a[i] != x) return 0;
    return 1;
}

static void test_bypassed(void)
{
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 1, 0, 1.0, 0.1) == 0);
    T_OK(gms_sim_set_time(sim, 0.0, 0.01) == 0);
    int f = gms_frame_add(sim, "spin axes");
    int bt = gms_body_add(sim, "translation only", GMS_ROOT);
    int br = gms_body_add(sim, "rotation only", GMS_ROOT);
    int bn = gms_body_add(sim, "no state", GMS_ROOT);
    const double r0[3] = {1, 0, 0}, v0[3] = {0, 1, 0}, w0[3] = {0, 0, 1};
    T_OK(gms_body_set_tstate(sim, bt, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_pos(sim, bt, r0) == 0 && gms_body_set_vel(sim, bt, v0) == 0);
    T_OK(gms_body_set_rstate(sim, br, f, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_angvel(sim, br, w0) == 0);
    /* a translational state set and then bypassed again (frame -1) */
    T_OK(gms_body_set_tstate(sim, bn, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_tstate(sim, bn, -1, GMS_INTEG_RK4) == 0);
    T_OK(gms_sim_link(sim) == 0);
    for (int pass = 0; pass < 2; pass++) {
        gms_state st;
        fill(&st, 42.0);
        T_CHECK(gms_body_state(sim, bt, &st) == 1, "pass %d: translation-only valid bits", pass);
        T_OK(all_equal(st.q, 4, 42.0) && all_equal(st.w, 3, 42.0));
        T_OK(!all_equal(st.r, 3, 42.0));
        fill(&st, 42.0);
        T_CHECK(gms_body_state(sim, br, &st) == 2, "pass %d: rotation-only valid bits", pass);
        T_OK(all_equal(st.r, 3, 42.0) && all_equal(st.v, 3, 42.0));
        T_OK(max_diff(st.w, w0, 3) == 0.0);
        fill(&st, 42.0);
        T_CHECK(gms_body_state(sim, bn, &st) == 0, "pass %d: bypassed body valid bits", pass);
        T_OK(all_equal(st.r, 3, 42.0) && all_equal(st.v, 3, 42.0) && all_equal(st.q, 4, 42.0) &&
             all_equal(st.w, 3, 42.0));
        int tm, wm, qm;
        gms_body_methods(sim, bt, &tm, &wm, &qm);
        T_OK(tm == GMS_INTEG_RK4 && wm == -1 && qm == -1);
        gms_body_methods(sim, br, &tm, &wm, &qm);
        T_OK(tm == -1 && wm == GMS_INTEG_RK4);
        gms_body_methods(sim, bn, &tm, &wm, &qm);
        T_OK(tm == -1 && wm == -1 && qm == -1);
        T_OK(run_steps(sim, 50) == 0);
    }
    /* the rotation-only body turned by 1 rad/s about z for 1 s: Q = R3(1) */
    gms_state st;
    gms_body_state(sim, br, &st);
    double M[9], R[9];
    q_matrix(M, st.q);
    rot(R, 3, 1.0);
    T_CHECK(max_diff(M, R, 9) < 1e-10, "rotation-only body: attitude %.3g off R3(1)", max_diff(M, R, 9));
    gms_sim_destroy(sim);
}

/* ======================================================================== */
/* Forces with points of application                                         */
/* ======================================================================== */

/* A force at a point produces r x F about the CG; a pure moment adds; the
 * force accelerates the CG along C_IB F / m. One rectangular step from rest
 * gives the derivatives exactly. */
static void test_force_moment(void)
{
    const double h = 1e-3;
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1.0, 1.0) == 0);
    T_OK(gms_sim_set_time(sim, 0.0, h) == 0);
    int f = gms_frame_add(sim, "body");
    int b = gms_body_add(sim, "vehicle", GMS_ROOT);
    T_OK(gms_body_set_tstate(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RECTANGULAR) == 0);
    T_OK(gms_body_set_rstate(sim, b, f, GMS_INTEG_RECTANGULAR) == 0);
    T_OK(gms_body_set_quat(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RECTANGULAR) == 0);
    gms_euler_seq seq;
    gms_euler_parse(&seq, "3-2-1");
    const double ang[3] = {0.4, 0.3, -0.2};
    T_OK(gms_body_set_euler(sim, b, &seq, ang) == 0);
    int mp = gms_body_set_mprop(sim, b, "mass", f);
    int mc = gms_comp_alloc(sim, GMS_COMP_MASS, "structure", f);
    const double J[6] = {1, 2, 3, 0, 0, 0};
    T_OK(gms_comp_set_mass(sim, mc, 2.0, NULL, -1, J) == 0 && gms_comp_link(sim, mp, mc) == 0);
    int fr = gms_body_set_fvect(sim, b, "forces", f);
    int fc = gms_comp_alloc(sim, GMS_COMP_FORCE, "jet", f);
    const double F[3] = {0, 0, 1}, P[3] = {1, 0, 0};
    T_OK(gms_comp_set_vector(sim, fc, F, P) == 0 && gms_comp_link(sim, fr, fc) == 0);
    int mr = gms_body_set_mvect(sim, b, "moments", f);
    int mo = gms_comp_alloc(sim, GMS_COMP_MOMENT, "torquer", f);
    const double Mo[3] = {0, 0, 0.3};
    T_OK(gms_comp_set_vector(sim, mo, Mo, NULL) == 0 && gms_comp_link(sim, mr, mo) == 0);
    T_OK(gms_sim_link(sim) == 0);
    gms_state s0, s1;
    gms_body_state(sim, b, &s0);
    T_OK(gms_sim_step(sim) == 0);
    gms_body_state(sim, b, &s1);
    /* r x F = (1,0,0) x (0,0,1) = (0,-1,0); plus (0,0,0.3); J^-1 M */
    const double wd[3] = {0, -1.0 / 2, 0.3 / 3};
    for (int i = 0; i < 3; i++) T_NEAR(s1.w[i], h * wd[i], 1e-17);
    /* CG acceleration F_I / m with F_I = C_IB F_B */
    double M[9], FI[3];
    q_matrix(M, s0.q);
    mtvec(FI, M, F);
    for (int i = 0; i < 3; i++) T_NEAR(s1.v[i], h * FI[i] / 2.0, 1e-17);
    double ft[3], mt[3];
    T_OK(gms_body_force(sim, b, ft, mt) == 0);
    T_OK(max_diff(ft, F, 3) == 0 && max_diff(mt, Mo, 3) == 0);
    gms_sim_destroy(sim);
}

/* The CG moves in the structural frame: the class-3 transform carries it,
 * so body axes stay centred on the CG and the moment arm of a force is
 * taken from the current CG.  Frames: "body" (Rstate, summation axes) and
 * "structure", related by [B:S] = diag(-1, 1, -1) with the CG as origin. */
static void test_cg_transform(void)
{
    const double h = 1e-3;
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1.0, 1.0) == 0);
    T_OK(gms_sim_set_time(sim, 0.0, h) == 0);
    int fb = gms_frame_add(sim, "body");
    int fs = gms_frame_add(sim, "structure");
    int xbs = gms_xform_declare(sim, "[B:S]", fb, fs);
    const double Mbs[9] = {-1, 0, 0, 0, 1, 0, 0, 0, -1}, d0[3] = {0, 0, 0};
    T_OK(xbs >= 0 && gms_xform_set_cg(sim, xbs, Mbs, d0) == 0);
    int b = gms_body_add(sim, "vehicle", GMS_ROOT);
    T_OK(gms_body_set_tstate(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RECTANGULAR) == 0);
    T_OK(gms_body_set_rstate(sim, b, fb, GMS_INTEG_RECTANGULAR) == 0);
    T_OK(gms_body_set_quat(sim, b, GMS_FRAME_INERTIAL, GMS_INTEG_RECTANGULAR) == 0);
    int mp = gms_body_set_mprop(sim, b, "mass", fb);
    int c1 = gms_comp_alloc(sim, GMS_COMP_MASS, "core", fb);
    int c2 = gms_comp_alloc(sim, GMS_COMP_MASS, "tank", fb);
    const double J[6] = {1, 1, 1, 0, 0, 0};
    const double p1[3] = {0, 0, 0}, p2[3] = {2, 0, 0};
    T_OK(gms_comp_set_mass(sim, c1, 1.0, p1, fs, J) == 0 && gms_comp_link(sim, mp, c1) == 0);
    T_OK(gms_comp_set_mass(sim, c2, 1.0, p2, fs, J) == 0 && gms_comp_link(sim, mp, c2) == 0);
    int fr = gms_body_set_fvect(sim, b, "forces", fb);
    int fc = gms_comp_alloc(sim, GMS_COMP_FORCE, "jet", fs);
    const double F[3] = {0, 1, 0}, P[3] = {3, 0, 0};
    T_OK(gms_comp_set_vector(sim, fc, F, P) == 0 && gms_comp_link(sim, fr, fc) == 0);
    T_OK(gms_sim_link(sim) == 0);
    T_OK(gms_xform_class(sim, xbs) == GMS_XF_CG);
    /* after link: CG (1,0,0) in the structural frame, forwarded to [B:S] */
    double m, cg[3], Jt[9];
    T_OK(gms_body_mass(sim, b, &m, cg, Jt) == 0);
    T_NEAR(m, 2.0, 0);
    const double cg1[3] = {1, 0, 0}, J1[9] = {2, 0, 0, 0, 4, 0, 0, 0, 4};
    T_CHECK(max_diff(cg, cg1, 3) < 1e-15, "CG (%g, %g, %g)", cg[0], cg[1], cg[2]);
    T_CHECK(max_diff(Jt, J1, 9) < 1e-15, "J diag (%g, %g, %g)", Jt[0], Jt[4], Jt[8]);
    const gms_xf *x = gms_xform_eval(sim, xbs, 0.0);
    T_OK(x != NULL);
    if (x) T_CHECK(max_diff(x->d, cg1, 3) < 1e-15, "[B:S] origin (%g, %g, %g)", x->d[0], x->d[1], x->d[2]);
    T_OK(gms_sim_step(sim) == 0);
    gms_state s1;
    gms_body_state(sim, b, &s1);
    /* arm in body axes M (P - CG) = (-2,0,0), F_B = (0,1,0): M = (0,0,-2);
     * J = diag(2,4,4) -> wd = (0,0,-0.5) */
    T_NEAR(s1.w[0], 0.0, 1e-18);
    T_NEAR(s1.w[1], 0.0, 1e-18);
    T_NEAR(s1.w[2], -0.5 * h, 1e-17);
    /* F_I = C_IB M_BS F_S = (0,1,0) at the identity attitude; m = 2 */
    T_NEAR(s1.v[1], 0.5 * h, 1e-17);
    /* fill the tank: m2 = 3, the CG moves to (1.5,0,0) */
    T_OK(gms_comp_set_mass(sim, c2, 3.0, p2, fs, J) == 0);
    T_OK(gms_sim_step(sim) == 0);
    gms_state s2;
    gms_body_state(sim, b, &s2);
    T_OK(gms_body_mass(sim, b, &m, cg, Jt) == 0);
    const double cg2[3] = {1.5, 0, 0}, J2[9] = {2, 0, 0, 0, 5, 0, 0, 0, 5};
    T_NEAR(m, 4.0, 0);
    T_CHECK(max_diff(cg, cg2, 3) < 1e-15, "CG (%g, %g, %g)", cg[0], cg[1], cg[2]);
    T_CHECK(max_diff(Jt, J2, 9) < 1e-15, "J diag (%g, %g, %g)", Jt[0], Jt[4], Jt[8]);
    x = gms_xform_eval(sim, xbs, gms_sim_time(sim));
    T_OK(x != NULL);
    if (x) T_CHECK(max_diff(x->d, cg2, 3) < 1e-15, "[B:S] origin (%g, %g, %g)", x->d[0], x->d[1], x->d[2]);
    /* arm (-1.5,0,0): M = (0,0,-1.5), J33 = 5 -> wd3 = -0.3; the rate is
     * about the principal axis 3, so no gyroscopic coupling */
    T_NEAR(s2.w[2] - s1.w[2], -0.3 * h, 1e-17);
    T_NEAR(s2.w[0], 0.0, 1e-18);
    T_NEAR(s2.w[1], 0.0, 1e-18);
    /* the force in inertial axes turned with the body by -0.5 h^2 about z;
     * m = 4 now */
    T_NEAR(s2.v[1] - s1.v[1], 0.25 * h, 1e-12);
    /* a point fixed in the structure maps through [B:S] relative to the CG */
    {
        int xsb = gms_xform_lookup(sim, fs, fb);
        T_OK(xsb >= 0 && gms_xform_class(sim, xsb) == GMS_XF_INVERSE);
        const gms_xf *xi = gms_xform_eval(sim, xsb, gms_sim_time(sim));
        double pb[3] = {0, 0, 0}, ps[3];
        if (xi) {
            gms_xf_point(xi, pb, ps);
            T_CHECK(max_diff(ps, cg2, 3) < 1e-15, "body origin in structure (%g, %g, %g)", ps[0], ps[1], ps[2]);
        }
    }
    gms_sim_destroy(sim);
}

/* Inertia of a component given in its own axes is rotated into the
 * summation axes (M J M^T) and moved to the total CG (parallel axes), and
 * Euler's equations use it: a moment about body z from rest gives
 * wd = J^-1 M exactly after one rectangular step. */
static void test_inertia_rotation(void)
{
    const double h = 1e-3;
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 0, 1.0, 1.0) == 0);
    T_OK(gms_sim_set_time(sim, 0.0, h) == 0);
    int fb = gms_frame_add(sim, "body"), fs = gms_frame_add(sim, "payload");
    int x = gms_xform_declare(sim, "[B:P]", fb, fs);
    double Mbp[9], A[9];
    rot(Mbp, 3, 0.3);
    rot(A, 1, -0.7);
    mmul(Mbp, A, Mbp);
    T_OK(gms_xform_set_constant(sim, x, Mbp, NULL) == 0);
    int b = gms_body_add(sim, "vehicle", GMS_ROOT);
    T_OK(gms_body_set_rstate(sim, b, fb, GMS_INTEG_RECTANGULAR) == 0);
    int mp = gms_body_set_mprop(sim, b, "mass", fb);
    int c1 = gms_comp_alloc(sim, GMS_COMP_MASS, "core", fb);
    int c2 = gms_comp_alloc(sim, GMS_COMP_MASS, "payload", fs);
    const double J1[6] = {4, 5, 6, 0, 0, 0}, J2[6] = {1, 2, 2.5, 0.1, -0.2, 0.3};
    const double p1[3] = {0, 0, 0}, p2[3] = {0, 0, 0};
    T_OK(gms_comp_set_mass(sim, c1, 3.0, p1, fb, J1) == 0 && gms_comp_link(sim, mp, c1) == 0);
    T_OK(gms_comp_set_mass(sim, c2, 1.0, p2, fb, J2) == 0 && gms_comp_link(sim, mp, c2) == 0);
    int mr = gms_body_set_mvect(sim, b, "moments", fb);
    int mc = gms_comp_alloc(sim, GMS_COMP_MOMENT, "torquer", fb);
    const double Mo[3] = {0.2, -0.1, 1.0};
    T_OK(gms_comp_set_vector(sim, mc, Mo, NULL) == 0 && gms_comp_link(sim, mr, mc) == 0);
    T_OK(gms_sim_link(sim) == 0);
    /* expected: J1 + M J2 M^T (both CGs at the origin) */
    double J2f[9] = {J2[0], J2[3], J2[5], J2[3], J2[1], J2[4], J2[5], J2[4], J2[2]}, T9[9], Mt[9], Je[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) Mt[3 * i + j] = Mbp[3 * j + i];
    mmul(T9, Mbp, J2f);
    mmul(Je, T9, Mt);
    Je[0] += J1[0];
    Je[4] += J1[1];
    Je[8] += J1[2];
    double m, cg[3], J[9];
    T_OK(gms_body_mass(sim, b, &m, cg, J) == 0);
    T_CHECK(max_diff(J, Je, 9) < 1e-14, "summed inertia differs from J1 + M J2 M^T by %.3g", max_diff(J, Je, 9));
    T_OK(gms_sim_step(sim) == 0);
    gms_state st;
    gms_body_state(sim, b, &st);
    /* J w1 = h M */
    double Jw[3];
    for (int i = 0; i < 3; i++) Jw[i] = Je[3 * i] * st.w[0] + Je[3 * i + 1] * st.w[1] + Je[3 * i + 2] * st.w[2];
    for (int i = 0; i < 3; i++) T_NEAR(Jw[i], h * Mo[i], 1e-16);
    gms_sim_destroy(sim);
}

int main(void)
{
    T_RUN(test_torque_free_published);
    T_RUN(test_torque_free_regimes);
    T_RUN(test_rotation_orders);
    T_RUN(test_rotation_switch);
    T_RUN(test_euler_init);
    T_RUN(test_massless);
    T_RUN(test_bypassed);
    T_RUN(test_force_moment);
    T_RUN(test_cg_transform);
    T_RUN(test_inertia_rotation);
    T_END();
}
