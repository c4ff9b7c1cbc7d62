/* The controller node (sil/nodes/ctl_node_core.h): configured once by a config_t from the
 * simulator, then one ctl_step() per sensor frame; the LCM side is sil/nodes/ctl_lcm.c.
 * Protocol: docs/sil.md. */
#define _POSIX_C_SOURCE 200809L
#include "ctl_node_core.h"

#include <stdio.h>

typedef sil_ctl_node_t node_t;

static int32_t configure(void *self, const sil_config_t *cfg)
{
    node_t *n = self;
    return sil_ctl_configure(cfg, &n->params, &n->state);
}

static int32_t tick_us(const void *self)
{
    (void)self;
    return (int32_t)CTL_TICK_US;
}

static int step(void *self, const sil_sensor_t *in, sil_command_t *cmd, sil_telemetry_t *tm,
                int32_t *status, int64_t *step_ns)
{
    node_t *n = self;
    *status = sil_ctl_tick(&n->params, &n->state, in, cmd, tm, step_ns);
    return 0;
}

static void answered(void *self, const sil_ctl_hop_t *hop)
{
    node_t *n = self;
    (void)sil_ctl_hops_push(&n->hops, &n->n_hops, &n->cap_hops, hop);
}

static void at_shutdown(void *self, sil_ctl_stats_t *s)
{
    node_t *n = self;
    (void)s;
    if (n->hops_path && !n->lcm.done && sil_ctl_hops_write(n->hops_path, n->hops, n->n_hops) != 0 &&
        !n->lcm.quiet)
        fprintf(stderr, "sil-ctl: %s: cannot write the hop timings\n", n->hops_path);
}

static const ctl_lcm_ops_t ctl_ops = {"sil-ctl", configure, tick_us, step, NULL, answered, at_shutdown};

void sil_ctl_node_attach(sil_ctl_node_t *n, lcm_t *lcm, bool quiet, bool inproc)
{
    ctl_lcm_attach(&n->lcm, lcm, &ctl_ops, n, quiet, inproc);
}
