/* The controller node (docs/sil.md "Protocol"), shared by sil-ctl (its own process, LCM udpm)
 * and sil-sim --inproc (the same handlers on the simulator's memq:// LCM instance, so the same
 * encoded messages pass and the same LCM log is written): the firmware's ctl_step behind the
 * LCM side every controller node shares (sil/nodes/ctl_lcm.h). */
#ifndef SIL_CTL_NODE_CORE_H
#define SIL_CTL_NODE_CORE_H

#include <lcm/lcm.h>
#include <stdbool.h>
#include <stdint.h>

#include "ctl_adapter.h"
#include "ctl_lcm.h"
#include "sil_hops.h"

typedef struct {
    ctl_lcm_t lcm;              /* the LCM side: its state, counters and timeouts */
    ctl_params_t params;
    ctl_state_t state;          /* the one controller instance */
    /* the round trip's hops (sil/transport/sil_hops.h): one record per answered frame */
    sil_ctl_hop_t *hops;
    int64_t n_hops, cap_hops;
    const char *hops_path;      /* written at the shutdown, before the answer; NULL: not */
} sil_ctl_node_t;

/* Subscribe the node's handlers (sensor_t, config_t) on lcm; n must be zeroed before. */
void sil_ctl_node_attach(sil_ctl_node_t *n, lcm_t *lcm, bool quiet, bool inproc);

#endif /* SIL_CTL_NODE_CORE_H */
