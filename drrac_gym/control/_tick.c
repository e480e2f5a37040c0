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
 * Arms are split into contiguous chunks over `nthreads` POSIX threads; each arm has its own
 * mjData, and the mjModels are only read, so the arms never touch each other's memory.
 *
 * The structs come from the MuJoCo headers this was compiled against (drrac_gym.envs.kernel uses
 * the kernel only when that version is the loaded library's); the three MuJoCo functions come as
 * addresses from the libmujoco that the mujoco package has loaded, so nothing is linked.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <pthread.h>
#include <stdint.h>
#include <string.h>

#include <mujoco/mujoco.h>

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
    Py_ssize_t first, last;
} work_t;

static void physics_steps(const work_t *w, Py_ssize_t i) {
    const mjModel *m = w->models[i];
    mjData *d = w->datas[i];
    const double *q = w->qdd + i * w->nv;
    for (long s = 0; s < w->nsub; s++) {
        if (s == 0 || w->recompute) {
            mul_m(m, d, d->ctrl, q);
            for (int j = 0; j < w->nv; j++) d->ctrl[j] += d->qfrc_bias[j];
            if (s == 0) memcpy(w->torque + i * w->nv, d->ctrl, (size_t)w->nv * sizeof(double));
        }
        step2(m, d);
        step1(m, d);
    }
}

static void measure(const work_t *w, Py_ssize_t i) {
    const mjModel *m = w->models[i];
    mjData *d = w->datas[i];
    int nv = w->nv, rows = w->rows;
    double *jj = w->jj + i * 2 * rows * nv;
    const double *point = d->site_xpos + 3 * w->site;
    jac_site(m, d, jj, w->rotation ? jj + 3 * nv : NULL, w->site);
    jac_dot(m, d, jj + rows * nv, w->rotation ? jj + (rows + 3) * nv : NULL, point, w->body);
    memcpy(w->xpos + 3 * i, point, 3 * sizeof(double));
    if (w->rotation) mat2quat(w->xquat + 4 * i, d->site_xmat + 9 * w->site);
    w->time[i] = d->time;
    memcpy(w->qpos + i * w->nq, d->qpos, (size_t)w->nq * sizeof(double));
    memcpy(w->qvel + i * nv, d->qvel, (size_t)nv * sizeof(double));
    uint8_t *limit = w->limit + i * nv;
    memset(limit, 0, (size_t)nv);
    for (int r = 0; r < d->nefc; r++) {
        if (d->efc_type[r] == mjCNSTR_LIMIT_JOINT) limit[m->jnt_dofadr[d->efc_id[r]]] = 1;
    }
    int32_t bad = 0;
    for (int k = mjWARN_BADQPOS; k <= mjWARN_BADCTRL; k++) bad += d->warning[k].number;
    w->unstable[i] = bad;
}

static void *run_chunk(void *arg) {
    const work_t *w = (const work_t *)arg;
    for (Py_ssize_t i = w->first; i < w->last; i++) {
        if (w->physics[i]) physics_steps(w, i);
        measure(w, i);
    }
    return NULL;
}

static int get_buffer(PyObject *obj, Py_buffer *view, Py_ssize_t count, Py_ssize_t itemsize,
                      int writable, const char *name) {
    int flags = PyBUF_C_CONTIGUOUS | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) return -1;
    if (view->itemsize != itemsize || view->len != count * itemsize) {
        PyBuffer_Release(view);
        PyErr_Format(PyExc_ValueError, "tick: %s must hold %zd contiguous items of %zd bytes",
                     name, count, itemsize);
        return -1;
    }
    return 0;
}

#define NBUF 13
/* tick(models, datas, physics, qdd, torque, jj, xpos, xquat, time, qpos, qvel, limit, unstable,
 *      nsub, recompute, site, body, rotation, nthreads)
 * models, datas: uint64 (N,) addresses of each arm's mjModel and mjData (same nq, nv);
 * physics: uint8 (N,), the arms to step; qdd (N, nv) in; the others out (see work_t). */
static PyObject *tick(PyObject *self, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != NBUF + 6) {
        PyErr_SetString(PyExc_TypeError, "tick takes 19 arguments");
        return NULL;
    }
    if (!step1) {
        PyErr_SetString(PyExc_RuntimeError, "tick: bind() the MuJoCo functions first");
        return NULL;
    }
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
    for (int k = 1; k < NBUF; k++) {
        if (get_buffer(args[k], &b[k], count[k], size[k], k >= 4, names[k]) < 0) goto done;
        held = k + 1;
    }
    mjData *const *dp = (mjData *const *)b[1].buf;
    for (Py_ssize_t i = 0; i < n; i++) {
        if (!mp[i] || !dp[i] || mp[i]->nv != nv || mp[i]->nq != nq || site >= mp[i]->nsite
            || body >= mp[i]->nbody) {
            PyErr_SetString(PyExc_ValueError, "tick: every arm needs the same nq, nv and the site");
            goto done;
        }
    }
    work_t w = {(mjModel **)mp, (mjData **)dp, b[2].buf, b[3].buf, b[4].buf, nsub, recompute,
                (int)site, (int)body, rotation, rows, nv, nq, b[5].buf, b[6].buf, b[7].buf,
                b[8].buf, b[9].buf, b[10].buf, b[11].buf, b[12].buf, 0, n};
    if (nthreads > n) nthreads = (long)n;
    if (nthreads > 64) nthreads = 64;
    int failed = 0;
    Py_BEGIN_ALLOW_THREADS
    if (nthreads == 1) {
        run_chunk(&w);
    } else {
        pthread_t threads[64];
        work_t chunks[64];
        long started = 0;
        for (long t = 0; t < nthreads; t++) {
            chunks[t] = w;
            chunks[t].first = n * t / nthreads;
            chunks[t].last = n * (t + 1) / nthreads;
            if (t == nthreads - 1) break;
            if (pthread_create(&threads[t], NULL, run_chunk, &chunks[t]) != 0) break;
            started = t + 1;
        }
        /* This thread runs the last chunk, and any chunk whose thread could not start. */
        for (long t = started; t < nthreads; t++) run_chunk(&chunks[t]);
        for (long t = 0; t < started; t++) failed |= pthread_join(threads[t], NULL) != 0;
    }
    Py_END_ALLOW_THREADS
    if (failed) {
        PyErr_SetString(PyExc_RuntimeError, "tick: a worker thread could not be joined");
        goto done;
    }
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
    {"header_version", header_version, METH_NOARGS,
     "The mjVERSION_HEADER this extension was compiled against."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_tick",
    "A control tick's physics and measurement for N arms, in C.", -1, methods,
};

PyMODINIT_FUNC PyInit__tick(void) { return PyModule_Create(&module); }
