/* The controller side of the bench's protocol, shared by the controller node (sil-ctl) and
 * the log replayer (sil-replay): configuration from a config_t, one ctl_step per sensor_t. */
#ifndef SIL_CTL_ADAPTER_H
#define SIL_CTL_ADAPTER_H

#include <stdint.h>

#include "ctl.h"
#include "sil_msg.h"

/* ctl_params_default, cpg_enabled, the overrides in order (ctl_params_set), ctl_init.
 * Returns the ready_t status: 0, the ctl_init status, 100 + i for override i rejected by
 * ctl_params_set, 99 for a bad override count. */
int32_t sil_ctl_configure(const sil_config_t *cfg, ctl_params_t *p, ctl_state_t *s);

/* One tick: sensor frame in, command and telemetry out (seq = the frame's 64-bit seq).
 * Returns ctl_step's status; *step_ns gets the time inside ctl_step (NULL: not measured). */
ctl_status_t sil_ctl_tick(const ctl_params_t *p, ctl_state_t *s, const sil_sensor_t *in,
                          sil_command_t *cmd, sil_telemetry_t *tm, int64_t *step_ns);

#endif /* SIL_CTL_ADAPTER_H */
