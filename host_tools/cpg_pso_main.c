/* cpg-pso: particle swarm search for the CPG pulse parameters (docs/pso.md).
 *
 * usage: cpg-pso [options]
 *   --fitness pulse|corr   fitness function (default pulse)
 *   --particles N          swarm size (default 128)
 *   --iterations N         evaluation rounds of each swarm (default 200)
 *   --neighbours K         ring topology: follow the best of particles i-K..i+K;
 *                          0 = global best (default 1)
 *   --restarts R           independent swarms, one after the other (default 6)
 *   --seed S               RNG seed, unsigned 64-bit (default 1)
 *   --threads N            threads (default 1; the result does not depend on it): with several
 *                          restarts each runs whole swarms, with one they split its rounds
 *   --w W --c1 C --c2 C    inertia and acceleration (default 0.7298, 1.49618, 1.49618)
 *   --vmax F               velocity clamp, fraction of each bound's width (default 0.2)
 *   --lo a,b,c,d,e --hi a,b,c,d,e   bounds on (Tu, Tv, s0, b, wfe)
 *   --slope-factor K       pulse slope limit, multiples of 2 pi / 3 1/s (default 3)
 *   --tau T --omega W --amp A   correlation template (default 1.91387, 2.50499, 2.5386)
 *   --rectified            search the rectified CPG (y_i = max(u_i, 0))
 *   --allow-negative-tau   let --lo reach Tu, Tv <= 0 (the reference optimiser's unbounded
 *                          search; the firmware rejects such vectors, so --out refuses them)
 *   --target F             stop after the first round whose best reaches F
 *   --goal F               stop after the first round whose best reaches F, and report when
 *                          (goal_evals, goal_seconds in the JSON)
 *   --keep-going           with --goal: report when, but run the whole search
 *   --csv FILE             convergence log (round, evals, best, parameters)
 *   --out FILE             write the firmware parameter header (atomically)
 *   --designed pso|published   which vector CPG_PARAMS_DESIGNED holds (default published)
 *   --json                 final summary as JSON on stdout
 *   --quiet                no progress line
 * Exit status: 0 done, 2 bad input or an output that cannot be written. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "cpg_objective.h"
#include "params_header.h"
#include "pso.h"

static const char *PROG = "cpg-pso";

/* The convergence log is written to a temporary file and renamed at the end; SIGINT,
   SIGTERM or SIGHUP during the search removes it (unlink and _exit are async-signal-safe)
   and exits with 128 + the signal, so an interrupted search leaves nothing behind. */
static const char *volatile g_csv_tmp;

static void on_stop_signal(int sig)
{
    if (g_csv_tmp != NULL) {
        (void)unlink(g_csv_tmp);
    }
    _exit(128 + sig);
}

static void remove_on_signal(const char *tmp)
{
    struct sigaction sa;
    g_csv_tmp = tmp;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

typedef struct {
    FILE *csv;
    bool quiet;
    bool tty;
    double last_print_s;
    int dim;
} progress_t;

static void on_progress(void *user, const pso_progress_t *pr)
{
    progress_t *p = user;
    if (p->csv != NULL) {
        int d;
        fprintf(p->csv, "%d,%ld,%.9g", pr->iteration, pr->evals, pr->best);
        for (d = 0; d < p->dim; d++) {
            fprintf(p->csv, ",%.9g", pr->best_x[d]);
        }
        fputc('\n', p->csv);
    }
    if (!p->quiet && (pr->seconds - p->last_print_s >= 0.5 || pr->iteration == pr->iterations)) {
        const double rate = (pr->seconds > 0.0) ? (double)pr->evals / pr->seconds : 0.0;
        const double eta = (pr->iteration > 0)
            ? pr->seconds / pr->iteration * (pr->iterations - pr->iteration) : 0.0;
        fprintf(stderr, "%siter %d/%d  best %.6f  %.0f evals/s  ETA %.1f s%s",
                p->tty ? "\r" : "", pr->iteration, pr->iterations, pr->best, rate, eta,
                p->tty ? "   " : "\n");
        p->last_print_s = pr->seconds;
    }
}

static void need_arg(int i, int argc, const char *opt)
{
    if (i + 1 >= argc) {
        cli_die(PROG, "option %s needs a value", opt);
    }
}

static int arg_int(const char *opt, const char *v)
{
    int x;
    if (!cli_int(v, &x)) {
        cli_die(PROG, "%s: malformed integer '%s'", opt, v);
    }
    return x;
}

static void arg_bounds(const char *opt, const char *v, double *out)
{
    const int k = cli_doubles(v, out, CPG_DIM);
    if (k < 0) {
        cli_die(PROG, "%s: malformed number in '%s'", opt, v);
    }
    if (k != CPG_DIM) {
        cli_die(PROG, "%s: '%s' has %d values, want 5 (Tu,Tv,s0,b,wfe)", opt, v, k);
    }
}

static void json_params(FILE *f, const double *x)
{
    fprintf(f, "{\"Tu\": %.9g, \"Tv\": %.9g, \"s0\": %.9g, \"b\": %.9g, \"wfe\": %.9g}",
            x[0], x[1], x[2], x[3], x[4]);
}

int main(int argc, char **argv)
{
    static const char *names[CPG_DIM] = { "Tu", "Tv", "s0", "b", "wfe" };
    pso_config_t cfg;
    cpg_objective_t obj;
    pso_result_t res;
    progress_t prog;
    cpg_eval_ctx_t *ctx;
    void *ctxp[PSO_MAX_THREADS];
    const char *csv_path = NULL, *out_path = NULL;
    char csv_tmp[4096] = "";
    bool json = false, ship_pso = false;
    char options[1024], target_txt[64] = "", swarm_txt[64] = "";
    const char *problem;
    int i, d;
    bool allow_negative_tau = false;

    pso_config_defaults(&cfg);
    cfg.dim = CPG_DIM;
    cpg_default_bounds(cfg.lo, cfg.hi);
    memset(&obj, 0, sizeof obj);
    obj.kind = FITNESS_PULSE;
    {
        const pulse_options_t po = PULSE_OPTIONS_DEFAULT;
        const corr_template_t ct = CORR_TEMPLATE_DEFAULT;
        obj.pulse = po;
        obj.tem = ct;
    }
    memset(&prog, 0, sizeof prog);
    prog.dim = CPG_DIM;

    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--json") == 0) { json = true; continue; }
        if (strcmp(a, "--quiet") == 0) { prog.quiet = true; continue; }
        if (strcmp(a, "--keep-going") == 0) { cfg.goal_continue = true; continue; }
        if (cli_objective_option(PROG, argc, argv, &i, &obj, &allow_negative_tau)) { continue; }
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            printf("usage: cpg-pso [--fitness pulse|corr] [--particles N] [--iterations N]\n"
                   "  [--neighbours K] [--restarts R] [--goal F [--keep-going]]\n"
                   "  [--seed S] [--threads N] [--w W] [--c1 C] [--c2 C] [--vmax F]\n"
                   "  [--lo a,b,c,d,e] [--hi a,b,c,d,e] [--slope-factor K] [--tau T]\n"
                   "  [--omega W] [--amp A] [--rectified] [--allow-negative-tau] [--target F] [--csv FILE]\n"
                   "  [--out FILE] [--designed pso|published] [--json] [--quiet]\n");
            return 0;
        }
        if (strncmp(a, "--", 2) != 0) {
            cli_die(PROG, "unexpected argument '%s'", a);
        }
        need_arg(i, argc, a);
        {
            const char *v = argv[++i];
            if (strcmp(a, "--particles") == 0) {
                cfg.particles = arg_int(a, v);
            } else if (strcmp(a, "--iterations") == 0) {
                cfg.iterations = arg_int(a, v);
            } else if (strcmp(a, "--seed") == 0) {
                if (!cli_u64(v, &cfg.seed)) {
                    cli_die(PROG, "--seed: malformed unsigned integer '%s'", v);
                }
            } else if (strcmp(a, "--threads") == 0) {
                cfg.threads = arg_int(a, v);
            } else if (strcmp(a, "--w") == 0) {
                cfg.w = cli_arg_double(PROG, a, v);
            } else if (strcmp(a, "--c1") == 0) {
                cfg.c1 = cli_arg_double(PROG, a, v);
            } else if (strcmp(a, "--c2") == 0) {
                cfg.c2 = cli_arg_double(PROG, a, v);
            } else if (strcmp(a, "--neighbours") == 0) {
                cfg.neighbours = arg_int(a, v);
            } else if (strcmp(a, "--restarts") == 0) {
                cfg.restarts = arg_int(a, v);
            } else if (strcmp(a, "--goal") == 0) {
                cfg.use_goal = true;
                cfg.goal = cli_arg_double(PROG, a, v);
            } else if (strcmp(a, "--vmax") == 0) {
                cfg.vmax_frac = cli_arg_double(PROG, a, v);
            } else if (strcmp(a, "--lo") == 0) {
                arg_bounds(a, v, cfg.lo);
            } else if (strcmp(a, "--hi") == 0) {
                arg_bounds(a, v, cfg.hi);
            } else if (strcmp(a, "--target") == 0) {
                cfg.use_target = true;
                cfg.target = cli_arg_double(PROG, a, v);
            } else if (strcmp(a, "--csv") == 0) {
                csv_path = v;
            } else if (strcmp(a, "--out") == 0) {
                out_path = v;
            } else if (strcmp(a, "--designed") == 0) {
                if (strcmp(v, "pso") == 0) {
                    ship_pso = true;
                } else if (strcmp(v, "published") == 0) {
                    ship_pso = false;
                } else {
                    cli_die(PROG, "--designed: unknown choice '%s' (want pso or published)", v);
                }
            } else {
                cli_die(PROG, "unknown option '%s'", a);
            }
        }
    }

    for (d = 0; d < CPG_DIM; d++) {
        if (cfg.lo[d] > cfg.hi[d]) {
            cli_die(PROG, "bounds: %s min %g > max %g", names[d], cfg.lo[d], cfg.hi[d]);
        }
    }
    for (d = 0; d < 2; d++) {
        if (!allow_negative_tau && !(cfg.lo[d] > 0.0)) {
            cli_die(PROG, "bounds: %s min %g: the firmware rejects non-positive time constants "
                    "(cpg_params_valid); --allow-negative-tau searches them anyway", names[d],
                    cfg.lo[d]);
        }
    }
    if (cfg.particles < 1) {
        cli_die(PROG, "--particles must be at least 1, got %d", cfg.particles);
    }
    if (cfg.iterations < 1) {
        cli_die(PROG, "--iterations must be at least 1, got %d", cfg.iterations);
    }
    if (cfg.neighbours < 0) {
        cli_die(PROG, "--neighbours must be 0 (global best) or more, got %d", cfg.neighbours);
    }
    if (cfg.goal_continue && !cfg.use_goal) {
        cli_die(PROG, "--keep-going is for --goal F (report when F was reached, run the whole search)");
    }
    if (cfg.restarts < 1) {
        cli_die(PROG, "--restarts must be at least 1, got %d", cfg.restarts);
    }
    if (cfg.threads < 1 || cfg.threads > PSO_MAX_THREADS) {
        cli_die(PROG, "--threads must be 1..%d, got %d", PSO_MAX_THREADS, cfg.threads);
    }
    if (out_path != NULL && !cli_path_writable(out_path)) {
        cli_die(PROG, "--out: cannot write '%s'", out_path);
    }
    if (csv_path != NULL) {
        int fd;
        if (!cli_path_writable(csv_path) ||
            snprintf(csv_tmp, sizeof csv_tmp, "%s.tmp.XXXXXX", csv_path) >= (int)sizeof csv_tmp ||
            (fd = mkstemp(csv_tmp)) < 0 || (prog.csv = fdopen(fd, "w")) == NULL) {
            cli_die(PROG, "--csv: cannot write '%s'", csv_path);
        }
        remove_on_signal(csv_tmp);
        fprintf(prog.csv, "iteration,evals,best,Tu,Tv,s0,b,wfe\n");
    }

    cfg.eval = cpg_eval;
    ctx = cpg_eval_ctx_new(&obj, cfg.threads);
    if (ctx == NULL) {
        cli_die(PROG, "cannot set up the fitness (template tau/omega/amp must be finite "
                      "and give a non-constant signal)");
    }
    for (i = 0; i < cfg.threads; i++) {
        ctxp[i] = &ctx[i];
    }
    cfg.thread_ctx = ctxp;
    cfg.progress = on_progress;
    cfg.progress_user = &prog;
    prog.tty = isatty(STDERR_FILENO) != 0;
    problem = pso_config_check(&cfg);
    if (problem != NULL) {
        cli_die(PROG, "%s", problem);
    }

    if (pso_run(&cfg, &res) != 0) {
        cli_die(PROG, "the swarm could not run (out of memory?)");
    }
    if (prog.tty && !prog.quiet) {
        fputc('\n', stderr);
    }
    if (prog.csv != NULL) {
        if (fclose(prog.csv) != 0 || rename(csv_tmp, csv_path) != 0) {
            unlink(csv_tmp);
            cli_die(PROG, "--csv: cannot write '%s'", csv_path);
        }
    }

    if (cfg.use_target) {
        snprintf(target_txt, sizeof target_txt, " target=%.9g", cfg.target);
    }
    if (cfg.use_goal && !cfg.goal_continue) {   /* a stop: the result depends on it */
        const size_t k = strlen(target_txt);
        snprintf(target_txt + k, sizeof target_txt - k, " goal=%.9g", cfg.goal);
    }
    /* a single global-best swarm is what every header before these options recorded
     * (without naming it); other searches name their topology and restarts */
    if (cfg.neighbours != 0 || cfg.restarts != 1) {
        snprintf(swarm_txt, sizeof swarm_txt, " neighbours=%d restarts=%d", cfg.neighbours,
                 cfg.restarts);
    }
    snprintf(options, sizeof options,
             "fitness=%s particles=%d iterations=%d w=%.9g c1=%.9g c2=%.9g vmax=%.9g "
             "lo=%.9g,%.9g,%.9g,%.9g,%.9g hi=%.9g,%.9g,%.9g,%.9g,%.9g slope_factor=%.9g "
             "template=%.9g,%.9g,%.9g rectified=%d%s%s",
             fitness_kind_name(obj.kind), cfg.particles, cfg.iterations, cfg.w, cfg.c1, cfg.c2,
             cfg.vmax_frac, cfg.lo[0], cfg.lo[1], cfg.lo[2], cfg.lo[3], cfg.lo[4], cfg.hi[0],
             cfg.hi[1], cfg.hi[2], cfg.hi[3], cfg.hi[4], obj.pulse.slope_factor,
             obj.tem.tau_per_s, obj.tem.w_rad_s, obj.tem.amp, obj.rectified ? 1 : 0,
             swarm_txt, target_txt);

    if (!isfinite(res.best)) {
        cpg_eval_ctx_free(ctx, cfg.threads);
        fprintf(stderr, "%s: error: no finite fitness in %ld evaluations\n", PROG, res.evals);
        return 1;
    }

    if (out_path != NULL) {
        static char text[8192];
        char err[512];
        params_header_info_t h;
        const cpg_params_t pub = CPG_PARAMS_PUBLISHED;
        double fpub;
        cpg_params_from_x(res.best_x, obj.rectified, &h.pso);
        if (!cpg_params_valid(&h.pso)) {
            cpg_eval_ctx_free(ctx, cfg.threads);
            cli_die(PROG, "--out: the best vector (Tu %g, Tv %g) is not one the firmware accepts "
                    "(cpg_params_valid: Tu, Tv >= 1e-4 s); no header written",
                    (double)h.pso.tu_s, (double)h.pso.tv_s);
        }
        {
            const double xpub[CPG_DIM] = { pub.tu_s, pub.tv_s, pub.s0, pub.b, pub.wfe };
            cpg_eval(&ctx[0], xpub, 1, CPG_DIM, &fpub);
        }
        h.pso_fitness = res.best;
        h.published_fitness = fpub;
        h.fitness_kind = fitness_kind_name(obj.kind);
        h.ship_pso = ship_pso;
        h.seed = cfg.seed;
        h.options = options;
        h.evals = res.evals;
        if (!params_header_text(&h, text, sizeof text) ||
            !cli_write_atomic(out_path, text, err, sizeof err)) {
            cpg_eval_ctx_free(ctx, cfg.threads);
            cli_die(PROG, "--out: %s", err);
        }
    }

    if (json) {
        printf("{\"fitness_kind\": \"%s\", \"best\": %.9g, \"params\": ",
               fitness_kind_name(obj.kind), res.best);
        json_params(stdout, res.best_x);
        printf(", \"evals\": %ld, \"evals_done\": %ld, \"iterations\": %d, \"nonfinite\": %ld, "
               "\"seconds\": %.4f, \"evals_per_s\": %.0f, \"cpu_seconds\": %.4f, \"evals_per_cpu_s\": %.0f, "
               "\"restarts\": %d, \"best_run\": %d, \"goal_evals\": %ld, "
               "\"goal_seconds\": %.4f, \"goal_cpu_seconds\": %.4f, "
               "\"seed\": %llu, \"threads\": %d, \"particles\": %d, \"options\": \"%s\"}\n",
               res.evals, res.evals_done, res.iterations_done, res.nonfinite, res.seconds,
               res.seconds > 0.0 ? (double)res.evals_done / res.seconds : 0.0, res.cpu_seconds,
               res.cpu_seconds > 0.0 ? (double)res.evals_done / res.cpu_seconds : 0.0,
               res.restarts_done, res.best_run, res.goal_evals, res.goal_seconds,
               res.goal_cpu_seconds, (unsigned long long)cfg.seed, cfg.threads, cfg.particles, options);
    } else {
        printf("best %.9g at Tu=%.9g Tv=%.9g s0=%.9g b=%.9g wfe=%.9g (%ld evals, %.3f s)\n",
               res.best, res.best_x[0], res.best_x[1], res.best_x[2], res.best_x[3],
               res.best_x[4], res.evals, res.seconds);
    }
    cpg_eval_ctx_free(ctx, cfg.threads);
    return 0;
}
