/*
 * One arm's control law in C: the damped least-squares solve in the SVD basis (the module
 * docstring of drrac_gym.control.laws: RAC, DARAC eq. 12, DRRAC eqs. 24-26, Wampler-Leifer
 * eq. 14), the damping schedules, the orientation error forms of section 2, and the SVD by
 * one-sided Jacobi rotations (Hestenes).
 *
 * This is the law's second implementation; drrac_gym.control.laws (NumPy/LAPACK) is the
 * reference, and the two agree to round-off (tests/control/test_native_law.py). Singular vectors
 * may differ from LAPACK's in sign, which no result depends on. Adding a law: a rate function
 * here and a row of LAW_TABLE, a rate function and a row of LAWS in laws.py (docs/development.md).
 */
#ifndef DRRAC_LAW_H
#define DRRAC_LAW_H

#include <float.h>
#include <math.h>
#include <string.h>

#define LAW_MAXN 16 /* joints */
#define LAW_MAXM 6  /* task rows */
#define JACOBI_SWEEPS 60

/* One row per law and per damping schedule, in the order of drrac_gym.control.laws.LAWS and
 * drrac_gym.control.spec.DAMPINGS (the kernel's `tables()` lets Python check it at import). A
 * law is its rate term w (NULL: w = 0) of the SVD-form solve, and whether rho is applied (RAC: 0). */
typedef struct law_s law_t;
typedef void (*law_rate_fn)(const law_t *law, const double *qd, int n, double *w);

struct law_s {
    int law, damping;
    double dparam[3]; /* constant: rho; Lin-Wu: rho_max, sigma_0, k; Nakamura: rho_0, epsilon */
    double dt, c;     /* control period [s]; Wampler-Leifer's scalar C [1/s] */
};

/* DRRAC, eqs. 24-26: w = qdot / dt. */
static void rate_drrac(const law_t *law, const double *qd, int n, double *w) {
    double gain = 1.0 / law->dt;
    for (int j = 0; j < n; j++) w[j] = qd[j] * gain;
}

/* Wampler-Leifer, eq. 14: w = C qdot with a scalar C. */
static void rate_wampler_leifer(const law_t *law, const double *qd, int n, double *w) {
    for (int j = 0; j < n; j++) w[j] = qd[j] * law->c;
}

#define LAW_TABLE(X)                                  \
    X(LAW_RAC, "rac", 0, NULL)                        \
    X(LAW_DARAC, "darac", 1, NULL)                    \
    X(LAW_DRRAC, "drrac", 1, rate_drrac)              \
    X(LAW_WAMPLER_LEIFER, "wampler_leifer", 1, rate_wampler_leifer)
#define DAMPING_TABLE(X)                              \
    X(DAMP_CONSTANT, "constant")                      \
    X(DAMP_LIN_WU, "lin_wu")                          \
    X(DAMP_NAKAMURA, "nakamura")
#define FORM_TABLE(X) X(FORM_THETA, "theta") X(FORM_TAN_HALF, "tan_half") X(FORM_SIN, "sin") \
    X(FORM_SIN_HALF, "sin_half")

#define LAW_ENUM(e, name, damped, rate) e,
#define NAME_ENUM(e, name) e,
enum { LAW_TABLE(LAW_ENUM) LAW_COUNT };
enum { DAMPING_TABLE(NAME_ENUM) DAMPING_COUNT };
enum { FORM_NONE = -1, FORM_TABLE(NAME_ENUM) FORM_COUNT };

typedef struct {
    const char *name;
    int damped;
    law_rate_fn rate;
} law_row_t;

#define LAW_ROW(e, name, damped, rate) {name, damped, rate},
#define NAME_ROW(e, name) name,
static const law_row_t LAWS[] = {LAW_TABLE(LAW_ROW)};
static const char *const DAMPINGS[] = {DAMPING_TABLE(NAME_ROW)};
static const char *const FORMS[] = {FORM_TABLE(NAME_ROW)};

/* rho(sigma_min) of drrac_gym.control.damping's schedules (eq. 28 for Lin-Wu); 0 for a law
 * that is not damped. */
static double law_rho(const law_t *law, double s) {
    const double *p = law->dparam;
    if (!LAWS[law->law].damped) return 0.0;
    if (law->damping == DAMP_CONSTANT) return p[0];
    if (law->damping == DAMP_LIN_WU) {
        double d = s - p[1];
        return d <= 0.0 ? p[0] : p[0] * exp(-p[2] * d * d);
    }
    if (s >= p[1]) return 0.0;
    double r = s / p[1];
    return p[0] * sqrt(1.0 - r * r);
}

/* J (m x n, row-major, m <= n) = U diag(sigma) V^T: sigma (m) descending, U (m x m) and
 * Vt (n x n) row-major; rows m..n-1 of Vt span the null space. A U column with sigma = 0 is
 * zero (no law reads it). Returns 0, or -1 for a non-finite J or no convergence. */
static int law_svd(const double *J, int m, int n, double *sigma, double *U, double *Vt) {
    double G[LAW_MAXN][LAW_MAXM], V[LAW_MAXN][LAW_MAXN], norm2[LAW_MAXN], frobenius2 = 0.0;
    int order[LAW_MAXN];
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < m; i++) {
            G[j][i] = J[i * n + j];
            if (!isfinite(G[j][i])) return -1;
            frobenius2 += G[j][i] * G[j][i];
        }
        for (int k = 0; k < n; k++) V[j][k] = j == k;
    }
    /* A column below eps ||J|| is round-off (a null-space direction): not rotated further. */
    double zero2 = DBL_EPSILON * DBL_EPSILON * frobenius2;
    int converged = 0;
    for (int sweep = 0; sweep < JACOBI_SWEEPS && !converged; sweep++) {
        converged = 1;
        for (int p = 0; p < n - 1; p++) {
            for (int q = p + 1; q < n; q++) {
                double a = 0.0, b = 0.0, g = 0.0;
                for (int i = 0; i < m; i++) {
                    a += G[p][i] * G[p][i];
                    b += G[q][i] * G[q][i];
                    g += G[p][i] * G[q][i];
                }
                if (g == 0.0 || a <= zero2 || b <= zero2
                    || fabs(g) <= (double)m * DBL_EPSILON * sqrt(a * b)) continue;
                converged = 0;
                double zeta = (b - a) / (2.0 * g);
                double t = copysign(1.0, zeta) / (fabs(zeta) + sqrt(1.0 + zeta * zeta));
                double c = 1.0 / sqrt(1.0 + t * t), s = c * t;
                for (int i = 0; i < m; i++) {
                    double x = G[p][i], y = G[q][i];
                    G[p][i] = c * x - s * y;
                    G[q][i] = s * x + c * y;
                }
                for (int k = 0; k < n; k++) {
                    double x = V[p][k], y = V[q][k];
                    V[p][k] = c * x - s * y;
                    V[q][k] = s * x + c * y;
                }
            }
        }
    }
    if (!converged) return -1;
    for (int j = 0; j < n; j++) {
        double s2 = 0.0;
        for (int i = 0; i < m; i++) s2 += G[j][i] * G[j][i];
        norm2[j] = s2;
        order[j] = j;
    }
    for (int j = 1; j < n; j++) { /* insertion sort, descending, stable */
        int o = order[j], k = j;
        while (k > 0 && norm2[order[k - 1]] < norm2[o]) {
            order[k] = order[k - 1];
            k--;
        }
        order[k] = o;
    }
    for (int r = 0; r < n; r++) memcpy(Vt + r * n, V[order[r]], (size_t)n * sizeof(double));
    for (int r = 0; r < m; r++) {
        double s = sqrt(norm2[order[r]]);
        sigma[r] = s;
        for (int i = 0; i < m; i++) U[i * m + r] = s > 0.0 ? G[order[r]][i] / s : 0.0;
    }
    return isfinite(sigma[0]) ? 0 : -1;
}

/* The SVD-form solve of drrac_gym.control.laws.combine for one arm: q_dd (n) from the SVD,
 * a* (m), rho and w (n, or NULL for RAC and DARAC). */
static void law_combine(const double *U, const double *sigma, const double *Vt, int m, int n,
                        const double *a, double rho, const double *w, double *qdd) {
    double c[LAW_MAXN], r[LAW_MAXN];
    double rho2 = rho * rho, tol = DBL_EPSILON * (double)n * sigma[0];
    for (int i = 0; i < m; i++) {
        double ua = 0.0, g, h;
        for (int k = 0; k < m; k++) ua += U[k * m + i] * a[k];
        if (rho2 == 0.0) { /* the rho -> 0+ limit: Moore-Penrose gains, h = 1 where they are 0 */
            g = sigma[i] > tol ? 1.0 / sigma[i] : 0.0;
            h = g == 0.0;
        } else {
            double d = sigma[i] * sigma[i] + rho2;
            g = sigma[i] / d;
            h = rho2 / d;
        }
        c[i] = ua * g;
        r[i] = h;
    }
    int rows = m;
    if (w) {
        for (int i = 0; i < n; i++) {
            double vw = 0.0;
            for (int k = 0; k < n; k++) vw += Vt[i * n + k] * w[k];
            c[i] = i < m ? c[i] - r[i] * vw : -vw;
        }
        rows = n;
    }
    for (int j = 0; j < n; j++) {
        double s = 0.0;
        for (int i = 0; i < rows; i++) s += c[i] * Vt[i * n + j];
        qdd[j] = s;
    }
}

/* e_o = f(theta) u of drrac_gym.control.command.orientation_error: q_e = q_d (x) q_c*, made a
 * unit quaternion with w >= 0. */
static void law_orientation_error(const double *qd, const double *qc, int form, double *e) {
    double w1 = qd[0], x1 = qd[1], y1 = qd[2], z1 = qd[3];
    double w2 = qc[0], x2 = -qc[1], y2 = -qc[2], z2 = -qc[3];
    double q[4] = {w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                   w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2};
    double norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (q[0] < 0.0) norm = -norm;
    for (int k = 0; k < 4; k++) q[k] /= norm;
    double scale = 1.0, w = q[0];
    if (form == FORM_SIN) {
        scale = 2.0 * w;
    } else if (form == FORM_TAN_HALF) {
        scale = 1.0 / (w > DBL_MIN ? w : DBL_MIN);
    } else if (form == FORM_THETA) {
        double s = sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        scale = s < 1e-8 ? 2.0 / w : 2.0 * atan2(s, w) / s;
    }
    for (int k = 0; k < 3; k++) e[k] = scale * q[k + 1];
}

#endif
