/* Small vector and matrix helpers for the tests, written from
 * conventions.md and independent of the library, so a test compares the
 * library against arithmetic it does not share. */
#ifndef GMS_TEST_TMATH_H
#define GMS_TEST_TMATH_H
#include <math.h>
#include <string.h>

static inline double vnorm(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

static inline double vdist(const double a[3], const double b[3])
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return vnorm(d);
}

static inline double max_diff(const double *a, const double *b, int n)
{
    double e = 0;
    for (int i = 0; i < n; i++) {
        double d = fabs(a[i] - b[i]);
        if (d > e || isnan(d)) e = d;
    }
    return e;
}

static inline void vcross(double r[3], const double a[3], const double b[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    memcpy(r, t, sizeof t);
}

static inline double vdot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static inline void vsub(double r[3], const double a[3], const double b[3])
{
    for (int i = 0; i < 3; i++) r[i] = a[i] - b[i];
}

static inline void mvec(double r[3], const double m[9], const double v[3])
{
    double t[3];
    for (int i = 0; i < 3; i++) t[i] = m[3 * i] * v[0] + m[3 * i + 1] * v[1] + m[3 * i + 2] * v[2];
    memcpy(r, t, sizeof t);
}

static inline void mtvec(double r[3], const double m[9], const double v[3])
{
    double t[3];
    for (int i = 0; i < 3; i++) t[i] = m[i] * v[0] + m[3 + i] * v[1] + m[6 + i] * v[2];
    memcpy(r, t, sizeof t);
}

static inline void mmul(double r[9], const double a[9], const double b[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) t[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    memcpy(r, t, sizeof t);
}

/* r = a * b^T */
static inline void mmult(double r[9], const double a[9], const double b[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) t[3 * i + j] = a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1] + a[3 * i + 2] * b[3 * j + 2];
    memcpy(r, t, sizeof t);
}

static inline void mtrans(double r[9], const double a[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) t[3 * i + j] = a[3 * j + i];
    memcpy(r, t, sizeof t);
}

static inline double fit_order(const int *N, const double *err, int n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int k = 0;
    for (int i = 0; i < n; i++) {
        if (!(err[i] > 0)) continue;
        double x = log2((double)N[i]), y = log2(err[i]);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        k++;
    }
    if (k < 2) return NAN;
    return -(k * sxy - sx * sy) / (k * sxx - sx * sx);
}

static inline void q_matrix(double m[9], const double q[4])
{
    double a = q[0], b = q[1], c = q[2], d = q[3];
    m[0] = a * a + b * b - c * c - d * d; m[1] = 2 * (b * c - a * d);       m[2] = 2 * (b * d + a * c);
    m[3] = 2 * (b * c + a * d);           m[4] = a * a - b * b + c * c - d * d; m[5] = 2 * (c * d - a * b);
    m[6] = 2 * (b * d - a * c);           m[7] = 2 * (c * d + a * b);       m[8] = a * a - b * b - c * c + d * d;
}

/* elementary frame rotations R1, R2, R3 of conventions.md */
static inline void rot(double m[9], int axis, double a)
{
    double c = cos(a), s = sin(a);
    static const double I9[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(m, I9, sizeof I9);
    if (axis == 1) {
        m[4] = c; m[5] = s; m[7] = -s; m[8] = c;
    } else if (axis == 2) {
        m[0] = c; m[2] = -s; m[6] = s; m[8] = c;
    } else {
        m[0] = c; m[1] = s; m[3] = -s; m[4] = c;
    }
}

#endif
