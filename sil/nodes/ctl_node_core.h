/* The controller node's protocol side (docs/sil.md "Protocol"), shared by sil-ctl (its own
 * process, LCM udpm) and sil-sim --inproc (the same handlers on the simulator's memq:// LCM
 * instance, so the same encoded messages pass and the same LCM log is written). */
#ifndef SIL_CTL_NODE_CORE_H
#define SIL_CTL_NODE_CORE_H

#include <lcm/lcm.h>
#include <stdbool.h>
#include <stdint.h>

#include "ctl_adapter.h"
#include "sil_hops.h"

typedef struct {
    lcm_t *lcm;                 /* where the simulator's messages arrive */
    lcm_t *lcm_tx;              /* where the answers go: lcm, or the uplink (sil-ctl --lcm-up) */
    ctl_params_t params;
    ctl_state_t state;          /* the one controller instance */
    bool configured;
    bool done;                  /* the shutdown message was answered */
    bool quiet;
    bool inproc;                /* sharing the simulator's process: no own CPU figure */
    int64_t run_id;
    int64_t frames, error_frames, ignored_frames, rejected;
    int64_t ctl_ns, node_ns;
    int64_t cpu0_ns;            /* process CPU time at the first sensor frame */
    int64_t last_msg_ns;
    /* the round trip's hops (sil/transport/sil_hops.h): one record per answered frame */
    int64_t rt_offset_ns;       /* CLOCK_REALTIME - CLOCK_MONOTONIC, for LCM's kernel stamps */
    sil_ctl_hop_t *hops;
    int64_t n_hops, cap_hops;
    const char *hops_path;      /* written at the shutdown, before the answer; NULL: not */
} sil_ctl_node_t;

/* Subscribe the node's handlers (sensor_t, config_t) on lcm; n must be zeroed before. */
void sil_ctl_node_attach(sil_ctl_node_t *n, lcm_t *lcm, bool quiet, bool inproc);

#endif /* SIL_CTL_NODE_CORE_H */
