/* bench-step (make bench): the head-room of the pulse fitness's integration step.
 *
 * Scores the same vectors with the firmware's cpg_step (what the fitness uses) and with
 * the matrix step (pulse_options_t.matrix_step: the exact RK4 map of the linear unit as
 * one 4x4 float mat-vec), on one thread, and prints evaluations per CPU-second of each and
 * how many fitness values differ by more than 1e-6 (docs/pso.md, "Throughput head-room").
 * Three sets of 100,000 vectors from a fixed xorshift stream: uniform in the default
 * bounds, within 1 % of the best known vector, within 5 % of the published one.
 * usage: bench-step [N]   (N vectors per set, default 100000; make bench's quick run: 20000) */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "cpg_objective.h"
#include "fitness.h"

enum { N_DEFAULT = 100000, BATCH = 64 };

static uint64_t g_rng = 0x9E3779B97F4A7C15ull;

static double uni(void)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 7;
    g_rng ^= g_rng << 17;
    return (double)(g_rng >> 11) * 0x1.0p-53;
}

static double cpu_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double score_all(const cpg_params_t *p, int n, const pulse_options_t *o, pulse_result_t *r)
{
    const double t0 = cpu_s();
    int i;
    for (i = 0; i < n; i += BATCH) {
        fit_pulse_batch(p + i, (n - i < BATCH) ? n - i : BATCH, o, r + i);
    }
    return cpu_s() - t0;
}

int main(int argc, char **argv)
{
    static const char *names[3] = { "uniform in the bounds", "within 1% of the best known",
                                    "within 5% of the published" };
    static const double best[CPG_DIM] = { 2.64765096, 0.304535566, -18.9869, 7.47693089,
                                          -0.201238388 };
    static const double pub[CPG_DIM] = { 3.10412, 0.424391, 9.28835, 9.31659, -2.99902 };
    double lo[CPG_DIM], hi[CPG_DIM];
    const long nl = (argc > 1) ? strtol(argv[1], NULL, 10) : N_DEFAULT;
    const int N = (int)nl;
    cpg_params_t *p;
    pulse_result_t *ra, *rb;
    int set;

    if (argc > 2 || nl < BATCH || nl > 10000000) {
        fprintf(stderr, "bench-step: error: usage: bench-step [N], N vectors per set in [%d, 10000000]\n",
                (int)BATCH);
        return 2;
    }
    p = malloc(sizeof *p * (size_t)N);
    ra = malloc(sizeof *ra * (size_t)N);
    rb = malloc(sizeof *rb * (size_t)N);

    if (p == NULL || ra == NULL || rb == NULL) {
        fprintf(stderr, "bench-step: error: out of memory\n");
        return 1;
    }
    cpg_default_bounds(lo, hi);
    for (set = 0; set < 3; set++) {
        pulse_options_t fw = PULSE_OPTIONS_DEFAULT, mx = PULSE_OPTIONS_DEFAULT;
        long differ = 0, flips = 0, steps = 0;
        double ta, tb;
        int i, d;
        mx.matrix_step = true;
        for (i = 0; i < N; i++) {
            double x[CPG_DIM];
            for (d = 0; d < CPG_DIM; d++) {
                if (set == 0) {
                    x[d] = lo[d] + uni() * (hi[d] - lo[d]);
                } else {
                    const double *c = (set == 1) ? best : pub;
                    const double frac = (set == 1) ? 0.01 : 0.05;
                    x[d] = c[d] * (1.0 + frac * (2.0 * uni() - 1.0));
                }
            }
            cpg_params_from_x(x, false, &p[i]);
        }
        ta = score_all(p, N, &fw, ra);
        tb = score_all(p, N, &mx, rb);
        for (i = 0; i < N; i++) {
            differ += (fabs(ra[i].fitness - rb[i].fitness) > 1e-6) ? 1 : 0;
            flips += (ra[i].fail != rb[i].fail) ? 1 : 0;
            steps += ra[i].steps;
        }
        printf("  %s (%.0f steps per vector): cpg_step %.0f, matrix step %.0f evals per "
               "CPU-second (x%.2f); fitness differs by > 1e-6 for %.2f %% (%ld feasible <-> "
               "infeasible)\n", names[set], (double)steps / N, N / ta, N / tb, ta / tb,
               100.0 * (double)differ / N, flips);
    }
    free(p);
    free(ra);
    free(rb);
    return 0;
}
