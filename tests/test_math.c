/* Tests of src/math: vectors, matrices, quaternions, Euler sequences.
 * Reference values are built here from the formulas of conventions.md, not
 * from the library, so a convention slip in the library shows up as a
 * mismatch.  Loops over random cases check their worst error once, so a
 * failure names the worst case and the counts stay readable. */
#include "gms/math.h"
#include "t.h"

#include <stdint.h>

static const double PI = 3.14159265358979323846;

/* ---- helpers ---- */

/* xorshift64*: deterministic, independent of the C library's rand() */
typedef struct { uint64_t s; } rng;

static double urand(rng *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    uint64_t x = r->s * 2685821657736338717ull;
    return (double)(x >> 11) * (1.0 / 9007199254740992.0); /* [0, 1) */
}

/* uniform in [lo, hi) */
static double urange(rng *r, double lo, double hi)
{
    return lo + (hi - lo) * urand(r);
}

static void rand_unit_q(rng *r, double q[4])
{
    double n;
    do {
        for (int i = 0; i < 4; i++)
            q[i] = urange(r, -1.0, 1.0);
        n = gms_q_norm(q);
    } while (n < 0.1 || n > 1.0);
    for (int i = 0; i < 4; i++)
        q[i] /= n;
}

static void rand_v3(rng *r, double v[3], double s)
{
    for (int i = 0; i < 3; i++)
        v[i] = urange(r, -s, s);
}

static double max_diff(const double *a, const double *b, int n)
{
    double e = 0.0;
    for (int i = 0; i < n; i++) {
        double d = fabs(a[i] - b[i]);
        if (d > e || isnan(d))
            e = d; /* a NaN sticks */
    }
    return e;
}

/* keep the largest error seen; a NaN sticks, so it cannot hide */
static void track(double *worst, double e)
{
    if (e > *worst || isnan(e))
        *worst = e;
}

/* distance between two angles modulo 2 pi */
static double ang_diff(double a, double b)
{
    return fabs(remainder(a - b, 2.0 * PI));
}

static int all_finite(const double *a, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(a[i]))
            return 0;
    return 1;
}

/* plain product for reference, independent of gms_m3_mul */
static void ref_mul(double r[9], const double a[9], const double b[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double s = 0.0;
            for (int k = 0; k < 3; k++)
                s += a[3 * i + k] * b[3 * k + j];
            t[3 * i + j] = s;
        }
    memcpy(r, t, sizeof t);
}

/* conventions.md's elementary frame rotations, written out literally */
static void ref_R1(double m[9], double a)
{
    double c = cos(a), s = sin(a);
    double t[9] = { 1, 0, 0, 0, c, s, 0, -s, c };
    memcpy(m, t, sizeof t);
}

static void ref_R2(double m[9], double a)
{
    double c = cos(a), s = sin(a);
    double t[9] = { c, 0, -s, 0, 1, 0, s, 0, c };
    memcpy(m, t, sizeof t);
}

static void ref_R3(double m[9], double a)
{
    double c = cos(a), s = sin(a);
    double t[9] = { c, s, 0, -s, c, 0, 0, 0, 1 };
    memcpy(m, t, sizeof t);
}

static void ref_R(double m[9], int axis, double a)
{
    if (axis == 1)
        ref_R1(m, a);
    else if (axis == 2)
        ref_R2(m, a);
    else
        ref_R3(m, a);
}

/* the twelve valid sequences, in a fixed order */
static int all_seqs(gms_euler_seq s[12])
{
    int n = 0;
    for (int a = 1; a <= 3; a++)
        for (int b = 1; b <= 3; b++)
            for (int c = 1; c <= 3; c++)
                if (a != b && b != c) {
                    s[n].a[0] = a;
                    s[n].a[1] = b;
                    s[n].a[2] = c;
                    n++;
                }
    return n;
}

static int is_proper(const gms_euler_seq *s)
{
    return s->a[0] == s->a[2];
}

/* angles in the documented ranges */
static int in_range(const gms_euler_seq *s, const double a[3])
{
    if (!(a[0] > -PI && a[0] <= PI && a[2] > -PI && a[2] <= PI))
        return 0;
    if (is_proper(s))
        return a[1] >= 0.0 && a[1] <= PI;
    return a[1] >= -PI / 2 && a[1] <= PI / 2;
}

/* the section-8 [I:M50] matrix, orthonormal only to ~4e-8 */
static const double M50[9] = {
    0.683481810691, -.729963786754, -.00233360053191,
    0.729959452662, 0.683485794199, -.00251551851639,
    0.003431220390, 0.000015877300, 0.999994113200,
};

/* ---- vectors ---- */

static void test_vectors(void)
{
    double a[3], b[3], r[3];
    gms_v3_set(a, 1, 2, 3);
    gms_v3_set(b, -4, 5, 0.5);
    gms_v3_add(r, a, b);
    T_OK(r[0] == -3 && r[1] == 7 && r[2] == 3.5);
    gms_v3_sub(r, a, b);
    T_OK(r[0] == 5 && r[1] == -3 && r[2] == 2.5);
    gms_v3_scale(r, a, -2);
    T_OK(r[0] == -2 && r[1] == -4 && r[2] == -6);
    gms_v3_axpy(r, a, 2, b);
    T_OK(r[0] == -7 && r[1] == 12 && r[2] == 4);
    T_NEAR(gms_v3_dot(a, b), -4 + 10 + 1.5, 0);
    gms_v3_cross(r, a, b);
    T_OK(r[0] == 2 * 0.5 - 3 * 5 && r[1] == 3 * -4 - 1 * 0.5 && r[2] == 1 * 5 - 2 * -4);
    T_NEAR(gms_v3_dot(r, a), 0, 1e-12);
    T_NEAR(gms_v3_dot(r, b), 0, 1e-12);
    /* right-handed basis */
    double x[3] = { 1, 0, 0 }, y[3] = { 0, 1, 0 };
    gms_v3_cross(r, x, y);
    T_OK(r[0] == 0 && r[1] == 0 && r[2] == 1);
    /* aliasing: the result may overwrite an input */
    gms_v3_copy(r, a);
    gms_v3_cross(r, r, b);
    double c[3];
    gms_v3_cross(c, a, b);
    T_OK(max_diff(r, c, 3) == 0);
    gms_v3_copy(r, a);
    gms_v3_axpy(r, r, 1, r);
    T_OK(r[0] == 2 && r[1] == 4 && r[2] == 6);

    T_NEAR(gms_v3_norm(a), sqrt(14.0), 1e-15);
    double n = gms_v3_normalize(r, a);
    T_NEAR(n, sqrt(14.0), 1e-15);
    T_NEAR(gms_v3_norm(r), 1, 1e-15);
    T_NEAR(r[2] * n, 3, 1e-14);
    double z[3] = { 0, 0, 0 };
    gms_v3_set(r, 9, 9, 9);
    n = gms_v3_normalize(r, z);
    T_OK(n == 0 && r[0] == 0 && r[1] == 0 && r[2] == 0);
    gms_v3_copy(r, a);
    gms_v3_normalize(r, r);
    T_NEAR(gms_v3_norm(r), 1, 1e-15);
}

/* ---- matrices ---- */

static void test_matrix_products(void)
{
    rng g = { 0x1234567u };
    double a[9], b[9], r[9], ref[9], at[9], bt[9];
    for (int i = 0; i < 9; i++) {
        a[i] = urange(&g, -2, 2);
        b[i] = urange(&g, -2, 2);
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            at[3 * i + j] = a[3 * j + i];
            bt[3 * i + j] = b[3 * j + i];
        }
    double id[9];
    gms_m3_identity(id);
    T_OK(id[0] == 1 && id[4] == 1 && id[8] == 1 && id[1] == 0 && id[2] == 0
         && id[3] == 0 && id[5] == 0 && id[6] == 0 && id[7] == 0);
    gms_m3_transpose(r, a);
    T_OK(max_diff(r, at, 9) == 0);
    gms_m3_copy(r, a);
    gms_m3_transpose(r, r);
    T_OK(max_diff(r, at, 9) == 0);

    ref_mul(ref, a, b);
    gms_m3_mul(r, a, b);
    T_NEAR(max_diff(r, ref, 9), 0, 1e-15);
    gms_m3_copy(r, a);
    gms_m3_mul(r, r, b); /* alias the first operand */
    T_NEAR(max_diff(r, ref, 9), 0, 1e-15);
    gms_m3_copy(r, b);
    gms_m3_mul(r, a, r); /* alias the second operand */
    T_NEAR(max_diff(r, ref, 9), 0, 1e-15);

    ref_mul(ref, at, b);
    gms_m3_tmul(r, a, b);
    T_NEAR(max_diff(r, ref, 9), 0, 1e-15);
    ref_mul(ref, a, bt);
    gms_m3_mult(r, a, b);
    T_NEAR(max_diff(r, ref, 9), 0, 1e-15);
    gms_m3_copy(r, a);
    gms_m3_mult(r, r, r); /* a a^T, fully aliased */
    ref_mul(ref, a, at);
    T_NEAR(max_diff(r, ref, 9), 0, 1e-15);

    double v[3] = { 0.3, -1.5, 2.25 }, w[3], wr[3];
    gms_m3_vec(w, a, v);
    for (int i = 0; i < 3; i++)
        wr[i] = a[3 * i] * v[0] + a[3 * i + 1] * v[1] + a[3 * i + 2] * v[2];
    T_NEAR(max_diff(w, wr, 3), 0, 1e-15);
    gms_m3_tvec(w, a, v);
    for (int i = 0; i < 3; i++)
        wr[i] = a[i] * v[0] + a[3 + i] * v[1] + a[6 + i] * v[2];
    T_NEAR(max_diff(w, wr, 3), 0, 1e-15);
    gms_v3_copy(w, v);
    gms_m3_vec(w, a, w);
    gms_m3_vec(wr, a, v);
    T_OK(max_diff(w, wr, 3) == 0);
}

static void test_det_inverse(void)
{
    double m[9] = { 2, -1, 0, 1, 3, 4, 0, 5, -2 };
    /* 2(3*-2 - 4*5) + 1(1*-2 - 0) + 0 = -52 - 2 */
    T_NEAR(gms_m3_det(m), -54, 1e-13);
    double id[9];
    gms_m3_identity(id);
    T_NEAR(gms_m3_det(id), 1, 0);

    rng g = { 99 };
    double worst = 0, worst_det = 0;
    for (int it = 0; it < 1000; it++) {
        double a[9], ai[9], p[9];
        for (int i = 0; i < 9; i++)
            a[i] = urange(&g, -1, 1);
        double d = gms_m3_det(a);
        if (fabs(d) < 1e-2)
            continue; /* ill-conditioned cases would only test roundoff */
        if (!gms_m3_inverse(ai, a)) {
            worst = INFINITY;
            continue;
        }
        gms_m3_mul(p, a, ai);
        double e = max_diff(p, id, 9);
        track(&worst, e);
        gms_m3_mul(p, ai, a);
        e = max_diff(p, id, 9);
        track(&worst, e);
        e = fabs(gms_m3_det(ai) * d - 1);
        track(&worst_det, e);
    }
    T_CHECK(worst < 1e-11, "worst |A A^-1 - I| %.3g", worst);
    T_CHECK(worst_det < 1e-11, "worst |det(A^-1) det(A) - 1| %.3g", worst_det);

    /* in place */
    double r[9], mi[9];
    gms_m3_copy(r, m);
    T_OK(gms_m3_inverse(r, r) == 1);
    T_OK(gms_m3_inverse(mi, m) == 1);
    T_OK(max_diff(r, mi, 9) == 0);
    T_NEAR(mi[0], (3 * -2 - 4 * 5) / -54.0, 1e-15);

    /* singular: rank 2, zero, NaN; the output is not touched */
    double s[9] = { 1, 2, 3, 2, 4, 6, 0, 1, 1 };
    double keep[9] = { 7, 7, 7, 7, 7, 7, 7, 7, 7 };
    gms_m3_copy(r, keep);
    T_OK(gms_m3_inverse(r, s) == 0);
    T_OK(max_diff(r, keep, 9) == 0);
    double zero[9] = { 0 };
    T_OK(gms_m3_inverse(r, zero) == 0);
    double nan9[9] = { NAN, 0, 0, 0, 1, 0, 0, 0, 1 };
    T_OK(gms_m3_inverse(r, nan9) == 0);
    T_OK(max_diff(r, keep, 9) == 0);
    /* tiny but regular scale is fine */
    double tiny[9] = { 1e-90, 0, 0, 0, 1e-90, 0, 0, 0, 1e-90 };
    T_OK(gms_m3_inverse(r, tiny) == 1);
    T_NEAR(r[0] * 1e-90, 1, 1e-15);
}

static void test_skew(void)
{
    double a[3] = { 0.7, -1.1, 2.3 }, b[3] = { -0.4, 0.9, 1.7 };
    double k[9], r[3], c[3];
    gms_m3_skew(k, a);
    gms_m3_vec(r, k, b);
    gms_v3_cross(c, a, b);
    T_NEAR(max_diff(r, c, 3), 0, 1e-15);
    double kt[9];
    gms_m3_transpose(kt, k);
    for (int i = 0; i < 9; i++)
        kt[i] = -kt[i];
    T_OK(max_diff(k, kt, 9) == 0); /* antisymmetric */
    T_OK(k[0] == 0 && k[4] == 0 && k[8] == 0);
    T_OK(k[1] == -a[2] && k[2] == a[1] && k[5] == -a[0]);
    /* [a x] a = 0 */
    gms_m3_vec(r, k, a);
    T_NEAR(gms_v3_norm(r), 0, 1e-15);
}

static void test_elementary_rotations(void)
{
    double angles[] = { 0.0, 0.3, -1.2, PI / 2, 2.9, -PI };
    for (size_t k = 0; k < sizeof angles / sizeof angles[0]; k++)
        for (int ax = 1; ax <= 3; ax++) {
            double r[9], ref[9];
            gms_m3_rot(r, ax, angles[k]);
            ref_R(ref, ax, angles[k]);
            T_CHECK(max_diff(r, ref, 9) == 0, "R%d(%g)", ax, angles[k]);
            /* the axis form of the same rotation */
            double u[3] = { 0, 0, 0 };
            u[ax - 1] = 1;
            gms_m3_axis_angle(r, u, angles[k]);
            T_CHECK(max_diff(r, ref, 9) < 1e-15, "axis_angle e%d (%g)", ax, angles[k]);
        }
    /* passive meaning: after turning the frame +90 deg about z, the old x
     * axis lies along the new -y */
    double r[9], x[3] = { 1, 0, 0 }, v[3];
    gms_m3_rot(r, 3, PI / 2);
    gms_m3_vec(v, r, x);
    T_NEAR(v[0], 0, 1e-16);
    T_NEAR(v[1], -1, 1e-16);
    T_NEAR(v[2], 0, 0);
    /* an invalid axis gives the identity */
    double id[9];
    gms_m3_identity(id);
    gms_m3_rot(r, 0, 1.0);
    T_OK(max_diff(r, id, 9) == 0);
    gms_m3_rot(r, 4, 1.0);
    T_OK(max_diff(r, id, 9) == 0);

    /* general axis: orthonormal, fixes the axis, unnormalized axis accepted */
    double u[3] = { 1, -2, 2 }, un[3], m[9], m2[9], w[3];
    gms_v3_normalize(un, u);
    gms_m3_axis_angle(m, un, 0.8);
    gms_m3_axis_angle(m2, u, 0.8);
    T_NEAR(max_diff(m, m2, 9), 0, 1e-15);
    T_NEAR(gms_m3_orth_error(m), 0, 1e-15);
    T_NEAR(gms_m3_det(m), 1, 1e-15);
    gms_m3_vec(w, m, un);
    T_NEAR(max_diff(w, un, 3), 0, 1e-15);
    /* angle: trace = 1 + 2 cos a */
    T_NEAR(m[0] + m[4] + m[8], 1 + 2 * cos(0.8), 1e-15);
    /* zero axis: identity rather than NaN */
    double z[3] = { 0, 0, 0 };
    gms_m3_axis_angle(m, z, 0.8);
    T_OK(max_diff(m, id, 9) == 0);
}

static void test_orth_error(void)
{
    double id[9];
    gms_m3_identity(id);
    T_OK(gms_m3_orth_error(id) == 0);
    double d[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1.001 };
    T_NEAR(gms_m3_orth_error(d), 1.001 * 1.001 - 1, 1e-15);
    double e = gms_m3_orth_error(M50);
    T_CHECK(e > 1e-8 && e < 1e-7, "section-8 orth error %.3g", e);
    double n[9] = { NAN, 0, 0, 0, 1, 0, 0, 0, 1 };
    T_OK(isnan(gms_m3_orth_error(n)));
}

static void test_nearest_rotation(void)
{
    double r[9], p[9], id[9];
    gms_m3_identity(id);

    /* the section-8 matrix: ~4e-8 before, roundoff after, barely moved */
    double before = gms_m3_orth_error(M50);
    T_OK(gms_m3_nearest_rotation(r, M50) == 0);
    double after = gms_m3_orth_error(r);
    T_CHECK(before > 1e-8, "before %.3g", before);
    T_CHECK(after < 1e-15, "after %.3g", after);
    double change = max_diff(r, M50, 9);
    T_CHECK(change < 1e-7 && change > 0, "change %.3g", change);
    T_NEAR(gms_m3_det(r), 1, 1e-15);
    /* polar property: R^T M is symmetric */
    gms_m3_tmul(p, r, M50);
    T_NEAR(p[1], p[3], 1e-15);
    T_NEAR(p[2], p[6], 1e-15);
    T_NEAR(p[5], p[7], 1e-15);
    /* in place gives the same */
    double m[9];
    gms_m3_copy(m, M50);
    T_OK(gms_m3_nearest_rotation(m, m) == 0);
    T_OK(max_diff(m, r, 9) == 0);
    /* a rotation is its own nearest rotation */
    double q[9];
    T_OK(gms_m3_nearest_rotation(q, r) == 0);
    T_NEAR(max_diff(q, r, 9), 0, 1e-15);

    /* scaled rotation: the scale is removed */
    double rot[9], s[9];
    double ax[3] = { 0.2, 0.5, -0.8 };
    gms_m3_axis_angle(rot, ax, 2.2);
    for (int i = 0; i < 9; i++)
        s[i] = 3.5 * rot[i];
    T_OK(gms_m3_nearest_rotation(r, s) == 0);
    T_NEAR(max_diff(r, rot, 9), 0, 1e-14);

    /* random matrices with det > 0, some badly conditioned: the result is
     * a rotation R and R^T M symmetric positive definite */
    rng g = { 4242 };
    double worst_orth = 0, worst_sym = 0;
    int not_pd = 0, fails = 0, n = 0;
    for (int it = 0; it < 500; it++) {
        double a[9];
        for (int i = 0; i < 9; i++)
            a[i] = urange(&g, -1, 1);
        if (it % 5 == 0)
            for (int i = 0; i < 3; i++)
                a[i] *= 1e-4; /* one row nearly zero */
        if (gms_m3_det(a) <= 0)
            for (int i = 0; i < 3; i++)
                a[i] = -a[i];
        if (!(gms_m3_det(a) > 1e-14))
            continue;
        n++;
        if (gms_m3_nearest_rotation(r, a) != 0) {
            fails++;
            continue;
        }
        double oe = gms_m3_orth_error(r);
        track(&worst_orth, oe);
        if (!(fabs(gms_m3_det(r) - 1) < 1e-14))
            worst_orth = INFINITY;
        gms_m3_tmul(p, r, a);
        double se = fmax(fabs(p[1] - p[3]), fmax(fabs(p[2] - p[6]), fabs(p[5] - p[7])));
        double scale = fabs(p[0]) + fabs(p[4]) + fabs(p[8]);
        track(&worst_sym, se / scale);
        /* positive definite: leading minors of the (symmetric) factor */
        double m1 = p[0], m2 = p[0] * p[4] - p[1] * p[3], m3 = gms_m3_det(p);
        if (!(m1 > 0 && m2 > 0 && m3 > 0))
            not_pd++;
    }
    T_CHECK(n > 300, "%d cases", n);
    T_CHECK(fails == 0, "%d failures", fails);
    T_CHECK(worst_orth < 2e-15, "worst orth error %.3g", worst_orth);
    T_CHECK(worst_sym < 1e-12, "worst asymmetry of R^T M %.3g", worst_sym);
    T_CHECK(not_pd == 0, "%d not positive definite", not_pd);

    /* rejected: a reflection, singular, NaN; the output is not touched */
    double keep[9] = { 7, 7, 7, 7, 7, 7, 7, 7, 7 };
    double refl[9] = { 1, 0, 0, 0, 1, 0, 0, 0, -1 };
    gms_m3_copy(r, keep);
    T_OK(gms_m3_nearest_rotation(r, refl) == -1);
    double mrefl[9];
    for (int i = 0; i < 9; i++)
        mrefl[i] = (i / 3 == 1) ? -M50[i] : M50[i]; /* section-8 matrix, one axis flipped */
    T_OK(gms_m3_nearest_rotation(r, mrefl) == -1);
    for (int i = 0; i < 9; i++)
        mrefl[i] = -M50[i]; /* -M: det < 0 in three dimensions */
    T_OK(gms_m3_nearest_rotation(r, mrefl) == -1);
    double sing[9] = { 1, 2, 3, 2, 4, 6, 0, 1, 1 };
    T_OK(gms_m3_nearest_rotation(r, sing) == -1);
    double zero[9] = { 0 };
    T_OK(gms_m3_nearest_rotation(r, zero) == -1);
    double nan9[9] = { 1, 0, 0, 0, 1, 0, 0, 0, NAN };
    T_OK(gms_m3_nearest_rotation(r, nan9) == -1);
    T_OK(max_diff(r, keep, 9) == 0);
}

static void test_sym(void)
{
    double j[6] = { 1.1, 2.2, 3.3, -0.12, -0.23, -0.31 }, m[9], back[6];
    gms_m3_from_sym(m, j);
    double ref[9] = { 1.1, -0.12, -0.31, -0.12, 2.2, -0.23, -0.31, -0.23, 3.3 };
    T_OK(max_diff(m, ref, 9) == 0);
    gms_m3_to_sym(back, m);
    T_OK(max_diff(back, j, 6) == 0);
    /* a slightly asymmetric matrix is symmetrized */
    m[2] += 2e-16;
    m[6] -= 2e-16;
    gms_m3_to_sym(back, m);
    T_NEAR(back[5], -0.31, 1e-16);
    /* rotating a tensor, M J M^T, keeps the packed form meaningful */
    double rot[9], t[9], jr[6], tr[9];
    double ax[3] = { 1, 1, 0 };
    gms_m3_axis_angle(rot, ax, 0.4);
    gms_m3_from_sym(t, j);
    gms_m3_mul(tr, rot, t);
    gms_m3_mult(tr, tr, rot);
    gms_m3_to_sym(jr, tr);
    T_NEAR(jr[0] + jr[1] + jr[2], 1.1 + 2.2 + 3.3, 1e-14); /* trace invariant */
}

/* ---- quaternions ---- */

static void test_quat_basic(void)
{
    double one[4] = { 1, 0, 0, 0 }, i[4] = { 0, 1, 0, 0 }, j[4] = { 0, 0, 1, 0 },
           k[4] = { 0, 0, 0, 1 }, r[4], q[4];
    gms_q_identity(q);
    T_OK(max_diff(q, one, 4) == 0);
    /* Hamilton: ij = k, jk = i, ki = j, ii = -1, ji = -k */
    gms_q_mul(r, i, j);
    T_OK(max_diff(r, k, 4) == 0);
    gms_q_mul(r, j, k);
    T_OK(max_diff(r, i, 4) == 0);
    gms_q_mul(r, k, i);
    T_OK(max_diff(r, j, 4) == 0);
    gms_q_mul(r, i, i);
    T_OK(r[0] == -1 && r[1] == 0 && r[2] == 0 && r[3] == 0);
    gms_q_mul(r, j, i);
    T_OK(r[0] == 0 && r[1] == 0 && r[2] == 0 && r[3] == -1);

    /* general product against the formula (q0p0 - q.p, q0 p + p0 q + q x p) */
    double a[4] = { 0.3, -0.5, 0.7, 0.1 }, b[4] = { -0.2, 0.4, 0.6, -0.9 }, ref[4];
    double cr[3];
    gms_v3_cross(cr, a + 1, b + 1);
    ref[0] = a[0] * b[0] - gms_v3_dot(a + 1, b + 1);
    for (int n = 0; n < 3; n++)
        ref[n + 1] = a[0] * b[n + 1] + b[0] * a[n + 1] + cr[n];
    gms_q_mul(r, a, b);
    T_NEAR(max_diff(r, ref, 4), 0, 1e-15);
    gms_q_copy(q, a);
    gms_q_mul(q, q, b);
    T_OK(max_diff(q, r, 4) == 0);
    gms_q_copy(q, b);
    gms_q_mul(q, a, q);
    T_OK(max_diff(q, r, 4) == 0);
    /* |ab| = |a||b| */
    T_NEAR(gms_q_norm(r), gms_q_norm(a) * gms_q_norm(b), 1e-15);

    gms_q_conj(q, a);
    T_OK(q[0] == a[0] && q[1] == -a[1] && q[2] == -a[2] && q[3] == -a[3]);
    /* a a* = |a|^2 */
    gms_q_mul(r, a, q);
    T_NEAR(r[0], gms_q_norm(a) * gms_q_norm(a), 1e-15);
    T_NEAR(fabs(r[1]) + fabs(r[2]) + fabs(r[3]), 0, 1e-16);

    gms_q_normalize(q, a);
    T_NEAR(gms_q_norm(q), 1, 1e-15);
    T_NEAR(q[2] * gms_q_norm(a), a[2], 1e-15);
    double z[4] = { 0, 0, 0, 0 };
    gms_q_normalize(q, z);
    T_OK(q[0] == 0 && q[1] == 0 && q[2] == 0 && q[3] == 0);

    double neg[4] = { -0.5, 0.5, -0.5, 0.5 };
    gms_q_canonical(q, neg);
    T_OK(q[0] == 0.5 && q[1] == -0.5 && q[2] == 0.5 && q[3] == -0.5);
    gms_q_canonical(q, q);
    T_OK(q[0] == 0.5 && q[1] == -0.5);
}

static void test_quat_axis_angle(void)
{
    /* (cos a/2, -u sin a/2) */
    double u[3] = { 2.0 / 3, -1.0 / 3, 2.0 / 3 }, q[4];
    double a = 1.3;
    gms_q_axis_angle(q, u, a);
    T_NEAR(q[0], cos(a / 2), 1e-16);
    T_NEAR(q[1], -u[0] * sin(a / 2), 1e-16);
    T_NEAR(q[2], -u[1] * sin(a / 2), 1e-16);
    T_NEAR(q[3], -u[2] * sin(a / 2), 1e-16);
    /* same rotation as the matrix form, and about z it is R3 */
    double m[9], mq[9], r3[9];
    gms_m3_axis_angle(m, u, a);
    gms_q_to_m3(mq, q);
    T_NEAR(max_diff(m, mq, 9), 0, 1e-15);
    double zax[3] = { 0, 0, 1 };
    gms_q_axis_angle(q, zax, a);
    gms_q_to_m3(mq, q);
    ref_R3(r3, a);
    T_NEAR(max_diff(mq, r3, 9), 0, 1e-15);
    /* passive: frame turned +90 deg about z sees old x along -y */
    double x[3] = { 1, 0, 0 }, v[3];
    gms_q_axis_angle(q, zax, PI / 2);
    gms_q_rotate(v, q, x);
    T_NEAR(v[0], 0, 1e-15);
    T_NEAR(v[1], -1, 1e-15);
    T_NEAR(v[2], 0, 1e-15);
    /* zero axis: identity */
    double zero[3] = { 0, 0, 0 };
    gms_q_axis_angle(q, zero, 0.7);
    T_OK(q[0] == 1 && q[1] == 0 && q[2] == 0 && q[3] == 0);
}

static void test_quat_matrix(void)
{
    rng g = { 777 };
    double worst_rot = 0, worst_rt = 0, worst_orth = 0, worst_rv = 0;
    int sign_bad = 0;
    for (int it = 0; it < 2000; it++) {
        double q[4], m[9], q2[4], c[4], v[3], w1[3], w2[3];
        rand_unit_q(&g, q);
        gms_q_to_m3(m, q);
        double oe = fmax(gms_m3_orth_error(m), fabs(gms_m3_det(m) - 1));
        track(&worst_orth, oe);
        /* q_rotate equals matrix times vector */
        rand_v3(&g, v, 10);
        gms_q_rotate(w1, q, v);
        gms_m3_vec(w2, m, v);
        double e = max_diff(w1, w2, 3);
        track(&worst_rot, e);
        /* and the literal q (x) (0,v) (x) q* */
        double pv[4] = { 0, v[0], v[1], v[2] }, qc[4], t[4];
        gms_q_conj(qc, q);
        gms_q_mul(t, q, pv);
        gms_q_mul(t, t, qc);
        e = fmax(max_diff(t + 1, w1, 3), fabs(t[0]));
        track(&worst_rv, e);
        /* back to the quaternion: canonical q */
        gms_q_from_m3(q2, m);
        gms_q_canonical(c, q);
        e = max_diff(q2, c, 4);
        track(&worst_rt, e);
        if (q2[0] < 0)
            sign_bad++;
    }
    T_CHECK(worst_orth < 3e-15, "q_to_m3 orth %.3g", worst_orth);
    T_CHECK(worst_rot < 1e-13, "rotate vs matrix %.3g", worst_rot);
    T_CHECK(worst_rv < 1e-13, "rotate vs q v q* %.3g", worst_rv);
    T_CHECK(worst_rt < 1e-15, "q -> m -> q %.3g", worst_rt);
    T_CHECK(sign_bad == 0, "%d with q0 < 0", sign_bad);

    /* every branch of Shepperd's method: the identity, and half turns (and
     * near half turns) about each axis, where q0 is 0 or tiny */
    double axes[4][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 }, { 1, 1, 1 } };
    double eps[3] = { 0, 1e-9, -1e-6 };
    for (int a = 0; a < 4; a++)
        for (int k = 0; k < 3; k++) {
            double q[4], m[9], q2[4], m2[9];
            gms_q_axis_angle(q, axes[a], PI + eps[k]);
            gms_q_to_m3(m, q);
            gms_q_from_m3(q2, m);
            gms_q_to_m3(m2, q2);
            T_CHECK(max_diff(m, m2, 9) < 1e-15, "half turn axis %d eps %g", a, eps[k]);
            T_NEAR(gms_q_norm(q2), 1, 1e-15);
            T_OK(q2[0] >= 0);
        }
    double id[9], q[4];
    gms_m3_identity(id);
    gms_q_from_m3(q, id);
    T_OK(q[0] == 1 && q[1] == 0 && q[2] == 0 && q[3] == 0);

    /* a non-unit quaternion still gives a rotation (that of q/|q|) */
    double qs[4] = { 0.2, -0.4, 1.0, 0.6 }, qn[4], m[9], mn[9];
    gms_q_to_m3(m, qs);
    gms_q_normalize(qn, qs);
    gms_q_to_m3(mn, qn);
    T_NEAR(max_diff(m, mn, 9), 0, 1e-15);
    double z4[4] = { 0, 0, 0, 0 };
    gms_q_to_m3(m, z4);
    T_OK(max_diff(m, id, 9) == 0);
    /* from a slightly non-orthonormal matrix: unit, q0 >= 0, close */
    gms_q_from_m3(q, M50);
    T_NEAR(gms_q_norm(q), 1, 1e-15);
    gms_q_to_m3(m, q);
    T_CHECK(max_diff(m, M50, 9) < 1e-7, "M50 %.3g", max_diff(m, M50, 9));
    /* degenerate input gives the identity, not NaN */
    double zero9[9] = { 0 };
    gms_q_from_m3(q, zero9);
    T_OK(all_finite(q, 4));
    double nan9[9] = { NAN, 0, 0, 0, 1, 0, 0, 0, 1 };
    gms_q_from_m3(q, nan9);
    T_OK(all_finite(q, 4));
}

static void test_quat_compose(void)
{
    /* Q_CA = Q_CB (x) Q_BA  <->  M_CA = M_CB M_BA */
    rng g = { 31337 };
    double worst_m = 0, worst_v = 0;
    for (int it = 0; it < 1000; it++) {
        double qcb[4], qba[4], qca[4], mcb[9], mba[9], mca[9], mq[9];
        rand_unit_q(&g, qcb);
        rand_unit_q(&g, qba);
        gms_q_mul(qca, qcb, qba);
        gms_q_to_m3(mcb, qcb);
        gms_q_to_m3(mba, qba);
        ref_mul(mca, mcb, mba);
        gms_q_to_m3(mq, qca);
        double e = max_diff(mq, mca, 9);
        track(&worst_m, e);
        /* v_C from v_A in one step or through B */
        double va[3], vb[3], vc1[3], vc2[3];
        rand_v3(&g, va, 1);
        gms_q_rotate(vb, qba, va);
        gms_q_rotate(vc1, qcb, vb);
        gms_q_rotate(vc2, qca, va);
        e = max_diff(vc1, vc2, 3);
        track(&worst_v, e);
    }
    T_CHECK(worst_m < 1e-14, "composition matrix %.3g", worst_m);
    T_CHECK(worst_v < 1e-14, "composition vector %.3g", worst_v);

    /* explicit: 90 deg about z then 90 deg about the new x */
    double z[3] = { 0, 0, 1 }, x[3] = { 1, 0, 0 }, q1[4], q2[4], q[4], m[9], ref[9], r1[9], r3[9];
    gms_q_axis_angle(q1, z, PI / 2);
    gms_q_axis_angle(q2, x, PI / 2);
    gms_q_mul(q, q2, q1);
    gms_q_to_m3(m, q);
    ref_R3(r3, PI / 2);
    ref_R1(r1, PI / 2);
    ref_mul(ref, r1, r3);
    T_NEAR(max_diff(m, ref, 9), 0, 1e-15);
    /* conjugate is the inverse transform */
    double qc[4], mc[9], mt[9];
    gms_q_conj(qc, q);
    gms_q_to_m3(mc, qc);
    gms_m3_transpose(mt, m);
    T_NEAR(max_diff(mc, mt, 9), 0, 1e-15);
}

static void test_quat_deriv(void)
{
    /* frame rotating at w about z: Q(t) = axis_angle(z, w t) */
    double w = 0.37, z[3] = { 0, 0, 1 }, wv[3] = { 0, 0, w };
    double worst = 0;
    for (int k = 0; k < 20; k++) {
        double t = -3 + 0.61 * k, h = 1e-5;
        double qp[4], qm[4], q[4], qd[4], fd[4];
        gms_q_axis_angle(qp, z, w * (t + h));
        gms_q_axis_angle(qm, z, w * (t - h));
        gms_q_axis_angle(q, z, w * t);
        for (int i = 0; i < 4; i++)
            fd[i] = (qp[i] - qm[i]) / (2 * h);
        gms_q_deriv(qd, q, wv);
        double e = max_diff(qd, fd, 4);
        track(&worst, e);
    }
    T_CHECK(worst < 1e-9, "z rotation: worst |dq/dt - finite difference| %.3g", worst);

    /* any attitude, any constant body rate: Q_BI(t) = Q(u, |w| t) (x) Q_BI(0) */
    rng g = { 2718 };
    worst = 0;
    double worst_orth = 0;
    for (int it = 0; it < 200; it++) {
        double q0[4], w3[3], u[3];
        rand_unit_q(&g, q0);
        rand_v3(&g, w3, 2);
        double wn = gms_v3_normalize(u, w3);
        double t = urange(&g, -5, 5), h = 1e-5;
        double qa[4], qp[4], qm[4], q[4], qd[4], fd[4];
        gms_q_axis_angle(qa, u, wn * (t + h));
        gms_q_mul(qp, qa, q0);
        gms_q_axis_angle(qa, u, wn * (t - h));
        gms_q_mul(qm, qa, q0);
        gms_q_axis_angle(qa, u, wn * t);
        gms_q_mul(q, qa, q0);
        for (int i = 0; i < 4; i++)
            fd[i] = (qp[i] - qm[i]) / (2 * h);
        gms_q_deriv(qd, q, w3);
        double e = max_diff(qd, fd, 4);
        track(&worst, e);
        /* the derivative keeps |q| constant: q . dq/dt = 0 */
        double dot = q[0] * qd[0] + q[1] * qd[1] + q[2] * qd[2] + q[3] * qd[3];
        track(&worst_orth, fabs(dot));
    }
    T_CHECK(worst < 1e-9, "general: worst |dq/dt - finite difference| %.3g", worst);
    T_CHECK(worst_orth < 1e-15, "q . dq/dt %.3g", worst_orth);

    /* aliasing: qd may be q */
    double q[4] = { 0.5, 0.5, 0.5, 0.5 }, qd[4], w3[3] = { 0.1, -0.2, 0.3 };
    gms_q_deriv(qd, q, w3);
    gms_q_deriv(q, q, w3);
    T_OK(max_diff(q, qd, 4) == 0);
}

/* ---- Euler sequences ---- */

static void test_euler_parse(void)
{
    static const struct { const char *name; int a, b, c; } ok[] = {
        { "Yaw-Pitch-Roll", 3, 2, 1 }, { "Yaw-Roll-Pitch", 3, 1, 2 },
        { "Pitch-Yaw-Roll", 2, 3, 1 }, { "Pitch-Roll-Yaw", 2, 1, 3 },
        { "Roll-Yaw-Pitch", 1, 3, 2 }, { "Roll-Pitch-Yaw", 1, 2, 3 },
        { "yaw-pitch-roll", 3, 2, 1 }, { "PITCH-YAW-ROLL", 2, 3, 1 },
        { "rOlL-pItCh-yAw", 1, 2, 3 }, { "Yaw-Pitch-Yaw", 3, 2, 3 },
        { "3-2-1", 3, 2, 1 }, { "321", 3, 2, 1 }, { "ZYX", 3, 2, 1 },
        { "zyx", 3, 2, 1 }, { "z-y-x", 3, 2, 1 }, { "Z-Y-X", 3, 2, 1 },
        { "3-1-3", 3, 1, 3 }, { "313", 3, 1, 3 }, { "ZXZ", 3, 1, 3 },
        { "1-2-1", 1, 2, 1 }, { "xyx", 1, 2, 1 }, { "2-3-1", 2, 3, 1 },
        { "Yaw - Pitch - Roll", 3, 2, 1 },
    };
    for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
        gms_euler_seq s = { { 0, 0, 0 } };
        int rc = gms_euler_parse(&s, ok[i].name);
        T_CHECK(rc == 0 && s.a[0] == ok[i].a && s.a[1] == ok[i].b && s.a[2] == ok[i].c,
                "\"%s\" -> rc %d, %d-%d-%d", ok[i].name, rc, s.a[0], s.a[1], s.a[2]);
    }
    static const char *bad[] = {
        "", "3-3-1", "1-2-2", "Yaw-Yaw-Roll", "Yaw-Pitch", "Yaw-Pitch-Roll-Yaw",
        "4-2-1", "0-1-2", "ABC", "3214", "32", "Yaw-Pich-Roll", "ZZX", "-3-2-1",
        "3-2-1-", "3--2-1", "3-2-", "Yaw-Pitch-Rolls", "yawpitchroll", "3 2 1",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        gms_euler_seq s = { { 7, 7, 7 } };
        int rc = gms_euler_parse(&s, bad[i]);
        T_CHECK(rc == -1 && s.a[0] == 7, "\"%s\" accepted", bad[i]);
    }
    gms_euler_seq s;
    T_OK(gms_euler_parse(&s, NULL) == -1);
    T_OK(gms_euler_parse(NULL, "3-2-1") == -1);

    /* canonical names, and every one of them parses back */
    gms_euler_seq all[12];
    int n = all_seqs(all);
    T_OK(n == 12);
    for (int i = 0; i < n; i++) {
        char buf[6];
        gms_euler_name(&all[i], buf);
        gms_euler_seq back;
        T_CHECK(strlen(buf) == 5 && buf[1] == '-' && buf[3] == '-'
                && gms_euler_parse(&back, buf) == 0 && back.a[0] == all[i].a[0]
                && back.a[1] == all[i].a[1] && back.a[2] == all[i].a[2], "name \"%s\"", buf);
    }
    char buf[6];
    gms_euler_seq spr = { { 2, 3, 1 } };
    gms_euler_name(&spr, buf);
    T_OK(strcmp(buf, "2-3-1") == 0);
}

static void test_euler_named(void)
{
    /* the six named sequences against explicit products of R1, R2, R3 */
    static const struct { const char *name; int a[3]; } named[] = {
        { "Yaw-Pitch-Roll", { 3, 2, 1 } }, { "Yaw-Roll-Pitch", { 3, 1, 2 } },
        { "Pitch-Yaw-Roll", { 2, 3, 1 } }, { "Pitch-Roll-Yaw", { 2, 1, 3 } },
        { "Roll-Yaw-Pitch", { 1, 3, 2 } }, { "Roll-Pitch-Yaw", { 1, 2, 3 } },
    };
    rng g = { 5150 };
    for (size_t k = 0; k < sizeof named / sizeof named[0]; k++) {
        gms_euler_seq s;
        T_OK(gms_euler_parse(&s, named[k].name) == 0);
        double worst = 0;
        for (int it = 0; it < 200; it++) {
            double t[3] = { urange(&g, -PI, PI), urange(&g, -PI / 2, PI / 2), urange(&g, -PI, PI) };
            double m[9], r1[9], r2[9], r3[9], ref[9];
            gms_euler_to_m3(m, &s, t);
            /* M = R_a3(t3) R_a2(t2) R_a1(t1) */
            ref_R(r1, named[k].a[0], t[0]);
            ref_R(r2, named[k].a[1], t[1]);
            ref_R(r3, named[k].a[2], t[2]);
            ref_mul(ref, r3, r2);
            ref_mul(ref, ref, r1);
            double e = max_diff(m, ref, 9);
            track(&worst, e);
        }
        T_CHECK(worst < 1e-15, "%s: %.3g", named[k].name, worst);
    }

    /* the two written out in conventions.md, literally */
    double psi = 0.4, theta = -0.7, phi = 1.9, m[9], r1[9], r2[9], r3[9], ref[9];
    gms_euler_seq s;
    gms_euler_parse(&s, "Yaw-Pitch-Roll");
    double ypr[3] = { psi, theta, phi };
    gms_euler_to_m3(m, &s, ypr);
    ref_R1(r1, phi);
    ref_R2(r2, theta);
    ref_R3(r3, psi);
    ref_mul(ref, r1, r2);
    ref_mul(ref, ref, r3); /* R1(phi) R2(theta) R3(psi) */
    T_NEAR(max_diff(m, ref, 9), 0, 1e-15);
    gms_euler_parse(&s, "Pitch-Yaw-Roll");
    double pyr[3] = { theta, psi, phi };
    gms_euler_to_m3(m, &s, pyr);
    ref_mul(ref, r1, r3);
    ref_mul(ref, ref, r2); /* R1(phi) R3(psi) R2(theta) */
    T_NEAR(max_diff(m, ref, 9), 0, 1e-15);
    /* a single yaw: the body x axis points along the reference (cos, sin, 0) */
    gms_euler_parse(&s, "Yaw-Pitch-Roll");
    double yaw[3] = { 0.5, 0, 0 };
    gms_euler_to_m3(m, &s, yaw);
    double xb[3] = { 1, 0, 0 }, xr[3];
    gms_m3_tvec(xr, m, xb);
    T_NEAR(xr[0], cos(0.5), 1e-16);
    T_NEAR(xr[1], sin(0.5), 1e-16);
}

static void test_euler_roundtrip(void)
{
    gms_euler_seq all[12];
    int n = all_seqs(all);
    rng g = { 0xC0FFEE };
    for (int k = 0; k < n; k++) {
        const gms_euler_seq *s = &all[k];
        char nm[6];
        gms_euler_name(s, nm);
        int proper = is_proper(s);
        double worst_a = 0, worst_m = 0, worst_m2 = 0;
        int range_bad = 0, count = 0;
        /* angles -> matrix -> angles, away from gimbal lock */
        for (int it = 0; it < 3000; it++) {
            double t[3], m[9], b[3];
            t[0] = urange(&g, -PI, PI);
            t[2] = urange(&g, -PI, PI);
            t[1] = proper ? urange(&g, 0, PI) : urange(&g, -PI / 2, PI / 2);
            if (proper ? fabs(sin(t[1])) < 1e-3 : fabs(cos(t[1])) < 1e-3)
                continue; /* the first and third are ill-determined there */
            count++;
            gms_euler_to_m3(m, s, t);
            gms_euler_from_m3(b, s, m);
            double e = fmax(ang_diff(b[0], t[0]), fmax(fabs(b[1] - t[1]), ang_diff(b[2], t[2])));
            track(&worst_a, e);
            if (!in_range(s, b))
                range_bad++;
        }
        /* matrix -> angles -> matrix for random rotations */
        for (int it = 0; it < 3000; it++) {
            double q[4], m[9], b[3], m2[9];
            rand_unit_q(&g, q);
            gms_q_to_m3(m, q);
            gms_euler_from_m3(b, s, m);
            gms_euler_to_m3(m2, s, b);
            double e = max_diff(m, m2, 9);
            track(&worst_m, e);
            if (!in_range(s, b))
                range_bad++;
        }
        /* angles outside the ranges come back as an equivalent set */
        for (int it = 0; it < 1000; it++) {
            double t[3], m[9], b[3], m2[9];
            for (int i = 0; i < 3; i++)
                t[i] = urange(&g, -10, 10);
            gms_euler_to_m3(m, s, t);
            gms_euler_from_m3(b, s, m);
            gms_euler_to_m3(m2, s, b);
            double e = max_diff(m, m2, 9);
            track(&worst_m2, e);
            if (!in_range(s, b))
                range_bad++;
        }
        T_CHECK(count > 2500, "%s: %d cases", nm, count);
        T_CHECK(worst_a < 1e-12, "%s: angles -> M -> angles %.3g", nm, worst_a);
        T_CHECK(worst_m < 1e-14, "%s: M -> angles -> M %.3g", nm, worst_m);
        T_CHECK(worst_m2 < 1e-14, "%s: wide angles %.3g", nm, worst_m2);
        T_CHECK(range_bad == 0, "%s: %d out of range", nm, range_bad);
    }
}

static void test_euler_gimbal_lock(void)
{
    gms_euler_seq all[12];
    int n = all_seqs(all);
    rng g = { 1969 };
    /* offsets from the lock: exact, and approaching it */
    static const double off[] = { 0, 1e-17, 1e-16, 3e-16, 1e-15, 1e-14, 1e-13, 3e-13,
                                  1e-12, 1e-10, 1e-8, 1e-6, 1e-4 };
    const int noff = (int)(sizeof off / sizeof off[0]);
    for (int k = 0; k < n; k++) {
        const gms_euler_seq *s = &all[k];
        char nm[6];
        gms_euler_name(s, nm);
        int proper = is_proper(s);
        double locks[2][2];
        /* each lock value, and the direction that leads back into range */
        if (proper) {
            locks[0][0] = 0;
            locks[0][1] = 1;
            locks[1][0] = PI;
            locks[1][1] = -1;
        } else {
            locks[0][0] = PI / 2;
            locks[0][1] = -1;
            locks[1][0] = -PI / 2;
            locks[1][1] = 1;
        }
        double worst_m = 0, worst_q = 0, worst_mid = 0, worst_sum = 0;
        int third_nonzero = 0, range_bad = 0, nan = 0;
        for (int it = 0; it < 200; it++)
            for (int l = 0; l < 2; l++)
                for (int o = 0; o < noff; o++)
                    for (int side = -1; side <= 1; side += 2) {
                        double t[3], m[9], b[3], m2[9], q[4], bq[3], mq[9];
                        t[0] = urange(&g, -PI, PI);
                        t[2] = urange(&g, -PI, PI);
                        /* both sides of the lock; outside the range too */
                        t[1] = locks[l][0] + side * locks[l][1] * off[o];
                        gms_euler_to_m3(m, s, t);
                        gms_euler_from_m3(b, s, m);
                        gms_euler_to_m3(m2, s, b);
                        double e = max_diff(m, m2, 9);
                        track(&worst_m, e);
                        /* through the quaternion as well */
                        gms_euler_to_q(q, s, t);
                        gms_euler_from_q(bq, s, q);
                        gms_q_to_m3(mq, q);
                        gms_euler_to_m3(m2, s, bq);
                        e = max_diff(mq, m2, 9);
                        track(&worst_q, e);
                        if (!all_finite(b, 3) || !all_finite(bq, 3))
                            nan++;
                        if (!in_range(s, b) || !in_range(s, bq))
                            range_bad++;
                        /* the middle angle itself stays accurate: the
                         * offset folds back into range */
                        double mid = proper ? (l == 0 ? off[o] : PI - off[o])
                                            : (l == 0 ? 1 : -1) * (PI / 2 - off[o]);
                        double em = fabs(b[1] - mid);
                        track(&worst_mid, em);
                        if (o == 0) {
                            /* exact lock: third angle 0, and the first
                             * carries the combined rotation */
                            if (b[2] != 0 || bq[2] != 0)
                                third_nonzero++;
                            /* the first and third rotations are about
                             * one axis: they add or subtract */
                            double comb;
                            if (proper)
                                comb = l == 0 ? t[0] + t[2] : t[0] - t[2];
                            else {
                                /* for Tait-Bryan the sign is that of
                                 * sin t2 times the handedness of the
                                 * sequence (3-2-1 at +90: yaw - roll) */
                                int even = (s->a[1] - s->a[0] + 3) % 3 == 1;
                                double sg = (l == 0 ? 1 : -1) * (even ? 1 : -1);
                                comb = t[0] + sg * t[2];
                            }
                            e = ang_diff(b[0], comb);
                            track(&worst_sum, e);
                        }
                    }
        T_CHECK(worst_m < 1e-12, "%s: M -> angles -> M near lock %.3g", nm, worst_m);
        T_CHECK(worst_q < 1e-12, "%s: via quaternion near lock %.3g", nm, worst_q);
        T_CHECK(worst_mid < 1e-7, "%s: middle angle near lock %.3g", nm, worst_mid);
        T_CHECK(worst_sum < 1e-12, "%s: combined angle at lock %.3g", nm, worst_sum);
        T_CHECK(third_nonzero == 0, "%s: %d locks with third angle != 0", nm, third_nonzero);
        T_CHECK(range_bad == 0, "%s: %d out of range", nm, range_bad);
        T_CHECK(nan == 0, "%s: %d NaN", nm, nan);
    }

    /* a clean case by hand: yaw 0.3, pitch 90 deg, roll 0.2 (3-2-1) is a
     * single rotation: yaw - roll = 0.1, roll reported 0 */
    gms_euler_seq s;
    gms_euler_parse(&s, "3-2-1");
    double t[3] = { 0.3, PI / 2, 0.2 }, m[9], b[3];
    gms_euler_to_m3(m, &s, t);
    gms_euler_from_m3(b, &s, m);
    T_NEAR(b[0], 0.1, 1e-15);
    T_NEAR(b[1], PI / 2, 1e-15);
    T_OK(b[2] == 0 && !signbit(b[2]));
}

static void test_euler_quat(void)
{
    gms_euler_seq all[12];
    int n = all_seqs(all);
    rng g = { 8086 };
    for (int k = 0; k < n; k++) {
        const gms_euler_seq *s = &all[k];
        char nm[6];
        gms_euler_name(s, nm);
        double worst_m = 0, worst_a = 0;
        int neg = 0;
        for (int it = 0; it < 1000; it++) {
            double t[3], q[4], mq[9], m[9], b[3], bm[3];
            for (int i = 0; i < 3; i++)
                t[i] = urange(&g, -4, 4);
            /* to_q is the quaternion of to_m3 */
            gms_euler_to_q(q, s, t);
            gms_euler_to_m3(m, s, t);
            gms_q_to_m3(mq, q);
            double e = max_diff(m, mq, 9);
            track(&worst_m, e);
            if (q[0] < 0)
                neg++;
            /* from_q agrees with from_m3 */
            double qr[4];
            rand_unit_q(&g, qr);
            gms_q_to_m3(m, qr);
            gms_euler_from_q(b, s, qr);
            gms_euler_from_m3(bm, s, m);
            e = fmax(ang_diff(b[0], bm[0]), fmax(fabs(b[1] - bm[1]), ang_diff(b[2], bm[2])));
            track(&worst_a, e);
            /* and q -> angles -> q is the same attitude */
            double q2[4], c[4];
            gms_euler_to_q(q2, s, b);
            gms_q_canonical(c, qr);
            e = max_diff(q2, c, 4);
            track(&worst_m, e);
        }
        T_CHECK(worst_m < 1e-14, "%s: to_q vs to_m3 %.3g", nm, worst_m);
        T_CHECK(worst_a < 1e-9, "%s: from_q vs from_m3 %.3g", nm, worst_a);
        T_CHECK(neg == 0, "%s: %d with q0 < 0", nm, neg);
    }
    /* the quaternion of one elementary rotation is the axis-angle one */
    gms_euler_seq s;
    gms_euler_parse(&s, "Yaw-Pitch-Roll");
    double t[3] = { 0.8, 0, 0 }, q[4], qa[4], z[3] = { 0, 0, 1 };
    gms_euler_to_q(q, &s, t);
    gms_q_axis_angle(qa, z, 0.8);
    T_NEAR(max_diff(q, qa, 4), 0, 1e-16);
}

static void test_euler_robust(void)
{
    /* slightly (and grossly) non-orthonormal or degenerate input: finite
     * angles in range, for every sequence */
    gms_euler_seq all[12];
    int n = all_seqs(all);
    double big[9] = { 2, 0, 0, 0, 2, 0, 0, 0, 2 };
    double ones[9] = { 1, 1, 1, 1, 1, 1, 1, 1, 1 };
    double zero[9] = { 0 };
    double over[9] = { 0, 0, 1.0000001, 0, 1, 0, -1.0000001, 0, 0 }; /* |sin| > 1 */
    double tilt[9] = { 0, 0, -1, 0, 1, 0, 1, 0, 0 };
    const double *cases[] = { M50, big, ones, zero, over, tilt };
    rng g = { 404 };
    for (int k = 0; k < n; k++) {
        const gms_euler_seq *s = &all[k];
        char nm[6];
        gms_euler_name(s, nm);
        int bad = 0;
        for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
            double b[3];
            gms_euler_from_m3(b, s, cases[c]);
            if (!all_finite(b, 3) || !in_range(s, b))
                bad++;
        }
        /* perturbed rotations (1e-8 .. 1e-3) */
        for (int it = 0; it < 300; it++) {
            double q[4], m[9], b[3];
            rand_unit_q(&g, q);
            gms_q_to_m3(m, q);
            double amp = pow(10.0, -urange(&g, 3, 8));
            for (int i = 0; i < 9; i++)
                m[i] += urange(&g, -amp, amp);
            gms_euler_from_m3(b, s, m);
            if (!all_finite(b, 3) || !in_range(s, b))
                bad++;
        }
        T_CHECK(bad == 0, "%s: %d bad extractions", nm, bad);
    }
    /* the section-8 matrix: its angles rebuild it to its own accuracy */
    gms_euler_seq s;
    gms_euler_parse(&s, "Pitch-Yaw-Roll");
    double b[3], m[9];
    gms_euler_from_m3(b, &s, M50);
    gms_euler_to_m3(m, &s, b);
    T_CHECK(max_diff(m, M50, 9) < 1e-7, "M50 %.3g", max_diff(m, M50, 9));
    /* invalid sequences give zeros, never garbage */
    gms_euler_seq inv = { { 1, 1, 2 } };
    double a[3] = { 9, 9, 9 };
    gms_euler_from_m3(a, &inv, M50);
    T_OK(a[0] == 0 && a[1] == 0 && a[2] == 0);
    gms_euler_seq inv2 = { { 0, 2, 5 } };
    gms_euler_from_m3(a, &inv2, M50);
    T_OK(a[0] == 0 && a[1] == 0 && a[2] == 0);
    /* the first angle at exactly pi comes back as +pi, never -pi */
    gms_euler_parse(&s, "3-2-1");
    double t[3] = { PI, 0.2, -0.4 }, r[3];
    gms_euler_to_m3(m, &s, t);
    gms_euler_from_m3(r, &s, m);
    T_OK(r[0] > 0);
    T_NEAR(ang_diff(r[0], PI), 0, 1e-15);
    /* the identity gives exact zeros, all positive */
    double id[9];
    gms_m3_identity(id);
    for (int k = 0; k < n; k++) {
        gms_euler_from_m3(r, &all[k], id);
        T_OK(r[0] == 0 && r[1] == 0 && r[2] == 0 && !signbit(r[0]) && !signbit(r[1])
             && !signbit(r[2]));
    }
}

int main(void)
{
    T_RUN(test_vectors);
    T_RUN(test_matrix_products);
    T_RUN(test_det_inverse);
    T_RUN(test_skew);
    T_RUN(test_elementary_rotations);
    T_RUN(test_orth_error);
    T_RUN(test_nearest_rotation);
    T_RUN(test_sym);
    T_RUN(test_quat_basic);
    T_RUN(test_quat_axis_angle);
    T_RUN(test_quat_matrix);
    T_RUN(test_quat_compose);
    T_RUN(test_quat_deriv);
    T_RUN(test_euler_parse);
    T_RUN(test_euler_named);
    T_RUN(test_euler_roundtrip);
    T_RUN(test_euler_gimbal_lock);
    T_RUN(test_euler_quat);
    T_RUN(test_euler_robust);
    T_END();
}
