/* sil-lola's side of LoLA's socket (sil/nodes/lola_node.h): the robot program started behind
 * it, one sensor packet out and its actuator packet and telemetry datagram back per tick,
 * the faults of --bench, the stiffness ramp-down at the end. */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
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

#include "lola_node.h"
#include "sil_msg.h"
#include "sil_util.h"
#include "wire.h"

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

static void push_rec(lola_node_t *n, const tick_rec_t *r)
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

int lola_write_params(lola_node_t *n, const sil_config_t *cfg)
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
static int read_datagram(lola_node_t *n, int64_t deadline_ns, wire_frame_t *f)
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

int lola_start_program(lola_node_t *n)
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

void lola_reap(lola_node_t *n, bool block)
{
    int st;
    if (n->pid <= 0 || n->exit_status >= 0) return;
    if (waitpid(n->pid, &st, block ? 0 : WNOHANG) == n->pid) n->exit_status = st;
}

void lola_stop_program(lola_node_t *n)
{
    if (n->pid > 0 && n->exit_status < 0) {
        kill(n->pid, SIGKILL);
        lola_reap(n, true);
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

static int send_bytes(lola_node_t *n, const uint8_t *p, size_t len)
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
static int read_actuator(lola_node_t *n, int64_t deadline_ns, lola_actuator_t *a)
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

const fault_t *lola_fault_at(const lola_node_t *n, int64_t k)
{
    for (int i = 0; i < n->n_faults; i++)
        if (k >= n->faults[i].tick && k < n->faults[i].tick + n->faults[i].count) return &n->faults[i];
    return NULL;
}

int lola_tick(lola_node_t *n, const ctl_sensors_t *in, int64_t k, double timeout_s,
                     lola_actuator_t *a, ctl_telemetry_t *t, int32_t *st)
{
    const fault_t *f = lola_fault_at(n, k);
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
        int64_t tdl = got_a ? sil_now_ns() + (int64_t)((n->lcm.lcm ? timeout_s : 0.02) * 1e9) : sil_now_ns();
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

void lola_ramp_down(lola_node_t *n)
{
    float prev = n->have_act ? leg_stiffness(&n->last_act) : 0.0f;
    int64_t deadline = sil_now_ns() + 10 * 1000000000ll;
    n->down_monotonic = true;
    if (n->pid <= 0 || n->exit_status >= 0) return;
    kill(n->pid, SIGTERM);
    while (sil_now_ns() < deadline && n->last_pkt_len > 0) {
        lola_actuator_t a;
        int rc;
        lola_reap(n, false);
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
    lola_reap(n, true);
}
