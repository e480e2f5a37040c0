/*
 * The kernel's thread pool: fn(ctx, i) for every arm i < n, the arms split into contiguous chunks
 * over nthreads threads, the calling thread running the last chunk.
 *
 * The worker threads are started on first use and then wait for work, so that worker t runs the
 * same arms at every step (their mjData stay in that core's caches) and no thread is created per
 * call. One call uses the pool at a time; a call that finds it busy (another Python thread's
 * env stepping at the same moment) or cannot start a worker starts its own threads for that call
 * (pool_spawn). A forked child starts with an empty pool (pthread_atfork), as its parent's workers
 * do not exist there. Workers block every signal: Python handles them on its own threads.
 */
#ifndef DRRAC_POOL_H
#define DRRAC_POOL_H

#include <pthread.h>
#include <signal.h>
#include <stdint.h>

#define POOL_MAX_THREADS 64

typedef void (*arm_fn)(const void *ctx, Py_ssize_t i);
typedef struct {
    arm_fn fn;
    const void *ctx;
    Py_ssize_t first, last;
} chunk_t;

static void *run_range(void *arg) {
    const chunk_t *c = (const chunk_t *)arg;
    for (Py_ssize_t i = c->first; i < c->last; i++) c->fn(c->ctx, i);
    return NULL;
}

static struct {
    pthread_mutex_t busy;    /* held by the call using the pool */
    pthread_mutex_t m;       /* guards the fields below */
    pthread_cond_t start, done;
    long workers;            /* started */
    long calls;              /* incremented by each call: the workers' signal to look */
    long chunks, pending;    /* this call's chunks; worker chunks not yet finished */
    chunk_t chunk[POOL_MAX_THREADS];
} pool = {PTHREAD_MUTEX_INITIALIZER, PTHREAD_MUTEX_INITIALIZER, PTHREAD_COND_INITIALIZER,
          PTHREAD_COND_INITIALIZER, 0, 0, 0, 0, {{0}}};

static void *pool_worker(void *arg) {
    long id = (long)(intptr_t)arg, seen = 0;
    pthread_mutex_lock(&pool.m);
    for (;;) {
        while (pool.calls == seen) pthread_cond_wait(&pool.start, &pool.m);
        seen = pool.calls;
        if (id < pool.chunks - 1) {
            chunk_t c = pool.chunk[id];
            pthread_mutex_unlock(&pool.m);
            run_range(&c);
            pthread_mutex_lock(&pool.m);
            if (--pool.pending == 0) pthread_cond_signal(&pool.done);
        }
    }
    return NULL;
}

static void pool_after_fork_child(void) {
    pthread_mutex_init(&pool.busy, NULL);
    pthread_mutex_init(&pool.m, NULL);
    pthread_cond_init(&pool.start, NULL);
    pthread_cond_init(&pool.done, NULL);
    pool.workers = pool.calls = pool.chunks = pool.pending = 0;
}

/* Start workers until there are `want` (called with pool.busy held): 0, or -1 if one could not
 * start. */
static int pool_grow(long want) {
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_SETMASK, &all, &old);
    int failed = 0;
    while (!failed && pool.workers < want) {
        pthread_t t;
        pthread_attr_t attr;
        pthread_attr_init(&attr);
        pthread_attr_setdetachstate(&attr, PTHREAD_CREATE_DETACHED);
        failed = pthread_create(&t, &attr, pool_worker, (void *)(intptr_t)pool.workers) != 0;
        pthread_attr_destroy(&attr);
        if (!failed) pool.workers++;
    }
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    return failed ? -1 : 0;
}

/* The chunks on threads of their own, joined before return: 0, or -1 if one could not be
 * joined. */
static int pool_spawn(chunk_t *chunks, long nthreads) {
    pthread_t threads[POOL_MAX_THREADS];
    long started = 0;
    int failed = 0;
    for (long t = 0; t < nthreads - 1; t++) {
        if (pthread_create(&threads[t], NULL, run_range, &chunks[t]) != 0) break;
        started = t + 1;
    }
    for (long t = started; t < nthreads; t++) run_range(&chunks[t]);
    for (long t = 0; t < started; t++) failed |= pthread_join(threads[t], NULL) != 0;
    return failed ? -1 : 0;
}

/* fn(ctx, i) for every arm i < n over nthreads threads (see the top). Call without the GIL.
 * Returns 0, or -1 if a thread of its own could not be joined. */
static int over_arms(arm_fn fn, const void *ctx, Py_ssize_t n, long nthreads) {
    if (nthreads > n) nthreads = (long)n;
    if (nthreads > POOL_MAX_THREADS) nthreads = POOL_MAX_THREADS;
    chunk_t chunks[POOL_MAX_THREADS];
    for (long t = 0; t < nthreads; t++) {
        chunk_t c = {fn, ctx, n * t / nthreads, n * (t + 1) / nthreads};
        chunks[t] = c;
    }
    if (nthreads == 1) {
        run_range(&chunks[0]);
        return 0;
    }
    if (pthread_mutex_trylock(&pool.busy) != 0) return pool_spawn(chunks, nthreads);
    if (pool_grow(nthreads - 1) != 0) {
        pthread_mutex_unlock(&pool.busy);
        return pool_spawn(chunks, nthreads);
    }
    pthread_mutex_lock(&pool.m);
    for (long t = 0; t < nthreads; t++) pool.chunk[t] = chunks[t];
    pool.chunks = nthreads;
    pool.pending = nthreads - 1;
    pool.calls++;
    pthread_cond_broadcast(&pool.start);
    pthread_mutex_unlock(&pool.m);
    run_range(&chunks[nthreads - 1]);
    pthread_mutex_lock(&pool.m);
    while (pool.pending > 0) pthread_cond_wait(&pool.done, &pool.m);
    pthread_mutex_unlock(&pool.m);
    pthread_mutex_unlock(&pool.busy);
    return 0;
}

#endif
