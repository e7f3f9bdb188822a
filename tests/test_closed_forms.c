/* Validates the closed-form reference solvers (closed_forms.c) against the
 * published cases of spec/quality.md and against independent solutions:
 * Kepler's equation, Barker's equation, quadrature, and RK4 integration. */
#include "closed_forms.h"
#include "t.h"

#include <float.h>

/* ---- small helpers ---- */

static double vnorm(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

static double vdist(const double a[3], const double b[3])
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return vnorm(d);
}

/* Classic RK4 for y' = f(y), n-dimensional (n <= 6). */
typedef void (*rhs_fn)(const void *ctx, const double *y, double *dy);

static void rk4(rhs_fn f, const void *ctx, int n, double *y, double h, long steps)
{
    double k1[6], k2[6], k3[6], k4[6], tmp[6];
    for (long s = 0; s < steps; s++) {
        f(ctx, y, k1);
        for (int i = 0; i < n; i++) tmp[i] = y[i] + 0.5 * h * k1[i];
        f(ctx, tmp, k2);
        for (int i = 0; i < n; i++) tmp[i] = y[i] + 0.5 * h * k2[i];
        f(ctx, tmp, k3);
        for (int i = 0; i < n; i++) tmp[i] = y[i] + h * k3[i];
        f(ctx, tmp, k4);
        for (int i = 0; i < n; i++)
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/* ======================================================================== */
/* Two-body                                                                  */
/* ======================================================================== */

static void test_stumpff(void)
{
    /* series / closed-form switch at |psi| = 1 must be seamless: values at
     * and either side of +-1 against c2(1) = 1 - cos 1, c3(1) = 1 - sin 1,
     * c2(-1) = cosh 1 - 1, c3(-1) = sinh 1 - 1 (to 17 digits) */
    double c2a, c3a;
    const double psis[3] = {nextafter(1.0, 0.0), 1.0, nextafter(1.0, 2.0)};
    for (int i = 0; i < 3; i++) {
        cf_stumpff(psis[i], &c2a, &c3a);
        T_NEAR(c2a, 0.45969769413186028, 1e-15);
        T_NEAR(c3a, 0.15852901519210349, 1e-15);
        cf_stumpff(-psis[i], &c2a, &c3a);
        T_NEAR(c2a, 0.54308063481524377, 1e-15);
        T_NEAR(c3a, 0.17520119364380146, 1e-15);
    }
    cf_stumpff(0.0, &c2a, &c3a);
    T_NEAR(c2a, 0.5, 0.0);
    T_NEAR(c3a, 1.0 / 6.0, 1e-17);
    /* psi = pi^2: c2 = 2/pi^2, c3 = 1/pi^2 */
    cf_stumpff(CF_PI * CF_PI, &c2a, &c3a);
    T_NEAR(c2a, 2.0 / (CF_PI * CF_PI), 1e-16);
    T_NEAR(c3a, 1.0 / (CF_PI * CF_PI), 1e-16);
    /* psi = -4: c2 = (cosh 2 - 1)/4, c3 = (sinh 2 - 2)/8 */
    cf_stumpff(-4.0, &c2a, &c3a);
    T_NEAR(c2a, (cosh(2.0) - 1.0) / 4.0, 1e-15);
    T_NEAR(c3a, (sinh(2.0) - 2.0) / 8.0, 1e-15);
}

static void test_kepler_curtis_3_7(void)
{
    const double mu = 398600.0;
    double r0[3] = {7000.0, -12124.0, 0.0}, v0[3] = {2.6679, 4.6210, 0.0};
    double r[3], v[3];
    T_OK(cf_kepler_propagate(mu, r0, v0, 3600.0, r, v) == 0);
    double rb[3] = {-3297.8, 7413.4, 0.0}, vb[3] = {-8.2976, -0.96404, 0.0};
    /* the book rounds its inputs and outputs to ~5 digits; spec asks ~1e-3,
     * the actual agreement is ~4e-6 */
    T_CHECK(vdist(r, rb) <= 1e-4 * vnorm(rb), "r = (%.6f, %.6f, %.6f)", r[0], r[1], r[2]);
    T_CHECK(vdist(v, vb) <= 1e-4 * vnorm(vb), "v = (%.8f, %.8f, %.8f)", v[0], v[1], v[2]);
    T_NEAR(r[2], 0.0, 0.0);
    T_NEAR(v[2], 0.0, 0.0);
    /* back to the start */
    double rr[3], vv[3];
    T_OK(cf_kepler_propagate(mu, r, v, -3600.0, rr, vv) == 0);
    T_CHECK(vdist(rr, r0) <= 1e-12 * vnorm(r0), "%.3g", vdist(rr, r0));
    T_CHECK(vdist(vv, v0) <= 1e-12 * vnorm(v0), "%.3g", vdist(vv, v0));
    /* invariants */
    double e0 = cf_energy_2body(mu, r0, v0), e1 = cf_energy_2body(mu, r, v);
    T_NEAR(e1, e0, 1e-13 * fabs(e0));
    double h0[3], h1[3];
    cf_angmom(r0, v0, h0);
    cf_angmom(r, v, h1);
    T_CHECK(vdist(h0, h1) <= 1e-13 * vnorm(h0), "%.3g", vdist(h0, h1));
}

static void test_kepler_vs_kepler_equation(void)
{
    /* e = 0.5, mu = 1, a = 1 from periapsis to t = 2 (the convergence case) */
    double r0[3] = {0.5, 0.0, 0.0}, v0[3] = {0.0, sqrt(3.0), 0.0};
    double re[3], ve[3], r[3], v[3];
    cf_kepler_ellipse(1.0, 1.0, 0.5, 0.0, re, ve);
    T_NEAR(re[0], 0.5, 1e-16);
    T_NEAR(ve[1], sqrt(3.0), 1e-15);
    T_OK(cf_kepler_propagate(1.0, r0, v0, 2.0, r, v) == 0);
    cf_kepler_ellipse(1.0, 1.0, 0.5, 2.0, re, ve);
    T_CHECK(vdist(r, re) <= 1e-12, "%.3g", vdist(r, re));
    T_CHECK(vdist(v, ve) <= 1e-12, "%.3g", vdist(v, ve));

    /* many times and eccentricities, including several revolutions and
     * negative times */
    const double es[] = {0.0, 0.01, 0.3, 0.7, 0.95, 0.999};
    double worst = 0.0;
    for (size_t i = 0; i < sizeof es / sizeof es[0]; i++) {
        double e = es[i], a = 2.5, mu = 3.0;
        double p0[3], q0[3];
        cf_kepler_ellipse(mu, a, e, 0.0, p0, q0);
        for (double t = -37.0; t <= 40.0; t += 3.7) {
            cf_kepler_ellipse(mu, a, e, t, re, ve);
            if (cf_kepler_propagate(mu, p0, q0, t, r, v) != 0) worst = INFINITY;
            double er = vdist(r, re) / a, ev = vdist(v, ve) / sqrt(mu / a);
            /* near-parabolic orbits are ill-conditioned in both methods */
            double tol = e > 0.99 ? 1e-9 : 1e-12;
            worst = fmax(worst, fmax(er, ev) * 1e-12 / tol);
        }
    }
    T_CHECK(worst <= 1e-12, "worst scaled error %.3g", worst);

    /* Kepler's equation solver itself */
    double wres = 0.0, wrev = 0.0;
    for (double M = -20.0; M <= 20.0; M += 0.37) {
        for (double e = 0.0; e < 1.0; e += 0.11) {
            double E = cf_kepler_solve_E(M, e);
            wres = fmax(wres, fabs(E - e * sin(E) - M) / fmax(1.0, fabs(M)));
            /* same revolution as M */
            wrev = fmax(wrev, fabs(E - M));
        }
    }
    T_CHECK(wres <= 4e-15, "Kepler residual %.3g", wres);
    T_CHECK(wrev <= 1.0, "E - M %.3g", wrev);
    T_OK(isnan(cf_kepler_solve_E(1.0, 1.0)));
}

/* hyperbolic: M = e sinh H - H, periapsis on +x */
static void hyperbola(double mu, double a_abs, double e, double t, double r[3], double v[3])
{
    double n = sqrt(mu / (a_abs * a_abs * a_abs)), M = n * t;
    double H = asinh(M / e);
    for (int i = 0; i < 100; i++) {
        double d = (e * sinh(H) - H - M) / (e * cosh(H) - 1.0);
        H -= d;
        if (fabs(d) <= 1e-16 * fmax(1.0, fabs(H))) break;
    }
    double q = sqrt((e - 1.0) * (e + 1.0)), Hd = n / (e * cosh(H) - 1.0);
    r[0] = a_abs * (e - cosh(H));
    r[1] = a_abs * q * sinh(H);
    r[2] = 0.0;
    v[0] = -a_abs * sinh(H) * Hd;
    v[1] = a_abs * q * cosh(H) * Hd;
    v[2] = 0.0;
}

static void test_kepler_hyperbolic(void)
{
    const double mu = 398600.4418, a = 20000.0;
    const double es[] = {1.001, 1.2, 2.0, 5.0};
    double worst = 0.0;
    for (size_t i = 0; i < sizeof es / sizeof es[0]; i++) {
        double r0[3], v0[3], re[3], ve[3], r[3], v[3];
        hyperbola(mu, a, es[i], 0.0, r0, v0);
        for (double t = -20000.0; t <= 20000.0; t += 1733.0) {
            hyperbola(mu, a, es[i], t, re, ve);
            if (cf_kepler_propagate(mu, r0, v0, t, r, v) != 0) worst = INFINITY;
            double er = vdist(r, re) / vnorm(re), ev = vdist(v, ve) / vnorm(ve);
            worst = fmax(worst, fmax(er, ev));
        }
    }
    T_CHECK(worst <= 1e-11, "worst relative error %.3g", worst);
}

/* parabola by Barker's equation, solved in closed form:
 * D + D^3/3 = B, D = tan(nu/2), D = s - 1/s with s^3 = (3B + sqrt(9B^2+4))/2 */
static void parabola(double mu, double q, double t, double r[3], double v[3])
{
    double B = t * sqrt(mu / (2.0 * q * q * q));
    double s = cbrt(0.5 * (3.0 * B + sqrt(9.0 * B * B + 4.0)));
    double D = s - 1.0 / s, den = 1.0 + D * D;
    r[0] = q * (1.0 - D * D);
    r[1] = 2.0 * q * D;
    r[2] = 0.0;
    double k = mu / sqrt(2.0 * mu * q);
    v[0] = -k * 2.0 * D / den;
    v[1] = k * (1.0 + (1.0 - D * D) / den);
    v[2] = 0.0;
}

static void test_kepler_parabolic(void)
{
    const double mu = 1.0, q = 1.5;
    double r0[3], v0[3], re[3], ve[3], r[3], v[3], worst = 0.0;
    parabola(mu, q, 0.0, r0, v0);
    for (double t = -50.0; t <= 50.0; t += 4.3) {
        parabola(mu, q, t, re, ve);
        if (cf_kepler_propagate(mu, r0, v0, t, r, v) != 0) worst = INFINITY;
        double er = vdist(r, re) / vnorm(re), ev = vdist(v, ve) / vnorm(ve);
        worst = fmax(worst, fmax(er, ev));
    }
    T_CHECK(worst <= 1e-12, "worst relative error %.3g", worst);
}

static void test_kepler_round_trip_3d(void)
{
    /* arbitrary 3-D states: elliptic, hyperbolic, near-circular; forward
     * then back, composition, multi-revolution, invariants */
    const double mu = 398600.4418;
    const double states[][6] = {
        {7000.0, -1200.0, 1500.0, 1.0, 7.2, 1.3},      /* elliptic */
        {-6678.0, 0.0, 0.0, 0.0, -7.7258, 0.0},        /* near circular */
        {7000.0, 300.0, -2000.0, -2.0, 9.0, 7.5},      /* hyperbolic */
        {8000.0, 100.0, 50.0, 0.1, 9.8, 0.2},          /* high e, elliptic */
    };
    const double dts[] = {-86400.0, -777.7, 13.0, 5400.0, 200000.0};
    double worst_rt = 0.0, worst_inv = 0.0;
    for (size_t i = 0; i < sizeof states / sizeof states[0]; i++) {
        const double *r0 = states[i], *v0 = states[i] + 3;
        double e0 = cf_energy_2body(mu, r0, v0), h0[3];
        cf_angmom(r0, v0, h0);
        for (size_t j = 0; j < sizeof dts / sizeof dts[0]; j++) {
            double r[3], v[3], rb[3], vb[3], h[3];
            T_OK(cf_kepler_propagate(mu, r0, v0, dts[j], r, v) == 0);
            T_OK(cf_kepler_propagate(mu, r, v, -dts[j], rb, vb) == 0);
            worst_rt = fmax(worst_rt, vdist(rb, r0) / vnorm(r0));
            worst_rt = fmax(worst_rt, vdist(vb, v0) / vnorm(v0));
            cf_angmom(r, v, h);
            worst_inv = fmax(worst_inv, fabs(cf_energy_2body(mu, r, v) - e0) /
                                            (0.5 * (v0[0] * v0[0] + v0[1] * v0[1] + v0[2] * v0[2])));
            worst_inv = fmax(worst_inv, vdist(h, h0) / vnorm(h0));
        }
        /* composition: (t1 then t2) = t1 + t2 */
        double ra[3], va[3], rb[3], vb[3], rc[3], vc[3];
        cf_kepler_propagate(mu, r0, v0, 1234.5, ra, va);
        cf_kepler_propagate(mu, ra, va, 4321.0, rb, vb);
        cf_kepler_propagate(mu, r0, v0, 1234.5 + 4321.0, rc, vc);
        T_CHECK(vdist(rb, rc) <= 1e-11 * vnorm(rc), "state %zu: %.3g", i, vdist(rb, rc));
        T_CHECK(vdist(vb, vc) <= 1e-11 * vnorm(vc), "state %zu: %.3g", i, vdist(vb, vc));
    }
    T_CHECK(worst_rt <= 1e-10, "round trip %.3g", worst_rt);
    T_CHECK(worst_inv <= 1e-12, "invariants %.3g", worst_inv);

    /* dt = 0 is the identity; bad input is refused */
    double r[3], v[3];
    const double *r0 = states[0], *v0 = states[0] + 3;
    T_OK(cf_kepler_propagate(mu, r0, v0, 0.0, r, v) == 0);
    T_OK(r[0] == r0[0] && r[1] == r0[1] && r[2] == r0[2] && v[2] == v0[2]);
    T_OK(cf_kepler_propagate(-1.0, r0, v0, 10.0, r, v) == -1 && isnan(r[0]));
    double z[3] = {0.0, 0.0, 0.0};
    T_OK(cf_kepler_propagate(mu, z, v0, 10.0, r, v) == -1);
    T_OK(cf_kepler_propagate(mu, r0, v0, NAN, r, v) == -1);
}

/* ======================================================================== */
/* J2                                                                       */
/* ======================================================================== */

struct j2ctx { double mu, j2, R; };

static void j2_rhs(const void *c, const double *y, double *dy)
{
    const struct j2ctx *k = c;
    dy[0] = y[3];
    dy[1] = y[4];
    dy[2] = y[5];
    cf_accel_j2(k->mu, k->j2, k->R, y, dy + 3);
}

static void test_j2(void)
{
    const struct j2ctx k = {398600.4418, 1.08262668e-3, 6378.137};
    /* known values on the equator and the pole */
    double req[3] = {7000.0, 0.0, 0.0}, rpo[3] = {0.0, 0.0, 7000.0};
    double q = k.j2 * (k.R / 7000.0) * (k.R / 7000.0);
    T_NEAR(cf_potential_j2(k.mu, k.j2, k.R, req), -k.mu / 7000.0 * (1.0 + 0.5 * q), 1e-13);
    T_NEAR(cf_potential_j2(k.mu, k.j2, k.R, rpo), -k.mu / 7000.0 * (1.0 - q), 1e-13);
    T_NEAR(cf_potential_j2(k.mu, 0.0, k.R, req), -k.mu / 7000.0, 1e-13);

    /* acceleration = -grad U (central differences) */
    double p[3] = {5000.0, -3100.0, 4200.0}, a[3], worst = 0.0;
    cf_accel_j2(k.mu, k.j2, k.R, p, a);
    for (int i = 0; i < 3; i++) {
        /* fourth-order central difference, h = 0.5 km */
        double u[4];
        const double off[4] = {-1.0, -0.5, 0.5, 1.0};
        for (int j = 0; j < 4; j++) {
            double q3[3] = {p[0], p[1], p[2]};
            q3[i] += off[j];
            u[j] = cf_potential_j2(k.mu, k.j2, k.R, q3);
        }
        double g = -(8.0 * (u[2] - u[1]) - (u[3] - u[0])) / 6.0;
        worst = fmax(worst, fabs(g - a[i]));
    }
    T_CHECK(worst <= 1e-10 * vnorm(a), "grad mismatch %.3g (|a| %.3g)", worst, vnorm(a));

    /* invariants under a J2 trajectory: energy with J2 and h_z are kept,
     * the point-mass energy and h_x are not (so the test has teeth) */
    double y[6] = {7000.0, 0.0, 0.0, 0.0, 7.5 * cos(0.9), 7.5 * sin(0.9)};
    double E0 = cf_energy_j2(k.mu, k.j2, k.R, y, y + 3), h0[3];
    double Ek0 = cf_energy_2body(k.mu, y, y + 3);
    cf_angmom(y, y + 3, h0);
    double dE = 0.0, dEk = 0.0, dhz = 0.0, dhx = 0.0;
    for (int s = 0; s < 60; s++) {
        rk4(j2_rhs, &k, 6, y, 1.0, 100);
        double h[3];
        cf_angmom(y, y + 3, h);
        dE = fmax(dE, fabs(cf_energy_j2(k.mu, k.j2, k.R, y, y + 3) - E0));
        dEk = fmax(dEk, fabs(cf_energy_2body(k.mu, y, y + 3) - Ek0));
        dhz = fmax(dhz, fabs(h[2] - h0[2]));
        dhx = fmax(dhx, fabs(h[0] - h0[0]));
    }
    T_CHECK(dE <= 1e-11 * fabs(E0), "dE %.3g", dE);
    T_CHECK(dhz <= 1e-11 * vnorm(h0), "dhz %.3g", dhz);
    T_CHECK(dEk >= 1e-5 * fabs(Ek0), "dEk %.3g", dEk);
    T_CHECK(dhx >= 1e-5 * vnorm(h0), "dhx %.3g", dhx);
}

/* ======================================================================== */
/* Elliptic functions                                                       */
/* ======================================================================== */

static void test_ellip_K(void)
{
    T_NEAR(cf_ellip_K(0.0), 0.5 * CF_PI, 1e-16);
    /* lemniscatic case: K(1/2) = Gamma(1/4)^2 / (4 sqrt(pi)) */
    double g = tgamma(0.25);
    T_NEAR(cf_ellip_K(0.5), g * g / (4.0 * sqrt(CF_PI)), 2e-15);
    T_NEAR(cf_ellip_K(0.5), 1.8540746773013719, 2e-15);
    T_OK(isinf(cf_ellip_K(1.0)));
    T_OK(isnan(cf_ellip_K(-0.1)) && isnan(cf_ellip_K(1.1)));
    /* power series K = pi/2 sum [(2n)!/(2^2n n!^2)]^2 m^n, small m */
    const double ms[] = {0.05, 0.1, 0.3};
    for (size_t i = 0; i < 3; i++) {
        double m = ms[i], c = 1.0, sum = 0.0, mp = 1.0;
        for (int n = 0; n < 200; n++) {
            sum += c * c * mp;
            c *= (2.0 * n + 1.0) / (2.0 * n + 2.0);
            mp *= m;
        }
        T_NEAR(cf_ellip_K(m), 0.5 * CF_PI * sum, 4e-16 * sum * 2);
    }
    /* AGM vs Carlson: K(m) = R_F(0, 1-m, 1) */
    double worst = 0.0;
    for (double m = 0.0; m < 1.0; m += 0.0137) {
        double K = cf_ellip_K(m);
        worst = fmax(worst, fabs(K - cf_carlson_rf(0.0, 1.0 - m, 1.0)) / K);
    }
    T_CHECK(worst <= 1e-14, "K agm vs rf %.3g", worst);
    /* near 1: K ~ ln(4/k') with k' = sqrt(1-m) (error O(k'^2 ln k')) */
    const double mnear = 1.0 - 1e-14, m1 = 1.0 - mnear; /* exact difference */
    T_NEAR(cf_ellip_K(mnear), log(4.0 / sqrt(m1)), 1e-12);
    /* R_F symmetric and homogeneous of degree -1/2 */
    T_NEAR(cf_carlson_rf(1.0, 2.0, 3.0), cf_carlson_rf(3.0, 1.0, 2.0), 1e-15);
    T_NEAR(cf_carlson_rf(4.0, 8.0, 12.0), 0.5 * cf_carlson_rf(1.0, 2.0, 3.0), 1e-15);
    T_NEAR(cf_carlson_rf(2.0, 2.0, 2.0), 1.0 / sqrt(2.0), 1e-16);
    /* R_F(x, y, y) = atan(sqrt((y-x)/x)) / sqrt(y-x) for x < y */
    T_NEAR(cf_carlson_rf(1.0, 3.0, 3.0), atan(sqrt(2.0)) / sqrt(2.0), 1e-15);
}

/* Simpson quadrature of 1/sqrt(1 - m sin^2) over [0, phi] */
static double F_quad(double phi, double m)
{
    const int n = 4000;
    double h = phi / n, s = 0.0;
    for (int i = 0; i <= n; i++) {
        double x = i * h, sx = sin(x), f = 1.0 / sqrt(1.0 - m * sx * sx);
        s += f * (i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0));
    }
    return s * h / 3.0;
}

static void test_ellip_F(void)
{
    const double ms[] = {0.0, 0.1, 0.5, 0.9};
    double worst = 0.0;
    for (size_t i = 0; i < 4; i++)
        for (double phi = -4.0; phi <= 4.0; phi += 0.61)
            worst = fmax(worst, fabs(cf_ellip_F(phi, ms[i]) - F_quad(phi, ms[i])));
    T_CHECK(worst <= 1e-12, "F vs quadrature %.3g", worst);
    T_NEAR(cf_ellip_F(0.5 * CF_PI, 0.7), cf_ellip_K(0.7), 1e-15);
    T_NEAR(cf_ellip_F(3.0 * CF_PI, 0.7), 6.0 * cf_ellip_K(0.7), 1e-14);
    T_NEAR(cf_ellip_F(0.3, 0.0), 0.3, 1e-16);
    T_NEAR(cf_ellip_F(0.3, 1.0), atanh(sin(0.3)), 1e-15); /* F(phi|1) = gd^-1 */
    /* inverse of sn/cn: sn(F(phi|m)) = sin phi, cn = cos phi */
    double worst_inv = 0.0;
    const double m2[] = {0.0, 1e-6, 0.25, 0.75, 0.99, 1.0 - 1e-9};
    for (size_t i = 0; i < 6; i++) {
        for (double phi = -7.0; phi <= 7.0; phi += 0.29) {
            double sn, cn, dn;
            cf_jacobi(cf_ellip_F(phi, m2[i]), m2[i], &sn, &cn, &dn);
            worst_inv = fmax(worst_inv, fmax(fabs(sn - sin(phi)), fabs(cn - cos(phi))));
        }
    }
    T_CHECK(worst_inv <= 1e-12, "sn(F) vs sin %.3g", worst_inv);
}

static void test_jacobi(void)
{
    double sn, cn, dn;
    /* limits */
    cf_jacobi(0.7, 0.0, &sn, &cn, &dn);
    T_OK(sn == sin(0.7) && cn == cos(0.7) && dn == 1.0);
    cf_jacobi(0.7, 1.0, &sn, &cn, &dn);
    T_NEAR(sn, tanh(0.7), 4e-16);
    T_NEAR(cn, 1.0 / cosh(0.7), 4e-16);
    cf_jacobi(0.7, 1e-12, &sn, &cn, &dn);
    T_NEAR(sn, sin(0.7), 1e-12);
    cf_jacobi(0.7, 1.0 - 1e-12, &sn, &cn, &dn);
    T_NEAR(sn, tanh(0.7), 1e-11);
    T_NEAR(dn, 1.0 / cosh(0.7), 1e-11);
    cf_jacobi(0.7, 1.5, &sn, &cn, &dn);
    T_OK(isnan(sn) && isnan(cn) && isnan(dn));

    const double ms[] = {1e-8, 0.1, 1.0 / 12.0, 0.5, 0.9, 0.999999};
    double wid = 0.0, wk = 0.0, wper = 0.0, wadd = 0.0, wder = 0.0;
    for (size_t i = 0; i < sizeof ms / sizeof ms[0]; i++) {
        double m = ms[i], K = cf_ellip_K(m);
        /* quarter period: sn = 1, cn = 0, dn = k' */
        cf_jacobi(K, m, &sn, &cn, &dn);
        wk = fmax(wk, fmax(fabs(sn - 1.0), fmax(fabs(cn), fabs(dn - sqrt(1.0 - m)) / sqrt(1.0 - m))));
        cf_jacobi(2.0 * K, m, &sn, &cn, &dn);
        wk = fmax(wk, fmax(fabs(sn), fmax(fabs(cn + 1.0), fabs(dn - 1.0))));
        for (double u = -9.0; u <= 9.0; u += 0.47) {
            double s, c, d, s2, c2, d2;
            cf_jacobi(u, m, &s, &c, &d);
            wid = fmax(wid, fabs(s * s + c * c - 1.0));
            wid = fmax(wid, fabs(d * d + m * s * s - 1.0));
            /* periods: sn, cn 4K; dn 2K */
            cf_jacobi(u + 4.0 * K, m, &s2, &c2, &d2);
            wper = fmax(wper, fmax(fabs(s2 - s), fabs(c2 - c)));
            cf_jacobi(u + 2.0 * K, m, &s2, &c2, &d2);
            wper = fmax(wper, fmax(fabs(s2 + s), fmax(fabs(c2 + c), fabs(d2 - d))));
            /* addition theorem with v = 0.3 */
            double sv, cv, dv, su, cu, du;
            cf_jacobi(0.3, m, &sv, &cv, &dv);
            cf_jacobi(u + 0.3, m, &su, &cu, &du);
            double den = 1.0 - m * s * s * sv * sv;
            wadd = fmax(wadd, fabs(su - (s * cv * dv + sv * c * d) / den));
            wadd = fmax(wadd, fabs(cu - (c * cv - s * d * sv * dv) / den));
            wadd = fmax(wadd, fabs(du - (d * dv - m * s * c * sv * cv) / den));
            /* derivatives: sn' = cn dn, cn' = -sn dn, dn' = -m sn cn */
            const double h = 2e-5;
            double sp, cp, dp, sm, cm, dm;
            cf_jacobi(u + h, m, &sp, &cp, &dp);
            cf_jacobi(u - h, m, &sm, &cm, &dm);
            wder = fmax(wder, fabs((sp - sm) / (2 * h) - c * d));
            wder = fmax(wder, fabs((cp - cm) / (2 * h) + s * d));
            wder = fmax(wder, fabs((dp - dm) / (2 * h) + m * s * c));
        }
    }
    T_CHECK(wk <= 1e-12, "quarter/half period %.3g", wk);
    T_CHECK(wid <= 1e-15, "identities %.3g", wid);
    T_CHECK(wper <= 1e-12, "periodicity %.3g", wper);
    T_CHECK(wadd <= 1e-14, "addition theorem %.3g", wadd);
    T_CHECK(wder <= 1e-9, "derivatives %.3g", wder);
}

/* ======================================================================== */
/* Torque-free rigid body                                                   */
/* ======================================================================== */

static void euler_rhs(const void *c, const double *w, double *dw)
{
    const double *I = c;
    dw[0] = (I[1] - I[2]) * w[1] * w[2] / I[0];
    dw[1] = (I[2] - I[0]) * w[2] * w[0] / I[1];
    dw[2] = (I[0] - I[1]) * w[0] * w[1] / I[2];
}

/* max |closed form - RK4| over [0, T] (checked every unit time), with the
 * RK4 error itself estimated from a run at twice the step */
static double tf_vs_rk4(const double I[3], const double w0[3], double T,
                        double *rk_err)
{
    cf_torque_free tf;
    if (cf_torque_free_init(&tf, I, w0) != 0) return INFINITY;
    double y[3] = {w0[0], w0[1], w0[2]}, y2[3] = {w0[0], w0[1], w0[2]};
    const double h = 5e-4;
    long per = (long)(1.0 / h + 0.5);
    double worst = 0.0;
    *rk_err = 0.0;
    for (int k = 1; k <= (int)T; k++) {
        rk4(euler_rhs, I, 3, y, h, per);
        rk4(euler_rhs, I, 3, y2, 2.0 * h, per / 2);
        double w[3];
        cf_torque_free_omega(&tf, (double)k, w);
        worst = fmax(worst, vdist(w, y));
        *rk_err = fmax(*rk_err, vdist(y, y2) / 15.0); /* 4th order */
    }
    return worst;
}

static void test_torque_free_published(void)
{
    const double I[3] = {1.0, 2.0, 3.0}, w0[3] = {1.0, 0.0, 2.0};
    cf_torque_free tf;
    T_OK(cf_torque_free_init(&tf, I, w0) == 0);
    T_OK(tf.regime == CF_TF_MAJOR);
    T_NEAR(tf.m, 1.0 / 12.0, 1e-16);
    T_NEAR(tf.lambda, 2.0, 1e-15);
    T_NEAR(tf.period, 3.210300156, 1e-9);
    double w[3];
    cf_torque_free_omega(&tf, 20.0, w);
    T_NEAR(w[0], 0.1229867328, 1e-8);
    T_NEAR(w[1], 0.9924083149, 1e-8);
    T_NEAR(w[2], 1.9161702896, 1e-8);
    cf_torque_free_omega(&tf, 0.0, w);
    T_CHECK(vdist(w, w0) <= 1e-15, "%.3g", vdist(w, w0));
    /* omega repeats after one period, not after half of one */
    double wp[3], wh[3];
    cf_torque_free_omega(&tf, 0.7 + tf.period, wp);
    cf_torque_free_omega(&tf, 0.7, w);
    cf_torque_free_omega(&tf, 0.7 + 0.5 * tf.period, wh);
    T_CHECK(vdist(w, wp) <= 1e-14, "%.3g", vdist(w, wp));
    T_CHECK(vdist(w, wh) > 0.1, "%.3g", vdist(w, wh));
    double rk, err = tf_vs_rk4(I, w0, 20.0, &rk);
    T_CHECK(err <= 1e-9 && rk <= 1e-10, "vs RK4 %.3g (rk est %.3g)", err, rk);
}

static void test_torque_free_regimes(void)
{
    const double I[3] = {1.0, 2.0, 3.0};
    /* L^2 = 13 < 2 E I2 = 14: polhode about the minor axis */
    const double wb[3] = {2.0, 0.0, 1.0};
    cf_torque_free tf;
    T_OK(cf_torque_free_init(&tf, I, wb) == 0);
    T_OK(tf.regime == CF_TF_MINOR);
    T_OK(tf.L2 < 2.0 * tf.energy * I[1]);
    double rk, err = tf_vs_rk4(I, wb, 20.0, &rk);
    T_CHECK(err <= 1e-9 && rk <= 1e-10, "minor vs RK4 %.3g (rk est %.3g)", err, rk);

    /* general initial conditions, all sign combinations and quadrants of
     * the phase, both regimes, other inertias */
    const double Is[][3] = {{1.0, 2.0, 3.0}, {0.3, 1.1, 1.25}, {10.0, 10.5, 30.0}};
    const double ws[][3] = {
        {0.4, 0.9, 1.5},   {-0.4, 0.9, 1.5},  {0.4, -0.9, -1.5}, {-1.7, -0.6, 0.3},
        {1.7, 0.6, -0.3},  {-0.2, 1.2, -0.2}, {0.0, 0.3, 1.0},   {1.0, 0.3, 0.0},
        {0.8, 0.0, -0.01},
    };
    double worst = 0.0, worst_rk = 0.0;
    int nmaj = 0, nmin = 0;
    for (size_t i = 0; i < sizeof Is / sizeof Is[0]; i++) {
        for (size_t j = 0; j < sizeof ws / sizeof ws[0]; j++) {
            T_OK(cf_torque_free_init(&tf, Is[i], ws[j]) == 0);
            if (tf.regime == CF_TF_MAJOR) nmaj++;
            if (tf.regime == CF_TF_MINOR) nmin++;
            err = tf_vs_rk4(Is[i], ws[j], 12.0, &rk);
            worst = fmax(worst, err);
            worst_rk = fmax(worst_rk, rk);
        }
    }
    T_CHECK(nmaj >= 6 && nmin >= 6, "major %d minor %d", nmaj, nmin);
    T_CHECK(worst <= 1e-9 && worst_rk <= 1e-10, "vs RK4 %.3g (rk est %.3g)", worst, worst_rk);

    /* exact separatrix: I = (2, 4, 4.5), omega = (3, w2, 4):
     * I3 (I3 - I2) w3^2 = 36 = I1 (I2 - I1) w1^2 */
    const double Isx[3] = {2.0, 4.0, 4.5};
    const double wsx[][3] = {{3.0, 0.5, 4.0}, {-3.0, 0.5, 4.0}, {3.0, -0.5, -4.0}};
    for (size_t j = 0; j < 3; j++) {
        T_OK(cf_torque_free_init(&tf, Isx, wsx[j]) == 0);
        T_OK(tf.regime == CF_TF_SEPARATRIX && isinf(tf.period));
        err = tf_vs_rk4(Isx, wsx[j], 3.0, &rk);
        T_CHECK(err <= 1e-9 && rk <= 1e-10, "separatrix %zu vs RK4 %.3g (rk %.3g)", j, err, rk);
    }

    /* steady spins: about axis 2 (unstable equilibrium) and about 1 and 3 */
    const double spins[][3] = {{0.0, 1.3, 0.0}, {0.0, 0.0, 0.0}, {1.3, 0.0, 0.0}, {0.0, 0.0, -1.3}};
    for (size_t j = 0; j < 4; j++) {
        double w[3];
        T_OK(cf_torque_free_init(&tf, I, spins[j]) == 0);
        cf_torque_free_omega(&tf, 17.0, w);
        T_CHECK(vdist(w, spins[j]) <= 1e-15, "spin %zu: %.3g", j, vdist(w, spins[j]));
    }
    T_OK(cf_torque_free_init(&tf, I, spins[0]) == 0 && tf.regime == CF_TF_STEADY);

    /* refused: unordered or equal inertias */
    const double bad1[3] = {2.0, 1.0, 3.0}, bad2[3] = {1.0, 1.0, 3.0}, bad3[3] = {0.0, 1.0, 3.0};
    T_OK(cf_torque_free_init(&tf, bad1, wb) == -1);
    T_OK(cf_torque_free_init(&tf, bad2, wb) == -1);
    T_OK(cf_torque_free_init(&tf, bad3, wb) == -1);
}

static void test_torque_free_invariants(void)
{
    const double I[3] = {1.0, 2.0, 3.0};
    const double ws[][3] = {{1.0, 0.0, 2.0}, {2.0, 0.0, 1.0}, {-0.3, 1.1, 0.7}, {0.9, -1.4, -0.1}};
    double wE = 0.0, wL = 0.0, wres = 0.0;
    for (size_t j = 0; j < 4; j++) {
        cf_torque_free tf;
        cf_torque_free_init(&tf, I, ws[j]);
        double E0 = tf.energy, L0 = sqrt(tf.L2);
        for (double t = 0.0; t <= 100.0; t += 0.731) {
            double w[3];
            cf_torque_free_omega(&tf, t, w);
            double E = 0.5 * (I[0] * w[0] * w[0] + I[1] * w[1] * w[1] + I[2] * w[2] * w[2]);
            double Lv[3] = {I[0] * w[0], I[1] * w[1], I[2] * w[2]};
            wE = fmax(wE, fabs(E - E0) / E0);
            wL = fmax(wL, fabs(vnorm(Lv) - L0) / L0);
            /* Euler's equations hold: central-difference residual */
            const double h = 2e-5;
            double wp[3], wm[3], dw[3];
            cf_torque_free_omega(&tf, t + h, wp);
            cf_torque_free_omega(&tf, t - h, wm);
            euler_rhs(I, w, dw);
            for (int i = 0; i < 3; i++)
                wres = fmax(wres, fabs((wp[i] - wm[i]) / (2.0 * h) - dw[i]));
        }
    }
    T_CHECK(wE <= 1e-13, "energy %.3g", wE);
    T_CHECK(wL <= 1e-13, "|L| %.3g", wL);
    T_CHECK(wres <= 1e-8, "Euler residual %.3g", wres);
}

/* ======================================================================== */
/* Clohessy-Wiltshire                                                       */
/* ======================================================================== */

static void cw_rhs(const void *c, const double *y, double *dy)
{
    double n = *(const double *)c;
    dy[0] = y[3];
    dy[1] = y[4];
    dy[2] = y[5];
    dy[3] = 3.0 * n * n * y[0] + 2.0 * n * y[4];
    dy[4] = -2.0 * n * y[3];
    dy[5] = -n * n * y[2];
}

static void test_cw(void)
{
    const double n = 1.131815498e-3; /* rad/s; distances in ft */
    const double z[3] = {0.0, 0.0, 0.0};
    double r[3], v[3];
    /* +1 ft/s along-track: y = -6 pi / n after one revolution, back at x = 0 */
    const double vy[3] = {0.0, 1.0, 0.0};
    cf_cw_state(n, z, vy, 2.0 * CF_PI / n, r, v);
    T_NEAR(r[1], -6.0 * CF_PI / n, 1e-9 * 6.0 * CF_PI / n);
    T_NEAR(r[1], -16654.27, 0.01);
    T_NEAR(r[0], 0.0, 1e-9);
    T_NEAR(v[1], 1.0, 1e-12);
    /* +1 ft/s radial: y = -4/n after half a revolution */
    const double vx[3] = {1.0, 0.0, 0.0};
    cf_cw_state(n, z, vx, CF_PI / n, r, v);
    T_NEAR(r[1], -4.0 / n, 1e-9 * 4.0 / n);
    T_NEAR(r[1], -3534.15, 0.01);
    T_NEAR(r[0], 0.0, 1e-9);

    /* general state against RK4 over 1.3 revolutions */
    double y[6] = {120.0, -300.0, 45.0, 0.3, -0.25, -0.1};
    const double r0[3] = {y[0], y[1], y[2]}, v0[3] = {y[3], y[4], y[5]};
    const double T = 1.3 * 2.0 * CF_PI / n;
    const long N = 20000;
    rk4(cw_rhs, &n, 6, y, T / N, N);
    cf_cw_state(n, r0, v0, T, r, v);
    T_CHECK(vdist(r, y) <= 1e-9 * vnorm(r), "pos %.3g", vdist(r, y));
    T_CHECK(vdist(v, y + 3) <= 1e-9 * vnorm(v), "vel %.3g", vdist(v, y + 3));

    /* STM: identity at 0, group property, inverse */
    double P0[36], Pa[36], Pb[36], Pab[36], Pm[36], worst = 0.0, winv = 0.0;
    cf_cw_stm(n, 0.0, P0);
    for (int i = 0; i < 36; i++) worst = fmax(worst, fabs(P0[i] - (i % 7 == 0 ? 1.0 : 0.0)));
    T_NEAR(worst, 0.0, 0.0);
    cf_cw_stm(n, 1234.0, Pa);
    cf_cw_stm(n, 4321.0, Pb);
    cf_cw_stm(n, 5555.0, Pab);
    cf_cw_stm(n, -1234.0, Pm);
    worst = 0.0;
    for (int i = 0; i < 6; i++) {
        for (int j = 0; j < 6; j++) {
            double s = 0.0, si = 0.0;
            for (int k = 0; k < 6; k++) {
                s += Pb[6 * i + k] * Pa[6 * k + j];
                si += Pm[6 * i + k] * Pa[6 * k + j];
            }
            /* scale rows/columns (position ~ 1/n velocity) */
            double sc = (i < 3 ? 1.0 : n) * (j < 3 ? 1.0 : 1.0 / n);
            worst = fmax(worst, fabs(s - Pab[6 * i + j]) / sc);
            winv = fmax(winv, fabs(si - (i == j ? 1.0 : 0.0)) / sc);
        }
    }
    T_CHECK(worst <= 1e-11, "composition %.3g", worst);
    T_CHECK(winv <= 1e-11, "inverse %.3g", winv);

    /* closed relative orbit: vy0 = -2 n x0 is periodic */
    const double rc[3] = {100.0, 0.0, 20.0}, vc[3] = {0.05, -2.0 * n * 100.0, 0.01};
    cf_cw_state(n, rc, vc, 2.0 * CF_PI / n, r, v);
    T_CHECK(vdist(r, rc) <= 1e-9 * vnorm(rc), "%.3g", vdist(r, rc));
    T_CHECK(vdist(v, vc) <= 1e-9 * vnorm(vc), "%.3g", vdist(v, vc));
}

int main(void)
{
    T_RUN(test_stumpff);
    T_RUN(test_kepler_curtis_3_7);
    T_RUN(test_kepler_vs_kepler_equation);
    T_RUN(test_kepler_hyperbolic);
    T_RUN(test_kepler_parabolic);
    T_RUN(test_kepler_round_trip_3d);
    T_RUN(test_j2);
    T_RUN(test_ellip_K);
    T_RUN(test_ellip_F);
    T_RUN(test_jacobi);
    T_RUN(test_torque_free_published);
    T_RUN(test_torque_free_regimes);
    T_RUN(test_torque_free_invariants);
    T_RUN(test_cw);
    T_END();
}
