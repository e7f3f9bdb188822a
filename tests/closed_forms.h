/* Closed-form "exact side" solutions that the physics tests compare the
 * simulation against (spec/quality.md, Fidelity).  Test-support code, not
 * library code: libc/libm only, no global mutable state, every name cf_.
 *
 * Vectors are double[3].  Functions that can fail return 0 on success and a
 * negative value on failure (outputs are then NaN). */
#ifndef GMS_TEST_CLOSED_FORMS_H
#define GMS_TEST_CLOSED_FORMS_H

#define CF_PI 3.14159265358979323846

/* ---- two-body (Kepler) ---- */

/* Stumpff functions c2(psi) = (1 - cos sqrt psi)/psi and
 * c3(psi) = (sqrt psi - sin sqrt psi)/psi^1.5, continued to psi <= 0. */
void   cf_stumpff(double psi, double *c2, double *c3);

/* Universal-variable propagation of r0, v0 by dt (any sign) about a point
 * mass mu: elliptic, parabolic and hyperbolic.  Returns 0, or -1 for bad
 * input (mu <= 0, r0 = 0, non-finite), -2 if the iteration failed. */
int    cf_kepler_propagate(double mu, const double r0[3], const double v0[3],
                           double dt, double r[3], double v[3]);

/* Eccentric anomaly E from mean anomaly M (any real) and 0 <= e < 1:
 * M = E - e sin E.  E is on the same revolution as M. */
double cf_kepler_solve_E(double M, double e);

/* Independent elliptic solution: orbit with semi-major axis a and
 * eccentricity e in the x-y plane, periapsis on +x, prograde (h along +z),
 * at time t after periapsis.  At t = 0: r = (a(1-e), 0, 0). */
void   cf_kepler_ellipse(double mu, double a, double e, double t,
                         double r[3], double v[3]);

/* Specific orbital energy v^2/2 - mu/r. */
double cf_energy_2body(double mu, const double r[3], const double v[3]);

/* Specific angular momentum h = r x v. */
void   cf_angmom(const double r[3], const double v[3], double h[3]);

/* ---- point mass plus J2 zonal term (z = polar axis) ---- */

/* Potential energy per unit mass
 * U = -mu/r [1 - J2 (R/r)^2 (3 sin^2(lat) - 1)/2],  sin(lat) = z/r. */
double cf_potential_j2(double mu, double j2, double R, const double r[3]);

/* Acceleration -grad U for the potential above. */
void   cf_accel_j2(double mu, double j2, double R, const double r[3],
                   double a[3]);

/* Specific energy v^2/2 + U, conserved under cf_accel_j2 (as is h_z). */
double cf_energy_j2(double mu, double j2, double R, const double r[3],
                    const double v[3]);

/* ---- elliptic integrals and Jacobi elliptic functions (parameter m = k^2) ---- */

/* Arithmetic-geometric mean of a, b >= 0. */
double cf_agm(double a, double b);

/* Complete elliptic integral of the first kind K(m), 0 <= m <= 1
 * (K(1) = +inf); NaN outside. */
double cf_ellip_K(double m);

/* Carlson's symmetric integral R_F(x, y, z), x, y, z >= 0, at most one 0. */
double cf_carlson_rf(double x, double y, double z);

/* Incomplete integral F(phi|m) = int_0^phi dt / sqrt(1 - m sin^2 t) for any
 * real phi (odd, F(phi + k pi) = F(phi) + 2 k K), 0 <= m <= 1. */
double cf_ellip_F(double phi, double m);

/* sn, cn, dn of (u|m), 0 <= m <= 1, by the AGM / descending Landen scheme
 * (m = 0: sin, cos, 1; m = 1: tanh, sech, sech).  NaN outside. */
void   cf_jacobi(double u, double m, double *sn, double *cn, double *dn);

/* ---- torque-free asymmetric rigid body (Euler's equations, body axes) ---- */

enum cf_tf_regime {
    CF_TF_MAJOR = 1,      /* L^2 > 2 E I2: polhode encircles axis 3 */
    CF_TF_MINOR = 2,      /* L^2 < 2 E I2: polhode encircles axis 1 */
    CF_TF_SEPARATRIX = 3, /* L^2 = 2 E I2 exactly, omega -> +-axis 2 */
    CF_TF_STEADY = 4      /* omega = 0 or a pure spin about axis 2 */
};

/* The solution, fixed at init:
 *   MAJOR/SEPARATRIX: w = (s1 A1 cn, s1 s3 A2 sn, s3 A3 dn)(lambda t + tau0)
 *   MINOR:            w = (s1 A1 dn, s1 s3 A2 sn, s3 A3 cn)(lambda t + tau0)
 * with parameter m; period is that of omega, 4K(m)/lambda (inf on the
 * separatrix and for STEADY). */
typedef struct {
    enum cf_tf_regime regime;
    double I[3];
    double w0[3];        /* initial omega (STEADY returns it) */
    double amp[3];       /* A1, A2, A3 >= 0 */
    double s1, s3;       /* signs, +-1 */
    double lambda, m, tau0;
    double period;
    double energy;       /* kinetic energy E = sum I_i w_i^2 / 2 */
    double L2;           /* |L|^2 = sum (I_i w_i)^2 */
} cf_torque_free;

/* Principal inertias I[0] < I[1] < I[2] (> 0) and initial body rate w0.
 * Returns 0, or -1 for bad input (unordered/equal/non-positive inertias). */
int    cf_torque_free_init(cf_torque_free *tf, const double I[3],
                           const double w0[3]);

/* Body angular velocity at time t (t = 0 is the initial condition). */
void   cf_torque_free_omega(const cf_torque_free *tf, double t, double w[3]);

/* ---- Clohessy-Wiltshire relative motion about a circular orbit ---- */
/* x radial outward, y along-track (direction of motion), z cross-track
 * (along the orbit normal); mean motion n > 0:
 *   x'' = 3 n^2 x + 2 n y',  y'' = -2 n x',  z'' = -n^2 z. */

/* State-transition matrix: (r, v)(t) = phi (r, v)(0), row-major 6x6. */
void   cf_cw_stm(double n, double t, double phi[36]);

/* Relative state at time t from r0, v0 at t = 0. */
void   cf_cw_state(double n, const double r0[3], const double v0[3], double t,
                   double r[3], double v[3]);

#endif
