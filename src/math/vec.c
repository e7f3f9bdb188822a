/* 3-vectors and 3x3 row-major matrices.  Every routine that writes a result
 * computes it into locals first, so outputs may alias inputs. */
#include "gms/math.h"

#include <math.h>

/* ---- vectors ---- */

void gms_v3_set(double r[3], double x, double y, double z)
{
    r[0] = x;
    r[1] = y;
    r[2] = z;
}

void gms_v3_copy(double r[3], const double a[3])
{
    gms_v3_set(r, a[0], a[1], a[2]);
}

void gms_v3_add(double r[3], const double a[3], const double b[3])
{
    gms_v3_set(r, a[0] + b[0], a[1] + b[1], a[2] + b[2]);
}

void gms_v3_sub(double r[3], const double a[3], const double b[3])
{
    gms_v3_set(r, a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

void gms_v3_scale(double r[3], const double a[3], double s)
{
    gms_v3_set(r, s * a[0], s * a[1], s * a[2]);
}

void gms_v3_axpy(double r[3], const double a[3], double s, const double b[3])
{
    gms_v3_set(r, a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]);
}

double gms_v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void gms_v3_cross(double r[3], const double a[3], const double b[3])
{
    gms_v3_set(r, a[1] * b[2] - a[2] * b[1],
                  a[2] * b[0] - a[0] * b[2],
                  a[0] * b[1] - a[1] * b[0]);
}

double gms_v3_norm(const double a[3])
{
    return sqrt(gms_v3_dot(a, a));
}

double gms_v3_normalize(double r[3], const double a[3])
{
    double n = gms_v3_norm(a);
    /* a zero vector has no direction: leave it zero rather than make NaNs */
    if (n > 0.0)
        gms_v3_scale(r, a, 1.0 / n);
    else
        gms_v3_set(r, 0.0, 0.0, 0.0);
    return n;
}

/* ---- 3x3 matrices ---- */

void gms_m3_identity(double m[9])
{
    for (int i = 0; i < 9; i++)
        m[i] = (i % 4 == 0) ? 1.0 : 0.0;
}

void gms_m3_copy(double r[9], const double a[9])
{
    for (int i = 0; i < 9; i++)
        r[i] = a[i];
}

void gms_m3_mul(double r[9], const double a[9], const double b[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j]
                         + a[3 * i + 2] * b[6 + j];
    gms_m3_copy(r, t);
}

void gms_m3_tmul(double r[9], const double a[9], const double b[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = a[i] * b[j] + a[3 + i] * b[3 + j]
                         + a[6 + i] * b[6 + j];
    gms_m3_copy(r, t);
}

void gms_m3_mult(double r[9], const double a[9], const double b[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1]
                         + a[3 * i + 2] * b[3 * j + 2];
    gms_m3_copy(r, t);
}

void gms_m3_transpose(double r[9], const double a[9])
{
    double t[9] = { a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8] };
    gms_m3_copy(r, t);
}

void gms_m3_vec(double r[3], const double m[9], const double v[3])
{
    gms_v3_set(r, m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
                  m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
                  m[6] * v[0] + m[7] * v[1] + m[8] * v[2]);
}

void gms_m3_tvec(double r[3], const double m[9], const double v[3])
{
    gms_v3_set(r, m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
                  m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
                  m[2] * v[0] + m[5] * v[1] + m[8] * v[2]);
}

double gms_m3_det(const double m[9])
{
    return m[0] * (m[4] * m[8] - m[5] * m[7])
         - m[1] * (m[3] * m[8] - m[5] * m[6])
         + m[2] * (m[3] * m[7] - m[4] * m[6]);
}

int gms_m3_inverse(double r[9], const double m[9])
{
    double det = gms_m3_det(m);
    /* written as a negation so that a NaN determinant also counts as singular;
     * r is left untouched then */
    if (!(fabs(det) >= 1e-300))
        return 0;
    double s = 1.0 / det;
    /* adjugate (transposed cofactors) over the determinant */
    double t[9] = {
        (m[4] * m[8] - m[5] * m[7]) * s, (m[2] * m[7] - m[1] * m[8]) * s,
        (m[1] * m[5] - m[2] * m[4]) * s,
        (m[5] * m[6] - m[3] * m[8]) * s, (m[0] * m[8] - m[2] * m[6]) * s,
        (m[2] * m[3] - m[0] * m[5]) * s,
        (m[3] * m[7] - m[4] * m[6]) * s, (m[1] * m[6] - m[0] * m[7]) * s,
        (m[0] * m[4] - m[1] * m[3]) * s,
    };
    gms_m3_copy(r, t);
    return 1;
}

void gms_m3_skew(double r[9], const double a[3])
{
    double x = a[0], y = a[1], z = a[2];
    r[0] = 0.0; r[1] = -z;  r[2] = y;
    r[3] = z;   r[4] = 0.0; r[5] = -x;
    r[6] = -y;  r[7] = x;   r[8] = 0.0;
}

void gms_m3_axis_angle(double r[9], const double axis[3], double angle)
{
    double u[3];
    /* normalizing costs little and keeps the result a rotation for a sloppy
     * axis; a zero axis gives the identity */
    if (!(gms_v3_normalize(u, axis) > 0.0)) {
        gms_m3_identity(r);
        return;
    }
    double c = cos(angle), s = sin(angle), k = 1.0 - c;
    /* passive form: c I + (1 - c) u u^T - s [u x] */
    r[0] = c + k * u[0] * u[0];
    r[1] = k * u[0] * u[1] + s * u[2];
    r[2] = k * u[0] * u[2] - s * u[1];
    r[3] = k * u[1] * u[0] - s * u[2];
    r[4] = c + k * u[1] * u[1];
    r[5] = k * u[1] * u[2] + s * u[0];
    r[6] = k * u[2] * u[0] + s * u[1];
    r[7] = k * u[2] * u[1] - s * u[0];
    r[8] = c + k * u[2] * u[2];
}

void gms_m3_rot(double r[9], int axis, double angle)
{
    double c = cos(angle), s = sin(angle);
    gms_m3_identity(r);
    /* the two axes that rotate, in cyclic order after `axis`; an axis outside
     * 1..3 leaves the identity */
    if (axis < 1 || axis > 3)
        return;
    int i = axis % 3, j = (axis + 1) % 3;
    r[3 * i + i] = c;
    r[3 * i + j] = s;
    r[3 * j + i] = -s;
    r[3 * j + j] = c;
}

double gms_m3_orth_error(const double m[9])
{
    double p[9], e = 0.0;
    gms_m3_tmul(p, m, m);
    for (int i = 0; i < 9; i++) {
        double d = fabs(p[i] - ((i % 4 == 0) ? 1.0 : 0.0));
        /* a NaN anywhere must show, not be dropped by the comparison */
        if (d > e || isnan(d))
            e = d;
    }
    return e;
}

static double frobenius(const double m[9])
{
    double s = 0.0;
    for (int i = 0; i < 9; i++)
        s += m[i] * m[i];
    return sqrt(s);
}

int gms_m3_nearest_rotation(double r[9], const double m[9])
{
    double x[9], xi[9];
    /* the orthogonal polar factor of m is the nearest orthogonal matrix in
     * the Frobenius norm; it is a rotation exactly when det(m) > 0 */
    if (!(gms_m3_det(m) > 0.0) || !gms_m3_inverse(xi, m))
        return -1;
    gms_m3_copy(x, m);
    /* Newton's iteration X <- (g X + X^-T / g) / 2 converges quadratically to
     * the polar factor.  Higham's scaling g = sqrt(|X^-1| / |X|) speeds up
     * the first steps for badly scaled input; it is dropped once X is close,
     * so that the last steps are plain Newton and settle at roundoff. */
    double prev = INFINITY;
    for (int it = 0; it < 100; it++) {
        if (it > 0 && !gms_m3_inverse(xi, x))
            return -1;
        double g = 1.0;
        if (prev > 1e-2)
            g = sqrt(frobenius(xi) / frobenius(x));
        double nx[9], d[9];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                nx[3 * i + j] = 0.5 * (g * x[3 * i + j] + xi[3 * j + i] / g);
        for (int i = 0; i < 9; i++)
            d[i] = nx[i] - x[i];
        double step = frobenius(d);
        gms_m3_copy(x, nx);
        /* stop at roundoff level, or when roundoff makes the step stop
         * shrinking (only after the unscaled phase has begun) */
        if (step <= 1e-15 || (prev <= 1e-2 && step >= prev))
            break;
        prev = step;
    }
    gms_m3_copy(r, x);
    return 0;
}

void gms_m3_from_sym(double r[9], const double j[6])
{
    double t[9] = { j[0], j[3], j[5],
                    j[3], j[1], j[4],
                    j[5], j[4], j[2] };
    gms_m3_copy(r, t);
}

void gms_m3_to_sym(double j[6], const double m[9])
{
    /* average the mirrored pairs: a rotated tensor M J M^T is symmetric only
     * to roundoff */
    double t[6] = { m[0], m[4], m[8],
                    0.5 * (m[1] + m[3]), 0.5 * (m[5] + m[7]),
                    0.5 * (m[6] + m[2]) };
    for (int i = 0; i < 6; i++)
        j[i] = t[i];
}
