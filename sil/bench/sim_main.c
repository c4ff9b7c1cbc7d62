/* sil-sim: the simulator node of the SIL bench. MuJoCo through models/nao_sim.h, driven in
 * lockstep with the controller node over LCM: publish sensor frame k, wait for the command
 * (and telemetry) answering k, apply it, advance 10 ms, repeat. Applies the scenario's
 * pushes, detects falls and swing-foot touchdown, adds seeded sensor noise on request, logs
 * every tick and writes the run's output folder. Protocol and formats: docs/sil.md; the
 * files of the node: sim_run.h. This file: arguments, set-up and teardown.
 *
 * usage: sil-sim SCENARIO.ini [--set section.key=value ...] [--out DIR] [--scene XML]
 *                [--lcm URL [--lcm-up URL] | --inproc] [--check] [--quiet] [--out-label DIR]
 *                [--hops FILE]
 * --lcm-up URL: receive the controller's answers there rather than on --lcm (sil-run gives each
 * direction its own udpm port: no node's receive thread then wakes up for its own datagrams).
 * (--out-label: the folder named in the closing message; sil-run gives the final one)
 * --hops FILE: the controller's per-frame timestamps (sil-ctl --hops FILE), read after the
 * run for run.json "transport_hops_us" (sil/transport/sil_hops.h); removed once read.
 * --inproc: the controller node's handlers (sil/nodes/ctl_node_core.c) run in this process on the
 * same LCM instance (memq://): the same encoded messages, the same log, no network.
 * exit: 0 run complete; 1 bench failure (lockstep, controller, I/O); 2 bad input. */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdlib.h>
#include <string.h>

#include "sil_util.h"
#include "sim_run.h"

#define MAX_SETS 64

/* The command line's inputs that are not the run's own. */
typedef struct {
    const char *path, *sets[MAX_SETS];
    int n_sets;
    bool check_only, scene_set, lcm_set;
    char out_buf[512];                  /* the default output folder, build/sil/<name> */
} args_t;

/* MuJoCo's stage timers (mjData.timer) count only when mjcb_time is set: microseconds. */
static mjtNum mj_clock_us(void) { return (mjtNum)sil_now_ns() * 1e-3; }

/* ---- arguments ---------------------------------------------------------------------------- */

static int usage(void)
{
    fprintf(stderr, "usage: sil-sim SCENARIO.ini [--set section.key=value ...] [--out DIR] "
                    "[--scene XML] [--lcm URL [--lcm-up URL] | --inproc] [--check] [--quiet] [--out-label DIR] "
                    "[--hops FILE]\n");
    return 2;
}

static int twice(const char *opt)
{
    fprintf(stderr, "sil-sim: %s given twice: give it once\n", opt);
    return 2;
}

/* One option with its value (argv[i + 1] exists); 0, or the exit status of a usage error. */
static int value_option(run_t *r, args_t *a, const char *opt, const char *val)
{
    if (strcmp(opt, "--set") == 0) {
        if (a->n_sets == MAX_SETS) return usage();
        a->sets[a->n_sets++] = val;
    } else if (strcmp(opt, "--out") == 0) {
        if (r->out_dir) return twice("--out");
        r->out_dir = val;
    } else if (strcmp(opt, "--scene") == 0) {
        if (a->scene_set) return twice("--scene");
        a->scene_set = true;
        r->scene = val;
    } else if (strcmp(opt, "--lcm") == 0) {
        if (a->lcm_set) return twice("--lcm");
        a->lcm_set = true;
        r->url = val;
    }
    else if (strcmp(opt, "--out-label") == 0) r->out_label = val;
    else if (strcmp(opt, "--hops") == 0) r->hops_path = val;
    else if (strcmp(opt, "--lcm-up") == 0) r->url_up = val;
    return 0;
}

static bool takes_value(const char *opt)
{
    static const char *const with_value[] = {"--set", "--out", "--scene", "--lcm", "--out-label",
                                             "--hops", "--lcm-up"};
    for (size_t i = 0; i < sizeof with_value / sizeof with_value[0]; i++)
        if (strcmp(opt, with_value[i]) == 0) return true;
    return false;
}

/* The command line into r and a; 0, or the exit status of a usage error (2). */
static int parse_args(run_t *r, args_t *a, int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        int st;
        if (takes_value(argv[i]) && i + 1 < argc) {
            if ((st = value_option(r, a, argv[i], argv[i + 1])) != 0) return st;
            i++;
        }
        else if (strcmp(argv[i], "--inproc") == 0) r->inproc = true;
        else if (strcmp(argv[i], "--check") == 0) a->check_only = true;
        else if (strcmp(argv[i], "--quiet") == 0) r->quiet = true;
        else if (argv[i][0] == '-' || a->path) return usage();
        else a->path = argv[i];
    }
    if (!a->path) return usage();
    if (r->inproc && r->url_up) {
        fprintf(stderr, "sil-sim: --inproc and --lcm-up: give one\n");
        return 2;
    }
    if (r->inproc && a->lcm_set) {
        fprintf(stderr, "sil-sim: --inproc and --lcm: give one (--inproc uses memq://)\n");
        return 2;
    }
    if (r->inproc) r->url = "memq://";
    return 0;
}

/* ---- set-up --------------------------------------------------------------------------------- */

/* The scenario (file, --set, resolved) and the default output folder; 0 or 2. */
static int load_scenario(run_t *r, args_t *a)
{
    char err[SIL_ERR_LEN];
    if (sil_scenario_load(&r->sc, a->path, err, sizeof err) != 0 ||
        sil_scenario_sets(&r->sc, a->sets, a->n_sets, err, sizeof err) != 0 ||
        sil_scenario_finish(&r->sc, err, sizeof err) != 0) {
        fprintf(stderr, "sil-sim: %s\n", err);
        return 2;
    }
    if (!r->out_dir) {
        snprintf(a->out_buf, sizeof a->out_buf, "build/sil/%s", r->sc.name);
        r->out_dir = a->out_buf;
    }
    return 0;
}

/* The model with the scenario's plant, its faults and pushes; 0 or 2 (the model closed). */
static int load_model(run_t *r)
{
    char err[SIL_ERR_LEN];
    if (nao_sim_open(&r->sim, r->scene, err, (int)sizeof err) != 0) {
        fprintf(stderr, "sil-sim: %s\n", err);
        return 2;
    }
    if (nao_sim_set_plant(&r->sim, &r->sc.plant, err, (int)sizeof err) != 0) {
        fprintf(stderr, "sil-sim: %s: [model] %s\n", r->sc.file, err);
        nao_sim_close(&r->sim);
        return 2;
    }
    if (!sim_faults_init(&r->fault, &r->sc, &r->sim, r->scene, err, sizeof err)) {
        fprintf(stderr, "sil-sim: %s\n", err);
        nao_sim_close(&r->sim);
        return 2;
    }
    r->physics_warnings = sim_physics_warnings(r->sim.d); /* fail on any new one */
    if (!sim_resolve_pushes(r)) {
        fprintf(stderr, "sil-sim: %s\n", r->error);
        nao_sim_close(&r->sim);
        return 2;
    }
    return 0;
}

/* --check: the scenario, its overrides and the model's sites/bodies are valid. */
static int check_only(run_t *r)
{
    sil_scenario_json(&r->sc, stdout);
    fputc('\n', stdout);
    nao_sim_close(&r->sim);
    return 0;
}

/* The run's constants (swing foot, run id, ticks) and the network namespace check; 0 or 1. */
static int prepare_run(run_t *r)
{
    char err[SIL_ERR_LEN];
    if (r->sc.support == SIL_SUPPORT_LEFT) r->swing = NAO_SIDE_RIGHT;
    if (r->sc.support == SIL_SUPPORT_RIGHT) r->swing = NAO_SIDE_LEFT;
    r->run_id = (int64_t)sil_scenario_hash(&r->sc);
    r->ticks_planned = sil_ticks_of(r->sc.duration_s);
    if (sil_netns_check(r->url, err, sizeof err) != 0 ||
        (r->url_up && sil_netns_check(r->url_up, err, sizeof err) != 0)) {
        fprintf(stderr, "sil-sim: %s\n", err);
        nao_sim_close(&r->sim);
        return 1;
    }
    return 0;
}

/* The output folder, ticks.csv, qpos.csv and the LCM log (temporary files); 0 or 2. */
static int open_outputs(run_t *r)
{
    static char blog[1 << 20]; /* 1 MiB: see sim_rows_open */
    int st;
    if (sil_mkdirs(r->out_dir) != 0) {
        fprintf(stderr, "sil-sim: %s: cannot create the output folder\n", r->out_dir);
        return 2;
    }
    if ((st = sim_rows_open(&r->rows, r->sim.m, r->out_dir)) != 0) return st;
    snprintf(r->log_path, sizeof r->log_path, "%s/run.log.lcm", r->out_dir);
    snprintf(r->log_tmp, sizeof r->log_tmp, "%s.tmp", r->log_path);
    r->log = lcm_eventlog_create(r->log_tmp, "w");
    if (!r->log) {
        fprintf(stderr, "sil-sim: %s: cannot create the LCM log\n", r->log_tmp);
        sil_afile_abort(&r->rows.ticks);
        sil_afile_abort(&r->rows.qpos);
        return 2;
    }
    setvbuf(r->log->f, blog, _IOFBF, sizeof blog);
    return 0;
}

/* LCM (and the uplink), the handlers, the in-process controller, the buffers; 0 or 1. */
static int open_link(run_t *r)
{
    r->lcm = lcm_create(r->url);
    r->lcm_rx = r->url_up && r->lcm ? lcm_create(r->url_up) : r->lcm;
    if (!r->lcm || !r->lcm_rx) {
        fprintf(stderr, "sil-sim: cannot open LCM at %s (inside the bench's network namespace? "
                        "see docs/sil.md)\n", r->lcm ? r->url_up : r->url);
        if (r->lcm) lcm_destroy(r->lcm);
        sil_afile_abort(&r->rows.ticks);
        sil_afile_abort(&r->rows.qpos);
        lcm_eventlog_destroy(r->log);
        remove(r->log_tmp);
        nao_sim_close(&r->sim);
        return 1;
    }
    sim_install_stop_signals();
    sim_link_subscribe(r);
    if (r->inproc) {
        static sil_ctl_node_t ctl; /* large (the controller state): static storage */
        sil_ctl_node_attach(&ctl, r->lcm, true, true);
        r->ctl = &ctl;
    }
    r->rt_offset_ns = sil_realtime_offset_ns();
    r->hops = r->ticks_planned > 0 ? calloc((size_t)r->ticks_planned, sizeof *r->hops) : NULL;
    r->rows.qpos_row = calloc((size_t)(r->sim.m->nq > 0 ? r->sim.m->nq : 1), sizeof *r->rows.qpos_row);
    if (!r->rows.qpos_row) {
        fprintf(stderr, "sil-sim: out of memory\n");
        return 1;
    }
    mjcb_time = mj_clock_us;
    return 0;
}

/* ---- the run -------------------------------------------------------------------------------- */

/* The lockstep loop, its last rows, and its wall, CPU and MuJoCo times. */
static void run_measured(run_t *r)
{
    int64_t t0 = sil_now_ns(), c0 = sil_cpu_ns();
    r->ns_startup = t0 - r->ns_total_start;
    for (int i = 0; i < mjNTIMER; i++) r->sim.d->timer[i].duration = 0, r->sim.d->timer[i].number = 0;
    sim_run_loop(r);
    sim_rows_write(&r->rows);
    r->ns_loop = sil_now_ns() - t0;
    for (int i = 0; i < mjNTIMER; i++) r->mj_us[i] = r->sim.d->timer[i].duration;
    r->mj_steps = r->sim.d->timer[mjTIMER_STEP].number;
    r->cpu_loop_ns = sil_cpu_ns() - c0;
}

/* The controller's per-frame records: in this process (--inproc) or its --hops file. */
static void collect_ctl_hops(run_t *r)
{
    if (r->ctl) { /* --inproc: the controller node's records are in this process */
        r->ctl_hops = r->ctl->hops;
        r->n_ctl_hops = r->ctl->n_hops;
    } else if (r->hops_path) {
        if (r->got_stats) r->n_ctl_hops = sil_ctl_hops_read(r->hops_path, &r->ctl_hops);
        if (r->n_ctl_hops < 0) r->n_ctl_hops = 0;
        remove(r->hops_path);
    }
}

/* ---- teardown ------------------------------------------------------------------------------- */

/* LCM closed; the log, ticks.csv and qpos.csv renamed into place; run.json written. */
static void close_outputs(run_t *r)
{
    char err[SIL_ERR_LEN];
    sil_afile_t fjson;
    if (r->lcm_rx != r->lcm) lcm_destroy(r->lcm_rx);
    lcm_destroy(r->lcm);
    lcm_eventlog_destroy(r->log);
    r->log = NULL;
    if (rename(r->log_tmp, r->log_path) != 0) sim_fail(r, 1, "cannot rename the LCM log into place");
    if (sil_afile_commit(&r->rows.ticks, err, sizeof err) || sil_afile_commit(&r->rows.qpos, err, sizeof err))
        sim_fail(r, 1, err);
    if (sil_afile_open(&fjson, r->out_dir, "run.json", err, sizeof err) == 0) {
        sim_write_run_json(r, fjson.f);
        if (sil_afile_commit(&fjson, err, sizeof err)) sim_fail(r, 1, err);
    } else {
        sim_fail(r, 1, err);
    }
}

/* The closing message; the exit status. */
static int finish(const run_t *r)
{
    double sim_s = (double)r->ticks_done * TICK_S, loop_s = (double)r->ns_loop * 1e-9;
    if (r->exit_status != 0) {
        fprintf(stderr, "sil-sim: %s: FAILED: %s\n", r->sc.name, r->error);
        return r->exit_status;
    }
    if (!r->quiet)
        fprintf(stderr, "sil-sim: %s: %lld ticks (%.2f s) in %.3f s wall, %.1fx real time; fell: %s; "
                        "swing-foot touchdown: %s -> %s\n", r->sc.name, (long long)r->ticks_done, sim_s,
                loop_s, loop_s > 0 ? sim_s / loop_s : 0.0, r->fell ? "yes" : "no",
                r->swing < 0 ? "n/a" : r->touchdown ? "yes" : "no", r->out_label ? r->out_label : r->out_dir);
    return 0;
}

int main(int argc, char **argv)
{
    static run_t r; /* large: static storage, owned by main */
    args_t a;
    int st;
    memset(&a, 0, sizeof a);
    r.scene = "models/scene.xml";
    r.url = SIL_DEFAULT_LCM_URL;
    r.swing = -1;
    r.first_err_tick = -1;
    r.ns_total_start = sil_now_ns();
    if ((st = parse_args(&r, &a, argc, argv)) != 0 || (st = load_scenario(&r, &a)) != 0 ||
        (st = load_model(&r)) != 0)
        return st;
    if (a.check_only) return check_only(&r);
    if ((st = prepare_run(&r)) != 0 || (st = open_outputs(&r)) != 0 || (st = open_link(&r)) != 0)
        return st;
    if (sim_handshake(&r)) run_measured(&r);
    sim_shutdown_ctl(&r);
    collect_ctl_hops(&r);
    close_outputs(&r);
    nao_sim_close(&r.sim);
    return finish(&r);
}
