/* Particle swarm optimisation (maximisation), bounded, seeded, multi-threaded.
 *
 * Synchronous PSO: every round evaluates the whole swarm, then updates the personal bests
 * in particle order, then moves every particle with its own random stream. With several
 * restarts the threads run whole swarms side by side; with one, they split its rounds
 * (pso.c). The result therefore depends only on the seed and the options, never on the
 * number of threads or on timing.
 *
 *   v <- w v + c1 r1 (pbest - x) + c2 r2 (sbest - x),  |v_d| <= vmax_frac (hi_d - lo_d)
 *   x <- clamp(x + v, lo, hi); a component that hits a bound has its velocity zeroed.
 *
 * sbest is the best personal best of the particle's ring neighbours i-k .. i+k
 * (neighbours = k, the default 1) or, with neighbours = 0, of the whole swarm (global
 * best). `restarts` swarms run one after the other, each from fresh random positions
 * (particle i of swarm r draws from stream r * particles + i); the result is the best of
 * all. Defaults are Clerc and Kennedy's constriction (w = 0.7298, c1 = c2 = 1.49618).
 * Non-finite fitness values never become a personal or global best. */
#ifndef HOST_TOOLS_PSO_H
#define HOST_TOOLS_PSO_H

#include <stdbool.h>
#include <stdint.h>

#define PSO_MAX_DIM     16
#define PSO_MAX_THREADS 64

/* Defaults (docs/pso.md, "Why these defaults": measured over seeds 1..100). */
#define PSO_DEFAULT_PARTICLES  128
#define PSO_DEFAULT_ITERATIONS 200
#define PSO_DEFAULT_NEIGHBOURS 1
#define PSO_DEFAULT_RESTARTS   6

/* Evaluates n points x[i * dim + d] into f[i]. ctx is the calling thread's context. */
typedef void (*pso_eval_fn)(void *ctx, const double *x, int n, int dim, double *f);

typedef struct {
    int iteration;       /* evaluation rounds done (1 = the initial swarm) */
    int iterations;      /* rounds planned                                 */
    long evals;          /* fitness evaluations so far                     */
    double best;         /* global best fitness so far (-inf if none)      */
    const double *best_x;
    double seconds;      /* wall time since the start (display only)       */
} pso_progress_t;

typedef void (*pso_progress_fn)(void *user, const pso_progress_t *pr);

typedef struct {
    int dim;
    double lo[PSO_MAX_DIM], hi[PSO_MAX_DIM];
    int particles;        /* > 0 */
    int iterations;       /* > 0, evaluation rounds of each swarm */
    double w, c1, c2;     /* inertia, cognitive and social coefficients */
    double vmax_frac;     /* velocity clamp as a fraction of the bound width, > 0 */
    uint64_t seed;
    int threads;          /* 1 .. PSO_MAX_THREADS */
    int neighbours;       /* 0: global best; k > 0: ring, each particle follows the
                             best personal best of particles i-k .. i+k           */
    int restarts;         /* >= 1 independent swarms, one after the other         */
    bool use_target;      /* stop after the round where best >= target */
    double target;
    bool use_goal;        /* record when best first reaches goal, and stop after that
                             round unless goal_continue                             */
    double goal;
    bool goal_continue;   /* with use_goal: record it, run the whole search         */
    pso_eval_fn eval;
    void **thread_ctx;    /* [threads] context handed to eval, one per thread; the
                             values may differ, the fitness computed with each must not */
    pso_progress_fn progress;  /* optional, called after every round, main thread */
    void *progress_user;
} pso_config_t;

typedef struct {
    double best;                 /* -inf if no finite fitness was ever seen */
    double best_x[PSO_MAX_DIM];
    long evals;                  /* evaluations the result is made of (as one thread
                                    would do them: never depends on the threads) */
    long evals_done;             /* evaluations done: more than evals when swarms run
                                    side by side and an earlier one stopped the search */
    int iterations_done;         /* rounds, over all restarts                */
    long nonfinite;              /* evaluations that returned NaN or Inf     */
    double seconds;              /* wall time of the run                     */
    double cpu_seconds;          /* CPU time of the process during the run   */
    int restarts_done;           /* swarms run (fewer than asked after target) */
    int best_run;                /* the swarm (0-based) that found best      */
    long goal_evals;             /* evaluations when best first >= goal, or -1 */
    double goal_seconds;         /* wall time then, or -1                    */
    double goal_cpu_seconds;     /* CPU time then, or -1                     */
} pso_result_t;

/* Fills the defaults (no problem-specific fields). */
void pso_config_defaults(pso_config_t *c);

/* NULL if the config is usable, else a message naming the problem. */
const char *pso_config_check(const pso_config_t *c);

/* 0 on success; -1 on a bad config or if memory or threads cannot be had. */
int pso_run(const pso_config_t *c, pso_result_t *r);

#endif /* HOST_TOOLS_PSO_H */
