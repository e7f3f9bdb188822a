/* gms math: 3-vectors, 3x3 matrices (row-major double[9]), quaternions
 * (scalar first, double[4]) and Euler sequences.  Conventions are those of
 * spec/conventions.md: passive (frame) rotations, Q_BA maps A components to
 * B components, v_B = Q_BA (x) v_A (x) Q_BA*.  Output arguments may alias
 * inputs unless a comment says otherwise. */
#ifndef GMS_MATH_H
#define GMS_MATH_H

#define GMS_PI 3.14159265358979323846

/* ---- vectors ---- */
void   gms_v3_set(double r[3], double x, double y, double z);
void   gms_v3_copy(double r[3], const double a[3]);
void   gms_v3_add(double r[3], const double a[3], const double b[3]);
void   gms_v3_sub(double r[3], const double a[3], const double b[3]);
void   gms_v3_scale(double r[3], const double a[3], double s);
/* r = a + s*b */
void   gms_v3_axpy(double r[3], const double a[3], double s, const double b[3]);
double gms_v3_dot(const double a[3], const double b[3]);
void   gms_v3_cross(double r[3], const double a[3], const double b[3]);
double gms_v3_norm(const double a[3]);
/* returns the norm before normalization; a zero vector is left zero */
double gms_v3_normalize(double r[3], const double a[3]);

/* ---- 3x3 matrices, row-major ---- */
void   gms_m3_identity(double m[9]);
void   gms_m3_copy(double r[9], const double a[9]);
/* r = a*b */
void   gms_m3_mul(double r[9], const double a[9], const double b[9]);
/* r = a^T * b */
void   gms_m3_tmul(double r[9], const double a[9], const double b[9]);
/* r = a * b^T */
void   gms_m3_mult(double r[9], const double a[9], const double b[9]);
void   gms_m3_transpose(double r[9], const double a[9]);
/* r = m v */
void   gms_m3_vec(double r[3], const double m[9], const double v[3]);
/* r = m^T v */
void   gms_m3_tvec(double r[3], const double m[9], const double v[3]);
double gms_m3_det(const double m[9]);
/* inverse of a general matrix; returns 0 when singular (|det| < 1e-300) */
int    gms_m3_inverse(double r[9], const double m[9]);
/* skew matrix [a x] so that [a x] b = a x b */
void   gms_m3_skew(double r[9], const double a[3]);
/* rotation matrix of a frame rotation by angle about unit axis (passive:
 * rotating the frame by +angle, so the matrix maps old to new components) */
void   gms_m3_axis_angle(double r[9], const double axis[3], double angle);
/* Elementary frame rotations R1, R2, R3 of conventions.md (axis 1..3). */
void   gms_m3_rot(double r[9], int axis, double angle);
/* max |M^T M - I| */
double gms_m3_orth_error(const double m[9]);
/* Nearest rotation (polar decomposition, Higham's iteration).  Returns 0 on
 * success, -1 when det(m) <= 0 or m is singular. */
int    gms_m3_nearest_rotation(double r[9], const double m[9]);
/* symmetric inertia: J[6] = (J11, J22, J33, J12, J23, J31) <-> full matrix */
void   gms_m3_from_sym(double r[9], const double j[6]);
void   gms_m3_to_sym(double j[6], const double m[9]);

/* ---- quaternions, scalar first ---- */
void   gms_q_identity(double q[4]);
void   gms_q_copy(double r[4], const double q[4]);
/* Hamilton product r = a (x) b (r may alias a or b) */
void   gms_q_mul(double r[4], const double a[4], const double b[4]);
void   gms_q_conj(double r[4], const double q[4]);
double gms_q_norm(const double q[4]);
void   gms_q_normalize(double r[4], const double q[4]);
/* sign so that q0 >= 0 (q and -q are the same attitude) */
void   gms_q_canonical(double r[4], const double q[4]);
/* rotation matrix of Q_BA: v_B = M v_A */
void   gms_q_to_m3(double m[9], const double q[4]);
/* quaternion of a rotation matrix (Shepperd's method), q0 >= 0 */
void   gms_q_from_m3(double q[4], const double m[9]);
/* v_B = Q_BA (x) v_A (x) Q_BA* */
void   gms_q_rotate(double r[3], const double q[4], const double v[3]);
/* dq/dt = -1/2 (0, w) (x) q for Q_BI with w the rate of B rel. I in B */
void   gms_q_deriv(double qd[4], const double q[4], const double w[3]);
/* quaternion of a frame rotation by angle about unit axis: (cos a/2, -u sin a/2) */
void   gms_q_axis_angle(double q[4], const double axis[3], double angle);

/* ---- Euler sequences ---- */
/* A sequence is three axes (1..3) in the order the rotations are applied:
 * M_F<-ref = R_{a3}(t3) R_{a2}(t2) R_{a1}(t1).  Twelve valid sequences:
 * six Tait-Bryan (all axes distinct) and six proper Euler (a1 == a3). */
typedef struct gms_euler_seq { int a[3]; } gms_euler_seq;
/* Parse "Yaw-Pitch-Roll" (Yaw=3, Pitch=2, Roll=1; case-insensitive),
 * "3-2-1", "321", "ZYX", "z-y-x".  Returns 0, or -1 for an unknown name or
 * an invalid sequence (two equal neighbours). */
int    gms_euler_parse(gms_euler_seq *seq, const char *name);
/* canonical axis name "3-2-1" into buf (>= 6 bytes) */
void   gms_euler_name(const gms_euler_seq *seq, char *buf);
void   gms_euler_to_m3(double m[9], const gms_euler_seq *seq, const double ang[3]);
/* Extraction: first and third angles in (-pi, pi], middle in [-pi/2, pi/2]
 * (Tait-Bryan) or [0, pi] (proper); at gimbal lock the third angle is 0.
 * Never NaN, even for slightly non-orthonormal input. */
void   gms_euler_from_m3(double ang[3], const gms_euler_seq *seq, const double m[9]);
void   gms_euler_to_q(double q[4], const gms_euler_seq *seq, const double ang[3]);
void   gms_euler_from_q(double ang[3], const gms_euler_seq *seq, const double q[4]);

#endif
