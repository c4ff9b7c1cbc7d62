/* A node that answers the bench as a controller (docs/sil.md "Protocol"): the LCM side that
 * sil-ctl, sil-pil and sil-lola share. It subscribes SIL_SENSOR and SIL_CONFIG, decodes every
 * message through sil_msg.c's checked decoders (a rejected one is counted, never acted on),
 * answers a configuration with a ready_t, a sensor frame with a command_t and a telemetry_t,
 * the shutdown with a ctl_stats_t, and runs the wait loop with the start-up and idle timeouts.
 * What stands behind it (the firmware in this process, an image behind a serial link, the robot
 * program behind LoLA's socket) comes in through ctl_lcm_ops_t. */
#ifndef SIL_CTL_LCM_H
#define SIL_CTL_LCM_H

#include <lcm/lcm.h>
#include <stdbool.h>
#include <stdint.h>

#include "sil_hops.h"
#include "sil_msg.h"

#define CTL_LCM_FAILED INT32_MIN /* configure(): the node cannot go on (no ready_t is sent) */

typedef struct {
    const char *name; /* the stderr prefix: "sil-ctl" */
    /* Configure the controller behind the node: the ready_t status (0: configured), or
     * CTL_LCM_FAILED (it printed why; the node ends, failed). */
    int32_t (*configure)(void *self, const sil_config_t *cfg);
    /* The ready_t's ctl_tick_us: the controller's tick as it last reported it. */
    int32_t (*tick_us)(const void *self);
    /* One sensor frame: 0 with *cmd, *tm, *status (and *step_ns, the time inside the
     * controller's step, 0 if not measured) filled; -1 unanswered (it printed why; nothing is
     * published and sil-sim's lockstep timeout reports it). */
    int (*step)(void *self, const sil_sensor_t *in, sil_command_t *cmd, sil_telemetry_t *tm,
                int32_t *status, int64_t *step_ns);
    /* CPU time of the processes behind the node (an emulator, a program), ns; NULL: none. */
    int64_t (*child_cpu_ns)(const void *self);
    /* After an answer is published: its hop record (sil/transport/sil_hops.h); NULL: not kept. */
    void (*answered)(void *self, const sil_ctl_hop_t *hop);
    /* At the shutdown, before the stats are published: may change *s (the controller's own
     * step time) and end what stands behind the node; NULL: nothing. */
    void (*shutdown)(void *self, sil_ctl_stats_t *s);
} ctl_lcm_ops_t;

typedef struct {
    const ctl_lcm_ops_t *ops;
    void *self;                 /* the node, passed to every ops function */
    lcm_t *lcm;                 /* where the simulator's messages arrive */
    lcm_t *lcm_tx;              /* where the answers go: lcm, or the uplink (sil-ctl --lcm-up) */
    bool configured;
    bool done;                  /* the shutdown message was answered */
    bool failed;                /* configure() failed: the node ends */
    bool quiet;
    bool inproc;                /* sharing the simulator's process: no own CPU figure */
    int64_t run_id;
    int64_t frames, error_frames, ignored_frames, rejected;
    int64_t ctl_ns, node_ns;
    int64_t cpu0_ns;            /* CPU time (own + child_cpu_ns) at the first sensor frame */
    int64_t last_msg_ns;
    int64_t rt_offset_ns;       /* CLOCK_REALTIME - CLOCK_MONOTONIC, for LCM's kernel stamps */
} ctl_lcm_t;

/* The options every controller node takes: --lcm URL, --startup-timeout-s S, --idle-timeout-s S. */
typedef struct {
    const char *url;            /* default SIL_DEFAULT_LCM_URL */
    double startup_s, idle_s;   /* default 10 s each */
} ctl_lcm_opts_t;

void ctl_lcm_opts_default(ctl_lcm_opts_t *o);
/* Option a with its value v: 1 taken, 0 not one of these, -1 a bad value. */
int ctl_lcm_opt(ctl_lcm_opts_t *o, const char *a, const char *v);
/* url inside the bench's network namespace (sil_netns_check): 0, or 1 with the reason printed. */
int ctl_lcm_check_url(const char *name, const char *url);
/* lcm_create(url), or NULL with the reason printed. */
lcm_t *ctl_lcm_create(const char *name, const char *url);

/* Subscribe the node's handlers on lcm (answers go to lcm until c->lcm_tx is changed); c must
 * be zeroed before. */
void ctl_lcm_attach(ctl_lcm_t *c, lcm_t *lcm, const ctl_lcm_ops_t *ops, void *self, bool quiet,
                    bool inproc);

/* Handle messages until the shutdown is answered: 0. Otherwise, with the reason printed:
 * -1 an LCM error, 1 no valid configuration within startup_s or no message for idle_s after
 * it. spin_ns: poll without blocking for that long after each message (0: block at once). */
int ctl_lcm_run(ctl_lcm_t *c, double startup_s, double idle_s, int64_t spin_ns);

#endif /* SIL_CTL_LCM_H */
