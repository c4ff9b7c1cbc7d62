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
#include <fcntl.h>
#include <lcm/lcm.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "ctl.h"
#include "ctl_adapter.h"
#include "lola_packet.h"
#include "sil_msg.h"
#include "sil_util.h"
#include "wire.h"

#define LN "sil-lola"
#define MAX_PROG_ARGS 16
#define MAX_SETS 32
#define MAX_FAULTS 32

typedef enum { F_LATE, F_SHORT, F_GARBLED, F_MISSING, F_STOP } fault_kind_t;
typedef struct {
    fault_kind_t kind;
    long tick, count;
    double arg_s;
    uint32_t omit;
} fault_t;

typedef struct {
    int64_t tick;
    bool answered, held;
    float leg_stiffness;
    int32_t status;
    double latency_us;
} tick_rec_t;

typedef struct {
    /* the program */
    const char *program;
    const char *prog_args[MAX_PROG_ARGS];
    int n_prog_args;
    const char *sets[MAX_SETS];
    int n_sets;
    char dir[256], sock_path[300], tm_path[300], ctl_path[300], params_path[300];
    int listen_fd, fd, tm_fd, ctl_fd;
    pid_t pid;
    int exit_status;            /* waitpid status, -1 while running */
    uint32_t tick_us;
    bool fsr_float32;
    double answer_s;
    /* stream from the program */
    uint8_t in[4096];
    size_t in_len;
    msgpack_zone zone;
    /* the packet */
    lola_sensor_t pkt;
    uint8_t last_pkt[LOLA_SENSOR_MAX_BYTES];
    size_t last_pkt_len;
    int mode_sent;
    lola_actuator_t last_act;
    bool have_act;
    /* LCM side, as sil-ctl */
    lcm_t *lcm;
    bool configured, done, quiet, failed;
    int64_t run_id;
    int64_t frames, error_frames, ignored_frames, unanswered;
    int64_t node_ns, cpu0_ns, last_msg_ns;
    /* statistics */
    double *lat_us, *rtt_us;
    size_t n_lat, n_rtt, cap_lat, cap_rtt;
    tick_rec_t *recs;
    size_t n_recs, cap_recs;
    int64_t ramp_up_ticks;      /* answers until the legs reached their full stiffness */
    float first_leg_stiffness;
    int64_t down_answers;       /* answers during the shutdown ramp */
    bool down_monotonic, down_to_zero;
    fault_t faults[MAX_FAULTS];
    int n_faults;
} node_t;

static node_t g; /* one per process */

/* ---- growing arrays (the bench side may allocate) ------------------------------------------ */

static void push_d(double **a, size_t *n, size_t *cap, double v)
{
    if (*n == *cap) {
        size_t c = *cap ? 2 * *cap : 4096;
        double *p = realloc(*a, c * sizeof *p);
        if (!p) return;
        *a = p;
        *cap = c;
    }
    (*a)[(*n)++] = v;
}

static void push_rec(node_t *n, const tick_rec_t *r)
{
    if (n->n_recs == n->cap_recs) {
        size_t c = n->cap_recs ? 2 * n->cap_recs : 4096;
        tick_rec_t *p = realloc(n->recs, c * sizeof *p);
        if (!p) return;
        n->recs = p;
        n->cap_recs = c;
    }
    n->recs[n->n_recs++] = *r;
}

/* ---- the program ----------------------------------------------------------------------------- */

static int write_params(node_t *n, const sil_config_t *cfg)
{
    FILE *f = fopen(n->params_path, "w");
    if (!f) {
        fprintf(stderr, LN ": %s: %s\n", n->params_path, strerror(errno));
        return -1;
    }
    fprintf(f, "# written by sil-lola for run %lld\ncpg.enabled %d\n", (long long)cfg->run_id,
            cfg->cpg_enabled ? 1 : 0);
    for (int i = 0; i < cfg->override_count && i < SIL_CONFIG_T_MAX_OVERRIDES; i++) {
        char name[SIL_CONFIG_T_NAME_LEN];
        memcpy(name, cfg->override_name[i], sizeof name);
        name[sizeof name - 1] = '\0';
        fprintf(f, "%s %.9g\n", name, (double)cfg->override_value[i]);
    }
    /* the bench is lockstep: the simulator may take longer than a tick between packets */
    fprintf(f, "lola.packet_timeout_s 600\n");
    for (int i = 0; i < n->n_sets; i++) {
        const char *eq = strchr(n->sets[i], '=');
        fprintf(f, "%.*s %s\n", (int)(eq - n->sets[i]), n->sets[i], eq + 1);
    }
    return fclose(f) == 0 ? 0 : -1;
}

/* Wait until fd is readable or the deadline passes: 1 readable, 0 timeout. */
static int wait_readable(int fd, int64_t deadline_ns)
{
    for (;;) {
        struct pollfd pf = {fd, POLLIN, 0};
        int64_t left = deadline_ns - sil_now_ns();
        int rc = poll(&pf, 1, left <= 0 ? 0 : (int)((left + 999999) / 1000000));
        if (rc < 0 && errno == EINTR) continue;
        if (rc < 0) return -1;
        if (rc > 0) return 1;
        if (left <= 0) return 0;
    }
}

/* One wire frame from the telemetry socket before the deadline: 1 with *f, 0 none. */
static int read_datagram(node_t *n, int64_t deadline_ns, wire_frame_t *f)
{
    for (;;) {
        uint8_t d[WIRE_MAX_FRAME + 8];
        ssize_t k;
        wire_rx_t rx;
        int rc = wait_readable(n->tm_fd, deadline_ns);
        if (rc <= 0) return rc;
        k = recv(n->tm_fd, d, sizeof d, MSG_DONTWAIT);
        if (k <= 0) continue;
        wire_rx_init(&rx);
        for (ssize_t i = 0; i < k; i++)
            if (wire_rx_push(&rx, d[i], f, NULL) == WIRE_RX_FRAME) return 1;
    }
}

static int start_program(node_t *n)
{
    struct sockaddr_un a;
    const char *argv[24 + MAX_PROG_ARGS];
    int ac = 0;
    if (lola_unix_addr(n->sock_path, &a) != 0) return -1;
    n->listen_fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (n->listen_fd < 0 || bind(n->listen_fd, (struct sockaddr *)&a, sizeof a) != 0 ||
        listen(n->listen_fd, 1) != 0) {
        fprintf(stderr, LN ": %s: %s\n", n->sock_path, strerror(errno));
        return -1;
    }
    if (lola_unix_addr(n->tm_path, &a) != 0) return -1;
    n->tm_fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (n->tm_fd < 0 || bind(n->tm_fd, (struct sockaddr *)&a, sizeof a) != 0) {
        fprintf(stderr, LN ": %s: %s\n", n->tm_path, strerror(errno));
        return -1;
    }
    {
        int sz = 1 << 20; /* room for the telemetry of many ticks */
        (void)setsockopt(n->tm_fd, SOL_SOCKET, SO_RCVBUF, &sz, sizeof sz);
    }
    argv[ac++] = n->program;
    argv[ac++] = "--socket";
    argv[ac++] = n->sock_path;
    argv[ac++] = "--params";
    argv[ac++] = n->params_path;
    argv[ac++] = "--telemetry";
    argv[ac++] = n->tm_path;
    argv[ac++] = "--control";
    argv[ac++] = n->ctl_path;
    if (n->quiet) argv[ac++] = "--quiet";
    for (int i = 0; i < n->n_prog_args; i++) argv[ac++] = n->prog_args[i];
    argv[ac] = NULL;
    n->pid = fork();
    if (n->pid < 0) return -1;
    if (n->pid == 0) {
        (void)prctl(PR_SET_PDEATHSIG, SIGKILL); /* never outlive the endpoint */
        execv(n->program, (char *const *)argv);
        fprintf(stderr, LN ": cannot run %s: %s (make lola)\n", n->program, strerror(errno));
        _exit(127);
    }
    n->exit_status = -1;
    {
        /* LoLA accepts the program's connection; then its HELLO gives the tick */
        int64_t deadline = sil_now_ns() + 10 * 1000000000ll;
        wire_frame_t f;
        int rc = wait_readable(n->listen_fd, deadline);
        if (rc <= 0) {
            fprintf(stderr, LN ": %s did not connect to %s within 10 s\n", n->program, n->sock_path);
            return -1;
        }
        n->fd = accept4(n->listen_fd, NULL, NULL, SOCK_CLOEXEC);
        if (n->fd < 0) return -1;
        while ((rc = read_datagram(n, deadline, &f)) == 1 && f.type != WIRE_T_HELLO) {
        }
        if (rc != 1) {
            fprintf(stderr, LN ": no HELLO datagram from %s\n", n->program);
            return -1;
        }
        {
            wire_hello_t h;
            wire_unpack_hello(f.payload, &h);
            n->tick_us = h.tick_us;
        }
    }
    if (lola_unix_addr(n->ctl_path, &a) != 0) return -1;
    n->ctl_fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (n->ctl_fd < 0 || connect(n->ctl_fd, (struct sockaddr *)&a, sizeof a) != 0) {
        fprintf(stderr, LN ": %s: %s\n", n->ctl_path, strerror(errno));
        return -1;
    }
    return 0;
}

static void reap(node_t *n, bool block)
{
    int st;
    if (n->pid <= 0 || n->exit_status >= 0) return;
    if (waitpid(n->pid, &st, block ? 0 : WNOHANG) == n->pid) n->exit_status = st;
}

static void stop_program(node_t *n)
{
    if (n->pid > 0 && n->exit_status < 0) {
        kill(n->pid, SIGKILL);
        reap(n, true);
    }
    if (n->fd >= 0) close(n->fd);
    if (n->listen_fd >= 0) close(n->listen_fd);
    if (n->tm_fd >= 0) close(n->tm_fd);
    if (n->ctl_fd >= 0) close(n->ctl_fd);
    n->fd = n->listen_fd = n->tm_fd = n->ctl_fd = -1;
    (void)unlink(n->sock_path);
    (void)unlink(n->tm_path);
    (void)unlink(n->params_path);
    (void)unlink(n->ctl_path);
    (void)rmdir(n->dir);
}

/* ---- one tick ---------------------------------------------------------------------------------- */

static float leg_stiffness(const lola_actuator_t *a)
{
    float m = 0.0f;
    for (int j = 7; j <= 17; j++) m += a->stiffness[j];
    return m / 11.0f;
}

static int send_bytes(node_t *n, const uint8_t *p, size_t len)
{
    while (len > 0) {
        ssize_t k = send(n->fd, p, len, MSG_NOSIGNAL);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return -1;
        p += k;
        len -= (size_t)k;
    }
    return 0;
}

/* The next actuator packet from the program before the deadline: 1 with *a, 0 none, -1 closed. */
static int read_actuator(node_t *n, int64_t deadline_ns, lola_actuator_t *a)
{
    for (;;) {
        lola_decode_info_t info;
        ssize_t k;
        int rc;
        if (n->in_len > 0) {
            lola_verdict_t v = lola_decode_actuator(n->in, n->in_len, &n->zone, a, &info);
            if (v == LOLA_OK || (v != LOLA_INCOMPLETE && info.used > 0)) {
                memmove(n->in, n->in + info.used, n->in_len - info.used);
                n->in_len -= info.used;
                if (v == LOLA_OK) return 1;
                fprintf(stderr, LN ": the program sent a bad actuator packet: %s\n", lola_verdict_name(v));
                continue;
            }
            if (v != LOLA_INCOMPLETE) {
                fprintf(stderr, LN ": the program sent bytes that are not msgpack\n");
                n->in_len = 0;
                return -1;
            }
        }
        rc = wait_readable(n->fd, deadline_ns);
        if (rc <= 0) return rc;
        k = recv(n->fd, n->in + n->in_len, sizeof n->in - n->in_len, MSG_DONTWAIT);
        if (k < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        if (k <= 0) return -1;
        n->in_len += (size_t)k;
    }
}

static void apply_fault_bytes(const fault_t *f, uint8_t *p, size_t *len)
{
    if (f->kind == F_SHORT) *len /= 2;
    else if (f->kind == F_GARBLED)
        for (size_t i = 3; i < *len; i += 7) p[i] ^= 0x5au;
}

static const fault_t *fault_at(const node_t *n, int64_t k)
{
    for (int i = 0; i < n->n_faults; i++)
        if (k >= n->faults[i].tick && k < n->faults[i].tick + n->faults[i].count) return &n->faults[i];
    return NULL;
}

/* Send frame k to the program and take its answer. Returns 1 answered (*a, *t, *st), 0 not
 * answered within the timeout, -1 the program is gone. */
static int lola_tick(node_t *n, const ctl_sensors_t *in, int64_t k, double timeout_s,
                     lola_actuator_t *a, ctl_telemetry_t *t, int32_t *st)
{
    const fault_t *f = fault_at(n, k);
    uint8_t buf[LOLA_SENSOR_MAX_BYTES];
    size_t len;
    int64_t t0, deadline;
    int rc;
    bool got_a = false, got_t = false;
    wire_link_t lk;
    tick_rec_t rec;
    memset(&rec, 0, sizeof rec);
    rec.tick = k;
    rec.status = -1;
    rec.latency_us = NAN;
    if (in->mode_request != n->mode_sent) {
        char m[2] = {(char)('0' + in->mode_request), 0};
        if (send(n->ctl_fd, m, 1, 0) != 1) return -1;
        n->mode_sent = in->mode_request;
    }
    lola_from_ctl_sensors(in, -1.0f, &n->pkt);
    if (n->have_act) memcpy(n->pkt.stiffness, n->last_act.stiffness, sizeof n->pkt.stiffness);
    len = lola_encode_sensor(&n->pkt, !n->fsr_float32, f && f->kind == F_MISSING ? f->omit : 0u, buf,
                             sizeof buf);
    if (len == 0) return -1;
    if (!f) {
        memcpy(n->last_pkt, buf, len);
        n->last_pkt_len = len;
    }
    if (f && f->kind == F_STOP) kill(n->pid, SIGTERM);
    if (f && f->kind == F_LATE) {
        struct timespec d = {(time_t)f->arg_s, (long)((f->arg_s - floor(f->arg_s)) * 1e9)};
        nanosleep(&d, NULL);
    }
    if (f) apply_fault_bytes(f, buf, &len);
    t0 = sil_now_ns();
    if (send_bytes(n, buf, len) != 0) return -1;
    deadline = t0 + (int64_t)((f ? (n->answer_s < timeout_s ? n->answer_s : timeout_s) : timeout_s) * 1e9);
    rc = read_actuator(n, deadline, a);
    if (rc < 0) return -1;
    got_a = rc == 1;
    if (got_a) {
        rec.answered = true;
        rec.held = n->have_act && memcmp(a->position_rad, n->last_act.position_rad, sizeof a->position_rad) == 0;
        rec.leg_stiffness = leg_stiffness(a);
        push_d(&n->rtt_us, &n->n_rtt, &n->cap_rtt, (double)(sil_now_ns() - t0) * 1e-3);
        n->last_act = *a;
        n->have_act = true;
    }
    /* the telemetry of this tick follows its answer (none for a held or limp answer) */
    {
        wire_frame_t fr;
        /* sent right after the answer: the bench (faults) waits 20 ms for it, a simulator
           run as long as for the answer */
        int64_t tdl = got_a ? sil_now_ns() + (int64_t)((n->lcm ? timeout_s : 0.02) * 1e9) : sil_now_ns();
        while (read_datagram(n, tdl, &fr) == 1) {
            if (fr.type != WIRE_T_TELEMETRY) continue;
            wire_unpack_telemetry(fr.payload, t, st, &lk);
            got_t = true;
            rec.status = *st;
            rec.latency_us = (double)lk.proc_cycles * 1e-3;
            push_d(&n->lat_us, &n->n_lat, &n->cap_lat, rec.latency_us);
            if (fr.seq == (uint32_t)k || !got_a) break;
        }
        if (got_a && !got_t) rec.status = -2; /* answered without telemetry (held, limp) */
    }
    push_rec(n, &rec);
    if (got_a && n->ramp_up_ticks < 0) {
        if (n->n_rtt == 1) n->first_leg_stiffness = rec.leg_stiffness;
        if (rec.leg_stiffness >= 0.999f) n->ramp_up_ticks = (int64_t)n->n_rtt;
    }
    return got_a && got_t ? 1 : 0;
}

/* SIGTERM, then the last packet again until the program has ramped down and exited. */
static void ramp_down(node_t *n)
{
    float prev = n->have_act ? leg_stiffness(&n->last_act) : 0.0f;
    int64_t deadline = sil_now_ns() + 10 * 1000000000ll;
    n->down_monotonic = true;
    if (n->pid <= 0 || n->exit_status >= 0) return;
    kill(n->pid, SIGTERM);
    while (sil_now_ns() < deadline && n->last_pkt_len > 0) {
        lola_actuator_t a;
        int rc;
        reap(n, false);
        if (n->exit_status >= 0) break;
        if (send_bytes(n, n->last_pkt, n->last_pkt_len) != 0) break;
        rc = read_actuator(n, sil_now_ns() + 500000000ll, &a);
        if (rc < 0) break;
        if (rc == 0) continue;
        n->down_answers++;
        if (leg_stiffness(&a) > prev + 1e-6f) n->down_monotonic = false;
        prev = leg_stiffness(&a);
        n->down_to_zero = prev == 0.0f;
    }
    reap(n, true);
}

/* ---- report ------------------------------------------------------------------------------------ */

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* p50, p99, max of v (sorted in place) */
static void stats3(double *v, size_t n, double out[3])
{
    if (n == 0) {
        out[0] = out[1] = out[2] = NAN;
        return;
    }
    qsort(v, n, sizeof *v, cmp_double);
    out[0] = v[(size_t)floor(0.5 * (double)(n - 1) + 0.5)];
    out[1] = v[(size_t)floor(0.99 * (double)(n - 1) + 0.5)];
    out[2] = v[n - 1];
}

static void report(node_t *n, const char *path, double wall_s)
{
    double lat[3], rtt[3];
    int code = n->exit_status >= 0 && WIFEXITED(n->exit_status) ? WEXITSTATUS(n->exit_status) : -1;
    stats3(n->lat_us, n->n_lat, lat);
    stats3(n->rtt_us, n->n_rtt, rtt);
    if (!n->quiet || !path)
        fprintf(stderr, LN ": %lld ticks, %zu answered; program: packet received -> answer sent p50 %.1f us, "
                        "p99 %.1f us, max %.1f us over %zu; round trip p50 %.1f us, p99 %.1f us, max %.1f us; "
                        "stiffness ramp: %.4f first, full after %lld answers; ramp-down %lld answers, %s; "
                        "program exit %d\n",
                (long long)n->n_recs, n->n_rtt, lat[0], lat[1], lat[2], n->n_lat, rtt[0], rtt[1], rtt[2],
                (double)n->first_leg_stiffness, (long long)n->ramp_up_ticks, (long long)n->down_answers,
                n->down_monotonic && n->down_to_zero ? "monotonic to 0" : "NOT monotonic to 0", code);
    if (path) {
        const char *slash = strrchr(path, '/');
        char dir[512], err[256];
        sil_afile_t af;
        snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - path) : 1, slash ? path : ".");
        if (sil_afile_open(&af, dir, slash ? slash + 1 : path, err, sizeof err) != 0) {
            fprintf(stderr, LN ": %s\n", err);
            n->failed = true;
            return;
        }
        fprintf(af.f, "{\n  \"ticks\": %lld,\n  \"answered\": %zu,\n  \"tick_us\": %u,\n  \"wall_s\": ",
                (long long)n->n_recs, n->n_rtt, (unsigned)n->tick_us);
        sil_json_num(af.f, wall_s);
        fputs(",\n  \"latency_us\": {\"what\": \"the program's time from the sensor packet's last byte "
              "read to its answer written (its telemetry)\", \"p50\": ", af.f);
        sil_json_num(af.f, lat[0]);
        fputs(", \"p99\": ", af.f);
        sil_json_num(af.f, lat[1]);
        fputs(", \"max\": ", af.f);
        sil_json_num(af.f, lat[2]);
        fprintf(af.f, ", \"n\": %zu},\n  \"round_trip_us\": {\"p50\": ", n->n_lat);
        sil_json_num(af.f, rtt[0]);
        fputs(", \"p99\": ", af.f);
        sil_json_num(af.f, rtt[1]);
        fputs(", \"max\": ", af.f);
        sil_json_num(af.f, rtt[2]);
        fputs("},\n  \"stiffness\": {\"first_legs\": ", af.f);
        sil_json_num(af.f, (double)n->first_leg_stiffness);
        fprintf(af.f, ", \"full_after_answers\": %lld, \"ramp_down_answers\": %lld, "
                      "\"ramp_down_monotonic_to_zero\": %s},\n  \"program_exit\": %d,\n"
                      "  \"unanswered\": %lld,\n  \"load_avg_1min\": ",
                (long long)n->ramp_up_ticks, (long long)n->down_answers,
                n->down_monotonic && n->down_to_zero ? "true" : "false", code, (long long)n->unanswered);
        {
            double la[1];
            sil_json_num(af.f, getloadavg(la, 1) == 1 ? la[0] : NAN);
        }
        fputs("\n}\n", af.f);
        if (sil_afile_commit(&af, err, sizeof err) != 0) {
            fprintf(stderr, LN ": %s\n", err);
            n->failed = true;
        }
    }
}

static int write_ticks_csv(const node_t *n, const char *path)
{
    FILE *f = fopen(path, "w");
    if (!f) return -1;
    fputs("tick,answered,held,leg_stiffness,status,latency_us\n", f);
    for (size_t i = 0; i < n->n_recs; i++) {
        const tick_rec_t *r = &n->recs[i];
        fprintf(f, "%lld,%d,%d,%.6g,%d,%.1f\n", (long long)r->tick, r->answered, r->held,
                (double)r->leg_stiffness, (int)r->status, r->latency_us);
    }
    return fclose(f);
}

/* ---- LCM side: as sil-ctl (sil/nodes/ctl_node_core.c) --------------------------------------------------- */

static void on_sensor(const lcm_recv_buf_t *rb, const char *ch, const sil_sensor_t *msg, void *user)
{
    node_t *n = user;
    ctl_sensors_t sen;
    lola_actuator_t a;
    ctl_telemetry_t t;
    int32_t st = 0;
    int64_t t0 = sil_now_ns();
    (void)rb;
    (void)ch;
    n->last_msg_ns = t0;
    if (!n->configured || n->failed) {
        n->ignored_frames++;
        return;
    }
    if (n->frames == 0) n->cpu0_ns = sil_cpu_ns() + sil_proc_cpu_ns((int)n->pid);
    memset(&t, 0, sizeof t);
    sil_sensor_to_ctl(msg, &sen);
    if (lola_tick(n, &sen, msg->seq, n->answer_s, &a, &t, &st) != 1) {
        if (n->unanswered++ == 0)
            fprintf(stderr, LN ": the program did not answer sensor frame %lld\n", (long long)msg->seq);
        return;
    }
    {
        ctl_command_t c;
        memset(&c, 0, sizeof c);
        lola_positions_to_ctl(a.position_rad, c.joint_target_rad);
        c.status = st;
        sil_publish_answer(n->lcm, &c, &t, msg->seq, st);
    }
    n->frames++;
    if (st != CTL_OK) n->error_frames++;
    n->node_ns += sil_now_ns() - t0;
}

static void on_config(const lcm_recv_buf_t *rb, const char *ch, const sil_config_t *msg, void *user)
{
    node_t *n = user;
    sil_ready_t ready;
    (void)rb;
    (void)ch;
    n->last_msg_ns = sil_now_ns();
    if (msg->op == SIL_CONFIG_T_OP_SHUTDOWN) {
        sil_ctl_stats_t s;
        if (msg->run_id != n->run_id || n->done) return;
        s.run_id = n->run_id;
        s.frames = n->frames;
        s.error_frames = n->error_frames;
        s.ctl_step_ns = 0;
        s.node_ns = n->node_ns;
        s.rejected = 0;
        s.cpu_ns = n->frames > 0 ? sil_cpu_ns() + sil_proc_cpu_ns((int)n->pid) - n->cpu0_ns : 0;
        ramp_down(n);
        sil_ctl_stats_t_publish(n->lcm, SIL_CH_STATS, &s);
        n->done = true;
        return;
    }
    if (msg->op != SIL_CONFIG_T_OP_CONFIGURE) return;
    if (n->frames > 0) {
        if (msg->run_id != n->run_id && !n->quiet)
            fprintf(stderr, LN ": ignoring configuration of run %lld during run %lld\n",
                    (long long)msg->run_id, (long long)n->run_id);
        return;
    }
    ready.run_id = msg->run_id;
    ready.ctl_tick_us = (int32_t)n->tick_us;
    ready.status = 0;
    if (!(n->configured && msg->run_id == n->run_id)) {
        static ctl_params_t p;
        static ctl_state_t s;
        /* the same status sil-ctl gives; the program is started only with a valid set */
        ready.status = sil_ctl_configure(msg, &p, &s);
        if (ready.status == 0) {
            if (write_params(n, msg) != 0 || start_program(n) != 0) {
                n->failed = true;
                n->done = true;
                return;
            }
            ready.ctl_tick_us = (int32_t)n->tick_us;
        }
        n->configured = ready.status == 0;
        n->run_id = msg->run_id;
    }
    sil_ready_t_publish(n->lcm, SIL_CH_READY, &ready);
}

/* ---- bench: N ticks of a standing robot, no simulator ------------------------------------------- */

static int bench(node_t *n, long ticks)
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
    if (write_params(n, &cfg) != 0 || start_program(n) != 0) return 1;
    n->configured = true;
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
        rc = lola_tick(n, &s, k, fault_at(n, k) || dry ? n->answer_s : 10.0, &a, &t, &st);
        reap(n, false);
        if (n->exit_status >= 0) break; /* the program ended (a stop, a fault) */
        if (rc < 0) break;
        if (rc == 0) {
            n->unanswered++;
            continue;
        }
        lola_positions_to_ctl(a.position_rad, q);
        if (st != CTL_OK) n->error_frames++;
    }
    n->frames = ticks;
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

static int parse_fault(node_t *n, const char *spec)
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

int main(int argc, char **argv)
{
    node_t *n = &g;
    const char *url = SIL_DEFAULT_LCM_URL, *report_path = NULL, *csv_path = NULL;
    double startup_s = 10.0, idle_s = 10.0;
    long bench_ticks = 0;
    int64_t t_start;
    bool answer_set = false;
    n->fd = n->listen_fd = n->tm_fd = n->ctl_fd = -1;
    n->exit_status = -1;
    n->tick_us = CTL_TICK_US;
    n->answer_s = 10.0;
    n->ramp_up_ticks = -1;
    for (int i = 1; i < argc; i++) {
        char *end = NULL;
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--quiet") == 0) { n->quiet = true; continue; }
        if (strcmp(a, "--fsr-float32") == 0) { n->fsr_float32 = true; continue; }
        if (!v) return usage();
        i++;
        if (strcmp(a, "--lcm") == 0) url = v;
        else if (strcmp(a, "--program") == 0) n->program = v;
        else if (strcmp(a, "--report") == 0) report_path = v;
        else if (strcmp(a, "--ticks-csv") == 0) csv_path = v;
        else if (strcmp(a, "--program-arg") == 0) {
            if (n->n_prog_args == MAX_PROG_ARGS) return usage();
            n->prog_args[n->n_prog_args++] = v;
        } else if (strcmp(a, "--set") == 0) {
            if (n->n_sets == MAX_SETS || !strchr(v, '=')) return usage();
            n->sets[n->n_sets++] = v;
        } else if (strcmp(a, "--fault") == 0) {
            if (parse_fault(n, v) != 0) {
                fprintf(stderr, LN ": --fault %s: expected KIND@TICK[xN][:ARG], KIND one of late, short, "
                                "garbled, missing, stop\n", v);
                return 2;
            }
        } else if (strcmp(a, "--startup-timeout-s") == 0) {
            startup_s = strtod(v, &end);
            if (*end || !(startup_s > 0.0)) return usage();
        } else if (strcmp(a, "--idle-timeout-s") == 0) {
            idle_s = strtod(v, &end);
            if (*end || !(idle_s > 0.0)) return usage();
        } else if (strcmp(a, "--answer-timeout-s") == 0) {
            n->answer_s = strtod(v, &end);
            answer_set = true;
            if (*end || !(n->answer_s > 0.0)) return usage();
        } else if (strcmp(a, "--bench") == 0) {
            bench_ticks = strtol(v, &end, 10);
            if (*end || bench_ticks <= 0) return usage();
        } else return usage();
    }
    if (!n->program) {
        fprintf(stderr, LN ": --program PATH is required (build/lola/nao-cpg-lola: make lola)\n");
        return usage();
    }
    if (bench_ticks && !answer_set) n->answer_s = 0.05;
    signal(SIGPIPE, SIG_IGN);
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
    }
    if (!msgpack_zone_init(&n->zone, 16384)) return 1;
    t_start = sil_now_ns();
    if (bench_ticks) {
        int rc = bench(n, bench_ticks);
        if (n->exit_status < 0) ramp_down(n);
        report(n, report_path, (double)(sil_now_ns() - t_start) * 1e-9);
        if (csv_path && write_ticks_csv(n, csv_path) != 0) {
            fprintf(stderr, LN ": %s: %s\n", csv_path, strerror(errno));
            rc = 1;
        }
        stop_program(n);
        return rc || n->failed;
    }
    {
        char err[512];
        if (sil_netns_check(url, err, sizeof err) != 0) {
            fprintf(stderr, LN ": %s\n", err);
            return 1;
        }
    }
    n->lcm = lcm_create(url);
    if (!n->lcm) {
        fprintf(stderr, LN ": cannot open LCM at %s (inside the bench's network namespace? see docs/sil.md)\n", url);
        stop_program(n);
        return 1;
    }
    sil_sensor_t_subscribe(n->lcm, SIL_CH_SENSOR, on_sensor, n);
    sil_config_t_subscribe(n->lcm, SIL_CH_CONFIG, on_config, n);
    n->last_msg_ns = sil_now_ns();
    while (!n->done) {
        int rc = lcm_handle_timeout(n->lcm, 100);
        double quiet_s = (double)(sil_now_ns() - n->last_msg_ns) * 1e-9;
        if (rc < 0) {
            fprintf(stderr, LN ": LCM error while waiting for messages\n");
            break;
        }
        if (!n->configured && n->frames == 0 && quiet_s > startup_s) {
            fprintf(stderr, LN ": no valid configuration from the simulator within %g s\n", startup_s);
            n->failed = true;
            break;
        }
        if (n->configured && quiet_s > idle_s) {
            fprintf(stderr, LN ": no message from the simulator for %g s after %lld frames; giving up\n",
                    idle_s, (long long)n->frames);
            n->failed = true;
            break;
        }
    }
    report(n, report_path, (double)(sil_now_ns() - t_start) * 1e-9);
    stop_program(n);
    lcm_destroy(n->lcm);
    {
        bool clean = n->exit_status >= 0 && WIFEXITED(n->exit_status) && WEXITSTATUS(n->exit_status) == 0;
        return (n->failed || n->unanswered || !clean || !n->down_monotonic || !n->down_to_zero) ? 1 : 0;
    }
}
