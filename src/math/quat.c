/* Quaternions, scalar first: q = (q0, q1, q2, q3), Hamilton product.
 * Q_BA maps A components to B components, v_B = Q_BA (x) v_A (x) Q_BA*, so
 * a frame rotation by a about u is (cos a/2, -u sin a/2) (conventions.md).
 * Results are computed into locals first, so outputs may alias inputs. */
#include "gms/math.h"

#include <math.h>

static void q_set(double r[4], double a, double b, double c, double d)
{
    r[0] = a;
    r[1] = b;
    r[2] = c;
    r[3] = d;
}

void gms_q_identity(double q[4])
{
    q_set(q, 1.0, 0.0, 0.0, 0.0);
}

void gms_q_copy(double r[4], const double q[4])
{
    q_set(r, q[0], q[1], q[2], q[3]);
}

void gms_q_mul(double r[4], const double a[4], const double b[4])
{
    /* (a0 b0 - a.b, a0 b + b0 a + a x b) */
    q_set(r, a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
             a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
             a[0] * b[2] + a[2] * b[0] + a[3] * b[1] - a[1] * b[3],
             a[0] * b[3] + a[3] * b[0] + a[1] * b[2] - a[2] * b[1]);
}

void gms_q_conj(double r[4], const double q[4])
{
    q_set(r, q[0], -q[1], -q[2], -q[3]);
}

double gms_q_norm(const double q[4])
{
    return sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
}

void gms_q_normalize(double r[4], const double q[4])
{
    double n = gms_q_norm(q);
    /* like gms_v3_normalize: a zero quaternion stays zero instead of NaN */
    if (n > 0.0)
        q_set(r, q[0] / n, q[1] / n, q[2] / n, q[3] / n);
    else
        q_set(r, 0.0, 0.0, 0.0, 0.0);
}

void gms_q_canonical(double r[4], const double q[4])
{
    if (q[0] < 0.0)
        q_set(r, -q[0], -q[1], -q[2], -q[3]);
    else
        gms_q_copy(r, q);
}

void gms_q_to_m3(double m[9], const double q[4])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double n2 = w * w + x * x + y * y + z * z;
    /* dividing by |q|^2 makes the matrix that of q/|q|, so a quaternion that
     * has drifted from unit length still gives a rotation; zero gives I */
    if (!(n2 > 0.0)) {
        gms_m3_identity(m);
        return;
    }
    double s = 2.0 / n2;
    double xx = s * x * x, yy = s * y * y, zz = s * z * z;
    double xy = s * x * y, xz = s * x * z, yz = s * y * z;
    double wx = s * w * x, wy = s * w * y, wz = s * w * z;
    m[0] = 1.0 - yy - zz; m[1] = xy - wz;       m[2] = xz + wy;
    m[3] = xy + wz;       m[4] = 1.0 - xx - zz; m[5] = yz - wx;
    m[6] = xz - wy;       m[7] = yz + wx;       m[8] = 1.0 - xx - yy;
}

void gms_q_from_m3(double q[4], const double m[9])
{
    double tr = m[0] + m[4] + m[8];
    double r[4];
    /* Shepperd: 4 q_i^2 = 1 + 2 m_ii - tr (i = 1..3) and 4 q0^2 = 1 + tr;
     * take the square root of the largest (that q_i^2 is at least 1/4 for a
     * rotation), so the divisions below never lose accuracy. */
    int k = 0;
    double best = tr;
    for (int i = 0; i < 3; i++)
        if (m[4 * i] > best) {
            best = m[4 * i];
            k = i + 1;
        }
    if (k == 0) {
        double t = 0.5 * sqrt(fmax(1.0 + tr, 0.0));
        double f = 0.25 / t;
        q_set(r, t, (m[7] - m[5]) * f, (m[2] - m[6]) * f, (m[3] - m[1]) * f);
    } else if (k == 1) {
        double t = 0.5 * sqrt(fmax(1.0 + 2.0 * m[0] - tr, 0.0));
        double f = 0.25 / t;
        q_set(r, (m[7] - m[5]) * f, t, (m[1] + m[3]) * f, (m[2] + m[6]) * f);
    } else if (k == 2) {
        double t = 0.5 * sqrt(fmax(1.0 + 2.0 * m[4] - tr, 0.0));
        double f = 0.25 / t;
        q_set(r, (m[2] - m[6]) * f, (m[1] + m[3]) * f, t, (m[5] + m[7]) * f);
    } else {
        double t = 0.5 * sqrt(fmax(1.0 + 2.0 * m[8] - tr, 0.0));
        double f = 0.25 / t;
        q_set(r, (m[3] - m[1]) * f, (m[2] + m[6]) * f, (m[5] + m[7]) * f, t);
    }
    /* t is 0 only for a degenerate (e.g. zero or NaN) matrix: identity then */
    double n = gms_q_norm(r);
    if (!(n > 0.0) || !isfinite(n)) {
        gms_q_identity(q);
        return;
    }
    gms_q_normalize(r, r);
    gms_q_canonical(q, r);
}

void gms_q_rotate(double r[3], const double q[4], const double v[3])
{
    /* q (x) (0,v) (x) q* expanded: (w^2 - u.u) v + 2 (u.v) u + 2 w (u x v);
     * exact for any q (a non-unit q scales the result by |q|^2) */
    double w = q[0];
    const double *u = q + 1;
    double c[3];
    gms_v3_cross(c, u, v);
    double a = w * w - gms_v3_dot(u, u), b = 2.0 * gms_v3_dot(u, v);
    gms_v3_set(r, a * v[0] + b * u[0] + 2.0 * w * c[0],
                  a * v[1] + b * u[1] + 2.0 * w * c[1],
                  a * v[2] + b * u[2] + 2.0 * w * c[2]);
}

void gms_q_deriv(double qd[4], const double q[4], const double w[3])
{
    double p[4] = { 0.0, -0.5 * w[0], -0.5 * w[1], -0.5 * w[2] };
    gms_q_mul(qd, p, q);
}

void gms_q_axis_angle(double q[4], const double axis[3], double angle)
{
    double u[3];
    /* as gms_m3_axis_angle: the axis is normalized, a zero axis gives 1 */
    if (!(gms_v3_normalize(u, axis) > 0.0)) {
        gms_q_identity(q);
        return;
    }
    double s = -sin(0.5 * angle);
    q_set(q, cos(0.5 * angle), s * u[0], s * u[1], s * u[2]);
}
