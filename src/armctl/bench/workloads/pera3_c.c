/* Peer: the PERA-3 circle closed loop written by hand in C (000 Appendix E, ported).
 *
 * The same model, law and integrator as pera3_numpy.py: the printed model (3.1)-(3.6) in
 * closed form, the circle (5.1)/(5.2) with its derivatives by hand, the saturated PBC of
 * Theorem 4.3, classical RK4 with the controller at every stage; state y = (q, qd, x_c),
 * plant qdd = M(q)^-1 (u - C(q, qd) qd - dV/dq) by Cramer's rule on the sparse 3x3 M.
 * Nothing here comes from armctl: the coefficients and gains are arguments.
 */
#include <math.h>

/* p: m11 m11s m13 m22 m33 v1 v2 alpha[3] beta[3] Kc[3] Rc[3] radius period length (22) */
static void gravity(const double *p, const double *q, double *g)
{
    const double s0 = sin(q[0]), s1 = sin(q[1]), s2 = sin(q[2]);
    const double c0 = cos(q[0]), c1 = cos(q[1]), c2 = cos(q[2]);
    g[0] = p[5] * s0 + p[6] * (c1 * c0 * s2 + s0 * c2);
    g[1] = -p[6] * s1 * s0 * s2;
    g[2] = p[6] * (c1 * s0 * c2 + c0 * s2);
}

static void coriolis(const double *p, const double *q, const double *qd, double *c)
{
    const double s1 = sin(q[0]), c1 = cos(q[0]), w = qd[0] * qd[0];
    c[0] = p[1] * s1 * c1 * w;
    c[1] = 0.0;
    c[2] = -p[2] * s1 * w;
}

static void mass(const double *p, const double *q, double *a11, double *a13)
{
    const double s1 = sin(q[0]);
    *a11 = p[0] + p[1] * s1 * s1;
    *a13 = p[2] * cos(q[0]);
}

static void rhs(double t, const double *y, const double *p, double *f)
{
    const double a = asin(p[19] / p[21]), w = 2.0 * M_PI / p[20];
    const double s = sin(w * t), c = cos(w * t);
    const double q_d[3] = {0.0, a * s, M_PI / 2 - a * c};
    const double qd_d[3] = {0.0, a * w * c, a * w * s};
    const double qdd_d[3] = {0.0, -a * w * w * s, a * w * w * c};
    const double *q = y, *qd = y + 3, *xc = y + 6;
    double g[3], cd[3], cq[3], u[3], r[3], a11, a13, det;
    int i;
    gravity(p, q, g);
    mass(p, q_d, &a11, &a13);
    coriolis(p, q_d, qd_d, cd);
    u[0] = a11 * qdd_d[0] + a13 * qdd_d[2];
    u[1] = p[3] * qdd_d[1];
    u[2] = a13 * qdd_d[0] + p[4] * qdd_d[2];
    for (i = 0; i < 3; i++) {
        const double sat = p[7 + i] * tanh(p[10 + i] * (q[i] - q_d[i] + xc[i]));
        u[i] = g[i] + u[i] + cd[i] - sat;
        f[6 + i] = -p[16 + i] * (sat + p[13 + i] * xc[i]);
    }
    coriolis(p, q, qd, cq);
    for (i = 0; i < 3; i++) {
        r[i] = u[i] - cq[i] - g[i];
        f[i] = qd[i];
    }
    mass(p, q, &a11, &a13);
    det = a11 * p[4] - a13 * a13;
    f[3] = (p[4] * r[0] - a13 * r[2]) / det;
    f[4] = r[1] / p[3];
    f[5] = (a11 * r[2] - a13 * r[0]) / det;
}

/* n RK4 steps of dt from q0 (qd = x_c = 0); out[(n + 1) * 9] */
void pera3_simulate_rk4(const double *p, const double *q0, double dt, long n, double *out)
{
    double y[9] = {q0[0], q0[1], q0[2], 0, 0, 0, 0, 0, 0}, k1[9], k2[9], k3[9], k4[9], yi[9];
    const double h2 = 0.5 * dt;
    long k;
    int i;
    for (i = 0; i < 9; i++)
        out[i] = y[i];
    for (k = 0; k < n; k++) {
        const double t = (double)k * dt;
        rhs(t, y, p, k1);
        for (i = 0; i < 9; i++)
            yi[i] = y[i] + h2 * k1[i];
        rhs(t + h2, yi, p, k2);
        for (i = 0; i < 9; i++)
            yi[i] = y[i] + h2 * k2[i];
        rhs(t + h2, yi, p, k3);
        for (i = 0; i < 9; i++)
            yi[i] = y[i] + dt * k3[i];
        rhs(t + dt, yi, p, k4);
        for (i = 0; i < 9; i++) {
            y[i] = y[i] + (dt / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            out[(k + 1) * 9 + i] = y[i];
        }
    }
}
