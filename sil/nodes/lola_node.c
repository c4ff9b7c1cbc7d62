/* sil-lola: the bench's LoLA endpoint. To sil-sim it is sil-ctl: the same LCM channels,
 * messages and answers (docs/sil.md). Behind it, instead of a host build of the firmware,
 * the robot program itself (build/lola/nao-cpg-lola, firmware/platform/lola/) runs as on a
 * NAO V6: sil-lola serves LoLA's Unix socket and packet format (msgpack maps, lola_packet.h)
 * from the MuJoCo NAO, as sil-pil serves the serial link (docs/pil.md, docs/integration.md).
 *
 * usage: sil-lola --program PATH [--lcm URL] [--startup-timeout-s S] [--idle-timeout-s S]
 *                 [--answer-timeout-s S] [--fsr-float32] [--set NAME=VALUE]... [--quiet]
 *                 [--report FILE] [--program-arg ARG]...
 *        sil-lola --bench N --program PATH [--ticks-csv FILE] [--fault SPEC]... [...]
 *
 * Per sensor_t: one LoLA sensor packet to the program, its actuator packet (Position,
 * Stiffness) and its telemetry datagram back, published as command_t and telemetry_t. The
 * configuration (cpg_enabled, the overrides) becomes the program's parameter file; the
 * support mode request goes to its control socket before the packet it applies to. The
 * plant has no stiffness input: the stiffness the program sends is recorded (the report's
 * ramp figures) but the MuJoCo servos stay at stiffness 1 (docs/integration.md).
 * At the shutdown the program gets SIGTERM and the last packet again until it has ramped
 * its stiffness down and exited; the report checks that it did.
 *
 * --bench N: no simulator; N ticks of a standing robot (sensors: the last command, the
 * weight on the FSRs, gravity on the accelerometer), as fast as the program answers, with
 * faults injected (--fault): KIND@TICK[xCOUNT][:ARG]
 *   late@K:S      packet K sent S seconds late (default 0.1)
 *   short@K       packet K cut after half its bytes (the rest never sent)
 *   garbled@K     packet K with every 7th byte XOR 0x5a
 *   missing@K:KEY packet K without KEY (default FSR)
 *   stop@K        SIGTERM to the program before packet K
 * A tick of a fault is not waited for longer than --answer-timeout-s (bench: 0.05 s).
 * --ticks-csv: per tick: tick,answered,held,leg_stiffness,status,latency_us.
 * The report (stderr, and --report as JSON): ticks, answers, the program's latency from
 * packet received to answer sent (p50, p99, max, from its telemetry), the round trip, the
 * stiffness ramp, the program's exit status. */
#define _GNU_SOURCE
#include <errno.h>
#include <lcm/lcm.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "ctl.h"
#include "ctl_adapter.h"
#include "ctl_lcm.h"
#include "lola_node.h"
#include "sil_msg.h"
#include "sil_util.h"

static lola_node_t g; /* one per process */

/* ---- LCM side: sil-ctl's (sil/nodes/ctl_lcm.h), the program behind it ----------------------- */

static int32_t lola_configure(void *self, const sil_config_t *cfg)
{
    lola_node_t *n = self;
    static ctl_params_t p;
    static ctl_state_t s;
    /* the same status sil-ctl gives; the program is started only with a valid set */
    int32_t st = sil_ctl_configure(cfg, &p, &s);
    if (st == 0 && (lola_write_params(n, cfg) != 0 || lola_start_program(n) != 0))
        return CTL_LCM_FAILED;
    return st;
}

static int32_t lola_tick_us(const void *self)
{
    return (int32_t)((const lola_node_t *)self)->tick_us;
}

static int lola_step(void *self, const sil_sensor_t *msg, sil_command_t *cmd, sil_telemetry_t *tm,
                     int32_t *st, int64_t *step_ns)
{
    lola_node_t *n = self;
    ctl_sensors_t sen;
    lola_actuator_t a;
    ctl_telemetry_t t;
    ctl_command_t c;
    (void)step_ns; /* the program's own time is in its telemetry (the report) */
    memset(&t, 0, sizeof t);
    sil_sensor_to_ctl(msg, &sen);
    if (lola_tick(n, &sen, msg->seq, n->answer_s, &a, &t, st) != 1) {
        if (n->unanswered++ == 0)
            fprintf(stderr, LN ": the program did not answer sensor frame %lld\n", (long long)msg->seq);
        return -1;
    }
    memset(&c, 0, sizeof c);
    lola_positions_to_ctl(a.position_rad, c.joint_target_rad);
    c.status = *st;
    sil_answer_from_ctl(&c, &t, msg->seq, *st, cmd, tm);
    return 0;
}

static int64_t lola_child_cpu_ns(const void *self)
{
    return sil_proc_cpu_ns((int)((const lola_node_t *)self)->pid);
}

static void lola_shutdown(void *self, sil_ctl_stats_t *s)
{
    (void)s; /* the program's step time is not measured: ctl_step_ns 0 */
    lola_ramp_down(self);
}

static const ctl_lcm_ops_t lola_ops = {LN, lola_configure, lola_tick_us, lola_step,
                                       lola_child_cpu_ns, NULL, lola_shutdown};

/* ---- bench: N ticks of a standing robot, no simulator ------------------------------------------- */

static int bench(lola_node_t *n, long ticks)
{
    sil_config_t cfg;
    ctl_sensors_t s;
    float q[NAO_JOINT_COUNT];
    bool dry = false; /* --dry-run: no answer comes, wait --answer-timeout-s for none */
    for (int i = 0; i < n->n_prog_args; i++) dry = dry || strcmp(n->prog_args[i], "--dry-run") == 0;
    {
        ctl_params_t p;
        ctl_params_default(&p);
        memcpy(q, p.stance_rad, sizeof q);
    }
    memset(&cfg, 0, sizeof cfg);
    cfg.op = SIL_CONFIG_T_OP_CONFIGURE;
    cfg.cpg_enabled = 1;
    if (lola_write_params(n, &cfg) != 0 || lola_start_program(n) != 0) return 1;
    for (long k = 0; k < ticks; k++) {
        lola_actuator_t a;
        ctl_telemetry_t t;
        int32_t st;
        int rc;
        memset(&s, 0, sizeof s);
        s.seq = (uint32_t)k;
        memcpy(s.joint_rad, q, sizeof q);
        for (int i = 0; i < NAO_FSR_COUNT; i++) s.fsr_n[i] = 5.30539f * 9.81f / 8.0f;
        s.acc_m_s2[2] = 9.81f;
        rc = lola_tick(n, &s, k, lola_fault_at(n, k) || dry ? n->answer_s : 10.0, &a, &t, &st);
        lola_reap(n, false);
        if (n->exit_status >= 0) break; /* the program ended (a stop, a fault) */
        if (rc < 0) break;
        if (rc == 0) {
            n->unanswered++;
            continue;
        }
        lola_positions_to_ctl(a.position_rad, q);
    }
    return 0;
}

static int usage(void)
{
    fprintf(stderr,
            "usage: " LN " --program PATH [--lcm URL] [--startup-timeout-s S] [--idle-timeout-s S]\n"
            "                [--answer-timeout-s S] [--fsr-float32] [--set NAME=VALUE]... [--quiet]\n"
            "                [--report FILE] [--program-arg ARG]...\n"
            "       " LN " --bench N --program PATH [--ticks-csv FILE] [--fault KIND@TICK[xN][:ARG]]...\n");
    return 2;
}

static int parse_fault(lola_node_t *n, const char *spec)
{
    fault_t f;
    char kind[16];
    const char *at = strchr(spec, '@'), *colon;
    char *end;
    memset(&f, 0, sizeof f);
    if (!at || (size_t)(at - spec) >= sizeof kind || n->n_faults == MAX_FAULTS) return -1;
    memcpy(kind, spec, (size_t)(at - spec));
    kind[at - spec] = '\0';
    if (strcmp(kind, "late") == 0) f.kind = F_LATE;
    else if (strcmp(kind, "short") == 0) f.kind = F_SHORT;
    else if (strcmp(kind, "garbled") == 0) f.kind = F_GARBLED;
    else if (strcmp(kind, "missing") == 0) f.kind = F_MISSING;
    else if (strcmp(kind, "stop") == 0) f.kind = F_STOP;
    else return -1;
    f.tick = strtol(at + 1, &end, 10);
    if (end == at + 1 || f.tick < 0) return -1;
    f.count = 1;
    if (*end == 'x') {
        f.count = strtol(end + 1, &end, 10);
        if (f.count < 1) return -1;
    }
    colon = *end == ':' ? end + 1 : NULL;
    if (*end && !colon) return -1;
    f.arg_s = 0.1;
    f.omit = LOLA_HAVE_FSR;
    if (colon && f.kind == F_LATE) {
        f.arg_s = strtod(colon, &end);
        if (*end || !(f.arg_s >= 0.0 && f.arg_s < 100.0)) return -1;
    } else if (colon && f.kind == F_MISSING) {
        static const struct { const char *k; uint32_t bit; } keys[] = {
            {"Position", LOLA_HAVE_POSITION}, {"FSR", LOLA_HAVE_FSR}, {"Accelerometer", LOLA_HAVE_ACC},
            {"Gyroscope", LOLA_HAVE_GYRO}, {"Angles", LOLA_HAVE_ANGLES}};
        f.omit = 0;
        for (size_t i = 0; i < sizeof keys / sizeof keys[0]; i++)
            if (strcmp(colon, keys[i].k) == 0) f.omit = keys[i].bit;
        if (!f.omit) return -1;
    } else if (colon) return -1;
    n->faults[n->n_faults++] = f;
    return 0;
}

typedef struct {
    ctl_lcm_opts_t lcm;         /* --lcm, --startup-timeout-s, --idle-timeout-s */
    const char *report_path, *csv_path;
    long bench_ticks;
    bool answer_set;
} args_t;

/* One option with its value v: 0, -1 a usage error, or 2 (a bad --fault, printed). */
static int parse_opt(lola_node_t *n, args_t *o, const char *a, const char *v)
{
    char *end = NULL;
    int k = ctl_lcm_opt(&o->lcm, a, v);
    if (k != 0) return k > 0 ? 0 : -1;
    if (strcmp(a, "--program") == 0) n->program = v;
    else if (strcmp(a, "--report") == 0) o->report_path = v;
    else if (strcmp(a, "--ticks-csv") == 0) o->csv_path = v;
    else if (strcmp(a, "--program-arg") == 0) {
        if (n->n_prog_args == MAX_PROG_ARGS) return -1;
        n->prog_args[n->n_prog_args++] = v;
    } else if (strcmp(a, "--set") == 0) {
        if (n->n_sets == MAX_SETS || !strchr(v, '=')) return -1;
        n->sets[n->n_sets++] = v;
    } else if (strcmp(a, "--fault") == 0) {
        if (parse_fault(n, v) != 0) {
            fprintf(stderr, LN ": --fault %s: expected KIND@TICK[xN][:ARG], KIND one of late, short, "
                            "garbled, missing, stop\n", v);
            return 2;
        }
    } else if (strcmp(a, "--answer-timeout-s") == 0) {
        n->answer_s = strtod(v, &end);
        o->answer_set = true;
        if (*end || !(n->answer_s > 0.0)) return -1;
    } else if (strcmp(a, "--bench") == 0) {
        o->bench_ticks = strtol(v, &end, 10);
        if (*end || o->bench_ticks <= 0) return -1;
    } else return -1;
    return 0;
}

/* 0, or the exit status of a usage error (printed). */
static int parse_args(int argc, char **argv, lola_node_t *n, args_t *o)
{
    ctl_lcm_opts_default(&o->lcm);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        int rc;
        if (strcmp(a, "--quiet") == 0) { n->quiet = true; continue; }
        if (strcmp(a, "--fsr-float32") == 0) { n->fsr_float32 = true; continue; }
        if (!v) return usage();
        i++;
        if ((rc = parse_opt(n, o, a, v)) != 0) return rc < 0 ? usage() : rc;
    }
    if (!n->program) {
        fprintf(stderr, LN ": --program PATH is required (build/lola/nao-cpg-lola: make lola)\n");
        return usage();
    }
    if (o->bench_ticks && !o->answer_set) n->answer_s = 0.05;
    return 0;
}

/* The folder of LoLA's sockets and the parameter file: 0, or 1 (printed). */
static int make_dir(lola_node_t *n)
{
    const char *tmp = getenv("TMPDIR");
    snprintf(n->dir, sizeof n->dir, "%s/sil-lola.XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(n->dir)) {
        fprintf(stderr, LN ": mkdtemp %s: %s\n", n->dir, strerror(errno));
        return 1;
    }
    snprintf(n->sock_path, sizeof n->sock_path, "%s/robocup", n->dir);
    snprintf(n->tm_path, sizeof n->tm_path, "%s/telemetry", n->dir);
    snprintf(n->ctl_path, sizeof n->ctl_path, "%s/control", n->dir);
    snprintf(n->params_path, sizeof n->params_path, "%s/params", n->dir);
    return 0;
}

/* --bench: the ticks, the ramp-down, the report and --ticks-csv; the exit status. */
static int run_bench(lola_node_t *n, const args_t *o, int64_t t_start)
{
    int rc = bench(n, o->bench_ticks);
    if (n->exit_status < 0) lola_ramp_down(n);
    lola_report(n, o->report_path, (double)(sil_now_ns() - t_start) * 1e-9);
    if (o->csv_path && lola_write_ticks_csv(n, o->csv_path) != 0) {
        fprintf(stderr, LN ": %s: %s\n", o->csv_path, strerror(errno));
        rc = 1;
    }
    lola_stop_program(n);
    return rc || n->failed;
}

/* sil-ctl's part on LCM until the shutdown, the report; the exit status. */
static int run_sim(lola_node_t *n, const args_t *o, int64_t t_start)
{
    lcm_t *lcm;
    bool clean;
    if (ctl_lcm_check_url(LN, o->lcm.url) != 0) return 1;
    lcm = ctl_lcm_create(LN, o->lcm.url);
    if (!lcm) {
        lola_stop_program(n);
        return 1;
    }
    ctl_lcm_attach(&n->lcm, lcm, &lola_ops, n, n->quiet, false);
    if (ctl_lcm_run(&n->lcm, o->lcm.startup_s, o->lcm.idle_s, 0) > 0) n->failed = true;
    lola_report(n, o->report_path, (double)(sil_now_ns() - t_start) * 1e-9);
    lola_stop_program(n);
    lcm_destroy(lcm);
    clean = n->exit_status >= 0 && WIFEXITED(n->exit_status) && WEXITSTATUS(n->exit_status) == 0;
    return (n->failed || n->lcm.failed || n->unanswered || !clean || !n->down_monotonic ||
            !n->down_to_zero) ? 1 : 0;
}

int main(int argc, char **argv)
{
    lola_node_t *n = &g;
    args_t o;
    int rc;
    memset(&o, 0, sizeof o);
    n->fd = n->listen_fd = n->tm_fd = n->ctl_fd = -1;
    n->exit_status = -1;
    n->tick_us = CTL_TICK_US;
    n->answer_s = 10.0;
    n->ramp_up_ticks = -1;
    if ((rc = parse_args(argc, argv, n, &o)) != 0) return rc;
    signal(SIGPIPE, SIG_IGN);
    if (make_dir(n) != 0) return 1;
    if (!msgpack_zone_init(&n->zone, 16384)) return 1;
    return o.bench_ticks ? run_bench(n, &o, sil_now_ns()) : run_sim(n, &o, sil_now_ns());
}
