#include "ctl_adapter.h"

#include <string.h>

#include "sil_util.h"

int32_t sil_ctl_configure(const sil_config_t *cfg, ctl_params_t *p, ctl_state_t *s)
{
    int count = cfg->override_count;
    ctl_params_default(p);
    p->cpg_enabled = cfg->cpg_enabled != 0;
    if (count < 0 || count > SIL_CONFIG_T_MAX_OVERRIDES) return 99;
    for (int i = 0; i < count; i++) {
        char name[SIL_CONFIG_T_NAME_LEN];
        memcpy(name, cfg->override_name[i], sizeof name);
        name[sizeof name - 1] = '\0';
        if (ctl_params_set(p, name, cfg->override_value[i]) != 0) return 100 + i;
    }
    return (int32_t)ctl_init(p, s);
}

ctl_status_t sil_ctl_tick(const ctl_params_t *p, ctl_state_t *s, const sil_sensor_t *in,
                          sil_command_t *cmd, sil_telemetry_t *tm, int64_t *step_ns)
{
    ctl_sensors_t sen;
    ctl_command_t c;
    ctl_telemetry_t t;
    ctl_status_t st;
    int64_t t0 = 0;
    memset(&sen, 0, sizeof sen);
    memset(&c, 0, sizeof c);
    memset(&t, 0, sizeof t);
    sil_sensor_to_ctl(in, &sen);
    if (step_ns) t0 = sil_now_ns();
    st = ctl_step(p, s, &sen, &c, &t);
    if (step_ns) *step_ns = sil_now_ns() - t0;
    sil_command_from_ctl(&c, cmd);
    cmd->seq = in->seq; /* the full 64-bit seq; the firmware's is its low 32 bits */
    sil_telemetry_from_ctl(&t, in->seq, (int32_t)st, tm);
    return st;
}
