/* The bench's fault model (sim_faults.h; docs/sil.md "Noise", "Faults"). */
#define _POSIX_C_SOURCE 200809L
#include "sim_faults.h"

#include <math.h>
#include <string.h>

#include "sil_msg.h"
#include "sil_util.h"

/* Mass scale: every body's (or mass_body's alone) mass and inertia. Returns false (err set)
 * if mass_body is not a body of the model. */
static bool scale_mass(const sil_scenario_t *sc, mjModel *m, const char *scene, char *err,
                       size_t errlen)
{
    const sil_faults_t *f = &sc->faults;
    int only = -1;
    if (f->mass_body[0]) {
        only = mj_name2id(m, mjOBJ_BODY, f->mass_body);
        if (only <= 0) { /* 0 is the world */
            if (f->mass_body_line > 0)
                snprintf(err, errlen, "%s:%d: [faults] mass_body '%s' is not a body of %s",
                         sc->file, f->mass_body_line, f->mass_body, scene);
            else
                snprintf(err, errlen, "--set faults.mass_body=%s: not a body of %s",
                         f->mass_body, scene);
            return false;
        }
    }
    for (int b = 1; b < m->nbody; b++) {
        if (only >= 0 && b != only) continue;
        m->body_mass[b] *= f->mass_scale;
        for (int i = 0; i < 3; i++) m->body_inertia[3 * b + i] *= f->mass_scale;
    }
    return true;
}

/* Floor friction: the floor's coefficient, and the highest geom priority so that it is the
 * contact's. MuJoCo mixes two geoms' friction by the maximum unless one has the higher
 * priority (the floor's condim, solref and solimp equal the robot's, docs/model.md "Contact"). */
static void set_floor_friction(nao_sim_t *sim, double friction)
{
    mjModel *m = sim->m;
    int top = 0;
    for (int g = 0; g < m->ngeom; g++)
        if (m->geom_priority[g] > top) top = m->geom_priority[g];
    m->geom_friction[3 * sim->floor_geom] = friction;
    m->geom_priority[sim->floor_geom] = top + 1;
    nao_sim_reset(sim); /* the contacts of the start state take the new friction */
}

/* Mass scale and floor friction: edits of the loaded model (after the plant), then the
 * model's constants recomputed and the state reset. */
bool sim_faults_init(sim_faults_t *f, const sil_scenario_t *sc, nao_sim_t *sim, const char *scene,
                     char *err, size_t errlen)
{
    mjModel *m = sim->m;
    memset(f, 0, sizeof *f);
    f->sc = sc;
    f->nan_tick = sc->nan_s >= 0.0 ? sil_ticks_of(sc->nan_s) : -1;
    f->garbage_tick = sc->garbage_s >= 0.0 ? sil_ticks_of(sc->garbage_s) : -1;
    sil_rng_init(&f->noise_rng, sc->noise_seed);
    sil_rng_init(&f->loss_rng, sc->faults.command_loss_seed);
    if (sc->faults.mass_scale != 1.0 && !scale_mass(sc, m, scene, err, errlen)) return false;
    if (sc->faults.floor_friction >= 0.0) set_floor_friction(sim, sc->faults.floor_friction);
    if (sc->faults.mass_scale != 1.0) {
        mj_setConst(m, sim->d); /* subtree masses, invweights, ... of the new masses */
        nao_sim_reset(sim);
    }
    f->total_mass_kg = 0.0;
    for (int b = 1; b < m->nbody; b++) f->total_mass_kg += m->body_mass[b];
    return true;
}

/* [noise]: an independent N(0, sigma^2) deviate on each value, in a fixed order. */
static void add_noise(sim_faults_t *f, ctl_sensors_t *s)
{
    const sil_scenario_t *sc = f->sc;
    for (int i = 0; i < NAO_JOINT_COUNT; i++)
        s->joint_rad[i] += (float)(sc->noise_joint_rad * sil_rng_gauss(&f->noise_rng));
    for (int i = 0; i < NAO_FSR_COUNT; i++) {
        double v = (double)s->fsr_n[i] + sc->noise_fsr_n * sil_rng_gauss(&f->noise_rng);
        s->fsr_n[i] = (float)(v > 0.0 ? v : 0.0); /* a force sensor reads >= 0 */
    }
    for (int i = 0; i < 3; i++) s->acc_m_s2[i] += (float)(sc->noise_acc_m_s2 * sil_rng_gauss(&f->noise_rng));
    for (int i = 0; i < 3; i++) s->gyro_rad_s[i] += (float)(sc->noise_gyro_rad_s * sil_rng_gauss(&f->noise_rng));
    for (int i = 0; i < 2; i++)
        s->torso_angle_rad[i] += (float)(sc->noise_angle_rad * sil_rng_gauss(&f->noise_rng));
}

/* The sensed frame's [faults]: a dead or stuck FSR cell, the IMU biases (after the noise). */
static void sensor_faults(const sil_faults_t *f, ctl_sensors_t *s)
{
    if (f->fsr != SIL_FSR_OK)
        s->fsr_n[f->fsr_foot * NAO_FSR_PER_FOOT + f->fsr_cell] =
            f->fsr == SIL_FSR_DEAD ? 0.0f : (float)f->fsr_stuck_n;
    /* a zero bias leaves the value's bits alone (-0 + 0 would be +0) */
    for (int i = 0; i < 3; i++) {
        if (f->acc_bias_m_s2[i] != 0.0)
            s->acc_m_s2[i] = (float)((double)s->acc_m_s2[i] + f->acc_bias_m_s2[i]);
        if (f->gyro_bias_rad_s[i] != 0.0)
            s->gyro_rad_s[i] = (float)((double)s->gyro_rad_s[i] + f->gyro_bias_rad_s[i]);
    }
    for (int i = 0; i < 2; i++)
        if (f->torso_angle_bias_rad[i] != 0.0)
            s->torso_angle_rad[i] = (float)((double)s->torso_angle_rad[i] + f->torso_angle_bias_rad[i]);
}

/* [inject] nan_field: one NaN in the frame. */
static void inject_nan(sil_nan_field_t field, ctl_sensors_t *s)
{
    switch (field) {
    case SIL_NAN_JOINT: s->joint_rad[NAO_L_KNEE_PITCH] = NAN; break;
    case SIL_NAN_FSR: s->fsr_n[NAO_FSR_L_FL] = NAN; break;
    case SIL_NAN_ACC: s->acc_m_s2[0] = NAN; break;
    case SIL_NAN_GYRO: s->gyro_rad_s[0] = NAN; break;
    case SIL_NAN_ANGLE: s->torso_angle_rad[1] = NAN; break;
    case SIL_NAN_NONE: break;
    }
}

void sim_faults_sense(sim_faults_t *f, int64_t k, ctl_sensors_t *s)
{
    if (f->sc->noise_enabled) add_noise(f, s);
    sensor_faults(&f->sc->faults, s);
    if (k == f->nan_tick) inject_nan(f->sc->nan_field, s);
}

/* Sensor latency n: frame k carries what was sensed at tick k - n (at tick 0 for the first
   n ticks); seq and mode_request stay tick k's. */
void sim_faults_delay(sim_faults_t *f, int64_t k, ctl_sensors_t *s)
{
    const int64_t n = f->sc->faults.sensor_latency_ticks, len = SIL_MAX_LATENCY_TICKS + 1;
    const int64_t src = k >= n ? k - n : 0;
    const uint32_t seq = s->seq;
    const uint8_t mode = s->mode_request;
    if (n <= 0) return;
    f->hist[k % len] = *s;
    *s = f->hist[src % len];
    s->seq = seq;
    s->mode_request = mode;
}

bool sim_faults_drop(sim_faults_t *f)
{
    if (f->sc->faults.command_loss_rate <= 0.0) return false;
    /* uniform in (0, 1]: rate 1 drops every command, rate 0 none */
    if (sil_rng_uniform(&f->loss_rng) > f->sc->faults.command_loss_rate) return false;
    f->commands_dropped++;
    return true;
}

/* [inject] garbage_s: malformed messages on both channels the controller listens to, just
   before the tick's frame (not logged: the log holds what the bench meant to send). */
void sim_faults_garbage(const sim_faults_t *f, int64_t k, lcm_t *lcm, int64_t run_id,
                        const uint8_t *sensor, int sensor_len)
{
    sil_config_t c;
    sil_command_t cmd;
    static uint8_t cbuf[4096], obuf[512];
    int clen, olen;
    if (k != f->garbage_tick) return;
    memset(&c, 0, sizeof c);
    memset(&cmd, 0, sizeof cmd);
    c.op = SIL_CONFIG_T_OP_CONFIGURE;
    c.run_id = run_id;
    clen = sil_config_t_encoded_size(&c);
    olen = sil_command_t_encoded_size(&cmd);
    if (clen > (int)sizeof cbuf || olen > (int)sizeof obuf || sil_config_t_encode(cbuf, 0, clen, &c) < 0 ||
        sil_command_t_encode(obuf, 0, olen, &cmd) < 0)
        return;
    (void)sil_publish_garbage(lcm, SIL_CH_SENSOR, sensor, sensor_len, obuf, olen);
    (void)sil_publish_garbage(lcm, SIL_CH_CONFIG, cbuf, clen, sensor, sensor_len);
}

void sim_faults_json(const sim_faults_t *f, FILE *out)
{
    if (!sil_faults_active(&f->sc->faults)) return; /* what the faults did (only with a fault) */
    fprintf(out, ",\n  \"faults\": {\"commands_dropped\": %lld, \"total_mass_kg\": ",
            (long long)f->commands_dropped);
    sil_json_num(out, f->total_mass_kg);
    fputs("}", out);
}
