/*
 * The computed torque made to fit the motors' limits |tau_i| <= L_i, in C: the modes of
 * drrac_gym.control.torque (the NumPy reference; its module docstring has the equations).
 * "clip" leaves tau to MuJoCo's ctrlrange clamp; "scale" takes tau = h + s M qdd with the largest
 * s in [0, 1] that fits; "qp" minimises the law's least-squares cost over the torque box by a
 * primal active-set method, warm-started from the previous tick's active set, and falls back to
 * "scale" at its iteration bound. Where h alone exceeds a limit the torque is clipped.
 */
#ifndef DRRAC_TORQUE_H
#define DRRAC_TORQUE_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "_law.h"

#define TORQUE_TABLE(X) X(TORQUE_CLIP, "clip") X(TORQUE_SCALE, "scale") X(TORQUE_QP, "qp")
enum { TORQUE_TABLE(NAME_ENUM) TORQUE_COUNT };
static const char *const TORQUE_MODES[] = {TORQUE_TABLE(NAME_ROW)};
#define QP_ROWS (LAW_MAXM + LAW_MAXN)
#define QP_MIN_RHO 1e-8

/* v clamped to [-limit, limit] (h + s a lands on a limit up to an ulp). */
static double clamp(double v, double limit) { return v > limit ? limit : v < -limit ? -limit : v; }

/* The largest s in [0, 1] with |h + s a| <= limit (n); -1 when h alone exceeds a limit. */
static double torque_scale(const double *a, const double *h, const double *limit, int n) {
    double s = 1.0;
    for (int i = 0; i < n; i++) {
        if (fabs(h[i]) > limit[i]) return -1.0;
    }
    for (int i = 0; i < n; i++) {
        double bound;
        if (a[i] > 0.0) {
            bound = (limit[i] - h[i]) / a[i];
        } else if (a[i] < 0.0) {
            bound = (-limit[i] - h[i]) / a[i];
        } else {
            continue;
        }
        if (bound < s) s = bound;
    }
    return s > 0.0 ? s : 0.0;
}

/* x (k) = H[idx, idx]^-1 rhs by Cholesky (H: n x n row-major); 0, or -1 if not definite. */
static int chol_solve(const double *H, int n, const int *idx, int k, const double *rhs, double *x) {
    double L[LAW_MAXN][LAW_MAXN];
    for (int r = 0; r < k; r++) {
        for (int c = 0; c <= r; c++) {
            double v = H[idx[r] * n + idx[c]];
            for (int t = 0; t < c; t++) v -= L[r][t] * L[c][t];
            if (r == c) {
                if (!(v > 0.0)) return -1;
                L[r][r] = sqrt(v);
            } else {
                L[r][c] = v / L[c][c];
            }
        }
    }
    for (int r = 0; r < k; r++) {
        double v = rhs[r];
        for (int t = 0; t < r; t++) v -= L[r][t] * x[t];
        x[r] = v / L[r][r];
    }
    for (int r = k - 1; r >= 0; r--) {
        double v = x[r];
        for (int t = r + 1; t < k; t++) v -= L[t][r] * x[t];
        x[r] = v / L[r][r];
    }
    return 0;
}

/* min 1/2 x'Hx - g'x subject to -limit <= x <= limit (n): drrac_gym.control.torque.box_qp.
 * active (n): -1 / +1 at the lower / upper bound, 0 free, in (warm start) and out. Returns the
 * iterations taken, or -1 if not converged within max_iter (or H not definite). */
static int box_qp(const double *H, const double *g, const double *limit, int n, int8_t *active,
                  int max_iter, double *x) {
    int all[LAW_MAXN], idx[LAW_MAXN], fixed[LAW_MAXN], nf, nw;
    double rhs[LAW_MAXN], sol[LAW_MAXN], target[LAW_MAXN];
    for (int i = 0; i < n; i++) all[i] = i;
    if (chol_solve(H, n, all, n, g, x) < 0) return -1;
    double gmax = 0.0;
    for (int i = 0; i < n; i++) {
        if (x[i] > limit[i]) x[i] = limit[i];
        if (x[i] < -limit[i]) x[i] = -limit[i];
        if (active[i]) x[i] = active[i] * limit[i];
        if (fabs(g[i]) > gmax) gmax = fabs(g[i]);
    }
    for (int it = 1; it <= max_iter; it++) {
        nf = nw = 0;
        for (int i = 0; i < n; i++) {
            if (active[i]) fixed[nw++] = i; else idx[nf++] = i;
        }
        memcpy(target, x, (size_t)n * sizeof(double));
        if (nf) {
            for (int r = 0; r < nf; r++) {
                double v = g[idx[r]];
                for (int c = 0; c < nw; c++) v -= H[idx[r] * n + fixed[c]] * x[fixed[c]];
                rhs[r] = v;
            }
            if (chol_solve(H, n, idx, nf, rhs, sol) < 0) return -1;
            for (int r = 0; r < nf; r++) target[idx[r]] = sol[r];
        }
        double alpha = 1.0;
        int block = -1;
        for (int r = 0; r < nf; r++) {
            int i = idx[r];
            double step = target[i] - x[i];
            if (step == 0.0) continue;
            double bound = step > 0.0 ? limit[i] : -limit[i];
            double reach = (bound - x[i]) / step;
            if (reach < alpha) {
                alpha = reach;
                block = i;
            }
        }
        if (block >= 0) {
            double sign = target[block] - x[block] > 0.0 ? 1.0 : -1.0;
            for (int r = 0; r < nf; r++) {
                int i = idx[r];
                x[i] = clamp(x[i] + alpha * (target[i] - x[i]), limit[i]); /* ulps of the step */
            }
            x[block] = sign * limit[block];
            active[block] = (int8_t)sign;
            continue;
        }
        for (int r = 0; r < nf; r++) x[idx[r]] = clamp(target[idx[r]], limit[idx[r]]);
        int worst = -1;
        double low = -1e-12 * (1.0 + gmax);
        for (int c = 0; c < nw; c++) {
            int i = fixed[c];
            double grad = -g[i];
            for (int t = 0; t < n; t++) grad += H[i * n + t] * x[t];
            double multiplier = active[i] < 0 ? grad : -grad;
            if (multiplier < low) {
                low = multiplier;
                worst = i;
            }
        }
        if (worst < 0) return it;
        active[worst] = 0;
    }
    return -1;
}

/* H (n x n) and g (n) of ||A qdd - b||^2 with qdd = M^-1 (tau - h): G = A M^-1 (rows x n),
 * H = G'G, g = G'(b + G h) (drrac_gym.control.torque.qp_problem). */
static void qp_problem(const double *Minv, const double *h, const double *A, const double *b,
                       int rows, int n, double *H, double *g) {
    double G[QP_ROWS * LAW_MAXN], c[QP_ROWS];
    for (int r = 0; r < rows; r++) {
        for (int j = 0; j < n; j++) {
            double v = 0.0;
            for (int k = 0; k < n; k++) v += A[r * n + k] * Minv[k * n + j];
            G[r * n + j] = v;
        }
        double v = 0.0;
        for (int j = 0; j < n; j++) v += G[r * n + j] * h[j];
        c[r] = b[r] + v;
    }
    for (int i = 0; i < n; i++) {
        double v = 0.0;
        for (int r = 0; r < rows; r++) v += G[r * n + i] * c[r];
        g[i] = v;
        for (int j = 0; j < n; j++) {
            double s = 0.0;
            for (int r = 0; r < rows; r++) s += G[r * n + i] * G[r * n + j];
            H[i * n + j] = s;
        }
    }
}

#endif
