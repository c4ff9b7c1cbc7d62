/* PSO: convergence on sphere and Rosenbrock from a fixed seed, reproducibility across
 * thread counts (generic and CPG objective), ring topology and restarts, NaN/Inf never a
 * best, config checks. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "cpg_objective.h"
#include "pso.h"

/* maximise -sum x^2, optimum 0 at the origin (shifted to 1.5 to avoid a centred box) */
static void sphere(void *ctx, const double *x, int n, int dim, double *f)
{
    int i, d;
    (void)ctx;
    for (i = 0; i < n; i++) {
        double s = 0.0;
        for (d = 0; d < dim; d++) {
            const double z = x[i * dim + d] - 1.5;
            s += z * z;
        }
        f[i] = -s;
    }
}

static void rosenbrock(void *ctx, const double *x, int n, int dim, double *f)
{
    int i, d;
    (void)ctx;
    for (i = 0; i < n; i++) {
        double s = 0.0;
        for (d = 0; d + 1 < dim; d++) {
            const double a = x[i * dim + d], b = x[i * dim + d + 1];
            s += 100.0 * (b - a * a) * (b - a * a) + (1.0 - a) * (1.0 - a);
        }
        f[i] = -s;
    }
}

/* sphere, but NaN where x0 > 1 and +Inf where x0 < -4: neither may become a best */
static void poisoned(void *ctx, const double *x, int n, int dim, double *f)
{
    int i;
    sphere(ctx, x, n, dim, f);
    for (i = 0; i < n; i++) {
        if (x[i * dim] > 1.0) {
            f[i] = NAN;
        } else if (x[i * dim] < -4.0) {
            f[i] = INFINITY;
        }
    }
}

static pso_config_t box(int dim, double lo, double hi, pso_eval_fn fn)
{
    pso_config_t c;
    int d;
    pso_config_defaults(&c);
    c.dim = dim;
    for (d = 0; d < dim; d++) {
        c.lo[d] = lo;
        c.hi[d] = hi;
    }
    c.eval = fn;
    c.seed = 42;
    c.neighbours = 0;  /* one global-best swarm unless a test says otherwise */
    c.restarts = 1;
    return c;
}

static void test_sphere(void **state)
{
    pso_config_t c = box(5, -5.0, 5.0, sphere);
    pso_result_t r;
    int d;
    (void)state;
    c.particles = 30;
    c.iterations = 300;
    assert_int_equal(pso_run(&c, &r), 0);
    assert_true(r.best > -1e-12);
    for (d = 0; d < 5; d++) {
        assert_true(fabs(r.best_x[d] - 1.5) < 1e-6);
    }
    assert_int_equal(r.evals, 30L * 300L);
    assert_int_equal(r.iterations_done, 300);
}

static void test_rosenbrock(void **state)
{
    pso_config_t c = box(2, -2.0, 2.0, rosenbrock);
    pso_result_t r;
    (void)state;
    c.particles = 40;
    c.iterations = 800;
    assert_int_equal(pso_run(&c, &r), 0);
    assert_true(r.best > -1e-8);
    assert_true(fabs(r.best_x[0] - 1.0) < 1e-3 && fabs(r.best_x[1] - 1.0) < 1e-3);
    /* 4-D Rosenbrock (a curved valley in more dimensions) */
    c = box(4, -2.0, 2.0, rosenbrock);
    c.particles = 60;
    c.iterations = 3000;
    assert_int_equal(pso_run(&c, &r), 0);
    assert_true(r.best > -1e-4);
}

static void test_target_stops_early(void **state)
{
    pso_config_t c = box(3, -5.0, 5.0, sphere);
    pso_result_t r;
    (void)state;
    c.use_target = true;
    c.target = -1e-2;
    assert_int_equal(pso_run(&c, &r), 0);
    assert_true(r.best >= -1e-2);
    assert_true(r.iterations_done < c.iterations);
}

static void test_nonfinite_never_best(void **state)
{
    pso_config_t c = box(2, -5.0, 5.0, poisoned);
    pso_result_t r;
    (void)state;
    c.iterations = 200;
    assert_int_equal(pso_run(&c, &r), 0);
    assert_true(isfinite(r.best));
    assert_true(r.nonfinite > 0);
    assert_true(r.best_x[0] <= 1.0 && r.best_x[0] >= -4.0);
    /* the true optimum (1.5, 1.5) is NaN here; the best feasible one is x0 = 1 */
    assert_true(fabs(r.best_x[0] - 1.0) < 1e-3);
}

static void test_bounds_respected(void **state)
{
    /* optimum 1.5 outside the box [-3, 0]: the best sits on the bound */
    pso_config_t c = box(3, -3.0, 0.0, sphere);
    pso_result_t r;
    int d;
    (void)state;
    assert_int_equal(pso_run(&c, &r), 0);
    for (d = 0; d < 3; d++) {
        assert_true(r.best_x[d] == 0.0);
    }
}

static void test_threads_reproducible_generic(void **state)
{
    pso_config_t c = box(4, -2.0, 2.0, rosenbrock);
    pso_result_t r1, r2, r3;
    (void)state;
    c.particles = 37;  /* not a multiple of the thread count */
    c.iterations = 200;
    c.threads = 1;
    assert_int_equal(pso_run(&c, &r1), 0);
    c.threads = 2;
    assert_int_equal(pso_run(&c, &r2), 0);
    c.threads = 5;
    assert_int_equal(pso_run(&c, &r3), 0);
    assert_true(memcmp(r1.best_x, r2.best_x, sizeof r1.best_x) == 0 && r1.best == r2.best);
    assert_true(memcmp(r1.best_x, r3.best_x, sizeof r1.best_x) == 0 && r1.best == r3.best);
    c.seed = 43;  /* and the seed matters */
    assert_int_equal(pso_run(&c, &r2), 0);
    assert_true(memcmp(r1.best_x, r2.best_x, sizeof r1.best_x) != 0);
}

/* Ring topology (each particle follows its neighbours' best): also converges, on a path
 * of its own, and a ring that spans the swarm is the global best. */
static void test_ring_topology(void **state)
{
    pso_config_t c = box(2, -2.0, 2.0, rosenbrock);
    pso_result_t rg, rr, rw;
    (void)state;
    c.particles = 40;
    c.iterations = 800;
    assert_int_equal(pso_run(&c, &rg), 0);
    c.neighbours = 1;
    assert_int_equal(pso_run(&c, &rr), 0);
    assert_true(rr.best > -1e-8);
    assert_true(fabs(rr.best_x[0] - 1.0) < 1e-3 && fabs(rr.best_x[1] - 1.0) < 1e-3);
    assert_true(memcmp(rg.best_x, rr.best_x, sizeof rg.best_x) != 0);
    c.neighbours = 20;  /* 2 k + 1 >= 40: every particle sees the whole swarm */
    assert_int_equal(pso_run(&c, &rw), 0);
    assert_true(memcmp(rg.best_x, rw.best_x, sizeof rg.best_x) == 0 && rg.best == rw.best);
}

/* Restarts: R independent swarms; swarm 0 is the single-swarm run of the same seed, so
 * the best of R is at least its best; the target stops the whole search. */
static void test_restarts(void **state)
{
    pso_config_t c = box(4, -2.0, 2.0, rosenbrock);
    pso_result_t r1, r3, rt;
    (void)state;
    c.particles = 12;
    c.iterations = 60;
    c.neighbours = 1;
    assert_int_equal(pso_run(&c, &r1), 0);
    assert_int_equal(r1.restarts_done, 1);
    c.restarts = 3;
    assert_int_equal(pso_run(&c, &r3), 0);
    assert_int_equal(r3.restarts_done, 3);
    assert_int_equal(r3.evals, 3L * 12L * 60L);
    assert_int_equal(r3.iterations_done, 3 * 60);
    assert_true(r3.best >= r1.best);
    assert_true(r3.best_run >= 0 && r3.best_run < 3);
    if (r3.best_run == 0) {
        assert_true(r3.best == r1.best);
    }
    /* with goal_continue a goal is recorded, not a stop; a target stops after that round */
    c.use_goal = true;
    c.goal = r1.best;
    c.goal_continue = true;
    assert_int_equal(pso_run(&c, &rt), 0);
    assert_true(rt.goal_evals > 0 && rt.goal_evals <= 12L * 60L);
    assert_int_equal(rt.evals, 3L * 12L * 60L);
    c.use_target = true;
    c.target = r1.best;
    assert_int_equal(pso_run(&c, &rt), 0);
    assert_int_equal(rt.evals, rt.goal_evals);
    assert_int_equal(rt.restarts_done, 1);
    /* a goal alone stops too (issue 25: the common case returns early) */
    c.use_target = false;
    c.goal_continue = false;
    assert_int_equal(pso_run(&c, &rt), 0);
    assert_int_equal(rt.evals, rt.goal_evals);
    assert_int_equal(rt.restarts_done, 1);
}

/* The progress of every round, for comparing runs. */
typedef struct {
    int n;
    int iteration[400];
    long evals[400];
    double best[400];
    double x0[400];
} trace_t;

static void record(void *user, const pso_progress_t *pr)
{
    trace_t *t = user;
    if (t->n < 400) {
        t->iteration[t->n] = pr->iteration;
        t->evals[t->n] = pr->evals;
        t->best[t->n] = pr->best;
        t->x0[t->n] = pr->best_x[0];
        t->n++;
    }
}

/* A goal that a later swarm reaches first: the search stops after that swarm's round, as
 * one thread would, whatever the threads (which run swarms side by side and abandon the
 * later ones); the progress is the same round by round. */
static void test_goal_stop_threads(void **state)
{
    pso_config_t c = box(3, -2.0, 2.0, rosenbrock);
    pso_result_t full, r[3];
    static trace_t tr[3];
    int k;
    (void)state;
    c.particles = 10;
    c.iterations = 30;
    c.neighbours = 1;
    c.restarts = 5;
    /* the first seed whose best comes from a middle swarm (2 or 3 of 0..4) */
    for (c.seed = 1; c.seed < 200; c.seed++) {
        assert_int_equal(pso_run(&c, &full), 0);
        if (full.best_run >= 2 && full.best_run <= 3) {
            break;
        }
    }
    assert_true(full.best_run >= 2 && full.best_run <= 3);
    c.use_goal = true;
    c.goal = full.best;
    c.progress = record;
    for (k = 0; k < 3; k++) {
        c.threads = k + 1;
        c.progress_user = &tr[k];
        assert_int_equal(pso_run(&c, &r[k]), 0);
        assert_true(r[k].best == full.best);
        assert_int_equal(r[k].best_run, full.best_run);
        assert_int_equal(r[k].restarts_done, full.best_run + 1);
        assert_int_equal(r[k].evals, r[k].goal_evals);
        assert_true(r[k].evals < full.evals);
        assert_true(r[k].evals_done >= r[k].evals);
        assert_int_equal(r[k].evals, r[0].evals);
        assert_int_equal(r[k].iterations_done, r[0].iterations_done);
        assert_true(memcmp(r[k].best_x, r[0].best_x, sizeof r[0].best_x) == 0);
        assert_int_equal(tr[k].n, r[k].iterations_done);
        assert_true(memcmp(tr[k].iteration, tr[0].iteration, sizeof tr[0].iteration) == 0);
        assert_true(memcmp(tr[k].evals, tr[0].evals, sizeof tr[0].evals) == 0);
        assert_true(memcmp(tr[k].best, tr[0].best, sizeof tr[0].best) == 0);
        assert_true(memcmp(tr[k].x0, tr[0].x0, sizeof tr[0].x0) == 0);
    }
    assert_int_equal(r[0].evals_done, r[0].evals);   /* one thread does no more */
}

static void test_threads_reproducible_restarts(void **state)
{
    pso_config_t c = box(3, -2.0, 2.0, rosenbrock);
    pso_result_t r1, r2;
    (void)state;
    c.particles = 21;
    c.iterations = 50;
    c.neighbours = 1;
    c.restarts = 4;
    c.threads = 1;
    assert_int_equal(pso_run(&c, &r1), 0);
    c.threads = 3;
    assert_int_equal(pso_run(&c, &r2), 0);
    assert_true(memcmp(r1.best_x, r2.best_x, sizeof r1.best_x) == 0 && r1.best == r2.best);
    assert_int_equal(r1.best_run, r2.best_run);
}

static void run_cpg(int threads, pso_result_t *r)
{
    cpg_objective_t obj;
    const pulse_options_t po = PULSE_OPTIONS_DEFAULT;
    pso_config_t c;
    cpg_eval_ctx_t *ctx;
    void *ctxp[2];
    memset(&obj, 0, sizeof obj);
    obj.kind = FITNESS_PULSE;
    obj.pulse = po;
    pso_config_defaults(&c);
    c.dim = CPG_DIM;
    cpg_default_bounds(c.lo, c.hi);
    c.particles = 24;
    c.iterations = 40;
    c.seed = 7;
    c.threads = threads;
    ctx = cpg_eval_ctx_new(&obj, 2);
    assert_non_null(ctx);
    ctxp[0] = &ctx[0];
    ctxp[1] = &ctx[1];
    c.thread_ctx = ctxp;
    c.eval = cpg_eval;
    assert_int_equal(pso_run(&c, r), 0);
    cpg_eval_ctx_free(ctx, 2);
}

static void test_threads_reproducible_cpg(void **state)
{
    pso_result_t r1, r2;
    (void)state;
    run_cpg(1, &r1);
    run_cpg(2, &r2);
    assert_true(r1.best > 0.0);
    assert_true(memcmp(r1.best_x, r2.best_x, sizeof r1.best_x) == 0 && r1.best == r2.best);
}

static void test_config_check(void **state)
{
    pso_config_t c = box(2, -1.0, 1.0, sphere);
    pso_result_t r;
    (void)state;
    assert_null(pso_config_check(&c));
    c.particles = 0;
    assert_non_null(pso_config_check(&c));
    assert_int_equal(pso_run(&c, &r), -1);
    c = box(2, -1.0, 1.0, sphere);
    c.iterations = 0;
    assert_non_null(pso_config_check(&c));
    c = box(2, -1.0, 1.0, sphere);
    c.lo[1] = 2.0;
    assert_non_null(pso_config_check(&c));
    c = box(2, -1.0, 1.0, sphere);
    c.vmax_frac = 0.0;
    assert_non_null(pso_config_check(&c));
    c = box(2, -1.0, 1.0, sphere);
    c.w = NAN;
    assert_non_null(pso_config_check(&c));
    c = box(2, -1.0, 1.0, sphere);
    c.neighbours = -1;
    assert_non_null(pso_config_check(&c));
    c = box(2, -1.0, 1.0, sphere);
    c.restarts = 0;
    assert_non_null(pso_config_check(&c));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_rosenbrock),
        cmocka_unit_test(test_target_stops_early),
        cmocka_unit_test(test_nonfinite_never_best),
        cmocka_unit_test(test_bounds_respected),
        cmocka_unit_test(test_threads_reproducible_generic),
        cmocka_unit_test(test_ring_topology),
        cmocka_unit_test(test_restarts),
        cmocka_unit_test(test_threads_reproducible_restarts),
        cmocka_unit_test(test_goal_stop_threads),
        cmocka_unit_test(test_threads_reproducible_cpg),
        cmocka_unit_test(test_config_check),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
