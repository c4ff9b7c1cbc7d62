/* sil-lola's parts (sil/nodes/lola_node.c): the endpoint's state, the robot program behind
 * LoLA's socket and one tick of packets (lola_program.c), the report (lola_report.c). */
#ifndef SIL_LOLA_NODE_H
#define SIL_LOLA_NODE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "ctl_io.h"
#include "ctl_lcm.h"
#include "lola_packet.h"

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
    bool quiet, failed;
    int64_t unanswered;
    /* LCM side, as sil-ctl (sil/nodes/ctl_lcm.h); its lcm is NULL in --bench */
    ctl_lcm_t lcm;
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
} lola_node_t;

/* ---- the program and its packets (lola_program.c) ---- */
/* The parameter file for cfg (cpg_enabled, the overrides, --set): 0, or -1 printed. */
int lola_write_params(lola_node_t *n, const sil_config_t *cfg);
/* Start the program, take its connection and its HELLO (the tick): 0, or -1 printed. */
int lola_start_program(lola_node_t *n);
/* Its exit status into n->exit_status once it has ended (block: wait for it). */
void lola_reap(lola_node_t *n, bool block);
/* Kill it if it still runs, close the sockets, remove the temporary folder. */
void lola_stop_program(lola_node_t *n);
/* The --fault that applies to tick k, or NULL. */
const fault_t *lola_fault_at(const lola_node_t *n, int64_t k);
/* Send frame k to the program and take its answer. Returns 1 answered (*a, *t, *st), 0 not
 * answered within the timeout, -1 the program is gone. */
int lola_tick(lola_node_t *n, const ctl_sensors_t *in, int64_t k, double timeout_s,
              lola_actuator_t *a, ctl_telemetry_t *t, int32_t *st);
/* SIGTERM, then the last packet again until the program has ramped down and exited. */
void lola_ramp_down(lola_node_t *n);

/* ---- the report (lola_report.c) ---- */
/* On stderr, and path (NULL: none) as JSON. */
void lola_report(lola_node_t *n, const char *path, double wall_s);
/* --ticks-csv: tick,answered,held,leg_stiffness,status,latency_us; 0, or not 0. */
int lola_write_ticks_csv(const lola_node_t *n, const char *path);

#endif /* SIL_LOLA_NODE_H */
