/* sil-sim, the simulator node of the SIL bench: the state of one run, shared by its files.
 *   sim_main.c    arguments, set-up and teardown (main)
 *   sim_link.c    the link to the controller node: the LCM handlers, the handshake, the
 *                 shutdown, the run's LCM log (run.log.lcm)
 *   sim_loop.c    the lockstep loop: one tick as sense, publish, wait for the answer,
 *                 actuate, step the physics, record
 *   sim_faults.c  the fault model ([noise], [faults], [inject]; sim_faults.h)
 *   sim_record.c  ticks.csv, qpos.csv (sim_record.h) and run.json
 *   push.c        the scenario's pushes
 *   sim_stop.c    how a run fails and stops (below all the others: it calls none of them)
 * Protocol and formats: docs/sil.md. */
#ifndef SIM_RUN_H
#define SIM_RUN_H

#include <lcm/lcm.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "ctl.h"
#include "ctl_node_core.h"
#include "nao_sim.h"
#include "push.h"
#include "scenario.h"
#include "sil_hops.h"
#include "sil_msg.h"
#include "sim_faults.h"
#include "sim_record.h"

#define TICK_S NAO_SIM_TICK_S /* the tick nao_sim_step_tick advances */

typedef struct {
    /* inputs */
    sil_scenario_t sc;
    const char *scene, *out_dir, *url;
    const char *out_label;              /* the folder named in messages (sil-run: the final one) */
    bool quiet;
    /* simulation */
    nao_sim_t sim;
    sil_push_rt_t push[SIL_MAX_PUSHES];
    sim_faults_t fault;
    /* LCM and the log */
    lcm_t *lcm;                         /* the simulator publishes here (config, sensor)    */
    lcm_t *lcm_rx;                      /* the controller's answers arrive here: lcm, or the
                                           uplink (--lcm-up) */
    const char *url_up;
    bool inproc;                        /* the controller node runs in this process (memq) */
    lcm_eventlog_t *log;
    char log_path[512], log_tmp[520];
    int64_t log_events, log_ts_us;
    int64_t run_id;
    /* handshake */
    bool got_ready, got_stats;
    sil_ready_t ready;
    sil_ctl_stats_t stats;
    /* lockstep */
    int64_t expect;
    bool got_cmd, got_tm;
    sil_command_t cmd;
    sil_telemetry_t tm;
    int64_t n_dup, n_future, n_missed, n_nonfinite, n_rejected;
    int64_t physics_warnings;           /* MuJoCo warnings that invalidate a run          */
    char first_anomaly[256];
    /* results */
    int64_t ticks_done, ticks_planned;
    int64_t status_count[CTL_ERR_IK_UNREACHABLE + 2]; /* last slot: unknown status values */
    int64_t first_err_tick;
    int32_t first_err_status;
    bool fell;
    double fell_t_s;
    const char *fall_reason;
    int swing;                          /* nao_side_t of the swing foot, -1 in double support */
    bool lifted, touchdown;
    double liftoff_t_s, touchdown_t_s;
    int low_streak;
    double mj_us[mjNTIMER];             /* MuJoCo's stage timers over the loop (us)       */
    int64_t mj_steps;
    int64_t ns_physics, ns_lcm, ns_loop, ns_startup, ns_total_start, cpu_loop_ns;
    /* the round trip's hops (sil/transport/sil_hops.h) */
    sil_sim_hop_t *hops;                /* one per planned tick; NULL: not measured */
    int64_t rx_ns;                      /* the raw handler being run was entered then */
    int64_t rt_offset_ns;
    const char *hops_path;              /* the controller's records (sil-ctl --hops) */
    const sil_ctl_node_t *ctl;          /* --inproc: the controller node, for its records */
    /* ticks.csv and qpos.csv: the last tick's rows, formatted while the next round trip is in
       flight (sim_rows_write) */
    sim_rows_t rows;
    sil_ctl_hop_t *ctl_hops;            /* the controller's records, read after the run */
    int64_t n_ctl_hops;
    char error[SIL_ERR_LEN];
    int exit_status;
    const char *failed_node;            /* "sil-ctl" when the controller is at fault      */
} run_t;

/* sim_stop.c: the run's failure (the first one counts), and the stop signals. */
void sim_fail(run_t *r, int status, const char *msg);
void sim_fail_ctl(run_t *r, int status, const char *msg); /* the controller node caused it */
int sim_stop_signal(void);              /* SIGINT, SIGTERM or SIGHUP once one arrived, else 0 */
bool sim_stopped(run_t *r, int64_t k);  /* true (and the run failed) once a signal arrived */
void sim_install_stop_signals(void);    /* SIGINT, SIGTERM, SIGHUP: stop at the next wait */

/* sim_link.c */
void sim_log_event(run_t *r, const char *ch, const void *data, int len);
void sim_link_subscribe(run_t *r);
bool sim_wait_flag(run_t *r, const bool *flag, int64_t deadline_ns);
bool sim_handshake(run_t *r);
void sim_shutdown_ctl(run_t *r);

/* sim_loop.c */
bool sim_resolve_pushes(run_t *r);
int64_t sim_physics_warnings(const mjData *d);
void sim_run_loop(run_t *r);

/* sim_record.c */
void sim_write_run_json(const run_t *r, FILE *f);

#endif
