/*
 * A control tick's physics and measurement for N arms, in C, with the GIL released.
 *
 * For each arm i whose `physics[i]` is set, the same calls in the same order as the Python loop of
 * drrac_gym.control.ArmController.integrate (which stays the reference): for each physics step,
 *     mj_mulM(m, d, ctrl, qdd);  ctrl += qfrc_bias;      (tau = M(q) qdd* + f, eqs. 3-5)
 *     mj_step2(m, d);  mj_step1(m, d);
 * with the torque recomputed at every step ("physics" hold) or only at the first ("control").
 * Then, for every arm, the measurement the next tick's law reads (the same as
 * drrac_gym.control.arm_batch.BatchArmController._gather_arm in Python): mj_jacSite and mj_jacDot of the
 * site, the site's position and (mju_mat2Quat) orientation, time, qpos, qvel, which dofs have an active joint-limit
 * constraint, and the count of MuJoCo's instability warnings.
 *
 * Arms are split into contiguous chunks over `nthreads` threads of a pool (_pool.h); each arm has
 * its own mjData, and the mjModels are only read, so the arms never touch each other's memory.
 *
 * The structs come from the MuJoCo headers this was compiled against (drrac_gym.envs.kernel uses
 * the kernel only when that version is the loaded library's); the three MuJoCo functions come as
 * addresses from the libmujoco that the mujoco package has loaded, so nothing is linked.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <string.h>

#include <mujoco/mujoco.h>

#include "_law.h"
#include "_pool.h"

typedef void (*step_fn)(const mjModel *m, mjData *d);
typedef void (*mulm_fn)(const mjModel *m, const mjData *d, mjtNum *res, const mjtNum *vec);
typedef void (*jac_site_fn)(const mjModel *m, const mjData *d, mjtNum *jacp, mjtNum *jacr,
                            int site);
typedef void (*jac_dot_fn)(const mjModel *m, const mjData *d, mjtNum *jacp, mjtNum *jacr,
                           const mjtNum point[3], int body);
typedef void (*mat2quat_fn)(mjtNum quat[4], const mjtNum mat[9]);

static step_fn step1 = NULL;
static step_fn step2 = NULL;
static mulm_fn mul_m = NULL;
static jac_site_fn jac_site = NULL;
static jac_dot_fn jac_dot = NULL;
static mat2quat_fn mat2quat = NULL;

static PyObject *bind(PyObject *self, PyObject *args) {
    unsigned long long a[6];
    if (!PyArg_ParseTuple(args, "KKKKKK", &a[0], &a[1], &a[2], &a[3], &a[4], &a[5])) return NULL;
    for (int i = 0; i < 6; i++) {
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
    Py_RETURN_NONE;
}

/* Everything one call needs; each thread reads it and writes its own arms' rows. */
typedef struct {
    mjModel **models;
    mjData **datas;
    const uint8_t *physics;
    const double *qdd;    /* (N, nv) */
    double *torque;       /* (N, nv) */
    long nsub;
    int recompute, site, body, rotation, rows, nv, nq;
    double *jj;           /* (N, 2 rows, nv): [J_p; J_r; Jdot_p; Jdot_r] */
    double *xpos;         /* (N, 3) */
    double *xquat;        /* (N, 4): the site's orientation (rotation tasks only) */
    double *time;         /* (N,) */
    double *qpos;         /* (N, nq) */
    double *qvel;         /* (N, nv) */
    uint8_t *limit;       /* (N, nv) */
    int32_t *unstable;    /* (N,) */
} work_t;

/* One arm's tick of physics: nsub x (mj_step2, mj_step1) under tau = M(q) qdd + f, recomputed
 * at every step or held from the first; the first step's tau goes to `torque` (nv). */
static void arm_physics(const mjModel *m, mjData *d, const double *qdd, double *torque, long nsub,
                        int recompute) {
    for (long s = 0; s < nsub; s++) {
        if (s == 0 || recompute) {
            mul_m(m, d, d->ctrl, qdd);
            for (int j = 0; j < m->nv; j++) d->ctrl[j] += d->qfrc_bias[j];
            if (s == 0) memcpy(torque, d->ctrl, (size_t)m->nv * sizeof(double));
        }
        step2(m, d);
        step1(m, d);
    }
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

static rows_t arm_rows(const work_t *w, Py_ssize_t i) {
    rows_t r = {w->jj + i * 2 * w->rows * w->nv, w->xpos + 3 * i, w->xquat + 4 * i, w->time + i,
                w->qpos + i * w->nq, w->qvel + i * w->nv, w->limit + i * w->nv, w->unstable + i};
    return r;
}

static void tick_arm(const void *ctx, Py_ssize_t i) {
    const work_t *w = (const work_t *)ctx;
    if (w->physics[i]) {
        arm_physics(w->models[i], w->datas[i], w->qdd + i * w->nv, w->torque + i * w->nv,
                    w->nsub, w->recompute);
    }
    rows_t r = arm_rows(w, i);
    arm_measure(w->models[i], w->datas[i], w->site, w->body, w->rotation, &r);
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

#define NBUF 13
/* tick(models, datas, physics, qdd, torque, jj, xpos, xquat, time, qpos, qvel, limit, unstable,
 *      nsub, recompute, site, body, rotation, nthreads)
 * models, datas: uint64 (N,) addresses of each arm's mjModel and mjData (same nq, nv);
 * physics: uint8 (N,), the arms to step; qdd (N, nv) in; the others out (see work_t). */
static PyObject *tick(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (check_call("tick", nargs, NBUF + 6) < 0) return NULL;
    long nsub = PyLong_AsLong(args[NBUF]);
    int recompute = PyObject_IsTrue(args[NBUF + 1]);
    long site = PyLong_AsLong(args[NBUF + 2]);
    long body = PyLong_AsLong(args[NBUF + 3]);
    int rotation = PyObject_IsTrue(args[NBUF + 4]);
    long nthreads = PyLong_AsLong(args[NBUF + 5]);
    if (PyErr_Occurred()) return NULL;
    Py_buffer b[NBUF];
    int held = 0;
    Py_buffer *models = &b[0];
    if (PyObject_GetBuffer(args[0], models, PyBUF_C_CONTIGUOUS) < 0) return NULL;
    held = 1;
    Py_ssize_t n = models->len / (Py_ssize_t)sizeof(uint64_t);
    mjModel *const *mp = (mjModel *const *)models->buf;
    PyObject *result = NULL;
    if (n < 1 || models->itemsize != sizeof(uint64_t) || nsub < 0 || nthreads < 1 || site < 0
        || body < 0 || !mp[0]) {
        PyErr_SetString(PyExc_ValueError, "tick: bad arm count, step count, site or threads");
        goto done;
    }
    int nv = (int)mp[0]->nv, nq = (int)mp[0]->nq, rows = rotation ? 6 : 3;
    const Py_ssize_t count[NBUF] = {n, n, n, n * nv, n * nv, n * 2 * rows * nv, n * 3, n * 4,
                                    n, n * nq, n * nv, n * nv, n};
    const Py_ssize_t size[NBUF] = {8, 8, 1, 8, 8, 8, 8, 8, 8, 8, 8, 1, 4};
    const char *names[NBUF] = {"models", "datas", "physics", "qdd", "torque", "jj", "xpos",
                               "xquat", "time", "qpos", "qvel", "limit", "unstable"};
    if (get_buffers("tick", args, b, 1, NBUF, count, size, 4, names, &held) < 0) goto done;
    mjData *const *dp = (mjData *const *)b[1].buf;
    if (check_arms("tick", mp, dp, n, site, body) < 0) goto done;
    work_t w = {(mjModel **)mp, (mjData **)dp, b[2].buf, b[3].buf, b[4].buf, nsub, recompute,
                (int)site, (int)body, rotation, rows, nv, nq, b[5].buf, b[6].buf, b[7].buf,
                b[8].buf, b[9].buf, b[10].buf, b[11].buf, b[12].buf};
    if (run_over_arms("tick", tick_arm, &w, n, nthreads) < 0) goto done;
    result = Py_None;
    Py_INCREF(result);
done:
    for (int k = 0; k < held; k++) PyBuffer_Release(&b[k]);
    return result;
}

/* ---------------------------------------------------------------- a whole step's ticks */

/* The controller's settings (drrac_gym.control.arm_batch.BatchArmController.native_settings):
 * icfg int32 [law, damping, form, rotation, m, nd, p, speed_limited, site, body, nsub,
 * recompute, ticks, then task_rows (m), driven (nd), held (nv - nd), axes (p)];
 * dcfg float64 [damping parameters (3), dt, C, max_speed, hold_kp, hold_kd, base (3),
 * failure speed^2, then kp (m), kd (m)]. */
enum { I_LAW, I_DAMPING, I_FORM, I_ROTATION, I_M, I_ND, I_P, I_SPEED, I_SITE, I_BODY, I_NSUB,
       I_RECOMPUTE, I_TICKS, I_COUNT };
enum { D_DAMPING, D_DT = 3, D_C, D_MAX_SPEED, D_HOLD_KP, D_HOLD_KD, D_BASE, D_FAIL2 = 11,
       D_COUNT };

typedef struct {
    mjModel **models;
    mjData **datas;
    law_t law;
    int form, rotation, m, nd, p, sd, speed_limited, site, body, recompute, ticks, nv, nq, rows;
    long nsub;
    const int32_t *task_rows, *driven, *held, *axes;
    double max_speed, hold_kp, hold_kd, base[3], fail2;
    const double *kp, *kd;
    const uint8_t *running;
    const double *targets, *q_hold; /* (N, sd), (N, nv) */
    work_t meas;                    /* the measurement buffer */
    /* records (N, ticks, ...): time, x (sd), qpos (nq), qvel (nv), sigma (m), vt (nd, nd),
     * qacc (nv), rho, torque (nv), limit (nv), valid */
    double *r_time, *r_x, *r_qpos, *r_qvel, *r_sigma, *r_vt, *r_qacc, *r_rho, *r_torque;
    uint8_t *r_limit, *r_valid, *failed;
} loop_t;

/* One arm's command for the tick: task state x (sd), q_dd (nv), and the law's sigma (m),
 * Vt (nd x nd) and rho. Returns 0, or -1 if the law failed (non-finite J or no convergence). */
static int arm_command(const loop_t *L, const rows_t *r, const double *target, const double *q_hold,
                       double *x, double *qdd, double *sigma, double *Vt, double *rho) {
    int m = L->m, nd = L->nd, nv = L->nv, p = L->p, rows = L->rows;
    double e[LAW_MAXM], a[LAW_MAXM], J[LAW_MAXM * LAW_MAXN], U[LAW_MAXM * LAW_MAXM];
    double qd[LAW_MAXN], w[LAW_MAXN], out[LAW_MAXN];
    for (int k = 0; k < p; k++) x[k] = r->xpos[L->axes[k]] - L->base[L->axes[k]];
    if (L->rotation) {
        double sign = r->xquat[0] < 0.0 ? -1.0 : 1.0;
        for (int k = 0; k < 4; k++) x[3 + k] = sign * r->xquat[k];
    }
    for (int k = 0; k < p; k++) e[k] = target[k] - x[k];
    if (L->form != FORM_NONE) law_orientation_error(target + 3, x + 3, L->form, e + 3);
    for (int k = 0; k < m; k++) a[k] = L->kp[k] * e[k];
    if (L->speed_limited) { /* eqs. 37-38 on the position rows */
        double s2 = 0.0;
        for (int k = 0; k < p; k++) {
            double u = a[k] / L->kd[k];
            s2 += u * u;
        }
        double speed = sqrt(s2);
        if (speed > L->max_speed) {
            double scale = L->max_speed / speed;
            for (int k = 0; k < p; k++) a[k] *= scale;
        }
    }
    for (int k = 0; k < m; k++) {
        const double *jrow = r->jj + L->task_rows[k] * nv;
        const double *drow = r->jj + (L->task_rows[k] + rows) * nv;
        double xdot = 0.0, jdq = 0.0;
        for (int j = 0; j < nv; j++) {
            xdot += jrow[j] * r->qvel[j];
            jdq += drow[j] * r->qvel[j];
        }
        a[k] = a[k] - L->kd[k] * xdot - jdq;
        for (int c = 0; c < nd; c++) J[k * nd + c] = jrow[L->driven[c]];
    }
    for (int c = 0; c < nd; c++) qd[c] = r->qvel[L->driven[c]];
    if (law_svd(J, m, nd, sigma, U, Vt) != 0) return -1;
    *rho = law_rho(&L->law, sigma[m - 1]);
    const double *wp = NULL;
    if (L->law.law == LAW_DRRAC || L->law.law == LAW_WAMPLER_LEIFER) {
        double gain = L->law.law == LAW_DRRAC ? 1.0 / L->law.dt : L->law.c;
        for (int c = 0; c < nd; c++) w[c] = qd[c] * gain;
        wp = w;
    }
    law_combine(U, sigma, Vt, m, nd, a, *rho, wp, out);
    for (int c = 0; c < nd; c++) qdd[L->driven[c]] = out[c];
    for (int h = 0; h < nv - nd; h++) {
        int j = L->held[h];
        qdd[j] = L->hold_kp * (q_hold[j] - r->qpos[j]) - L->hold_kd * r->qvel[j];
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
    const mjModel *mod = L->models[i];
    mjData *d = L->datas[i];
    int nv = L->nv, nq = L->nq, m = L->m, nd = L->nd, sd = L->sd, T = L->ticks;
    rows_t r = arm_rows(&L->meas, i);
    arm_measure(mod, d, L->site, L->body, L->rotation, &r);
    int32_t bad0 = *r.unstable;
    L->failed[i] = 0;
    if (!L->running[i]) return;
    const double *target = L->targets + i * sd, *q_hold = L->q_hold + i * nv;
    double next[LAW_MAXN];
    for (int k = 0; k < T; k++) {
        Py_ssize_t row = i * T + k;
        double *x = L->r_x + row * sd, *qdd = L->r_qacc + row * nv;
        int bad = arm_command(L, &r, target, q_hold, x, qdd, L->r_sigma + row * m,
                              L->r_vt + row * nd * nd, L->r_rho + row);
        if (!bad) {
            for (int j = 0; j < nv; j++) next[j] = r.qvel[j] + L->law.dt * qdd[j];
            bad = !(norm2(next, nv) < L->fail2);
        }
        if (bad) {
            L->failed[i] = 1;
            return;
        }
        L->r_time[row] = *r.time;
        memcpy(L->r_qpos + row * nq, r.qpos, (size_t)nq * sizeof(double));
        memcpy(L->r_qvel + row * nv, r.qvel, (size_t)nv * sizeof(double));
        memcpy(L->r_limit + row * nv, r.limit, (size_t)nv);
        arm_physics(mod, d, qdd, L->r_torque + row * nv, L->nsub, L->recompute);
        arm_measure(mod, d, L->site, L->body, L->rotation, &r);
        if (!(norm2(r.qvel, nv) < L->fail2) || *r.unstable != bad0) {
            L->failed[i] = 1;
            return;
        }
        L->r_valid[row] = 1;
    }
}

#define NRUN 27
/* run(icfg, dcfg, models, datas, running, targets, q_hold, jj, xpos, xquat, time, qpos, qvel,
 *     limit, unstable, r_time, r_x, r_qpos, r_qvel, r_sigma, r_vt, r_qacc, r_rho, r_torque,
 *     r_limit, r_valid, failed, nthreads): a step's ticks of N arms (see loop_t). */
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
    if (PyObject_GetBuffer(args[2], &b[2], PyBUF_C_CONTIGUOUS) < 0) goto done;
    held = 3;
    const int32_t *ic = (const int32_t *)b[0].buf;
    const double *dc = (const double *)b[1].buf;
    Py_ssize_t n = b[2].len / (Py_ssize_t)sizeof(uint64_t);
    mjModel *const *mp = (mjModel *const *)b[2].buf;
    if (b[0].itemsize != 4 || b[0].len < I_COUNT * 4 || b[1].itemsize != 8 || b[2].itemsize != 8
        || n < 1 || nthreads < 1 || !mp[0]) {
        PyErr_SetString(PyExc_ValueError, "run: bad settings, arm count or threads");
        goto done;
    }
    int nv = (int)mp[0]->nv, nq = (int)mp[0]->nq, m = ic[I_M], nd = ic[I_ND], p = ic[I_P];
    int rotation = ic[I_ROTATION], rows = rotation ? 6 : 3, T = ic[I_TICKS];
    int sd = rotation ? 7 : p;
    if (m < 1 || m > LAW_MAXM || nd < m || nd > nv || nv > LAW_MAXN || p < 1 || p > 3 || T < 1
        || b[0].len != (I_COUNT + m + nd + (nv - nd) + p) * 4 || b[1].len != (D_COUNT + 2 * m) * 8) {
        PyErr_SetString(PyExc_ValueError, "run: settings of the wrong size for this arm");
        goto done;
    }
    const Py_ssize_t count[NRUN] = {0, 0, n, n, n, n * sd, n * nv, n * 2 * rows * nv, n * 3, n * 4,
        n, n * nq, n * nv, n * nv, n, n * T, n * T * sd, n * T * nq, n * T * nv, n * T * m,
        n * T * nd * nd, n * T * nv, n * T, n * T * nv, n * T * nv, n * T, n};
    const Py_ssize_t size[NRUN] = {4, 8, 8, 8, 1, 8, 8, 8, 8, 8, 8, 8, 8, 1, 4, 8, 8, 8, 8, 8, 8, 8,
                                   8, 8, 1, 1, 1};
    const char *names[NRUN] = {"icfg", "dcfg", "models", "datas", "running", "targets", "q_hold",
        "jj", "xpos", "xquat", "time", "qpos", "qvel", "limit", "unstable", "r_time", "r_x",
        "r_qpos", "r_qvel", "r_sigma", "r_vt", "r_qacc", "r_rho", "r_torque", "r_limit",
        "r_valid", "failed"};
    if (get_buffers("run", args, b, 3, NRUN, count, size, 7, names, &held) < 0) goto done;
    mjData *const *dp = (mjData *const *)b[3].buf;
    int site = ic[I_SITE], body = ic[I_BODY];
    if (check_arms("run", mp, dp, n, site, body) < 0) goto done;
    const int32_t *idx = ic + I_COUNT;
    L.models = (mjModel **)mp;
    L.datas = (mjData **)dp;
    law_t law = {ic[I_LAW], ic[I_DAMPING], {dc[0], dc[1], dc[2]}, dc[D_DT], dc[D_C]};
    L.law = law;
    L.form = ic[I_FORM];
    L.rotation = rotation;
    L.m = m, L.nd = nd, L.p = p, L.sd = sd, L.nv = nv, L.nq = nq, L.rows = rows, L.ticks = T;
    L.speed_limited = ic[I_SPEED];
    L.site = site, L.body = body, L.nsub = ic[I_NSUB], L.recompute = ic[I_RECOMPUTE];
    L.task_rows = idx, L.driven = idx + m, L.held = idx + m + nd, L.axes = idx + m + nv;
    L.max_speed = dc[D_MAX_SPEED], L.hold_kp = dc[D_HOLD_KP], L.hold_kd = dc[D_HOLD_KD];
    memcpy(L.base, dc + D_BASE, 3 * sizeof(double));
    L.fail2 = dc[D_FAIL2];
    L.kp = dc + D_COUNT, L.kd = dc + D_COUNT + m;
    L.running = b[4].buf, L.targets = b[5].buf, L.q_hold = b[6].buf;
    work_t meas = {L.models, L.datas, NULL, NULL, NULL, L.nsub, L.recompute, site, body, rotation,
                   rows, nv, nq, b[7].buf, b[8].buf, b[9].buf, b[10].buf, b[11].buf, b[12].buf,
                   b[13].buf, b[14].buf};
    L.meas = meas;
    L.r_time = b[15].buf, L.r_x = b[16].buf, L.r_qpos = b[17].buf, L.r_qvel = b[18].buf;
    L.r_sigma = b[19].buf, L.r_vt = b[20].buf, L.r_qacc = b[21].buf, L.r_rho = b[22].buf;
    L.r_torque = b[23].buf, L.r_limit = b[24].buf, L.r_valid = b[25].buf, L.failed = b[26].buf;
    if (run_over_arms("run", loop_arm, &L, n, nthreads) < 0) goto done;
    result = Py_None;
    Py_INCREF(result);
done:
    for (int k = 0; k < held; k++) PyBuffer_Release(&b[k]);
    return result;
}

static PyObject *header_version(PyObject *self, PyObject *unused) {
    return PyLong_FromLong(mjVERSION_HEADER);
}

static PyMethodDef methods[] = {
    {"bind", bind, METH_VARARGS,
     "bind(mj_step1, mj_step2, mj_mulM, mj_jacSite, mj_jacDot, mju_mat2Quat): the functions' "
     "addresses."},
    {"tick", (PyCFunction)(void (*)(void))tick, METH_FASTCALL,
     "tick(models, datas, physics, qdd, torque, jj, xpos, xquat, time, qpos, qvel, limit, "
     "unstable, nsub, recompute, site, body, rotation, nthreads)"},
    {"run", (PyCFunction)(void (*)(void))run, METH_FASTCALL,
     "run(icfg, dcfg, models, datas, running, targets, q_hold, jj, xpos, xquat, time, qpos, qvel, "
     "limit, unstable, r_time, r_x, r_qpos, r_qvel, r_sigma, r_vt, r_qacc, r_rho, r_torque, "
     "r_limit, r_valid, failed, nthreads): a step's control ticks of N arms, law included."},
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
