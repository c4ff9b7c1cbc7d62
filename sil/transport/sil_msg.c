#include "sil_msg.h"

#include <limits.h>
#include <stdbool.h>
#include <string.h>

/* The .lcm files spell the array sizes as literals; they must match the firmware's. */
#define SIL_SAME_SIZE(a, b) typedef char sil_size_check_##a[(sizeof(((sil_sensor_t *)0)->a) == \
                                                            sizeof(((ctl_sensors_t *)0)->b)) ? 1 : -1]
SIL_SAME_SIZE(joint_rad, joint_rad);
SIL_SAME_SIZE(fsr_n, fsr_n);
SIL_SAME_SIZE(acc_m_s2, acc_m_s2);
SIL_SAME_SIZE(gyro_rad_s, gyro_rad_s);
SIL_SAME_SIZE(torso_angle_rad, torso_angle_rad);
typedef char sil_size_check_cmd[(sizeof(((sil_command_t *)0)->joint_target_rad) ==
                                 sizeof(((ctl_command_t *)0)->joint_target_rad)) ? 1 : -1];
#define SIL_SAME_TM(a) typedef char sil_size_check_tm_##a[(sizeof(((sil_telemetry_t *)0)->a) == \
                                                           sizeof(((ctl_telemetry_t *)0)->a)) ? 1 : -1]
SIL_SAME_TM(zmp_m);
SIL_SAME_TM(pog_m);
SIL_SAME_TM(dead_zone_m);
SIL_SAME_TM(contact_force_raw_n);
SIL_SAME_TM(contact_force_n);
SIL_SAME_TM(feed);
SIL_SAME_TM(cpg_state);
SIL_SAME_TM(cpg_out);
SIL_SAME_TM(pelvis_shift_m);
SIL_SAME_TM(hip_offset_rad);
SIL_SAME_TM(com_m);
SIL_SAME_TM(pulse_phase);

const char *sil_msg_verdict_name(int verdict)
{
    switch (verdict) {
    case SIL_MSG_OK: return "ok";
    case SIL_MSG_UNDECODABLE: return "undecodable (truncated, garbage or another type)";
    case SIL_MSG_TRAILING: return "oversized (bytes after the message)";
    case SIL_MSG_BAD_FIELD: return "a field out of its range";
    default: return "unknown";
    }
}

static bool ok_sensor(const sil_sensor_t *m)
{
    return m->seq >= 0 && m->seq <= (int64_t)UINT32_MAX && m->sim_time_us >= 0;
}
static bool ok_command(const sil_command_t *m) { return m->seq >= 0; }
static bool ok_telemetry(const sil_telemetry_t *m) { return m->seq >= 0; }
static bool ok_ready(const sil_ready_t *m) { return m->ctl_tick_us > 0; }
static bool ok_stats(const sil_ctl_stats_t *m)
{
    return m->frames >= 0 && m->error_frames >= 0 && m->error_frames <= m->frames &&
           m->ctl_step_ns >= 0 && m->node_ns >= 0 && m->cpu_ns >= 0 && m->rejected >= 0;
}
static bool ok_config(const sil_config_t *m)
{
    if (m->op != SIL_CONFIG_T_OP_CONFIGURE && m->op != SIL_CONFIG_T_OP_SHUTDOWN) return false;
    if (m->cpg_enabled != 0 && m->cpg_enabled != 1) return false;
    if (m->override_count < 0 || m->override_count > SIL_CONFIG_T_MAX_OVERRIDES) return false;
    for (int i = 0; i < m->override_count; i++) {
        const int8_t *name = m->override_name[i];
        if (name[0] == 0 || memchr(name, 0, SIL_CONFIG_T_NAME_LEN) == NULL) return false;
    }
    return true;
}

/* lcm-gen's decoder checks the type's fingerprint and the length it needs; the rest is
 * ours: the message must fill the buffer exactly, and its fields must make sense. */
#define SIL_DECODER(fn, type, check)                                                   \
    int fn(const void *buf, size_t len, type *m)                                       \
    {                                                                                  \
        int n;                                                                         \
        memset(m, 0, sizeof *m);                                                       \
        if (buf == NULL || len > (size_t)INT_MAX) return SIL_MSG_UNDECODABLE;          \
        n = type##_decode(buf, 0, (int)len, m);                                        \
        if (n < 0) return SIL_MSG_UNDECODABLE;                                         \
        if ((size_t)n != len) return SIL_MSG_TRAILING;                                 \
        return check(m) ? SIL_MSG_OK : SIL_MSG_BAD_FIELD;                              \
    }
SIL_DECODER(sil_decode_sensor, sil_sensor_t, ok_sensor)
SIL_DECODER(sil_decode_command, sil_command_t, ok_command)
SIL_DECODER(sil_decode_telemetry, sil_telemetry_t, ok_telemetry)
SIL_DECODER(sil_decode_config, sil_config_t, ok_config)
SIL_DECODER(sil_decode_ready, sil_ready_t, ok_ready)
SIL_DECODER(sil_decode_stats, sil_ctl_stats_t, ok_stats)

int sil_publish_garbage(lcm_t *lcm, const char *ch, const void *valid, int len, const void *other,
                        int olen)
{
    uint8_t buf[8192];
    if (len <= 0 || len + 16 > (int)sizeof buf || olen <= 0) return 0;
    lcm_publish(lcm, ch, valid, (unsigned)(len / 2));
    memcpy(buf, valid, (size_t)len);
    memset(buf + len, 0xa5, 16);
    lcm_publish(lcm, ch, buf, (unsigned)(len + 16));
    lcm_publish(lcm, ch, other, (unsigned)olen);
    for (int i = 0; i < 64; i++) buf[i] = (uint8_t)(i * 37 + 11);
    lcm_publish(lcm, ch, buf, 64);
    return 4;
}

/* The sensor arrays, field for field (same sizes: the checks above), either way. */
#define SIL_COPY_SENSOR_ARRAYS(out, in)                                                \
    do {                                                                               \
        memcpy((out)->joint_rad, (in)->joint_rad, sizeof (out)->joint_rad);            \
        memcpy((out)->fsr_n, (in)->fsr_n, sizeof (out)->fsr_n);                        \
        memcpy((out)->acc_m_s2, (in)->acc_m_s2, sizeof (out)->acc_m_s2);               \
        memcpy((out)->gyro_rad_s, (in)->gyro_rad_s, sizeof (out)->gyro_rad_s);         \
        memcpy((out)->torso_angle_rad, (in)->torso_angle_rad, sizeof (out)->torso_angle_rad); \
    } while (0)

void sil_sensor_from_ctl(const ctl_sensors_t *in, int64_t sim_time_us, sil_sensor_t *out)
{
    out->seq = (int64_t)in->seq;
    out->sim_time_us = sim_time_us;
    SIL_COPY_SENSOR_ARRAYS(out, in);
    out->mode_request = (int8_t)in->mode_request;
}

void sil_sensor_to_ctl(const sil_sensor_t *in, ctl_sensors_t *out)
{
    out->seq = (uint32_t)in->seq;
    SIL_COPY_SENSOR_ARRAYS(out, in);
    out->mode_request = (uint8_t)in->mode_request;
}

void sil_command_from_ctl(const ctl_command_t *in, sil_command_t *out)
{
    out->seq = (int64_t)in->seq;
    memcpy(out->joint_target_rad, in->joint_target_rad, sizeof out->joint_target_rad);
    out->status = in->status;
}

void sil_telemetry_from_ctl(const ctl_telemetry_t *in, int64_t seq, int32_t status,
                            sil_telemetry_t *out)
{
    out->seq = seq;
    out->status = status;
    memcpy(out->zmp_m, in->zmp_m, sizeof out->zmp_m);
    memcpy(out->pog_m, in->pog_m, sizeof out->pog_m);
    memcpy(out->dead_zone_m, in->dead_zone_m, sizeof out->dead_zone_m);
    memcpy(out->contact_force_raw_n, in->contact_force_raw_n, sizeof out->contact_force_raw_n);
    memcpy(out->contact_force_n, in->contact_force_n, sizeof out->contact_force_n);
    memcpy(out->feed, in->feed, sizeof out->feed);
    memcpy(out->cpg_state, in->cpg_state, sizeof out->cpg_state);
    memcpy(out->cpg_out, in->cpg_out, sizeof out->cpg_out);
    memcpy(out->pelvis_shift_m, in->pelvis_shift_m, sizeof out->pelvis_shift_m);
    memcpy(out->hip_offset_rad, in->hip_offset_rad, sizeof out->hip_offset_rad);
    memcpy(out->com_m, in->com_m, sizeof out->com_m);
    for (int i = 0; i < 2; i++) out->pulse_phase[i] = (int8_t)in->pulse_phase[i];
    out->posture_phase = (int8_t)in->posture_phase;
    out->support = (int8_t)in->support;
}

void sil_answer_from_ctl(const ctl_command_t *c, const ctl_telemetry_t *t, int64_t seq,
                         int32_t status, sil_command_t *cmd, sil_telemetry_t *tm)
{
    sil_command_from_ctl(c, cmd);
    cmd->seq = seq;
    sil_telemetry_from_ctl(t, seq, status, tm);
}
