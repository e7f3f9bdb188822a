/* Closed-form reference solutions for the physics tests; see closed_forms.h. */
#include "closed_forms.h"

#include <float.h>
#include <math.h>

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double norm3(const double a[3]) { return sqrt(dot3(a, a)); }

static void nan3(double r[3]) { r[0] = r[1] = r[2] = NAN; }

/* ======================================================================== */
/* Two-body                                                                  */
/* ======================================================================== */

void cf_stumpff(double psi, double *c2, double *c3)
{
    if (fabs(psi) < 1.0) {
        /* Both closed forms cancel badly near 0; the series converges fast
         * (12 terms leave < 1/27! relative). */
        double t2 = 0.5, t3 = 1.0 / 6.0, s2 = 0.0, s3 = 0.0;
        for (int k = 0; k < 12; k++) {
            s2 += t2;
            s3 += t3;
            t2 *= -psi / ((2.0 * k + 3.0) * (2.0 * k + 4.0));
            t3 *= -psi / ((2.0 * k + 4.0) * (2.0 * k + 5.0));
        }
        *c2 = s2;
        *c3 = s3;
    } else if (psi > 0.0) {
        double x = sqrt(psi), h = sin(0.5 * x);
        *c2 = 2.0 * h * h / psi;           /* 1 - cos x without cancellation */
        *c3 = (x - sin(x)) / (psi * x);
    } else {
        double y = sqrt(-psi), h = sinh(0.5 * y);
        *c2 = 2.0 * h * h / (-psi);
        *c3 = (sinh(y) - y) / (-psi * y);
    }
}

/* Universal Kepler equation in chi: F(chi) = sqrt(mu) dt, F' = r > 0. */
struct kep_ctx {
    double alpha, r0, s0; /* 1/a, |r0|, r0.v0 / sqrt(mu) */
};

static void kep_eval(const struct kep_ctx *k, double chi, double *F, double *r)
{
    double c2, c3, psi = k->alpha * chi * chi;
    cf_stumpff(psi, &c2, &c3);
    double chi2 = chi * chi;
    *F = chi2 * chi * c3 + k->s0 * chi2 * c2 + k->r0 * chi * (1.0 - psi * c3);
    *r = chi2 * c2 + k->s0 * chi * (1.0 - psi * c3) + k->r0 * (1.0 - psi * c2);
}

/* Newton on the monotone F, kept inside a bracket and falling back to
 * bisection, so a poor first guess can never run away. */
static int kep_solve(const struct kep_ctx *k, double target, double guess,
                     double *chi_out)
{
    double lo, hi, F, r;
    if (target > 0.0) {
        if (!(guess > 0.0) || !isfinite(guess)) guess = target / k->r0;
        lo = 0.0;
        hi = guess;
        for (int i = 0;; i++) {
            kep_eval(k, hi, &F, &r);
            if (!(F < target)) break; /* NaN/inf count as overshoot */
            if (i > 2000) return -2;
            lo = hi;
            hi *= 2.0;
        }
    } else {
        if (!(guess < 0.0) || !isfinite(guess)) guess = target / k->r0;
        hi = 0.0;
        lo = guess;
        for (int i = 0;; i++) {
            kep_eval(k, lo, &F, &r);
            if (!(F > target)) break;
            if (i > 2000) return -2;
            hi = lo;
            lo *= 2.0;
        }
    }
    double chi = guess, prev = INFINITY;
    if (!(chi > lo && chi < hi)) chi = 0.5 * (lo + hi);
    for (int it = 0; it < 300; it++) {
        kep_eval(k, chi, &F, &r);
        if (!isfinite(F)) {
            if (chi > 0.0) hi = chi; else lo = chi;
        } else if (F < target) {
            lo = chi;
        } else if (F > target) {
            hi = chi;
        } else {
            *chi_out = chi;
            return 0;
        }
        double d = (target - F) / r, next = chi + d;
        if (!isfinite(d) || !(next > lo && next < hi)) {
            next = 0.5 * (lo + hi);
            d = next - chi;
        }
        chi = next;
        double ad = fabs(d), tol = 2.0 * DBL_EPSILON * fabs(chi);
        /* Quadratic convergence: done when the step is at round-off, or when
         * a tiny step stops shrinking (noise floor of F). */
        if (ad <= tol || (ad < 1e-9 * fabs(chi) && ad >= prev)) {
            *chi_out = chi;
            return 0;
        }
        if (hi - lo <= tol) {
            *chi_out = 0.5 * (lo + hi);
            return 0;
        }
        prev = ad;
    }
    return -2;
}

int cf_kepler_propagate(double mu, const double r0[3], const double v0[3],
                        double dt, double r[3], double v[3])
{
    double rr0 = norm3(r0), vv0 = dot3(v0, v0);
    if (!(mu > 0.0) || !(rr0 > 0.0) || !isfinite(rr0) || !isfinite(vv0) ||
        !isfinite(dt) || !isfinite(mu)) {
        nan3(r);
        nan3(v);
        return -1;
    }
    double r0c[3] = {r0[0], r0[1], r0[2]}, v0c[3] = {v0[0], v0[1], v0[2]};
    if (dt == 0.0) {
        for (int i = 0; i < 3; i++) r[i] = r0c[i], v[i] = v0c[i];
        return 0;
    }
    double smu = sqrt(mu);
    struct kep_ctx k = {2.0 / rr0 - vv0 / mu, rr0, dot3(r0c, v0c) / smu};

    /* Whole revolutions change nothing; dropping them keeps chi bounded. */
    if (k.alpha > 0.0) {
        double P = 2.0 * CF_PI / (smu * k.alpha * sqrt(k.alpha));
        if (fabs(dt) > 0.5 * P) dt -= P * nearbyint(dt / P);
        if (dt == 0.0) {
            for (int i = 0; i < 3; i++) r[i] = r0c[i], v[i] = v0c[i];
            return 0;
        }
    }

    double guess;
    if (k.alpha * rr0 > 1e-6) {
        guess = smu * dt * k.alpha;
    } else if (k.alpha * rr0 < -1e-6) {
        /* Vallado's hyperbolic start; bad arguments fall back in kep_solve */
        double a = 1.0 / k.alpha, sg = dt > 0.0 ? 1.0 : -1.0;
        double den = k.s0 * smu + sg * sqrt(-mu * a) * (1.0 - rr0 * k.alpha);
        guess = sg * sqrt(-a) * log(-2.0 * mu * k.alpha * dt / den);
    } else {
        guess = smu * dt / rr0;
    }

    double chi;
    if (kep_solve(&k, smu * dt, guess, &chi) != 0) {
        nan3(r);
        nan3(v);
        return -2;
    }
    double c2, c3, F, rn, psi = k.alpha * chi * chi;
    cf_stumpff(psi, &c2, &c3);
    kep_eval(&k, chi, &F, &rn);
    double chi2 = chi * chi;
    double f = 1.0 - chi2 * c2 / rr0;
    /* g from the Kepler equation itself, not dt - chi^3 c3/sqrt(mu): no
     * cancellation and consistent with the solved chi. */
    double g = (k.s0 * chi2 * c2 + rr0 * chi * (1.0 - psi * c3)) / smu;
    double fd = smu * chi * (psi * c3 - 1.0) / (rn * rr0);
    double gd = 1.0 - chi2 * c2 / rn;
    for (int i = 0; i < 3; i++) {
        r[i] = f * r0c[i] + g * v0c[i];
        v[i] = fd * r0c[i] + gd * v0c[i];
    }
    return 0;
}

double cf_kepler_solve_E(double M, double e)
{
    if (!(e >= 0.0 && e < 1.0) || !isfinite(M)) return NAN;
    double turns = nearbyint(M / (2.0 * CF_PI));
    double Mr = M - 2.0 * CF_PI * turns; /* in [-pi, pi] */
    /* f(E) = E - e sin E - Mr is increasing; root lies in [Mr - e, Mr + e]. */
    double lo = Mr - e, hi = Mr + e;
    double E = e < 0.8 ? Mr : Mr + (Mr >= 0.0 ? 0.85 * e : -0.85 * e);
    double prev = INFINITY;
    for (int it = 0; it < 200; it++) {
        double f = E - e * sin(E) - Mr;
        if (f < 0.0) lo = E;
        else if (f > 0.0) hi = E;
        else break;
        double d = -f / (1.0 - e * cos(E)), next = E + d;
        if (!(next >= lo && next <= hi)) {
            next = 0.5 * (lo + hi);
            d = next - E;
        }
        E = next;
        double ad = fabs(d);
        if (ad <= 2.0 * DBL_EPSILON * fmax(fabs(E), 1.0) ||
            (ad < 1e-9 && ad >= prev))
            break;
        prev = ad;
    }
    return E + 2.0 * CF_PI * turns;
}

void cf_kepler_ellipse(double mu, double a, double e, double t, double r[3],
                       double v[3])
{
    double n = sqrt(mu / (a * a * a));
    double E = cf_kepler_solve_E(n * t, e);
    double cE = cos(E), sE = sin(E), q = sqrt((1.0 - e) * (1.0 + e));
    double rn = a * (1.0 - e * cE);
    r[0] = a * (cE - e);
    r[1] = a * q * sE;
    r[2] = 0.0;
    double k = sqrt(mu * a) / rn; /* dE/dt = n a / r */
    v[0] = -k * sE;
    v[1] = k * q * cE;
    v[2] = 0.0;
}

double cf_energy_2body(double mu, const double r[3], const double v[3])
{
    return 0.5 * dot3(v, v) - mu / norm3(r);
}

void cf_angmom(const double r[3], const double v[3], double h[3])
{
    double x = r[1] * v[2] - r[2] * v[1];
    double y = r[2] * v[0] - r[0] * v[2];
    double z = r[0] * v[1] - r[1] * v[0];
    h[0] = x;
    h[1] = y;
    h[2] = z;
}

/* ======================================================================== */
/* J2                                                                       */
/* ======================================================================== */

double cf_potential_j2(double mu, double j2, double R, const double r[3])
{
    double r2 = dot3(r, r), rn = sqrt(r2);
    double s2 = r[2] * r[2] / r2; /* sin^2(latitude) */
    return -mu / rn * (1.0 - j2 * (R * R / r2) * (3.0 * s2 - 1.0) * 0.5);
}

void cf_accel_j2(double mu, double j2, double R, const double r[3], double a[3])
{
    double r2 = dot3(r, r), rn = sqrt(r2);
    double s2 = r[2] * r[2] / r2, k = 1.5 * j2 * R * R / r2;
    double g = -mu / (r2 * rn);
    double fxy = g * (1.0 + k * (1.0 - 5.0 * s2));
    double fz = g * (1.0 + k * (3.0 - 5.0 * s2));
    a[0] = fxy * r[0];
    a[1] = fxy * r[1];
    a[2] = fz * r[2];
}

double cf_energy_j2(double mu, double j2, double R, const double r[3],
                    const double v[3])
{
    return 0.5 * dot3(v, v) + cf_potential_j2(mu, j2, R, r);
}

/* ======================================================================== */
/* Elliptic integrals, Jacobi functions                                     */
/* ======================================================================== */

double cf_agm(double a, double b)
{
    if (!(a >= 0.0 && b >= 0.0)) return NAN;
    for (int i = 0; i < 100 && fabs(a - b) > 2.0 * DBL_EPSILON * a; i++) {
        double an = 0.5 * (a + b);
        b = sqrt(a * b);
        a = an;
    }
    return 0.5 * (a + b);
}

double cf_ellip_K(double m)
{
    if (!(m >= 0.0 && m <= 1.0)) return NAN;
    if (m == 1.0) return INFINITY;
    return 0.5 * CF_PI / cf_agm(1.0, sqrt(1.0 - m));
}

double cf_carlson_rf(double x, double y, double z)
{
    if (!(x >= 0.0 && y >= 0.0 && z >= 0.0)) return NAN;
    if ((x == 0.0) + (y == 0.0) + (z == 0.0) >= 2) return INFINITY;
    /* Duplication x -> (x + lambda)/4 shrinks the spread by 4 per step;
     * stop at spread 1e-3, where the neglected 6th-order terms are ~1e-18. */
    for (int i = 0; i < 200; i++) {
        double A = (x + y + z) / 3.0;
        double X = 1.0 - x / A, Y = 1.0 - y / A, Z = -(X + Y);
        if (fmax(fabs(X), fmax(fabs(Y), fabs(Z))) < 1e-3) {
            double e2 = X * Y - Z * Z, e3 = X * Y * Z;
            return (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 -
                    3.0 * e2 * e3 / 44.0) / sqrt(A);
        }
        double sx = sqrt(x), sy = sqrt(y), sz = sqrt(z);
        double lam = sx * sy + sy * sz + sz * sx;
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
    }
    return NAN;
}

double cf_ellip_F(double phi, double m)
{
    if (!(m >= 0.0 && m <= 1.0) || !isfinite(phi)) return NAN;
    double k = nearbyint(phi / CF_PI);
    double p = phi - k * CF_PI; /* [-pi/2, pi/2] */
    double s = sin(p), c = cos(p);
    /* 1 - m s^2 written as c^2 + (1-m) s^2: no cancellation near m = 1 */
    double F = s * cf_carlson_rf(c * c, c * c + (1.0 - m) * s * s, 1.0);
    if (k != 0.0) F += 2.0 * k * cf_ellip_K(m);
    return F;
}

#define CF_LANDEN_MAX 64

void cf_jacobi(double u, double m, double *sn, double *cn, double *dn)
{
    if (!(m >= 0.0 && m <= 1.0) || !isfinite(u)) {
        *sn = *cn = *dn = NAN;
        return;
    }
    if (m == 0.0) {
        *sn = sin(u);
        *cn = cos(u);
        *dn = 1.0;
        return;
    }
    if (m == 1.0) {
        *sn = tanh(u);
        *cn = *dn = 1.0 / cosh(u);
        return;
    }
    /* AGM sequence a_n, c_n (c_n^2 = a_n^2 - b_n^2), then the amplitude
     * phi_N = 2^N a_N u and back: phi_{n-1} = (phi_n + asin(c_n/a_n sin phi_n))/2. */
    double a[CF_LANDEN_MAX], c[CF_LANDEN_MAX], b = sqrt(1.0 - m);
    a[0] = 1.0;
    c[0] = sqrt(m);
    int n = 0;
    while (c[n] > DBL_EPSILON * a[n] && n < CF_LANDEN_MAX - 1) {
        a[n + 1] = 0.5 * (a[n] + b);
        c[n + 1] = c[n] * c[n] / (4.0 * a[n + 1]); /* = (a_n - b_n)/2, exact form */
        b = sqrt(a[n] * b);
        n++;
    }
    double phi = ldexp(a[n] * u, n);
    for (int i = n; i > 0; i--) phi = 0.5 * (phi + asin(c[i] / a[i] * sin(phi)));
    double s = sin(phi), co = cos(phi);
    *sn = s;
    *cn = co;
    /* dn^2 = 1 - m sn^2 = cn^2 + (1-m) sn^2: a sum, accurate even when small */
    *dn = sqrt(co * co + (1.0 - m) * s * s);
}

/* ======================================================================== */
/* Torque-free rigid body                                                   */
/* ======================================================================== */

int cf_torque_free_init(cf_torque_free *tf, const double I[3], const double w0[3])
{
    double I1 = I[0], I2 = I[1], I3 = I[2];
    if (!(I1 > 0.0 && I1 < I2 && I2 < I3) || !isfinite(I3) ||
        !isfinite(w0[0]) || !isfinite(w0[1]) || !isfinite(w0[2]))
        return -1;
    double w1 = w0[0], w2 = w0[1], w3 = w0[2];
    for (int i = 0; i < 3; i++) tf->I[i] = I[i], tf->w0[i] = w0[i];
    tf->energy = 0.5 * (I1 * w1 * w1 + I2 * w2 * w2 + I3 * w3 * w3);
    tf->L2 = I1 * I1 * w1 * w1 + I2 * I2 * w2 * w2 + I3 * I3 * w3 * w3;
    tf->s1 = tf->s3 = 1.0;
    tf->tau0 = 0.0;

    /* The differences 2E I3 - L^2, L^2 - 2E I1, L^2 - 2E I2 written out
     * term by term, so they carry no cancellation from forming E and L^2. */
    double P3 = I1 * (I3 - I1) * w1 * w1 + I2 * (I3 - I2) * w2 * w2;
    double P1 = I2 * (I2 - I1) * w2 * w2 + I3 * (I3 - I1) * w3 * w3;
    double a = I3 * (I3 - I2) * w3 * w3, b = I1 * (I2 - I1) * w1 * w1;
    double Q = a - b;
    double III = I1 * I2 * I3;

    if (w1 == 0.0 && w3 == 0.0) {
        /* rest, or the (unstable) equilibrium spin about axis 2 */
        tf->regime = CF_TF_STEADY;
        tf->amp[0] = tf->amp[2] = 0.0;
        tf->amp[1] = fabs(w2);
        tf->lambda = 0.0;
        tf->m = 0.0;
        tf->period = INFINITY;
        return 0;
    }

    double sn0, cn0;
    if (Q >= 0.0) {
        /* MAJOR (and the separatrix at Q == 0): omega3 never changes sign */
        tf->regime = Q > 0.0 ? CF_TF_MAJOR : CF_TF_SEPARATRIX;
        tf->amp[0] = sqrt(P3 / (I1 * (I3 - I1)));
        tf->amp[1] = sqrt(P3 / (I2 * (I3 - I2)));
        tf->amp[2] = sqrt(P1 / (I3 * (I3 - I1)));
        tf->lambda = sqrt((I3 - I2) * P1 / III);
        tf->m = Q > 0.0 ? (I2 - I1) * P3 / ((I3 - I2) * P1) : 1.0;
        if (tf->m > 1.0) tf->m = 1.0;
        tf->s3 = w3 < 0.0 ? -1.0 : 1.0;
        /* off the separatrix a sign flip of s1 is a phase shift of 2K; on
         * it, cn = sech > 0, so omega1's sign must be carried by s1 */
        if (tf->m == 1.0 && w1 < 0.0) tf->s1 = -1.0;
        cn0 = tf->s1 * w1 * tf->amp[1];          /* cn(tau0) * A1 A2 */
        sn0 = tf->s1 * tf->s3 * w2 * tf->amp[0]; /* sn(tau0) * A1 A2 */
    } else {
        /* MINOR: omega1 never changes sign */
        tf->regime = CF_TF_MINOR;
        tf->amp[0] = sqrt(P3 / (I1 * (I3 - I1)));
        tf->amp[1] = sqrt(P1 / (I2 * (I2 - I1)));
        tf->amp[2] = sqrt(P1 / (I3 * (I3 - I1)));
        tf->lambda = sqrt((I2 - I1) * P3 / III);
        tf->m = (I3 - I2) * P1 / ((I2 - I1) * P3);
        if (tf->m > 1.0) tf->m = 1.0;
        tf->s1 = w1 < 0.0 ? -1.0 : 1.0;
        if (tf->m == 1.0 && w3 < 0.0) tf->s3 = -1.0; /* as above, for cn */
        cn0 = tf->s3 * w3 * tf->amp[1];          /* cn(tau0) * A3 A2 */
        sn0 = tf->s1 * tf->s3 * w2 * tf->amp[2]; /* sn(tau0) * A3 A2 */
    }
    /* amplitude of tau0 from sn, cn (positive common scale, no division by
     * a possibly zero amplitude), then tau0 = F(phi0|m) */
    double phi0 = atan2(sn0, cn0);
    tf->tau0 = cf_ellip_F(phi0, tf->m);
    tf->period = tf->m < 1.0 ? 4.0 * cf_ellip_K(tf->m) / tf->lambda : INFINITY;
    return 0;
}

void cf_torque_free_omega(const cf_torque_free *tf, double t, double w[3])
{
    if (tf->regime == CF_TF_STEADY) {
        for (int i = 0; i < 3; i++) w[i] = tf->w0[i];
        return;
    }
    double sn, cn, dn;
    cf_jacobi(tf->lambda * t + tf->tau0, tf->m, &sn, &cn, &dn);
    double s1 = tf->s1, s3 = tf->s3;
    if (tf->regime == CF_TF_MINOR) {
        w[0] = s1 * tf->amp[0] * dn;
        w[1] = s1 * s3 * tf->amp[1] * sn;
        w[2] = s3 * tf->amp[2] * cn;
    } else {
        w[0] = s1 * tf->amp[0] * cn;
        w[1] = s1 * s3 * tf->amp[1] * sn;
        w[2] = s3 * tf->amp[2] * dn;
    }
}

/* ======================================================================== */
/* Clohessy-Wiltshire                                                       */
/* ======================================================================== */

void cf_cw_stm(double n, double t, double phi[36])
{
    double nt = n * t, s = sin(nt), c = cos(nt);
    double h = sin(0.5 * nt), omc = 2.0 * h * h; /* 1 - cos nt, small-t safe */
    double P[36] = {
        /* x  */ 1.0 + 3.0 * omc,  0, 0,      s / n,             2.0 * omc / n,            0,
        /* y  */ 6.0 * (s - nt),   1, 0,      -2.0 * omc / n,    (4.0 * s - 3.0 * nt) / n, 0,
        /* z  */ 0,                0, c,      0,                 0,                        s / n,
        /* vx */ 3.0 * n * s,      0, 0,      c,                 2.0 * s,                  0,
        /* vy */ -6.0 * n * omc,   0, 0,      -2.0 * s,          1.0 - 4.0 * omc,          0,
        /* vz */ 0,                0, -n * s, 0,                 0,                        c,
    };
    for (int i = 0; i < 36; i++) phi[i] = P[i];
}

void cf_cw_state(double n, const double r0[3], const double v0[3], double t,
                 double r[3], double v[3])
{
    double phi[36], x0[6] = {r0[0], r0[1], r0[2], v0[0], v0[1], v0[2]}, x[6];
    cf_cw_stm(n, t, phi);
    for (int i = 0; i < 6; i++) {
        double acc = 0.0;
        for (int j = 0; j < 6; j++) acc += phi[6 * i + j] * x0[j];
        x[i] = acc;
    }
    for (int i = 0; i < 3; i++) r[i] = x[i], v[i] = x[3 + i];
}
