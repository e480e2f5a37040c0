/*
 * An env step's control ticks for N arms in C, law included, with the GIL released: `run`.
 *
 * For each running arm, `ticks` times: the law's q_dd* (_law.h, from the measurement), the
 * failure checks, the tick's record, then `nsub` physics steps under the computed torque
 *     mj_mulM(m, d, ctrl, qdd);  ctrl += qfrc_bias;      (tau = M(q) qdd* + f, eqs. 3-5)
 *     mj_step2(m, d);  mj_step1(m, d);
 * recomputed at every step ("physics" hold) or only at the first ("control"), and the
 * measurement the next tick reads: mj_jacSite and mj_jacDot of the site, its position and
 * (mju_mat2Quat) orientation, time, qpos, qvel, the dofs with an active joint-limit constraint,
 * and the count of MuJoCo's instability warnings. The reference in Python is
 * drrac_gym.control.tick_loop.TickLoop's NumPy path (the same MuJoCo calls in the same order).
 *
 * The controller's settings come as one struct, spec_t, whose layout Python mirrors
 * (drrac_gym.control.spec.CSpec) and checks against `tables()` at import, with the law,
 * schedule and orientation-form names in enum order.
 *
 * Arms are split into contiguous chunks over `nthreads` threads of a pool (_pool.h); each arm has
 * its own mjData, and the mjModels are only read, so the arms never touch each other's memory.
 *
 * The structs come from the MuJoCo headers this was compiled against (drrac_gym.control.kernel
 * uses the kernel only when that version is the loaded library's); the MuJoCo functions come as
 * addresses from the libmujoco that the mujoco package has loaded, so nothing is linked.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <mujoco/mujoco.h>

#include "_law.h"
#include "_torque.h"
#include "_pool.h"

typedef void (*step_fn)(const mjModel *m, mjData *d);
typedef void (*mulm_fn)(const mjModel *m, const mjData *d, mjtNum *res, const mjtNum *vec);
typedef void (*jac_site_fn)(const mjModel *m, const mjData *d, mjtNum *jacp, mjtNum *jacr,
                            int site);
typedef void (*jac_dot_fn)(const mjModel *m, const mjData *d, mjtNum *jacp, mjtNum *jacr,
                           const mjtNum point[3], int body);
typedef void (*mat2quat_fn)(mjtNum quat[4], const mjtNum mat[9]);
typedef void (*solvem_fn)(const mjModel *m, mjData *d, mjtNum *x, const mjtNum *y, int n);

static step_fn step1 = NULL;
static step_fn step2 = NULL;
static mulm_fn mul_m = NULL;
static jac_site_fn jac_site = NULL;
static jac_dot_fn jac_dot = NULL;
static mat2quat_fn mat2quat = NULL;
static solvem_fn solve_m = NULL;

static PyObject *bind(PyObject *self, PyObject *args) {
    unsigned long long a[7];
    if (!PyArg_ParseTuple(args, "KKKKKKK", &a[0], &a[1], &a[2], &a[3], &a[4], &a[5], &a[6]))
        return NULL;
    for (int i = 0; i < 7; i++) {
        if (!a[i]) {
            PyErr_SetString(PyExc_ValueError, "bind: null function address");
            return NULL;
        }
    }
    step1 = (step_fn)(uintptr_t)a[0];
    step2 = (step_fn)(uintptr_t)a[1];
    mul_m = (mulm_fn)(uintptr_t)a[2];
    jac_site = (jac_site_fn)(uintptr_t)a[3];
    jac_dot = (jac_dot_fn)(uintptr_t)a[4];
    mat2quat = (mat2quat_fn)(uintptr_t)a[5];
    solve_m = (solvem_fn)(uintptr_t)a[6];
    Py_RETURN_NONE;
}

/* One tick's torque handling for one arm (_torque.h): the mode, the limits (NULL: none), the
 * qp's least-squares rows A (rows x nv) and b of the tick and its active set (warm start in,
 * result out), and what the tick's first physics step did: scale s, active joints, fallback. */
typedef struct {
    int mode, qp, max_iter, rows;
    const double *limit;
    double A[QP_ROWS * LAW_MAXN], b[QP_ROWS];
    int8_t *active;
    double scale;
    int32_t nactive;
    uint8_t fallback;
} torque_t;

/* tau into d->ctrl: M(q) qdd + f made to fit the limits (drrac_gym.control.arm_batch's
 * _apply_torque, step for step); the step's scale, active joints and fallback into *t. */
static void apply_torque(const mjModel *m, mjData *d, const double *qdd, torque_t *t) {
    int nv = m->nv;
    double a[LAW_MAXN];
    mul_m(m, d, d->ctrl, qdd);
    if (!t->limit || t->mode == TORQUE_CLIP) {
        for (int j = 0; j < nv; j++) d->ctrl[j] += d->qfrc_bias[j];
        return;
    }
    const double *h = d->qfrc_bias, *limit = t->limit;
    int over = 0, solved = 0, infeasible = 0;
    memcpy(a, d->ctrl, (size_t)nv * sizeof(double));
    for (int j = 0; j < nv; j++) {
        d->ctrl[j] += h[j];
        over |= fabs(d->ctrl[j]) > limit[j];
        infeasible |= fabs(h[j]) > limit[j];
    }
    t->scale = 1.0, t->nactive = 0, t->fallback = 0;
    if (!over) return;
    if (t->qp && !infeasible) {
        double Minv[LAW_MAXN * LAW_MAXN], eye[LAW_MAXN * LAW_MAXN], H[LAW_MAXN * LAW_MAXN];
        double g[LAW_MAXN], x[LAW_MAXN];
        int8_t active[LAW_MAXN];
        memset(eye, 0, sizeof eye);
        for (int j = 0; j < nv; j++) eye[j * nv + j] = 1.0;
        solve_m(m, d, Minv, eye, nv);
        qp_problem(Minv, h, t->A, t->b, t->rows, nv, H, g);
        memcpy(active, t->active, (size_t)nv);
        solved = box_qp(H, g, limit, nv, active, t->max_iter, x) > 0;
        t->fallback = !solved;
        if (solved) {
            memcpy(d->ctrl, x, (size_t)nv * sizeof(double));
            memcpy(t->active, active, (size_t)nv);
            for (int j = 0; j < nv; j++) t->nactive += active[j] != 0;
        }
    }
    if (!solved) {
        double s = torque_scale(a, h, limit, nv);
        if (s < 0.0) {
            t->fallback = 1;
            for (int j = 0; j < nv; j++) d->ctrl[j] = clamp(a[j] + h[j], limit[j]);
        } else {
            t->scale = s;
            for (int j = 0; j < nv; j++) d->ctrl[j] = clamp(h[j] + s * a[j], limit[j]);
        }
    }
}

/* One arm's tick of physics: nsub x (mj_step2, mj_step1) under the torque of apply_torque,
 * recomputed at every step or held from the first; the first step's tau goes to `torque` (nv),
 * and its handling stays in *t. */
static void arm_physics(const mjModel *m, mjData *d, const double *qdd, double *torque, long nsub,
                        int recompute, torque_t *t) {
    double scale = 1.0;
    int32_t nactive = 0;
    uint8_t fallback = 0;
    for (long s = 0; s < nsub; s++) {
        if (s == 0 || recompute) {
            apply_torque(m, d, qdd, t);
            if (s == 0) {
                memcpy(torque, d->ctrl, (size_t)m->nv * sizeof(double));
                scale = t->scale, nactive = t->nactive, fallback = t->fallback;
            }
        }
        step2(m, d);
        step1(m, d);
    }
    t->scale = scale, t->nactive = nactive, t->fallback = fallback;
}

/* One arm's measurement: its rows of the buffer (jj, xpos, xquat, time, qpos, qvel, limit,
 * unstable), each pointer at the arm's row. */
typedef struct {
    double *jj, *xpos, *xquat, *time, *qpos, *qvel;
    uint8_t *limit;
    int32_t *unstable;
} rows_t;

static void arm_measure(const mjModel *m, mjData *d, int site, int body, int rotation,
                        const rows_t *r) {
    int nv = m->nv, rows = rotation ? 6 : 3;
    double *jj = r->jj;
    const double *point = d->site_xpos + 3 * site;
    jac_site(m, d, jj, rotation ? jj + 3 * nv : NULL, site);
    jac_dot(m, d, jj + rows * nv, rotation ? jj + (rows + 3) * nv : NULL, point, body);
    memcpy(r->xpos, point, 3 * sizeof(double));
    if (rotation) mat2quat(r->xquat, d->site_xmat + 9 * site);
    *r->time = d->time;
    memcpy(r->qpos, d->qpos, (size_t)m->nq * sizeof(double));
    memcpy(r->qvel, d->qvel, (size_t)nv * sizeof(double));
    memset(r->limit, 0, (size_t)nv);
    for (int k = 0; k < d->nefc; k++) {
        if (d->efc_type[k] == mjCNSTR_LIMIT_JOINT) r->limit[m->jnt_dofadr[d->efc_id[k]]] = 1;
    }
    int32_t bad = 0;
    for (int k = mjWARN_BADQPOS; k <= mjWARN_BADCTRL; k++) bad += d->warning[k].number;
    *r->unstable = bad;
}

/* The measurement buffer (N rows each): jj (N, 2 rows, nv) = [J_p; J_r; Jdot_p; Jdot_r], xpos (N, 3),
 * xquat (N, 4, rotation tasks only), time (N,), qpos (N, nq), qvel (N, nv), limit (N, nv),
 * unstable (N,), and sigma (N, m): the task Jacobian's singular values at the step's end. */
typedef struct {
    double *jj, *xpos, *xquat, *time, *qpos, *qvel;
    uint8_t *limit;
    int32_t *unstable;
    double *sigma;
    int rows, nv, nq;
} buffer_t;

static rows_t arm_rows(const buffer_t *w, Py_ssize_t i) {
    rows_t r = {w->jj + i * 2 * w->rows * w->nv, w->xpos + 3 * i, w->xquat + 4 * i, w->time + i,
                w->qpos + i * w->nq, w->qvel + i * w->nv, w->limit + i * w->nv, w->unstable + i};
    return r;
}

/* `fn` called with `nargs` arguments where it takes `want`, after bind(): 0, or -1 with the
 * Python error set. */
static int check_call(const char *fn, Py_ssize_t nargs, Py_ssize_t want) {
    if (nargs != want) {
        PyErr_Format(PyExc_TypeError, "%s takes %zd arguments", fn, want);
        return -1;
    }
    if (!step1) {
        PyErr_Format(PyExc_RuntimeError, "%s: bind() the MuJoCo functions first", fn);
        return -1;
    }
    return 0;
}

/* args[k] as C-contiguous buffers b[k] of count[k] items of size[k] bytes, for first <= k < last
 * (writable from k = writable_from on). *held counts the buffers taken, for their release. */
static int get_buffers(const char *fn, PyObject *const *args, Py_buffer *b, int first, int last,
                       const Py_ssize_t *count, const Py_ssize_t *size, int writable_from,
                       const char *const *names, int *held) {
    for (int k = first; k < last; k++) {
        int flags = PyBUF_C_CONTIGUOUS | (k >= writable_from ? PyBUF_WRITABLE : 0);
        if (PyObject_GetBuffer(args[k], &b[k], flags) < 0) return -1;
        *held = k + 1;
        if (b[k].itemsize != size[k] || b[k].len != count[k] * size[k]) {
            PyErr_Format(PyExc_ValueError, "%s: %s must hold %zd contiguous items of %zd bytes",
                         fn, names[k], count[k], size[k]);
            return -1;
        }
    }
    return 0;
}

/* Every arm has a model and a data, the first arm's nq and nv, and the site and its body. */
static int check_arms(const char *fn, mjModel *const *mp, mjData *const *dp, Py_ssize_t n,
                      long site, long body) {
    for (Py_ssize_t i = 0; i < n; i++) {
        if (!mp[i] || !dp[i] || mp[i]->nv != mp[0]->nv || mp[i]->nq != mp[0]->nq || site < 0
            || site >= mp[i]->nsite || body < 0 || body >= mp[i]->nbody) {
            PyErr_Format(PyExc_ValueError, "%s: every arm needs the same nq, nv and the site", fn);
            return -1;
        }
    }
    return 0;
}

/* over_arms without the GIL: 0, or -1 with the Python error set. */
static int run_over_arms(const char *fn, arm_fn f, const void *ctx, Py_ssize_t n, long nthreads) {
    int failed;
    Py_BEGIN_ALLOW_THREADS
    failed = over_arms(f, ctx, n, nthreads);
    Py_END_ALLOW_THREADS
    if (failed) PyErr_Format(PyExc_RuntimeError, "%s: a worker thread could not be joined", fn);
    return failed;
}

/* ---------------------------------------------------------------- a whole step's ticks */

/* The controller's settings for one call (drrac_gym.control.spec.CSpec mirrors it field by field):
 * law, damping (enum rows of _law.h), form (FORM_NONE for a position task), rotation (the site's
 * rotation is measured), m task rows, nd driven joints of nv, p position rows, speed_limited, the
 * site and its body, nsub physics steps per tick, recompute (torque hold "physics"), ticks per
 * call; task_rows (m), driven (nd), held (nv - nd), axes (p); the damping parameters, dt [s],
 * Wampler-Leifer's C [1/s], max_speed [m/s], hold_kp [1/s^2], hold_kd [1/s], the base position
 * (3) [m], the failure speed squared [(rad/s)^2], the gains kp (m) [1/s^2], kd (m) [1/s]; the
 * torque mode (_torque.h), whether the motors are limited, their limits (nv) [N m], and the qp's
 * iteration bound. */
typedef struct {
    int32_t law, damping, form, rotation, m, nd, nv, p, speed_limited, site, body, nsub,
        recompute, ticks, torque_mode, limited, qp_max_iter;
    int32_t task_rows[LAW_MAXM], driven[LAW_MAXN], held[LAW_MAXN], axes[3];
    double dparam[3], dt, c, max_speed, hold_kp, hold_kd, base[3], fail2;
    double kp[LAW_MAXM], kd[LAW_MAXM], limit[LAW_MAXN];
} spec_t;

typedef struct {
    mjModel **models;
    mjData **datas;
    const spec_t *spec;
    law_t law;
    int sd, nq, rows;
    const uint8_t *running;
    const double *targets, *q_hold; /* (N, sd), (N, nv) */
    buffer_t meas;
    /* records (N, ticks, ...): time, x (sd), qpos (nq), qvel (nv), sigma (m), vt (nd, nd),
     * qacc (nv), rho, torque (nv), limit (nv), valid */
    double *r_time, *r_x, *r_qpos, *r_qvel, *r_sigma, *r_vt, *r_qacc, *r_rho, *r_torque;
    uint8_t *r_limit, *r_valid, *failed;
    /* the torque handling: per tick (N, ticks) scale, active joints, fallback; the qp's active
     * sets (N, nv), its warm start */
    double *r_scale;
    int32_t *r_active;
    uint8_t *r_fallback;
    int8_t *active_set;
} loop_t;

/* The task Jacobian J (m x nd, row-major) over the driven joints, from a measurement. */
static void task_jacobian(const spec_t *S, const rows_t *r, double *J) {
    for (int k = 0; k < S->m; k++) {
        const double *jrow = r->jj + S->task_rows[k] * S->nv;
        for (int c = 0; c < S->nd; c++) J[k * S->nd + c] = jrow[S->driven[c]];
    }
}

/* One arm's command for the tick: task state x (sd), q_dd (nv), and the law's sigma (m),
 * Vt (nd x nd) and rho. Returns 0, or -1 if the law failed (non-finite J or no convergence). */
static int arm_command(const loop_t *L, const rows_t *r, const double *target, const double *q_hold,
                       double *x, double *qdd, double *sigma, double *Vt, double *rho,
                       torque_t *t) {
    const spec_t *S = L->spec;
    int m = S->m, nd = S->nd, nv = S->nv, p = S->p, rows = L->rows;
    double e[LAW_MAXM], a[LAW_MAXM], J[LAW_MAXM * LAW_MAXN], U[LAW_MAXM * LAW_MAXM];
    double qd[LAW_MAXN], w[LAW_MAXN], out[LAW_MAXN];
    for (int k = 0; k < p; k++) x[k] = r->xpos[S->axes[k]] - S->base[S->axes[k]];
    if (S->rotation) {
        double sign = r->xquat[0] < 0.0 ? -1.0 : 1.0;
        for (int k = 0; k < 4; k++) x[3 + k] = sign * r->xquat[k];
    }
    for (int k = 0; k < p; k++) e[k] = target[k] - x[k];
    if (S->form != FORM_NONE) law_orientation_error(target + 3, x + 3, S->form, e + 3);
    for (int k = 0; k < m; k++) a[k] = S->kp[k] * e[k];
    if (S->speed_limited) { /* eqs. 37-38 on the position rows */
        double s2 = 0.0;
        for (int k = 0; k < p; k++) {
            double u = a[k] / S->kd[k];
            s2 += u * u;
        }
        double speed = sqrt(s2);
        if (speed > S->max_speed) {
            double scale = S->max_speed / speed;
            for (int k = 0; k < p; k++) a[k] *= scale;
        }
    }
    for (int k = 0; k < m; k++) {
        const double *jrow = r->jj + S->task_rows[k] * nv;
        const double *drow = r->jj + (S->task_rows[k] + rows) * nv;
        double xdot = 0.0, jdq = 0.0;
        for (int j = 0; j < nv; j++) {
            xdot += jrow[j] * r->qvel[j];
            jdq += drow[j] * r->qvel[j];
        }
        a[k] = a[k] - S->kd[k] * xdot - jdq;
    }
    task_jacobian(S, r, J);
    for (int c = 0; c < nd; c++) qd[c] = r->qvel[S->driven[c]];
    if (law_svd(J, m, nd, sigma, U, Vt) != 0) return -1;
    *rho = law_rho(&L->law, sigma[m - 1]);
    law_rate_fn rate = LAWS[L->law.law].rate;
    if (rate) rate(&L->law, qd, nd, w);
    law_combine(U, sigma, Vt, m, nd, a, *rho, rate ? w : NULL, out);
    for (int c = 0; c < nd; c++) qdd[S->driven[c]] = out[c];
    for (int h = 0; h < nv - nd; h++) {
        int j = S->held[h];
        qdd[j] = S->hold_kp * (q_hold[j] - r->qpos[j]) - S->hold_kd * r->qvel[j];
    }
    if (t->qp) { /* A = [J S_d; rho S_d; S_h], b = [a*; -rho w; qdd_h*] (arm_batch._qp_rows) */
        double rq = *rho > QP_MIN_RHO ? *rho : QP_MIN_RHO;
        memset(t->A, 0, (size_t)t->rows * nv * sizeof(double));
        for (int k = 0; k < m; k++) {
            for (int c = 0; c < nd; c++) t->A[k * nv + S->driven[c]] = J[k * nd + c];
            t->b[k] = a[k];
        }
        for (int c = 0; c < nd; c++) {
            t->A[(m + c) * nv + S->driven[c]] = rq;
            t->b[m + c] = rate ? -rq * w[c] : 0.0;
        }
        for (int h = 0; h < nv - nd; h++) {
            t->A[(m + nd + h) * nv + S->held[h]] = 1.0;
            t->b[m + nd + h] = qdd[S->held[h]];
        }
    }
    return 0;
}

static double norm2(const double *u, int n) {
    double s = 0.0;
    for (int j = 0; j < n; j++) s += u[j] * u[j];
    return s;
}

/* Arm i's step: measure, then up to `ticks` ticks (command, checks, record, physics); stops at
 * a failure (law, speed, or one of MuJoCo's instability warnings) with failed[i] set. */
static void loop_arm(const void *ctx, Py_ssize_t i) {
    const loop_t *L = (const loop_t *)ctx;
    const spec_t *S = L->spec;
    const mjModel *mod = L->models[i];
    mjData *d = L->datas[i];
    int nv = S->nv, nq = L->nq, m = S->m, nd = S->nd, sd = L->sd, T = S->ticks;
    rows_t r = arm_rows(&L->meas, i);
    arm_measure(mod, d, S->site, S->body, S->rotation, &r);
    int32_t bad0 = *r.unstable;
    L->failed[i] = 0;
    if (!L->running[i]) return;
    const double *target = L->targets + i * sd, *q_hold = L->q_hold + i * nv;
    double next[LAW_MAXN];
    torque_t t;
    t.mode = S->torque_mode, t.max_iter = S->qp_max_iter, t.rows = m + nv;
    t.limit = S->limited ? S->limit : NULL;
    t.qp = t.limit && S->torque_mode == TORQUE_QP && LAWS[S->law].damped;
    t.active = L->active_set + i * nv;
    t.scale = 1.0, t.nactive = 0, t.fallback = 0;
    for (int k = 0; k < T; k++) {
        Py_ssize_t row = i * T + k;
        double *x = L->r_x + row * sd, *qdd = L->r_qacc + row * nv;
        int bad = arm_command(L, &r, target, q_hold, x, qdd, L->r_sigma + row * m,
                              L->r_vt + row * nd * nd, L->r_rho + row, &t);
        if (!bad) {
            for (int j = 0; j < nv; j++) next[j] = r.qvel[j] + L->law.dt * qdd[j];
            bad = !(norm2(next, nv) < S->fail2);
        }
        if (bad) {
            L->failed[i] = 1;
            return;
        }
        L->r_time[row] = *r.time;
        memcpy(L->r_qpos + row * nq, r.qpos, (size_t)nq * sizeof(double));
        memcpy(L->r_qvel + row * nv, r.qvel, (size_t)nv * sizeof(double));
        memcpy(L->r_limit + row * nv, r.limit, (size_t)nv);
        arm_physics(mod, d, qdd, L->r_torque + row * nv, S->nsub, S->recompute, &t);
        L->r_scale[row] = t.scale, L->r_active[row] = t.nactive, L->r_fallback[row] = t.fallback;
        arm_measure(mod, d, S->site, S->body, S->rotation, &r);
        if (!(norm2(r.qvel, nv) < S->fail2) || *r.unstable != bad0) {
            L->failed[i] = 1;
            return;
        }
        L->r_valid[row] = 1;
    }
    /* sigma of the state the step ends in, for the observation (a J that has none fails) */
    double J[LAW_MAXM * LAW_MAXN], U[LAW_MAXM * LAW_MAXM], Vt[LAW_MAXN * LAW_MAXN];
    task_jacobian(S, &r, J);
    if (law_svd(J, m, nd, L->meas.sigma + i * m, U, Vt) != 0) L->failed[i] = 1;
}

/* A spec that the kernel can run for arms of nv joints: 0, or -1 with the Python error set. */
static int check_spec(const spec_t *S, int nv) {
    int ok = S->law >= 0 && S->law < LAW_COUNT && S->damping >= 0 && S->damping < DAMPING_COUNT
        && S->form >= FORM_NONE && S->form < FORM_COUNT && S->m >= 1 && S->m <= LAW_MAXM
        && S->nd >= S->m && S->nd <= nv && S->nv == nv && nv <= LAW_MAXN && S->p >= 1
        && S->p <= 3 && S->ticks >= 1 && S->nsub >= 1 && (S->form == FORM_NONE) == !S->rotation
        && S->torque_mode >= 0 && S->torque_mode < TORQUE_COUNT && S->qp_max_iter >= 1;
    for (int k = 0; ok && k < S->m; k++) ok = S->task_rows[k] >= 0 && S->task_rows[k] < 6;
    for (int k = 0; ok && k < S->nd; k++) ok = S->driven[k] >= 0 && S->driven[k] < nv;
    for (int k = 0; ok && k < nv - S->nd; k++) ok = S->held[k] >= 0 && S->held[k] < nv;
    for (int k = 0; ok && k < S->p; k++) ok = S->axes[k] >= 0 && S->axes[k] < 3;
    if (!ok) PyErr_SetString(PyExc_ValueError, "run: spec does not fit this arm or the kernel");
    return ok ? 0 : -1;
}

#define NRUN 31
/* run(spec, models, datas, running, targets, q_hold, jj, xpos, xquat, time, qpos, qvel, limit,
 *     unstable, sigma, active_set, r_time, r_x, r_qpos, r_qvel, r_sigma, r_vt, r_qacc, r_rho, r_torque, r_limit,
 *     r_valid, r_scale, r_active, r_fallback, failed, nthreads): a step's ticks of N arms (see loop_t); spec: a spec_t's bytes;
 * models, datas: uint64 (N,) addresses of each arm's mjModel and mjData (same nq, nv). */
static PyObject *run(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (check_call("run", nargs, NRUN + 1) < 0) return NULL;
    long nthreads = PyLong_AsLong(args[NRUN]);
    if (PyErr_Occurred()) return NULL;
    Py_buffer b[NRUN];
    int held = 0;
    PyObject *result = NULL;
    loop_t L;
    memset(&L, 0, sizeof L);
    if (PyObject_GetBuffer(args[0], &b[0], PyBUF_C_CONTIGUOUS) < 0) return NULL;
    held = 1;
    if (PyObject_GetBuffer(args[1], &b[1], PyBUF_C_CONTIGUOUS) < 0) goto done;
    held = 2;
    Py_ssize_t n = b[1].len / (Py_ssize_t)sizeof(uint64_t);
    mjModel *const *mp = (mjModel *const *)b[1].buf;
    if (b[0].len != (Py_ssize_t)sizeof(spec_t) || b[1].itemsize != 8 || n < 1 || nthreads < 1
        || !mp[0]) {
        PyErr_SetString(PyExc_ValueError, "run: bad spec size, arm count or threads");
        goto done;
    }
    const spec_t *S = (const spec_t *)b[0].buf;
    int nv = (int)mp[0]->nv, nq = (int)mp[0]->nq, m = S->m, nd = S->nd, T = S->ticks;
    if (check_spec(S, nv) < 0) goto done;
    int rows = S->rotation ? 6 : 3, sd = S->rotation ? 7 : S->p;
    const Py_ssize_t count[NRUN] = {0, n, n, n, n * sd, n * nv, n * 2 * rows * nv, n * 3, n * 4,
        n, n * nq, n * nv, n * nv, n, n * m, n * nv, n * T, n * T * sd, n * T * nq, n * T * nv,
        n * T * m, n * T * nd * nd, n * T * nv, n * T, n * T * nv, n * T * nv, n * T, n * T,
        n * T, n * T, n};
    const Py_ssize_t size[NRUN] = {1, 8, 8, 1, 8, 8, 8, 8, 8, 8, 8, 8, 1, 4, 8, 1, 8, 8, 8, 8, 8,
                                   8, 8, 8, 8, 1, 1, 8, 4, 1, 1};
    const char *names[NRUN] = {"spec", "models", "datas", "running", "targets", "q_hold", "jj",
        "xpos", "xquat", "time", "qpos", "qvel", "limit", "unstable", "sigma", "active_set",
        "r_time", "r_x", "r_qpos", "r_qvel", "r_sigma", "r_vt", "r_qacc", "r_rho", "r_torque",
        "r_limit", "r_valid", "r_scale", "r_active", "r_fallback", "failed"};
    if (get_buffers("run", args, b, 2, NRUN, count, size, 6, names, &held) < 0) goto done;
    mjData *const *dp = (mjData *const *)b[2].buf;
    if (check_arms("run", mp, dp, n, S->site, S->body) < 0) goto done;
    L.models = (mjModel **)mp;
    L.datas = (mjData **)dp;
    L.spec = S;
    law_t law = {S->law, S->damping, {S->dparam[0], S->dparam[1], S->dparam[2]}, S->dt, S->c};
    L.law = law;
    L.sd = sd, L.nq = nq, L.rows = rows;
    L.running = b[3].buf, L.targets = b[4].buf, L.q_hold = b[5].buf;
    buffer_t meas = {b[6].buf, b[7].buf, b[8].buf, b[9].buf, b[10].buf, b[11].buf, b[12].buf,
                     b[13].buf, b[14].buf, rows, nv, nq};
    L.meas = meas;
    L.active_set = b[15].buf;
    L.r_time = b[16].buf, L.r_x = b[17].buf, L.r_qpos = b[18].buf, L.r_qvel = b[19].buf;
    L.r_sigma = b[20].buf, L.r_vt = b[21].buf, L.r_qacc = b[22].buf, L.r_rho = b[23].buf;
    L.r_torque = b[24].buf, L.r_limit = b[25].buf, L.r_valid = b[26].buf;
    L.r_scale = b[27].buf, L.r_active = b[28].buf, L.r_fallback = b[29].buf, L.failed = b[30].buf;
    if (run_over_arms("run", loop_arm, &L, n, nthreads) < 0) goto done;
    result = Py_None;
    Py_INCREF(result);
done:
    for (int k = 0; k < held; k++) PyBuffer_Release(&b[k]);
    return result;
}

/* A tuple of C strings as Python str. */
static PyObject *names_tuple(const char *const *names, int n) {
    PyObject *t = PyTuple_New(n);
    for (int k = 0; t && k < n; k++) {
        PyObject *s = PyUnicode_FromString(names[k]);
        if (!s) {
            Py_DECREF(t);
            return NULL;
        }
        PyTuple_SET_ITEM(t, k, s);
    }
    return t;
}

#define SPEC_FIELD(f) {#f, offsetof(spec_t, f), sizeof(((spec_t *)0)->f)},
static PyObject *tables(PyObject *self, PyObject *unused) {
    static const struct { const char *name; size_t offset, size; } fields[] = {
        SPEC_FIELD(law) SPEC_FIELD(damping) SPEC_FIELD(form) SPEC_FIELD(rotation) SPEC_FIELD(m)
        SPEC_FIELD(nd) SPEC_FIELD(nv) SPEC_FIELD(p) SPEC_FIELD(speed_limited) SPEC_FIELD(site)
        SPEC_FIELD(body) SPEC_FIELD(nsub) SPEC_FIELD(recompute) SPEC_FIELD(ticks)
        SPEC_FIELD(torque_mode) SPEC_FIELD(limited) SPEC_FIELD(qp_max_iter) SPEC_FIELD(task_rows) SPEC_FIELD(driven) SPEC_FIELD(held) SPEC_FIELD(axes)
        SPEC_FIELD(dparam) SPEC_FIELD(dt) SPEC_FIELD(c) SPEC_FIELD(max_speed) SPEC_FIELD(hold_kp)
        SPEC_FIELD(hold_kd) SPEC_FIELD(base) SPEC_FIELD(fail2) SPEC_FIELD(kp) SPEC_FIELD(kd)
        SPEC_FIELD(limit)};
    int nf = (int)(sizeof fields / sizeof fields[0]);
    const char *laws[LAW_COUNT];
    for (int k = 0; k < LAW_COUNT; k++) laws[k] = LAWS[k].name;
    PyObject *layout = PyTuple_New(nf);
    for (int k = 0; layout && k < nf; k++) {
        PyObject *row = Py_BuildValue("(snn)", fields[k].name, (Py_ssize_t)fields[k].offset,
                                      (Py_ssize_t)fields[k].size);
        if (!row) {
            Py_CLEAR(layout);
            break;
        }
        PyTuple_SET_ITEM(layout, k, row);
    }
    PyObject *l = names_tuple(laws, LAW_COUNT), *d = names_tuple(DAMPINGS, DAMPING_COUNT);
    PyObject *f = names_tuple(FORMS, FORM_COUNT), *out = NULL;
    PyObject *tm = names_tuple(TORQUE_MODES, TORQUE_COUNT);
    if (layout && l && d && f && tm) {
        out = Py_BuildValue("{sOsOsOsOsOsnsisi}", "laws", l, "dampings", d, "forms", f,
                            "torque_modes", tm, "spec", layout, "spec_size",
                            (Py_ssize_t)sizeof(spec_t), "max_joints", LAW_MAXN, "max_rows",
                            LAW_MAXM);
    }
    Py_XDECREF(tm);
    Py_XDECREF(layout);
    Py_XDECREF(l);
    Py_XDECREF(d);
    Py_XDECREF(f);
    return out;
}

static PyObject *header_version(PyObject *self, PyObject *unused) {
    return PyLong_FromLong(mjVERSION_HEADER);
}

static PyMethodDef methods[] = {
    {"bind", bind, METH_VARARGS,
     "bind(mj_step1, mj_step2, mj_mulM, mj_jacSite, mj_jacDot, mju_mat2Quat, mj_solveM): the "
     "functions' addresses."},
    {"run", (PyCFunction)(void (*)(void))run, METH_FASTCALL,
     "run(spec, models, datas, running, targets, q_hold, jj, xpos, xquat, time, qpos, qvel, "
     "limit, unstable, sigma, active_set, r_time, r_x, r_qpos, r_qvel, r_sigma, r_vt, r_qacc, "
     "r_rho, r_torque, r_limit, r_valid, r_scale, r_active, r_fallback, failed, nthreads): a "
     "step's control ticks of N arms, law included."},
    {"tables", tables, METH_NOARGS,
     "The law, damping and orientation-form names in enum order, spec_t's fields (name, offset, "
     "size) and size, and the largest joint and task-row counts."},
    {"header_version", header_version, METH_NOARGS,
     "The mjVERSION_HEADER this extension was compiled against."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_tick",
    "A control tick's physics and measurement for N arms, in C.", -1, methods,
};

PyMODINIT_FUNC PyInit__tick(void) {
    if (pthread_atfork(NULL, NULL, pool_after_fork_child) != 0) {
        PyErr_SetString(PyExc_RuntimeError, "_tick: pthread_atfork failed");
        return NULL;
    }
    return PyModule_Create(&module);
}
