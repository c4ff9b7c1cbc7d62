/* Particle swarm optimisation; see pso.h. */
#define _POSIX_C_SOURCE 200809L
#include "pso.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* xoshiro256** (Blackman and Vigna), one stream per particle, seeded by splitmix64. */
typedef struct {
    uint64_t s[4];
} rng_t;

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static void rng_seed(rng_t *r, uint64_t seed, uint64_t stream)
{
    uint64_t x = seed ^ (0xD1B54A32D192ED03ull * (stream + 1u));
    int i;
    for (i = 0; i < 4; i++) {
        r->s[i] = splitmix64(&x);
    }
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

static uint64_t rng_next(rng_t *r)
{
    uint64_t *s = r->s;
    const uint64_t result = rotl(s[1] * 5u, 7) * 9u;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

/* Uniform in [0, 1). */
static double rng_uniform(rng_t *r)
{
    return (double)(rng_next(r) >> 11) * 0x1.0p-53;
}

static double clock_s(clockid_t id)
{
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double now_s(void)
{
    return clock_s(CLOCK_MONOTONIC);
}

void pso_config_defaults(pso_config_t *c)
{
    memset(c, 0, sizeof *c);
    c->particles = PSO_DEFAULT_PARTICLES;
    c->iterations = PSO_DEFAULT_ITERATIONS;
    c->w = 0.7298;
    c->c1 = 1.49618;
    c->c2 = 1.49618;
    c->vmax_frac = 0.2;
    c->seed = 1;
    c->threads = 1;
    c->use_target = false;
    c->target = INFINITY;
    c->use_goal = false;
    c->goal = INFINITY;
    c->neighbours = PSO_DEFAULT_NEIGHBOURS;
    c->restarts = PSO_DEFAULT_RESTARTS;
}

const char *pso_config_check(const pso_config_t *c)
{
    int d;
    if (c->dim < 1 || c->dim > PSO_MAX_DIM) { return "dimension out of range"; }
    if (c->particles < 1) { return "particles must be at least 1"; }
    if (c->iterations < 1) { return "iterations must be at least 1"; }
    if (c->threads < 1 || c->threads > PSO_MAX_THREADS) { return "threads must be 1..64"; }
    if (c->neighbours < 0) { return "neighbours must be 0 (global best) or more"; }
    if (c->restarts < 1) { return "restarts must be at least 1"; }
    if (!isfinite(c->w) || !isfinite(c->c1) || !isfinite(c->c2)) {
        return "coefficients must be finite";
    }
    if (!(c->vmax_frac > 0.0) || !isfinite(c->vmax_frac)) {
        return "velocity clamp must be positive";
    }
    for (d = 0; d < c->dim; d++) {
        if (!isfinite(c->lo[d]) || !isfinite(c->hi[d])) { return "bounds must be finite"; }
        if (c->lo[d] > c->hi[d]) { return "a lower bound is above its upper bound"; }
    }
    if (c->eval == NULL) { return "no fitness function"; }
    return NULL;
}

/* Threads. With several restarts (the default search: 6), each thread runs whole swarms,
 * taken in order from an atomic counter, with its own arrays and fitness context: nothing is
 * shared within a round, so two free cores can do the six swarms in the time of three. With
 * one swarm (restarts = 1) the rounds are split instead: the swarm is cut into chunks of
 * PSO_CHUNK particles handed out through an atomic counter, and the main thread, which takes
 * chunks itself, waits only for chunks another thread has taken, never for a thread to wake
 * up (on a loaded machine a helper that wakes late costs nothing but its help). Either way a
 * particle's fitness does not depend on the thread that computes it, the swarms are combined
 * in restart order, and a stop (target, goal) is the first round in restart order that
 * reaches it, as one thread would run them: the result does not depend on the threads. */
#define PSO_CHUNK 16

typedef struct {
    const pso_config_t *c;
    double *x;    /* [particles * dim] positions of the swarm being evaluated */
    double *f;    /* [particles] fitness of x                                  */
    int nchunks;
    pthread_mutex_t mu;
    pthread_cond_t wake, done_cv;
    unsigned long gen;   /* round counter, bumped by the main thread */
    int active;          /* threads taking part, main thread included */
    int quit;
    atomic_int next_chunk;
    atomic_int chunks_done;
} pool_t;

typedef struct {
    pool_t *pool;
    int tid;
} worker_t;

static void eval_chunks(pool_t *pl, int tid)
{
    const pso_config_t *c = pl->c;
    void *ctx = (c->thread_ctx != NULL) ? c->thread_ctx[tid] : NULL;
    for (;;) {
        const int k = atomic_fetch_add(&pl->next_chunk, 1);
        int lo, hi;
        if (k >= pl->nchunks) {
            break;
        }
        lo = k * PSO_CHUNK;
        hi = (lo + PSO_CHUNK < c->particles) ? lo + PSO_CHUNK : c->particles;
        c->eval(ctx, pl->x + (long)lo * c->dim, hi - lo, c->dim, pl->f + lo);
        if (atomic_fetch_add(&pl->chunks_done, 1) + 1 == pl->nchunks) {
            pthread_mutex_lock(&pl->mu);
            pthread_cond_signal(&pl->done_cv);
            pthread_mutex_unlock(&pl->mu);
        }
    }
}

static void *pool_worker(void *arg)
{
    worker_t *w = arg;
    pool_t *pl = w->pool;
    unsigned long seen = 0;
    for (;;) {
        pthread_mutex_lock(&pl->mu);
        while (pl->gen == seen && !pl->quit) {
            pthread_cond_wait(&pl->wake, &pl->mu);
        }
        if (pl->quit) {
            pthread_mutex_unlock(&pl->mu);
            break;
        }
        seen = pl->gen;
        pthread_mutex_unlock(&pl->mu);
        eval_chunks(pl, w->tid);   /* a late wake-up finds no chunk left, or the next round's */
    }
    return NULL;
}

/* Evaluates x into f over the pool; the main thread is thread 0. */
static void pool_eval(pool_t *pl, double *x, double *f)
{
    pl->x = x;
    pl->f = f;
    atomic_store(&pl->chunks_done, 0);   /* before next_chunk: a chunk taken is counted here */
    atomic_store(&pl->next_chunk, 0);
    if (pl->active > 1) {
        pthread_mutex_lock(&pl->mu);
        pl->gen++;
        pthread_cond_broadcast(&pl->wake);
        pthread_mutex_unlock(&pl->mu);
    }
    eval_chunks(pl, 0);
    if (atomic_load(&pl->chunks_done) < pl->nchunks) {
        pthread_mutex_lock(&pl->mu);
        while (atomic_load(&pl->chunks_done) < pl->nchunks) {
            pthread_cond_wait(&pl->done_cv, &pl->mu);
        }
        pthread_mutex_unlock(&pl->mu);
    }
}

/* One swarm's memory. */
typedef struct {
    double *x, *v, *pbx, *pbf, *f;
    rng_t *rng;
} swarm_mem_t;

static int swarm_mem_alloc(swarm_mem_t *m, int n, int dim)
{
    m->x = malloc(sizeof(double) * (size_t)n * (size_t)dim);
    m->v = malloc(sizeof(double) * (size_t)n * (size_t)dim);
    m->pbx = malloc(sizeof(double) * (size_t)n * (size_t)dim);
    m->pbf = malloc(sizeof(double) * (size_t)n);
    m->f = malloc(sizeof(double) * (size_t)n);
    m->rng = malloc(sizeof(rng_t) * (size_t)n);
    return (m->x && m->v && m->pbx && m->pbf && m->f && m->rng) ? 0 : -1;
}

static void swarm_mem_free(swarm_mem_t *m)
{
    free(m->x);
    free(m->v);
    free(m->pbx);
    free(m->pbf);
    free(m->f);
    free(m->rng);
}

/* Initial positions and velocities of restart `run`: particle i draws from stream
 * run * particles + i (run 0: stream i, as before restarts existed). */
static void swarm_init(const pso_config_t *c, int run, const double *vmax, swarm_mem_t *m)
{
    const int n = c->particles, dim = c->dim;
    int i, d;
    for (i = 0; i < n; i++) {
        rng_seed(&m->rng[i], c->seed, (uint64_t)run * (uint64_t)n + (uint64_t)i);
        for (d = 0; d < dim; d++) {
            const long k = (long)i * dim + d;
            m->x[k] = c->lo[d] + rng_uniform(&m->rng[i]) * (c->hi[d] - c->lo[d]);
            m->v[k] = (2.0 * rng_uniform(&m->rng[i]) - 1.0) * vmax[d];
            m->pbx[k] = m->x[k];
        }
        m->pbf[i] = -INFINITY;
    }
}

/* The personal best that particle i follows: the best of its ring neighbours
 * i - k .. i + k (a tie keeps i itself, else the lowest offset), or the global best g
 * (neighbours = 0, or a ring that spans the whole swarm). */
static int social_best(const pso_config_t *c, const double *pbf, int i, int g)
{
    const int n = c->particles;
    int j, b = i;
    if (c->neighbours <= 0 || 2 * c->neighbours + 1 >= n) {
        return g;
    }
    for (j = -c->neighbours; j <= c->neighbours; j++) {
        const int q = ((i + j) % n + n) % n;
        if (pbf[q] > pbf[b]) {
            b = q;
        }
    }
    return b;
}

/* What one swarm (restart) did. */
typedef struct {
    double best;                 /* the swarm's best personal best, -inf if none */
    double best_x[PSO_MAX_DIM];
    int rounds;                  /* rounds evaluated                                 */
    long nonfinite;
    int goal_round;              /* first round whose best >= goal, or -1            */
    double goal_s, goal_cpu_s;   /* when (since the start of the search)             */
    int stop_round;              /* the round it stopped after (best >= stop), or -1 */
    bool abandoned;              /* an earlier swarm stopped the search: not counted */
    double *hist;                /* NULL, or [iterations][1 + dim]: best, best_x per round */
} swarm_out_t;

/* The search: its configuration, the stop threshold, the shared stop. */
typedef struct {
    const pso_config_t *c;
    double vmax[PSO_MAX_DIM];
    bool use_stop;
    double stop;                 /* stop after the round whose best >= stop            */
    double t0, cpu0;
    atomic_int next_run;         /* parallel restarts: the next swarm to run            */
    atomic_int stop_run;         /* the earliest swarm that stopped (restarts if none)  */
    swarm_out_t *out;            /* [restarts] */
    pso_result_t *live;          /* one thread: the running totals, for the progress   */
} search_t;

static void swarm_move(const pso_config_t *c, const double *vmax, swarm_mem_t *m, int g)
{
    const int n = c->particles, dim = c->dim;
    int i, d;
    /* Without a finite best yet, particles only follow inertia and their own (initial)
     * positions. */
    for (i = 0; i < n; i++) {
        const int sb = (g >= 0) ? social_best(c, m->pbf, i, g) : i;
        const double *gx = m->pbx + (long)sb * dim;
        for (d = 0; d < dim; d++) {
            const long k = (long)i * dim + d;
            const double r1 = rng_uniform(&m->rng[i]);
            const double r2 = rng_uniform(&m->rng[i]);
            double vk = c->w * m->v[k] + c->c1 * r1 * (m->pbx[k] - m->x[k]) +
                        c->c2 * r2 * (gx[d] - m->x[k]);
            double xk;
            if (vk > vmax[d]) { vk = vmax[d]; }
            if (vk < -vmax[d]) { vk = -vmax[d]; }
            xk = m->x[k] + vk;
            if (xk < c->lo[d]) { xk = c->lo[d]; vk = 0.0; }
            if (xk > c->hi[d]) { xk = c->hi[d]; vk = 0.0; }
            m->x[k] = xk;
            m->v[k] = vk;
        }
    }
}

static void report_progress(const search_t *s)
{
    const pso_config_t *c = s->c;
    const pso_result_t *r = s->live;
    pso_progress_t pr;
    pr.iteration = r->iterations_done;
    pr.iterations = c->iterations * c->restarts;
    pr.evals = r->evals;
    pr.best = r->best;
    pr.best_x = r->best_x;
    pr.seconds = now_s() - s->t0;
    c->progress(c->progress_user, &pr);
}

/* Runs swarm `run` to its last round, its stop, or until an earlier swarm stops the
 * search (parallel restarts). pool: evaluate over the pool (one swarm, split rounds),
 * else with ctx on this thread. */
static void swarm_run(search_t *s, int run, swarm_mem_t *m, pool_t *pool, void *ctx)
{
    const pso_config_t *c = s->c;
    const int n = c->particles, dim = c->dim;
    swarm_out_t *o = &s->out[run];
    int i, it, g = -1;
    swarm_init(c, run, s->vmax, m);
    for (it = 0; it < c->iterations; it++) {
        if (atomic_load(&s->stop_run) < run) {
            o->abandoned = true;   /* the result is that of the swarms up to the earlier one */
            return;
        }
        if (pool != NULL) {
            pool_eval(pool, m->x, m->f);
        } else {
            c->eval(ctx, m->x, n, dim, m->f);
        }
        for (i = 0; i < n; i++) {
            const double fi = m->f[i];
            if (!isfinite(fi)) {
                o->nonfinite++;
                continue;
            }
            if (fi > m->pbf[i]) {
                m->pbf[i] = fi;
                memcpy(m->pbx + (long)i * dim, m->x + (long)i * dim, sizeof(double) * (size_t)dim);
            }
        }
        for (i = 0; i < n; i++) {
            if (m->pbf[i] > -INFINITY && (g < 0 || m->pbf[i] > m->pbf[g])) {
                g = i;
            }
        }
        o->rounds = it + 1;
        if (g >= 0) {
            o->best = m->pbf[g];
            memcpy(o->best_x, m->pbx + (long)g * dim, sizeof(double) * (size_t)dim);
        }
        if (c->use_goal && o->goal_round < 0 && o->best >= c->goal) {
            o->goal_round = it;
            o->goal_s = now_s() - s->t0;
            o->goal_cpu_s = clock_s(CLOCK_PROCESS_CPUTIME_ID) - s->cpu0;
        }
        if (o->hist != NULL) {
            o->hist[(long)it * (1 + dim)] = o->best;
            memcpy(o->hist + (long)it * (1 + dim) + 1, o->best_x, sizeof(double) * (size_t)dim);
        }
        if (s->live != NULL) {   /* one thread: the totals as they go, and the progress */
            pso_result_t *r = s->live;
            r->evals += n;
            r->iterations_done++;
            if (o->best > r->best) {   /* strictly better: earlier swarms win ties */
                r->best = o->best;
                memcpy(r->best_x, o->best_x, sizeof(double) * (size_t)dim);
            }
            if (c->progress != NULL) {
                report_progress(s);
            }
        }
        if (s->use_stop && o->best >= s->stop) {
            int cur = atomic_load(&s->stop_run);
            o->stop_round = it;
            while (run < cur && !atomic_compare_exchange_weak(&s->stop_run, &cur, run)) {
            }
            return;
        }
        if (it + 1 < c->iterations) {
            swarm_move(c, s->vmax, m, g);
        }
    }
}

/* Parallel restarts: each thread takes the next swarm until none is left or an earlier
 * one has stopped the search. */
typedef struct {
    search_t *s;
    swarm_mem_t mem;
    void *ctx;
    int failed;
    pthread_t th;
} runner_t;

static void *restart_worker(void *arg)
{
    runner_t *rn = arg;
    search_t *s = rn->s;
    for (;;) {
        const int run = atomic_fetch_add(&s->next_run, 1);
        if (run >= s->c->restarts || run > atomic_load(&s->stop_run)) {
            if (run < s->c->restarts) {
                s->out[run].abandoned = true;
            }
            if (run >= s->c->restarts) {
                break;
            }
            continue;
        }
        swarm_run(s, run, &rn->mem, NULL, rn->ctx);
    }
    return NULL;
}

/* The result from the swarms in restart order, as one thread would have found it; with
 * histories, the progress of every round replayed in that order. */
static void combine(search_t *s, pso_result_t *r)
{
    const pso_config_t *c = s->c;
    const int n = c->particles, dim = c->dim;
    const int last = atomic_load(&s->stop_run) < c->restarts ? atomic_load(&s->stop_run)
                                                             : c->restarts - 1;
    int run, it;
    r->best = -INFINITY;
    r->evals = 0;
    r->iterations_done = 0;
    r->nonfinite = 0;
    for (run = 0; run <= last; run++) {
        const swarm_out_t *o = &s->out[run];
        if (c->use_goal && r->goal_evals < 0 && o->goal_round >= 0) {
            r->goal_evals = r->evals + (long)(o->goal_round + 1) * n;
            r->goal_seconds = o->goal_s;
            r->goal_cpu_seconds = o->goal_cpu_s;
        }
        for (it = 0; o->hist != NULL && it < o->rounds; it++) {
            pso_progress_t pr;
            const double *h = o->hist + (long)it * (1 + dim);
            double bx[PSO_MAX_DIM];
            double best = r->best;
            if (h[0] > best) {
                best = h[0];
                memcpy(bx, h + 1, sizeof(double) * (size_t)dim);
            } else {
                memcpy(bx, r->best_x, sizeof(double) * (size_t)dim);
            }
            pr.iteration = r->iterations_done + it + 1;
            pr.iterations = c->iterations * c->restarts;
            pr.evals = r->evals + (long)(it + 1) * n;
            pr.best = best;
            pr.best_x = bx;
            pr.seconds = now_s() - s->t0;
            c->progress(c->progress_user, &pr);
        }
        r->evals += (long)o->rounds * n;
        r->iterations_done += o->rounds;
        r->nonfinite += o->nonfinite;
        if (o->best > r->best) {   /* strictly better: earlier runs win ties */
            r->best = o->best;
            r->best_run = run;
            memcpy(r->best_x, o->best_x, sizeof(double) * (size_t)dim);
        }
        r->restarts_done = run + 1;
    }
}

int pso_run(const pso_config_t *c, pso_result_t *r)
{
    const int n = c->particles;
    search_t s;
    swarm_mem_t mem;
    pool_t pool;
    pthread_t th[PSO_MAX_THREADS];
    worker_t wk[PSO_MAX_THREADS];
    runner_t rn[PSO_MAX_THREADS];
    pso_result_t live;
    int i, d, run, rc = -1, nthreads;
    bool parallel_restarts;

    memset(r, 0, sizeof *r);
    r->best = -INFINITY;
    r->goal_evals = -1;
    r->goal_seconds = -1.0;
    r->goal_cpu_seconds = -1.0;
    if (pso_config_check(c) != NULL) {
        return -1;
    }
    memset(&s, 0, sizeof s);
    memset(&mem, 0, sizeof mem);
    s.c = c;
    s.t0 = now_s();
    s.cpu0 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
    for (d = 0; d < c->dim; d++) {
        s.vmax[d] = c->vmax_frac * (c->hi[d] - c->lo[d]);
    }
    s.stop = INFINITY;
    if (c->use_target) {
        s.use_stop = true;
        s.stop = c->target;
    }
    if (c->use_goal && !c->goal_continue) {
        s.use_stop = true;
        s.stop = fmin(s.stop, c->goal);
    }
    atomic_init(&s.next_run, 0);
    atomic_init(&s.stop_run, c->restarts);
    s.out = calloc((size_t)c->restarts, sizeof *s.out);
    if (s.out == NULL) {
        goto out;
    }
    for (run = 0; run < c->restarts; run++) {
        s.out[run].best = -INFINITY;
        s.out[run].goal_round = -1;
        s.out[run].stop_round = -1;
    }
    nthreads = c->threads < c->restarts ? c->threads : c->restarts;
    parallel_restarts = nthreads > 1;

    if (parallel_restarts) {
        int started = 0;
        if (c->progress != NULL) {   /* replayed in restart order at the end */
            for (run = 0; run < c->restarts; run++) {
                s.out[run].hist = malloc(sizeof(double) * (size_t)c->iterations * (size_t)(1 + c->dim));
                if (s.out[run].hist == NULL) {
                    goto out;
                }
            }
        }
        for (i = 0; i < nthreads; i++) {
            memset(&rn[i], 0, sizeof rn[i]);
            rn[i].s = &s;
            rn[i].ctx = (c->thread_ctx != NULL) ? c->thread_ctx[i] : NULL;
            if (swarm_mem_alloc(&rn[i].mem, n, c->dim) != 0) {
                swarm_mem_free(&rn[i].mem);
                break;
            }
            if (i > 0 && pthread_create(&rn[i].th, NULL, restart_worker, &rn[i]) != 0) {
                swarm_mem_free(&rn[i].mem);
                break;   /* fewer threads: the same swarms, the same result, just slower */
            }
            started++;
        }
        if (started == 0) {
            goto out;
        }
        restart_worker(&rn[0]);
        for (i = 1; i < started; i++) {
            pthread_join(rn[i].th, NULL);
        }
        for (i = 0; i < started; i++) {
            swarm_mem_free(&rn[i].mem);
        }
        combine(&s, r);
        r->evals_done = 0;
        for (run = 0; run < c->restarts; run++) {
            r->evals_done += (long)s.out[run].rounds * n;
        }
        rc = 0;
        goto out;
    }

    /* one swarm at a time, its rounds split over the pool */
    if (swarm_mem_alloc(&mem, n, c->dim) != 0) {
        goto out;
    }
    memset(&pool, 0, sizeof pool);
    pool.c = c;
    pool.nchunks = (n + PSO_CHUNK - 1) / PSO_CHUNK;
    atomic_init(&pool.next_chunk, pool.nchunks);
    atomic_init(&pool.chunks_done, 0);
    pthread_mutex_init(&pool.mu, NULL);
    pthread_cond_init(&pool.wake, NULL);
    pthread_cond_init(&pool.done_cv, NULL);
    pool.active = 1;
    for (i = 1; i < c->threads && i < pool.nchunks; i++) {
        wk[i].pool = &pool;
        wk[i].tid = i;
        if (pthread_create(&th[i], NULL, pool_worker, &wk[i]) != 0) {
            break;  /* fewer threads: same chunks, same result, just slower */
        }
        pool.active++;
    }
    memset(&live, 0, sizeof live);
    live.best = -INFINITY;
    s.live = &live;
    for (run = 0; run < c->restarts && atomic_load(&s.stop_run) == c->restarts; run++) {
        swarm_run(&s, run, &mem, &pool, NULL);
    }
    combine(&s, r);
    r->evals_done = r->evals;
    pthread_mutex_lock(&pool.mu);
    pool.quit = 1;
    pthread_cond_broadcast(&pool.wake);
    pthread_mutex_unlock(&pool.mu);
    for (i = 1; i < pool.active; i++) {
        pthread_join(th[i], NULL);
    }
    pthread_mutex_destroy(&pool.mu);
    pthread_cond_destroy(&pool.wake);
    pthread_cond_destroy(&pool.done_cv);
    rc = 0;
out:
    r->seconds = now_s() - s.t0;
    r->cpu_seconds = clock_s(CLOCK_PROCESS_CPUTIME_ID) - s.cpu0;
    swarm_mem_free(&mem);
    if (s.out != NULL) {
        for (run = 0; run < c->restarts; run++) {
            free(s.out[run].hist);
        }
    }
    free(s.out);
    return rc;
}
