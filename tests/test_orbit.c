/* Translational physics of the core through the public API: two-body
 * propagation against the universal-variable Kepler solution and the
 * published Curtis case, observed convergence orders of every method,
 * invariants (with and without J2), a method switch in the middle of a run,
 * the paper's first-order multistep start, Clohessy-Wiltshire relative
 * motion, and the zonal gravity field against the gradient of its potential
 * (spec/quality.md, Fidelity).  Measured numbers are printed, the bounds
 * asserted. */
#include "gms/gms.h"
#include "closed_forms.h"
#include "t.h"
#include "tmath.h"
#include "tsim.h"

#include <stdlib.h>

/* ---- small helpers ---- */






/* A simulation with point-mass (degree 0) or zonal gravity, step h. */
static gms_sim *new_sim(int degree, double mu, double R, double h)
{
    gms_sim *sim = gms_sim_create();
    if (!sim) return NULL;
    if (gms_gravity_set(sim, 1, degree, mu, R) || gms_sim_set_time(sim, 0.0, h)) {
        gms_sim_destroy(sim);
        return NULL;
    }
    return sim;
}

/* A body with a translational state in "inertial".  generic = 1 gives it a
 * mass and a rotational state as well, so it is propagated by the general
 * 6-DOF path instead of the particle fast path. */
static int add_orbiter(gms_sim *sim, const char *name, int method, const double r0[3], const double v0[3],
                       int generic)
{
    int b = gms_body_add(sim, name, GMS_ROOT);
    if (b < 0) return b;
    if (gms_body_set_tstate(sim, b, GMS_FRAME_INERTIAL, method) || gms_body_set_pos(sim, b, r0) ||
        gms_body_set_vel(sim, b, v0))
        return -1;
    if (generic) {
        char fname[64];
        snprintf(fname, sizeof fname, "%s body", name);
        int f = gms_frame_add(sim, fname);
        if (f < 0) return -1;
        if (gms_body_set_rstate(sim, b, f, method) || gms_body_set_quat(sim, b, GMS_FRAME_INERTIAL, method))
            return -1;
        int root = gms_body_set_mprop(sim, b, "mass", f);
        int c = gms_comp_alloc(sim, GMS_COMP_MASS, "structure", f);
        const double J[6] = {1, 2, 3, 0, 0, 0};
        if (root < 0 || c < 0 || gms_comp_set_mass(sim, c, 10.0, NULL, -1, J) || gms_comp_link(sim, root, c))
            return -1;
    }
    return b;
}

/* Propagate one body from r0, v0 for N steps of h; final state in r, v.
 * Returns 0 or the failing status. */
static int propagate(int method, int generic, int paper_start, double mu, const double r0[3],
                     const double v0[3], double h, long N, double r[3], double v[3])
{
    gms_sim *sim = new_sim(0, mu, 1.0, h);
    if (!sim) return -1;
    int rc = -1;
    gms_sim_set_start(sim, paper_start);
    int b = add_orbiter(sim, "sat", method, r0, v0, generic);
    if (b < 0 || gms_sim_link(sim)) goto out;
    if ((rc = run_steps(sim, N))) goto out;
    gms_state st;
    rc = (gms_body_state(sim, b, &st) & 1) ? 0 : -1;
    memcpy(r, st.r, sizeof st.r);
    memcpy(v, st.v, sizeof st.v);
out:
    if (rc) fprintf(stderr, "propagate: %s\n", gms_sim_error(sim));
    gms_sim_destroy(sim);
    return rc;
}

/* ======================================================================== */
/* Two-body                                                                  */
/* ======================================================================== */

/* Curtis, Example 3.7: to near round-off against the Kepler solution with
 * RK4 and Cowell at a small step, and to ~1e-3 against the book. */
static void test_curtis_3_7(void)
{
    const double mu = 398600.0;
    const double r0[3] = {7000.0, -12124.0, 0.0}, v0[3] = {2.6679, 4.6210, 0.0};
    const double rb[3] = {-3297.8, 7413.4, 0.0}, vb[3] = {-8.2976, -0.96404, 0.0};
    double rk[3], vk[3];
    T_OK(cf_kepler_propagate(mu, r0, v0, 3600.0, rk, vk) == 0);
    const int methods[2] = {GMS_INTEG_RK4, GMS_INTEG_COWELL};
    for (int g = 0; g < 2; g++)
        for (int i = 0; i < 2; i++) {
            double r[3], v[3];
            /* h = 1 s: truncation far below round-off for both methods.
             * RK4 lands at ~2e-14.  Cowell's Stoermer recursion
             * r+ = 2 r - r- + h^2 sum(...) accumulates round-off as a random
             * walk of second differences, ~N^1.5 eps = 2.4e-11 at N = 3600
             * (measured 2.6e-11, growing with N while the step shrinks:
             * 1.1e-12 at h = 8 s, 4.1e-12 at 2 s, 4.8e-11 at 0.5 s) */
            const double tol = methods[i] == GMS_INTEG_RK4 ? 1e-12 : 1e-10;
            T_OK(propagate(methods[i], g, 0, mu, r0, v0, 1.0, 3600, r, v) == 0);
            double er = vdist(r, rk) / vnorm(rk), ev = vdist(v, vk) / vnorm(vk);
            printf("curtis 3.7 %-6s %s: |dr|/r = %.3g, |dv|/v = %.3g (vs Kepler); vs book %.3g, %.3g\n",
                   gms_integ_name(methods[i]), g ? "6-DOF   " : "particle", er, ev,
                   vdist(r, rb) / vnorm(rb), vdist(v, vb) / vnorm(vb));
            T_CHECK(er < tol, "%s: relative position error %.3g", gms_integ_name(methods[i]), er);
            T_CHECK(ev < tol, "%s: relative velocity error %.3g", gms_integ_name(methods[i]), ev);
            T_CHECK(vdist(r, rb) < 1e-3 * vnorm(rb), "r = (%.4f, %.4f, %.4f)", r[0], r[1], r[2]);
            T_CHECK(vdist(v, vb) < 1e-3 * vnorm(vb), "v = (%.6f, %.6f, %.6f)", v[0], v[1], v[2]);
            T_NEAR(r[2], 0.0, 0.0);   /* planar orbit stays planar, exactly */
        }
}

/* The particle fast path and the general 6-DOF path are the same
 * arithmetic: they agree to round-off, for every method. */
static void test_fast_vs_generic(void)
{
    const double r0[3] = {0.5, 0, 0}, v0[3] = {0, sqrt(3.0), 0};
    for (int m = 0; m < GMS_INTEG_COUNT; m++) {
        double r1[3], v1[3], r2[3], v2[3];
        T_OK(propagate(m, 0, 0, 1.0, r0, v0, 0.01, 200, r1, v1) == 0);
        T_OK(propagate(m, 1, 0, 1.0, r0, v0, 0.01, 200, r2, v2) == 0);
        T_CHECK(vdist(r1, r2) < 1e-13 && vdist(v1, v2) < 1e-13, "%s: particle vs 6-DOF differ by %.3g, %.3g",
                gms_integ_name(m), vdist(r1, r2), vdist(v1, v2));
    }
}

/* Observed order on the e = 0.5 orbit (mu = 1, a = 1) from periapsis to
 * t = 2, N = 100 .. 1600 steps. */
static void test_convergence_orders(void)
{
    const double r0[3] = {0.5, 0, 0}, v0[3] = {0, sqrt(3.0), 0};
    double rk[3], vk[3], re[3], ve[3];
    T_OK(cf_kepler_propagate(1.0, r0, v0, 2.0, rk, vk) == 0);
    /* the independent elliptic solution agrees with the universal one */
    cf_kepler_ellipse(1.0, 1.0, 0.5, 2.0, re, ve);
    T_CHECK(vdist(re, rk) < 1e-13, "Kepler solutions differ by %.3g", vdist(re, rk));
    const int N[5] = {100, 200, 400, 800, 1600};
    /* expected order ranges (rectangular and trapezoidal are first and
     * second order; RK4 fourth; Cowell is a 6-point method: at least 4) */
    const double lo[4] = {0.85, 1.85, 3.7, 4.0}, hi[4] = {1.15, 2.15, 4.3, 7.5};
    for (int g = 0; g < 2; g++)
        for (int m = 0; m < GMS_INTEG_COUNT; m++) {
            double err[5];
            int Nf[5], nf = 0;
            double efit[5];
            for (int i = 0; i < 5; i++) {
                double r[3], v[3];
                int rc = propagate(m, g, 0, 1.0, r0, v0, 2.0 / N[i], N[i], r, v);
                T_OK(rc == 0);
                err[i] = rc ? NAN : vdist(r, rk);
                /* fit only where the error is far above round-off (the
                 * floor is ~1e-14 for the one-step methods and ~1e-12 for
                 * Cowell at N = 1600, see test_curtis_3_7) */
                if (err[i] > 1e-11) {
                    Nf[nf] = N[i];
                    efit[nf++] = err[i];
                }
            }
            double p = fit_order(Nf, efit, nf);
            printf("order %-11s %s: err(N=100..1600) = %.3g %.3g %.3g %.3g %.3g, fitted order %.3f (%d points)\n",
                   gms_integ_name(m), g ? "6-DOF   " : "particle", err[0], err[1], err[2], err[3], err[4], p, nf);
            T_CHECK(nf >= 3, "%s: only %d points above round-off", gms_integ_name(m), nf);
            T_CHECK(p >= lo[m] && p <= hi[m], "%s: observed order %.3f not in [%.2f, %.2f]", gms_integ_name(m), p,
                    lo[m], hi[m]);
            /* monotone convergence */
            for (int i = 0; i + 1 < 5; i++)
                T_CHECK(err[i + 1] < err[i] || err[i + 1] < 1e-11, "%s: error grew from N=%d to N=%d",
                        gms_integ_name(m), N[i], N[i + 1]);
        }
}

/* Energy and angular momentum of the two-body problem. */
static void test_invariants_2body(void)
{
    const double r0[3] = {0.5, 0, 0}, v0[3] = {0, sqrt(3.0), 0.1};
    const double E0 = cf_energy_2body(1.0, r0, v0);
    double h0[3];
    cf_angmom(r0, v0, h0);
    const int methods[2] = {GMS_INTEG_RK4, GMS_INTEG_COWELL};
    for (int i = 0; i < 2; i++) {
        gms_sim *sim = new_sim(0, 1.0, 1.0, 1e-3);
        int b = add_orbiter(sim, "sat", methods[i], r0, v0, 0);
        T_OK(b >= 0 && gms_sim_link(sim) == 0);
        double dE = 0, dh = 0;
        int nbad = 0;
        for (int k = 0; k < 20; k++) {   /* 20 x 500 steps: t = 10, > 1 period */
            nbad += run_steps(sim, 500) != 0;
            gms_state st;
            gms_body_state(sim, b, &st);
            double h[3];
            cf_angmom(st.r, st.v, h);
            dE = fmax(dE, fabs(cf_energy_2body(1.0, st.r, st.v) - E0) / fabs(E0));
            dh = fmax(dh, vdist(h, h0) / vnorm(h0));
        }
        T_CHECK(nbad == 0, "%s", gms_sim_error(sim));
        printf("invariants %-6s h=1e-3 t=10: max |dE/E| = %.3g, max |dh|/h = %.3g\n", gms_integ_name(methods[i]), dE,
               dh);
        T_CHECK(dE < 1e-11, "%s: energy drift %.3g", gms_integ_name(methods[i]), dE);
        T_CHECK(dh < 1e-11, "%s: angular momentum drift %.3g", gms_integ_name(methods[i]), dh);
        gms_sim_destroy(sim);
    }
}

/* With J2 the energy including the J2 potential and h_z are conserved; the
 * point-mass energy is not. */
static void test_invariants_j2(void)
{
    const double mu = 3.986004418e14, R = 6378137.0, J2 = 1.08262668e-3;
    /* an eccentric, inclined LEO orbit: 700 km x ~2300 km, i = 50 deg */
    const double r0[3] = {R + 700e3, 0, 0};
    const double vc = 7.9e3, inc = 50 * CF_PI / 180;
    const double v0[3] = {0, vc * cos(inc), vc * sin(inc)};
    const double E0 = cf_energy_j2(mu, J2, R, r0, v0);
    const double hz0 = r0[0] * v0[1] - r0[1] * v0[0];
    const double Ep0 = cf_energy_2body(mu, r0, v0);
    const int methods[2] = {GMS_INTEG_RK4, GMS_INTEG_COWELL};
    for (int i = 0; i < 2; i++) {
        gms_sim *sim = new_sim(2, mu, R, 2.0);
        T_OK(gms_gravity_set_zonal(sim, 2, J2) == 0);
        /* the default J2 is that of conventions.md */
        int on, deg;
        double gm, gr;
        gms_gravity_get(sim, &on, &deg, &gm, &gr);
        T_OK(on == 1 && deg == 2 && gm == mu && gr == R);
        int b = add_orbiter(sim, "sat", methods[i], r0, v0, 0);
        T_OK(b >= 0 && gms_sim_link(sim) == 0);
        double dE = 0, dhz = 0, dEp = 0;
        int nbad = 0;
        for (int k = 0; k < 60; k++) {   /* 60 x 100 x 2 s = 12000 s, ~1.8 orbits */
            nbad += run_steps(sim, 100) != 0;
            gms_state st;
            gms_body_state(sim, b, &st);
            dE = fmax(dE, fabs(cf_energy_j2(mu, J2, R, st.r, st.v) - E0) / fabs(E0));
            dhz = fmax(dhz, fabs(st.r[0] * st.v[1] - st.r[1] * st.v[0] - hz0) / fabs(hz0));
            dEp = fmax(dEp, fabs(cf_energy_2body(mu, st.r, st.v) - Ep0) / fabs(Ep0));
        }
        T_CHECK(nbad == 0, "%s", gms_sim_error(sim));
        printf("J2 %-6s h=2 s, 12000 s: max |dE_J2/E| = %.3g, |dh_z/h_z| = %.3g; point-mass energy varies %.3g\n",
               gms_integ_name(methods[i]), dE, dhz, dEp);
        T_CHECK(dE < 1e-10, "%s: J2 energy drift %.3g", gms_integ_name(methods[i]), dE);
        T_CHECK(dhz < 1e-10, "%s: h_z drift %.3g", gms_integ_name(methods[i]), dhz);
        T_CHECK(dEp > 1e-4, "%s: point-mass energy varies only %.3g (is J2 acting?)", gms_integ_name(methods[i]),
                dEp);
        gms_sim_destroy(sim);
    }
}

/* Gravity through a tilted, spinning "geographic" frame (a massless Earth
 * body with Rstate "geographic", as in section 8): the acceleration is
 * computed in geographic axes from the converted position and converted
 * back.  The zonal field is axisymmetric about the Earth's pole, so the
 * energy with the J2 potential at the geographic position and the angular
 * momentum along the (inertially fixed) pole are conserved; a transposed
 * conversion would break both. */
static void test_gravity_tilted_earth(void)
{
    const double mu = 3.986004418e14, R = 6378137.0, J2 = 1.08262668e-3;
    gms_sim *sim = new_sim(2, mu, R, 2.0);
    T_OK(gms_gravity_set_zonal(sim, 2, J2) == 0);
    int earth = gms_body_add(sim, "Earth", GMS_ROOT);
    const double wE[3] = {0, 0, 7.2921151467e-5 * 10};   /* ten times the Earth rate */
    const double tilt[3] = {0.4, 0.5, 0.2};
    gms_euler_seq seq;
    gms_euler_parse(&seq, "Yaw-Pitch-Roll");
    T_OK(gms_body_set_rstate(sim, earth, GMS_FRAME_GEOGRAPHIC, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_quat(sim, earth, GMS_FRAME_INERTIAL, GMS_INTEG_RK4) == 0);
    T_OK(gms_body_set_angvel(sim, earth, wE) == 0 && gms_body_set_euler(sim, earth, &seq, tilt) == 0);
    const double r0[3] = {R + 700e3, 0, 0}, v0[3] = {0, 7.9e3 * cos(0.3), 7.9e3 * sin(0.3)};
    int b = add_orbiter(sim, "sat", GMS_INTEG_RK4, r0, v0, 0);
    T_OK(b >= 0 && gms_sim_link(sim) == 0);
    gms_state se, st;
    gms_body_state(sim, earth, &se);
    double M[9], pole[3], rg[3];
    gms_q_to_m3(M, se.q);
    gms_m3_tvec(pole, M, (const double[3]){0, 0, 1});   /* the pole in inertial axes */
    gms_m3_vec(rg, M, r0);
    const double E0 = cf_energy_j2(mu, J2, R, rg, v0);
    double h0[3];
    cf_angmom(r0, v0, h0);
    const double hp0 = vdot(h0, pole);
    double dE = 0, dhp = 0, dhz = 0, dp = 0;
    int nbad = 0;
    for (int k = 0; k < 60; k++) {
        nbad += run_steps(sim, 100) != 0;
        gms_body_state(sim, earth, &se);
        gms_body_state(sim, b, &st);
        gms_q_to_m3(M, se.q);
        double p[3], h[3];
        gms_m3_tvec(p, M, (const double[3]){0, 0, 1});
        dp = fmax(dp, vdist(p, pole));
        gms_m3_vec(rg, M, st.r);
        cf_angmom(st.r, st.v, h);
        dE = fmax(dE, fabs(cf_energy_j2(mu, J2, R, rg, st.v) - E0) / fabs(E0));
        dhp = fmax(dhp, fabs(vdot(h, pole) - hp0) / vnorm(h0));
        dhz = fmax(dhz, fabs(h[2] - h0[2]) / vnorm(h0));
    }
    T_CHECK(nbad == 0, "%s", gms_sim_error(sim));
    printf("J2, tilted spinning Earth: |dE_J2/E| = %.3g, |dh.pole|/h = %.3g (h_z inertial varies %.3g), pole moved "
           "%.3g\n",
           dE, dhp, dhz, dp);
    T_CHECK(dp < 1e-12, "the pole moved by %.3g", dp);
    T_CHECK(dE < 1e-10, "energy with J2 through the geographic frame drifts %.3g", dE);
    T_CHECK(dhp < 1e-10, "polar angular momentum drifts %.3g", dhp);
    T_CHECK(dhz > 1e-5, "inertial h_z should vary with a tilted pole (%.3g)", dhz);
    gms_sim_destroy(sim);
}

/* Switching methods between steps: no jump.  RK4 for 100 steps, Cowell for
 * 100 (its history rebuilt from the state at the switch: RK4's order is
 * below Cowell's), trapezoidal for 200, on the e = 0.5 orbit at N = 400;
 * compared with a run that keeps RK4 and with the new methods' own error
 * from the switch point on. */
static void test_method_switch(void)
{
    const double r0[3] = {0.5, 0, 0}, v0[3] = {0, sqrt(3.0), 0};
    const long N = 400;
    const double h = 2.0 / N;
    for (int g = 0; g < 2; g++) {
        gms_sim *sim = new_sim(0, 1.0, 1.0, h);
        int b = add_orbiter(sim, "switched", GMS_INTEG_RK4, r0, v0, g);
        int ref = add_orbiter(sim, "reference", GMS_INTEG_RK4, r0, v0, g);
        T_OK(b >= 0 && ref >= 0 && gms_sim_link(sim) == 0);
        double max_jump = 0, err_cowell = 0, err_rk4 = 0, err_trap = 0;
        double prev_r[3], prev_ref[3];
        gms_state st, sr;
        int nbad = 0;
        for (long k = 0; k < N; k++) {
            if (k == 100) {
                T_OK(gms_body_set_methods(sim, b, GMS_INTEG_COWELL, GMS_INTEG_COWELL, GMS_INTEG_COWELL) == 0);
                int tm, wm, qm;
                gms_body_methods(sim, b, &tm, &wm, &qm);
                T_OK(tm == GMS_INTEG_COWELL);
            }
            if (k == 200) T_OK(gms_body_set_methods(sim, b, GMS_INTEG_TRAPEZOIDAL, -1, -1) == 0);
            gms_body_state(sim, b, &st);
            gms_body_state(sim, ref, &sr);
            memcpy(prev_r, st.r, sizeof prev_r);
            memcpy(prev_ref, sr.r, sizeof prev_ref);
            nbad += gms_sim_step(sim) != 0;
            gms_body_state(sim, b, &st);
            gms_body_state(sim, ref, &sr);
            double rk[3], vk[3];
            cf_kepler_propagate(1.0, r0, v0, (double)(k + 1) * h, rk, vk);
            /* the step taken differs from the reference step by the local
             * error of the methods only, also on the steps of the switch */
            double d1[3], d2[3];
            for (int i = 0; i < 3; i++) {
                d1[i] = st.r[i] - prev_r[i];
                d2[i] = sr.r[i] - prev_ref[i];
            }
            if (k < 200) max_jump = fmax(max_jump, vdist(d1, d2));
            if (k >= 100 && k < 200) {
                err_cowell = fmax(err_cowell, vdist(st.r, rk));
                err_rk4 = fmax(err_rk4, vdist(sr.r, rk));
            }
            if (k == 199) {
                /* the trapezoidal bound: a pure trapezoidal run from the
                 * exact state at the switch, 200 steps */
                double rt[3], vt[3];
                propagate(GMS_INTEG_TRAPEZOIDAL, 0, 0, 1.0, rk, vk, h, 200, rt, vt);
                double rf[3], vf[3];
                cf_kepler_propagate(1.0, r0, v0, 2.0, rf, vf);
                err_trap = vdist(rt, rf);
            }
        }
        T_CHECK(nbad == 0, "%s", gms_sim_error(sim));
        double rf[3], vf[3];
        cf_kepler_propagate(1.0, r0, v0, 2.0, rf, vf);
        double err_end = vdist(st.r, rf);
        printf("switch %s: max step difference to RK4 (steps 0-199) %.3g; Cowell phase err %.3g (RK4 %.3g); "
               "final err %.3g (pure trapezoidal from switch %.3g)\n",
               g ? "6-DOF   " : "particle", max_jump, err_cowell, err_rk4, err_end, err_trap);
        /* no jump: the increments differ by local errors (~1e-10 here) */
        T_CHECK(max_jump < 1e-8, "jump at a method switch: %.3g", max_jump);
        /* in the Cowell phase the error stays at the RK4 level (Cowell's own
         * truncation is smaller; a bad history would not be) */
        T_CHECK(err_cowell < 2 * err_rk4 + 1e-12, "Cowell phase error %.3g vs RK4 %.3g", err_cowell, err_rk4);
        /* after switching to trapezoidal, the error is that method's */
        T_CHECK(err_end < 1.5 * err_trap && err_end > 0.5 * err_trap, "final error %.3g vs trapezoidal bound %.3g",
                err_end, err_trap);
        gms_sim_destroy(sim);
    }
}

/* The paper's first-order backward start still converges, but starts the
 * multistep history with a larger error than the default RK4 start. */
static void test_paper_start(void)
{
    const double r0[3] = {0.5, 0, 0}, v0[3] = {0, sqrt(3.0), 0};
    double rk[3], vk[3];
    cf_kepler_propagate(1.0, r0, v0, 2.0, rk, vk);
    const int N[4] = {200, 400, 800, 1600};
    double ep[4], ed[4];
    for (int i = 0; i < 4; i++) {
        double r[3], v[3];
        T_OK(propagate(GMS_INTEG_COWELL, 0, 1, 1.0, r0, v0, 2.0 / N[i], N[i], r, v) == 0);
        ep[i] = vdist(r, rk);
        T_OK(propagate(GMS_INTEG_COWELL, 0, 0, 1.0, r0, v0, 2.0 / N[i], N[i], r, v) == 0);
        ed[i] = vdist(r, rk);
    }
    double p = fit_order(N, ep, 4);
    printf("paper start: err = %.3g %.3g %.3g %.3g (order %.2f); default start %.3g %.3g %.3g %.3g\n", ep[0], ep[1],
           ep[2], ep[3], p, ed[0], ed[1], ed[2], ed[3]);
    /* The backward Euler step leaves the history positions wrong by
     * O(h^2); the Stoermer recursion reads r_{n-1}, so that is an O(h)
     * velocity error and the whole run becomes first order.  Converging
     * (order ~1), but far less accurate than the default start. */
    T_CHECK(p > 0.8 && p < 1.5, "paper start: observed order %.3f", p);
    for (int i = 0; i < 4; i++) T_CHECK(ep[i] > 1e3 * ed[i], "N=%d: paper %.3g vs default %.3g", N[i], ep[i], ed[i]);
    T_CHECK(ep[3] < ep[0] / 6, "paper start does not converge: %.3g -> %.3g", ep[0], ep[3]);
}

/* ======================================================================== */
/* Clohessy-Wiltshire                                                        */
/* ======================================================================== */

/* Relative position of the deputy in the chief's LVLH axes (x radial, y
 * along-track, z orbit normal). */
static void lvlh(const double rc[3], const double vc[3], const double rd[3], const double vd[3], double x[3],
                 double xd[3])
{
    double ex[3], ez[3], ey[3], hz[3], dr[3], dv[3];
    double rn = vnorm(rc);
    for (int i = 0; i < 3; i++) ex[i] = rc[i] / rn;
    vcross(hz, rc, vc);
    double hn = vnorm(hz);
    for (int i = 0; i < 3; i++) ez[i] = hz[i] / hn;
    vcross(ey, ez, ex);
    for (int i = 0; i < 3; i++) {
        dr[i] = rd[i] - rc[i];
        dv[i] = vd[i] - vc[i];
    }
    /* frame rate of LVLH: w = h/r^2 about ez; relative velocity in LVLH */
    double w[3], wxr[3];
    for (int i = 0; i < 3; i++) w[i] = ez[i] * hn / (rn * rn);
    vcross(wxr, w, dr);
    for (int i = 0; i < 3; i++) dv[i] -= wxr[i];
    x[0] = vdot(dr, ex);
    x[1] = vdot(dr, ey);
    x[2] = vdot(dr, ez);
    xd[0] = vdot(dv, ex);
    xd[1] = vdot(dv, ey);
    xd[2] = vdot(dv, ez);
}

/* Curvilinear relative coordinates: radial = |rd| - |rc|, along-track =
 * |rc| times the angle from rc to rd about the chief's orbit normal. */
static void curvilinear(const double rc[3], const double vc[3], const double rd[3], double xc[2])
{
    double hz[3], c[3];
    vcross(hz, rc, vc);
    vcross(c, rc, rd);
    double ang = atan2(vdot(c, hz) / vnorm(hz), vdot(rc, rd));
    xc[0] = vnorm(rd) - vnorm(rc);
    xc[1] = vnorm(rc) * ang;
}

static void cw_case(const char *what, const double dv0[3], double frac, double y_book, double *rel_cw,
                    double *rel_book)
{
    const double mu = 1.4076441757e16, n = 1.131815498e-3;
    const double a = cbrt(mu / (n * n));
    const double T = 2 * CF_PI / n * frac;
    const long N = (long)(4000 * frac);
    const double h = T / (double)N;
    const double rc0[3] = {a, 0, 0}, vc0[3] = {0, n * a, 0};
    /* dv0 in LVLH: x radial = +X, y along-track = +Y, z = +Z here */
    const double vd0[3] = {vc0[0] + dv0[0], vc0[1] + dv0[1], vc0[2] + dv0[2]};
    gms_sim *sim = gms_sim_create();
    T_OK(gms_sim_set_units(sim, GMS_UNITS_ENGLISH) == 0);
    T_OK(gms_gravity_set(sim, 1, 0, mu, 20925646.3255) == 0);
    T_OK(gms_sim_set_time(sim, 0.0, h) == 0);
    int c = add_orbiter(sim, "chief", GMS_INTEG_RK4, rc0, vc0, 0);
    int d = add_orbiter(sim, "deputy", GMS_INTEG_RK4, rc0, vd0, 0);
    T_OK(c >= 0 && d >= 0 && gms_sim_link(sim) == 0);
    T_OK(run_steps(sim, N) == 0);
    gms_state sc, sd;
    gms_body_state(sim, c, &sc);
    gms_body_state(sim, d, &sd);
    /* the simulation against the exact (nonlinear) two-body motion */
    double rck[3], vck[3], rdk[3], vdk[3];
    cf_kepler_propagate(mu, rc0, vc0, T, rck, vck);
    cf_kepler_propagate(mu, rc0, vd0, T, rdk, vdk);
    double x[3], xd[3], xk[3], xkd[3], xcw[3], vcw[3];
    lvlh(sc.r, sc.v, sd.r, sd.v, x, xd);
    lvlh(rck, vck, rdk, vdk, xk, xkd);
    const double zero[3] = {0, 0, 0};
    cf_cw_state(n, zero, dv0, T, xcw, vcw);
    double sep = vnorm(xcw);
    *rel_cw = vdist(x, xcw) / sep;
    *rel_book = fabs(x[1] - y_book) / fabs(y_book);
    double xc[2];
    curvilinear(sc.r, sc.v, sd.r, xc);
    double rel_curv = hypot(xc[0] - xcw[0], xc[1] - xcw[1]) / sep;
    printf("CW %s: y = %.3f ft (CW %.3f, book %.2f), x = %.3f ft (CW %.3f); |sim - Kepler| = %.3g ft; "
           "|sim - CW|/|r| = %.3g rectilinear, %.3g curvilinear (y_c = %.3f, x_c = %.3f)\n",
           what, x[1], xcw[1], y_book, x[0], xcw[0], vdist(x, xk), *rel_cw, rel_curv, xc[1], xc[0]);
    /* the simulation is the two-body motion to integration accuracy */
    T_CHECK(vdist(x, xk) < 1e-4, "%s: relative position differs from Kepler by %.3g ft", what, vdist(x, xk));
    /* CW is the linearization.  In rectilinear LVLH coordinates the
     * curvature of the orbit shows as x ~ -y^2/(2a) (-6.2 ft after one
     * revolution, 4e-4 of the separation); in curvilinear coordinates what
     * is left is second order in dv/v = 4e-5 (1.6e-4 along-track, 6e-5
     * radial).  The honest bound is 1e-3 relative. */
    T_CHECK(*rel_cw < 1e-3, "%s: CW mismatch %.3g", what, *rel_cw);
    T_CHECK(rel_curv < 3e-4, "%s: curvilinear CW mismatch %.3g", what, rel_curv);
    T_CHECK(*rel_book < 1e-3, "%s: y = %.3f vs %.2f", what, x[1], y_book);
    T_CHECK(fabs(xcw[1] - y_book) < 0.01, "%s: CW closed form y = %.4f vs book %.2f", what, xcw[1], y_book);
    gms_sim_destroy(sim);
}

static void test_clohessy_wiltshire(void)
{
    const double n = 1.131815498e-3;
    double a, b;
    const double along[3] = {0, 1, 0}, radial[3] = {1, 0, 0};
    cw_case("+1 ft/s along-track, 1 rev", along, 1.0, -6 * CF_PI / n, &a, &b);
    T_NEAR(-6 * CF_PI / n, -16654.27, 0.01);
    cw_case("+1 ft/s radial, 1/2 rev", radial, 0.5, -4 / n, &a, &b);
    T_NEAR(-4 / n, -3534.15, 0.01);
}

/* ======================================================================== */
/* Gravity field                                                             */
/* ======================================================================== */

/* U = -mu/r [1 - sum_{n=2}^{deg} Jn (R/r)^n Pn(z/r)], Legendre by Bonnet's
 * recurrence, written independently of the library. */
static double zonal_potential(double mu, double R, const double *J, int deg, const double r[3])
{
    double rn = vnorm(r), u = r[2] / rn;
    double P[10];
    P[0] = 1;
    P[1] = u;
    for (int k = 1; k < 9; k++) P[k + 1] = ((2 * k + 1) * u * P[k] - k * P[k - 1]) / (k + 1);
    double s = 0;
    for (int k = 2; k <= deg; k++) s += J[k] * pow(R / rn, k) * P[k];
    return -mu / rn * (1 - s);
}

static void test_gravity_gradient(void)
{
    const double mu = 3.986004418e14, R = 6378137.0;
    double J[9] = {0, 0, 1.08262668e-3, -2.53265649e-6, -1.61962159e-6, 0, 0, 0, 0};
    const double pts[4][3] = {
        {7000e3, 0, 0}, {4000e3, -3000e3, 4500e3}, {-1000e3, 2000e3, -6500e3}, {100e3, 50e3, 6900e3}};
    gms_sim *sim = gms_sim_create();
    for (int deg = 0; deg <= 4; deg++) {
        if (deg == 1) continue;
        T_OK(gms_gravity_set(sim, 1, deg, mu, R) == 0);
        for (int k = 2; k <= 4; k++) T_OK(gms_gravity_set_zonal(sim, k, J[k]) == 0);
        double worst = 0;
        for (int p = 0; p < 4; p++) {
            double a[3], g[3];
            gms_gravity_accel(sim, pts[p], a);
            /* central differences, 4th order (Richardson), step 10 m */
            const double dx = 10.0;
            for (int i = 0; i < 3; i++) {
                double q[4][3];
                for (int s = 0; s < 4; s++) memcpy(q[s], pts[p], sizeof q[s]);
                q[0][i] += dx;
                q[1][i] -= dx;
                q[2][i] += 2 * dx;
                q[3][i] -= 2 * dx;
                double u0 = zonal_potential(mu, R, J, deg, q[0]), u1 = zonal_potential(mu, R, J, deg, q[1]);
                double u2 = zonal_potential(mu, R, J, deg, q[2]), u3 = zonal_potential(mu, R, J, deg, q[3]);
                g[i] = -(8 * (u0 - u1) - (u2 - u3)) / (12 * dx);
            }
            double e = vdist(a, g) / vnorm(g);
            worst = fmax(worst, e);
            if (deg == 2) {
                double aj[3];
                cf_accel_j2(mu, J[2], R, pts[p], aj);
                T_CHECK(vdist(a, aj) < 1e-14 * vnorm(aj), "J2 vs cf_accel_j2 at point %d: %.3g", p,
                        vdist(a, aj) / vnorm(aj));
            }
            if (deg == 0) {
                double rn = vnorm(pts[p]);
                for (int i = 0; i < 3; i++) T_NEAR(a[i], -mu * pts[p][i] / (rn * rn * rn), 1e-15 * mu / (rn * rn));
            }
        }
        printf("gravity degree %d: max |a + grad U|/|a| by finite differences = %.3g\n", deg, worst);
        T_CHECK(worst < 1e-9, "degree %d: acceleration vs -grad U: %.3g", deg, worst);
    }
    /* the general zonal path with only J2 agrees with the closed-form J2 */
    T_OK(gms_gravity_set(sim, 1, 4, mu, R) == 0);
    T_OK(gms_gravity_set_zonal(sim, 3, 0.0) == 0 && gms_gravity_set_zonal(sim, 4, 0.0) == 0);
    double worst = 0;
    for (int p = 0; p < 4; p++) {
        double a[3], aj[3];
        gms_gravity_accel(sim, pts[p], a);
        cf_accel_j2(mu, J[2], R, pts[p], aj);
        worst = fmax(worst, vdist(a, aj) / vnorm(aj));
    }
    T_CHECK(worst < 1e-14, "degree-4 path with J3 = J4 = 0 vs J2: %.3g", worst);
    /* the J3 and J4 contributions are really there (well above the test
     * tolerance) */
    {
        double a4[3], a2[3];
        T_OK(gms_gravity_set_zonal(sim, 3, J[3]) == 0 && gms_gravity_set_zonal(sim, 4, J[4]) == 0);
        gms_gravity_accel(sim, pts[1], a4);
        T_OK(gms_gravity_set(sim, 1, 2, mu, R) == 0);
        gms_gravity_accel(sim, pts[1], a2);
        T_CHECK(vdist(a4, a2) > 1e-6 * vnorm(a2), "J3/J4 change the acceleration by %.3g only",
                vdist(a4, a2) / vnorm(a2));
    }
    /* bad arguments are refused */
    T_OK(gms_gravity_set(sim, 1, 9, mu, R) < 0);
    T_OK(gms_gravity_set(sim, 1, 2, -1.0, R) < 0);
    T_OK(gms_gravity_set_zonal(sim, 1, 0.1) < 0);
    gms_sim_destroy(sim);
}

/* Component forces (summed into the Fvect chain) under every method.
 * (a) a constant force in inertial axes on a body in the e = 0.5 orbit: the
 *     multistep methods apply component forces as constant over a step
 *     (impulse-exact), which is exact here, so Cowell keeps its order;
 * (b) a body-fixed force on a spinning body in free space: its inertial
 *     direction turns within a step, and the per-step average costs the
 *     multistep method its order on that part (second order), while the
 *     one-step methods keep theirs.  Orders against a fine RK4 run. */
static int forced_run(int method, int spinning, long N, double r[3], double v[3])
{
    const double T = 2.0;
    gms_sim *sim = gms_sim_create();
    int rc = -1;
    if (spinning) gms_gravity_set(sim, 0, 0, 1.0, 1.0);
    else gms_gravity_set(sim, 1, 0, 1.0, 1.0);
    gms_sim_set_time(sim, 0.0, T / (double)N);
    const double r0[3] = {0.5, 0, 0}, v0[3] = {0, sqrt(3.0), 0};
    int b = gms_body_add(sim, "thrusting", GMS_ROOT);
    int f = gms_frame_add(sim, "thrusting body");
    if (b < 0 || f < 0 || gms_body_set_tstate(sim, b, GMS_FRAME_INERTIAL, method) ||
        gms_body_set_pos(sim, b, r0) || gms_body_set_vel(sim, b, v0))
        goto out;
    if (spinning) {
        const double w0[3] = {0.9, 0.3, 3.0};
        if (gms_body_set_rstate(sim, b, f, method) || gms_body_set_quat(sim, b, GMS_FRAME_INERTIAL, method) ||
            gms_body_set_angvel(sim, b, w0))
            goto out;
    }
    int cf = spinning ? f : GMS_FRAME_INERTIAL;
    int root = gms_body_set_mprop(sim, b, "mass", spinning ? f : GMS_FRAME_INERTIAL);
    int c = gms_comp_alloc(sim, GMS_COMP_MASS, "structure", spinning ? f : GMS_FRAME_INERTIAL);
    const double J[6] = {1, 2, 3, 0, 0, 0};
    if (root < 0 || c < 0 || gms_comp_set_mass(sim, c, 2.0, NULL, -1, J) || gms_comp_link(sim, root, c)) goto out;
    int fr = gms_body_set_fvect(sim, b, "forces", cf);
    int fc = gms_comp_alloc(sim, GMS_COMP_FORCE, "thrust", cf);
    const double F[3] = {0.1, 0.2, 0.04};
    if (fr < 0 || fc < 0 || gms_comp_set_vector(sim, fc, F, NULL) || gms_comp_link(sim, fr, fc)) goto out;
    if (gms_sim_link(sim) || run_steps(sim, N)) goto out;
    gms_state st;
    gms_body_state(sim, b, &st);
    memcpy(r, st.r, sizeof st.r);
    memcpy(v, st.v, sizeof st.v);
    rc = 0;
out:
    if (rc) fprintf(stderr, "forced_run: %s\n", gms_sim_error(sim));
    gms_sim_destroy(sim);
    return rc;
}

static void test_component_forces(void)
{
    const int N[5] = {100, 200, 400, 800, 1600};
    for (int spinning = 0; spinning < 2; spinning++) {
        double rref[3], vref[3];
        T_OK(forced_run(GMS_INTEG_RK4, spinning, 12800, rref, vref) == 0);
        for (int m = 0; m < GMS_INTEG_COUNT; m++) {
            double err[5], ef[5];
            int Nf[5], nf = 0;
            for (int i = 0; i < 5; i++) {
                double r[3], v[3];
                T_OK(forced_run(m, spinning, N[i], r, v) == 0);
                err[i] = vdist(r, rref);
                /* above round-off: ~1e-12 for Cowell in the orbit, ~1e-14
                 * for the others and in free space */
                if (err[i] > (spinning ? 1e-12 : 1e-11)) {
                    Nf[nf] = N[i];
                    ef[nf++] = err[i];
                }
            }
            double p = fit_order(Nf, ef, nf);
            printf("component force %s %-11s: err = %.3g %.3g %.3g %.3g %.3g, order %.3f\n",
                   spinning ? "body-fixed, spinning" : "inertial, in orbit  ", gms_integ_name(m), err[0], err[1],
                   err[2], err[3], err[4], p);
            double lo = m == GMS_INTEG_RECTANGULAR ? 0.85 : m == GMS_INTEG_TRAPEZOIDAL ? 1.85 : 3.7;
            if (m == GMS_INTEG_COWELL && spinning) lo = 1.85;
            T_CHECK(nf >= 3 && p >= lo, "%s %s: observed order %.3f (%d points)", spinning ? "body-fixed" : "inertial",
                    gms_integ_name(m), p, nf);
            T_CHECK(err[4] < 0.1 * err[0] || err[4] < 1e-11, "%s: no convergence", gms_integ_name(m));
        }
    }
}

/* A body whose mass is zero moves as a particle (gravity only, its force
 * components ignored); when a component gains mass at run time the forces
 * act from the next step on, for the one-step and the multistep methods
 * alike (RK4 and Cowell agree to their truncation error, both before and
 * after). */
static void test_mass_at_run_time(void)
{
    const double r0[3] = {0.5, 0, 0}, v0[3] = {0, sqrt(3.0), 0};
    const double h = 0.005;
    const double F[3] = {0.2, -0.4, 0.1};
    gms_state st[2];
    double dv_force = 0;
    for (int m = 0; m < 2; m++) {
        int method = m ? GMS_INTEG_COWELL : GMS_INTEG_RK4;
        gms_sim *sim = new_sim(0, 1.0, 1.0, h);
        int b = add_orbiter(sim, "tank", method, r0, v0, 0);
        int root = gms_body_set_mprop(sim, b, "mass", GMS_FRAME_INERTIAL);
        int c = gms_comp_alloc(sim, GMS_COMP_MASS, "propellant", GMS_FRAME_INERTIAL);
        const double J[6] = {1, 1, 1, 0, 0, 0};
        T_OK(root >= 0 && c >= 0 && gms_comp_set_mass(sim, c, 0.0, NULL, -1, J) == 0);
        T_OK(gms_comp_link(sim, root, c) == 0);
        int fr = gms_body_set_fvect(sim, b, "forces", GMS_FRAME_INERTIAL);
        int fc = gms_comp_alloc(sim, GMS_COMP_FORCE, "thrust", GMS_FRAME_INERTIAL);
        T_OK(fr >= 0 && fc >= 0 && gms_comp_set_vector(sim, fc, F, NULL) == 0 && gms_comp_link(sim, fr, fc) == 0);
        T_OK(gms_sim_link(sim) == 0);
        T_OK(run_steps(sim, 100) == 0);
        gms_body_state(sim, b, &st[m]);
        double rk[3], vk[3];
        cf_kepler_propagate(1.0, r0, v0, 100 * h, rk, vk);
        T_CHECK(vdist(st[m].r, rk) < 1e-9, "%s: massless phase off Kepler by %.3g", gms_integ_name(method),
                vdist(st[m].r, rk));
        T_OK(gms_comp_set_mass(sim, c, 2.0, NULL, -1, J) == 0);
        T_OK(run_steps(sim, 200) == 0);
        gms_body_state(sim, b, &st[m]);
        /* the force made a difference of the order of F/m t */
        cf_kepler_propagate(1.0, r0, v0, 300 * h, rk, vk);
        dv_force = vdist(st[m].v, vk);
        gms_sim_destroy(sim);
    }
    printf("mass at run time: RK4 vs Cowell after the force switched on: |dr| = %.3g, |dv| = %.3g (force effect %.3g)\n",
           vdist(st[0].r, st[1].r), vdist(st[0].v, st[1].v), dv_force);
    T_CHECK(dv_force > 0.05, "the force did not act: %.3g", dv_force);
    T_CHECK(vdist(st[0].r, st[1].r) < 1e-8 && vdist(st[0].v, st[1].v) < 1e-8, "RK4 and Cowell differ by %.3g, %.3g",
            vdist(st[0].r, st[1].r), vdist(st[0].v, st[1].v));
}

/* gravity switched off: a body moves in a straight line */
static void test_gravity_off(void)
{
    gms_sim *sim = gms_sim_create();
    T_OK(gms_gravity_set(sim, 0, 2, 1.0, 1.0) == 0);
    T_OK(gms_sim_set_time(sim, 0.0, 0.5) == 0);
    const double r0[3] = {1, 2, 3}, v0[3] = {0.5, -0.25, 2};
    int b = add_orbiter(sim, "free", GMS_INTEG_RECTANGULAR, r0, v0, 0);
    T_OK(b >= 0 && gms_sim_link(sim) == 0);
    T_OK(run_steps(sim, 10) == 0);
    gms_state st;
    gms_body_state(sim, b, &st);
    for (int i = 0; i < 3; i++) {
        T_NEAR(st.r[i], r0[i] + 5.0 * v0[i], 1e-14);
        T_NEAR(st.v[i], v0[i], 0.0);
    }
    T_NEAR(gms_sim_time(sim), 5.0, 0.0);
    gms_sim_destroy(sim);
}

int main(void)
{
    T_RUN(test_curtis_3_7);
    T_RUN(test_fast_vs_generic);
    T_RUN(test_convergence_orders);
    T_RUN(test_invariants_2body);
    T_RUN(test_invariants_j2);
    T_RUN(test_gravity_tilted_earth);
    T_RUN(test_method_switch);
    T_RUN(test_paper_start);
    T_RUN(test_clohessy_wiltshire);
    T_RUN(test_gravity_gradient);
    T_RUN(test_gravity_off);
    T_RUN(test_component_forces);
    T_RUN(test_mass_at_run_time);
    T_END();
}
