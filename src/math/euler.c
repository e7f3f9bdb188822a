/* Euler sequences (conventions.md): M_F<-ref = R_a3(t3) R_a2(t2) R_a1(t1)
 * with the passive elementary rotations R1, R2, R3.
 *
 * Extraction works on a single canonical form.  N = M^T is a product of
 * active rotations A_a1(t1) A_a2(t2) A_a3(t3); relabelling the axes with a
 * permutation matrix P turns it into N' = P^T N P, either
 * Rx Ry Rz (Tait-Bryan) or Rx Ry Rx (proper Euler), so one pair of formulas
 * serves all twelve sequences:
 *  - Tait-Bryan: P is the plain permutation (a1, a2, a3).  An odd
 *    permutation (det P = -1) negates every angle, since
 *    P [n x] P^T = det(P) [(P n) x].
 *  - proper Euler: the third column of P is the remaining axis, signed so
 *    that det P = +1; P is then a rotation and the angles carry over. */
#include "gms/math.h"

#include <ctype.h>
#include <math.h>
#include <stddef.h>

static const double PI = 3.14159265358979323846;

/* Below this |cos t2| (Tait-Bryan) or |sin t2| (proper) the first and third
 * axes are treated as aligned: the third angle is set to 0 and the first
 * takes the combined rotation.  Dropping the third angle there changes the
 * matrix by at most about this much, so the round trip stays exact to well
 * below 1e-12, while matrices built at exactly +-pi/2 (or 0, pi), whose
 * residual is roundoff of order 1e-16, are always caught. */
#define LOCK_EPS 1e-13

static int seq_valid(const gms_euler_seq *seq)
{
    for (int i = 0; i < 3; i++)
        if (seq->a[i] < 1 || seq->a[i] > 3)
            return 0;
    return seq->a[0] != seq->a[1] && seq->a[1] != seq->a[2];
}

/* ---- names ---- */

/* case-insensitive comparison of the n characters at s with a word */
static int word_eq(const char *s, size_t n, const char *w)
{
    size_t i = 0;
    for (; i < n && w[i]; i++)
        if (tolower((unsigned char)s[i]) != w[i])
            return 0;
    return i == n && w[i] == '\0';
}

/* axis 1..3 of one token (a name, a digit or a letter), 0 if unknown */
static int token_axis(const char *s, size_t n)
{
    static const struct { const char *w; int axis; } words[] = {
        { "roll", 1 }, { "pitch", 2 }, { "yaw", 3 },
        { "1", 1 },    { "2", 2 },     { "3", 3 },
        { "x", 1 },    { "y", 2 },     { "z", 3 },
    };
    /* blanks around a token are harmless ("Yaw - Pitch - Roll") */
    while (n > 0 && isspace((unsigned char)*s)) {
        s++;
        n--;
    }
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        n--;
    for (size_t i = 0; i < sizeof words / sizeof words[0]; i++)
        if (word_eq(s, n, words[i].w))
            return words[i].axis;
    return 0;
}

int gms_euler_parse(gms_euler_seq *seq, const char *name)
{
    gms_euler_seq t = { { 0, 0, 0 } };
    if (!seq || !name)
        return -1;
    const char *dash = name;
    while (*dash && *dash != '-')
        dash++;
    if (*dash) {
        /* "Yaw-Pitch-Roll", "3-2-1", "z-y-x": exactly three tokens */
        const char *s = name;
        for (int i = 0; i < 3; i++) {
            const char *e = s;
            while (*e && *e != '-')
                e++;
            if ((i < 2) != (*e == '-'))
                return -1;
            if (!(t.a[i] = token_axis(s, (size_t)(e - s))))
                return -1;
            s = e + 1;
        }
    } else {
        /* compact "321", "ZYX": three one-character tokens */
        for (int i = 0; i < 3; i++)
            if (!name[i] || !(t.a[i] = token_axis(name + i, 1)))
                return -1;
        if (name[3])
            return -1;
    }
    if (!seq_valid(&t))
        return -1;
    *seq = t;
    return 0;
}

void gms_euler_name(const gms_euler_seq *seq, char *buf)
{
    for (int i = 0; i < 3; i++) {
        int a = seq->a[i];
        buf[2 * i] = (a >= 1 && a <= 3) ? (char)('0' + a) : '?';
        if (i < 2)
            buf[2 * i + 1] = '-';
    }
    buf[5] = '\0';
}

/* ---- matrices and quaternions of angles ---- */

void gms_euler_to_m3(double m[9], const gms_euler_seq *seq, const double ang[3])
{
    double r[9];
    gms_m3_rot(m, seq->a[0], ang[0]);
    gms_m3_rot(r, seq->a[1], ang[1]);
    gms_m3_mul(m, r, m);
    gms_m3_rot(r, seq->a[2], ang[2]);
    gms_m3_mul(m, r, m);
}

/* quaternion of the elementary frame rotation R_axis(a) */
static void q_rot(double q[4], int axis, double a)
{
    q[0] = cos(0.5 * a);
    q[1] = q[2] = q[3] = 0.0;
    if (axis >= 1 && axis <= 3)
        q[axis] = -sin(0.5 * a);
    else
        q[0] = 1.0;
}

void gms_euler_to_q(double q[4], const gms_euler_seq *seq, const double ang[3])
{
    double r[4];
    /* Q = Q3 (x) Q2 (x) Q1, mirroring M = R3 R2 R1 */
    q_rot(q, seq->a[0], ang[0]);
    q_rot(r, seq->a[1], ang[1]);
    gms_q_mul(q, r, q);
    q_rot(r, seq->a[2], ang[2]);
    gms_q_mul(q, r, q);
    gms_q_canonical(q, q);
}

/* ---- extraction ---- */

static double wrap_pi(double a)
{
    /* atan2 results lie in [-pi, pi]; fold -pi onto pi */
    if (a <= -PI)
        a += 2.0 * PI;
    else if (a > PI)
        a -= 2.0 * PI;
    return a;
}

/* n = Rx(a) Ry(b) Rz(c) (active): b in [-pi/2, pi/2] */
static void extract_xyz(double t[3], const double n[9])
{
    double cb = hypot(n[0], n[1]);
    t[1] = atan2(n[2], cb);
    if (cb <= LOCK_EPS) {
        /* b = +-pi/2: only a +- c is defined; n[7], n[4] = sin, cos of it */
        t[0] = atan2(n[7], n[4]);
        t[2] = 0.0;
        return;
    }
    t[0] = atan2(-n[5], n[8]);
    /* c from Rx(a)^T n = Ry(b) Rz(c), whose row 2 is (sin c, cos c, 0):
     * these elements are of unit size whatever cb is, so c matches the a
     * found, even where a itself is poorly determined near gimbal lock, and
     * the matrix round trip stays exact */
    double ca = cos(t[0]), sa = sin(t[0]);
    t[2] = atan2(ca * n[3] + sa * n[6], ca * n[4] + sa * n[7]);
}

/* n = Rx(a) Ry(b) Rx(c) (active): b in [0, pi] */
static void extract_xyx(double t[3], const double n[9])
{
    double sb = hypot(n[3], n[6]);
    t[1] = atan2(sb, n[0]);
    if (sb <= LOCK_EPS) {
        /* b = 0 or pi: only a +- c is defined */
        t[0] = atan2(n[7], n[4]);
        t[2] = 0.0;
        return;
    }
    t[0] = atan2(n[3], -n[6]);
    /* c from row 2 of Rx(a)^T n = Ry(b) Rx(c), (0, cos c, -sin c) */
    double ca = cos(t[0]), sa = sin(t[0]);
    t[2] = atan2(-(ca * n[5] + sa * n[8]), ca * n[4] + sa * n[7]);
}

void gms_euler_from_m3(double ang[3], const gms_euler_seq *seq, const double m[9])
{
    if (!seq_valid(seq)) {
        ang[0] = ang[1] = ang[2] = 0.0;
        return;
    }
    int p[3], s[3] = { 1, 1, 1 };
    for (int i = 0; i < 3; i++)
        p[i] = seq->a[i] - 1;
    int proper = p[0] == p[2];
    if (proper)
        p[2] = 3 - p[0] - p[1];
    /* sign of the permutation p: +1 when cyclic */
    int even = (p[1] - p[0] + 3) % 3 == 1;
    double e = even ? 1.0 : -1.0;
    if (proper)
        s[2] = even ? 1 : -1;
    /* n' = P^T M^T P: n'[r][c] = s_r s_c M[p_c][p_r] */
    double n[9], t[3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            n[3 * r + c] = (double)(s[r] * s[c]) * m[3 * p[c] + p[r]];
    if (proper) {
        extract_xyx(t, n);
    } else {
        extract_xyz(t, n);
        for (int i = 0; i < 3; i++)
            t[i] *= e;
    }
    /* + 0.0 turns a negated zero into +0, so outputs never print "-0" */
    ang[0] = wrap_pi(t[0]) + 0.0;
    ang[1] = t[1] + 0.0;
    ang[2] = wrap_pi(t[2]) + 0.0;
}

void gms_euler_from_q(double ang[3], const gms_euler_seq *seq, const double q[4])
{
    double m[9];
    gms_q_to_m3(m, q);
    gms_euler_from_m3(ang, seq, m);
}
