/* The resolved scenario: the checks that span keys and sections once everything is read
 * (sil_scenario_finish), the tick rounding, the JSON record and the hash the nodes use.
 * Reading: scenario_ini.c; the keys and their tables: scenario_keys.c. */
#define _POSIX_C_SOURCE 200809L
#include "scenario_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ctl.h"
#include "sil_util.h"

static void where(const sil_scenario_t *sc, int line, char *buf, size_t len)
{
    if (line > 0) snprintf(buf, len, "%s:%d", sc->file, line);
    else if (line < 0) snprintf(buf, len, "%s: --set", sc->file);
    else snprintf(buf, len, "%s:%d", sc->file, sc->n_lines > 0 ? sc->n_lines : 1);
}

/* [faults]: the FSR fault's keys go together. */
static int faults_finish(const sil_scenario_t *sc, char *err, size_t errlen)
{
    char loc[SIL_TEXT_LEN + 16];
    const sil_faults_t *f = &sc->faults;
    uint32_t seen = sc->seen[SEC_FAULTS];
    bool cell = (seen & (1u << FK_FSR_FOOT)) && (seen & (1u << FK_FSR_CELL));
    where(sc, sc->section_line[SEC_FAULTS], loc, sizeof loc);
    if (f->fsr != SIL_FSR_OK && !cell) {
        snprintf(err, errlen, "%s: [faults] fsr_fault = %s needs fsr_foot (left, right) and fsr_cell "
                 "(fl, fr, rl, rr)", loc, f->fsr == SIL_FSR_DEAD ? "dead" : "stuck");
        return 2;
    }
    if (f->fsr == SIL_FSR_STUCK && !(seen & (1u << FK_FSR_STUCK))) {
        snprintf(err, errlen, "%s: [faults] fsr_fault = stuck needs fsr_stuck_n (what the cell reads, N)",
                 loc);
        return 2;
    }
    if (f->fsr != SIL_FSR_STUCK && (seen & (1u << FK_FSR_STUCK))) {
        snprintf(err, errlen, "%s: [faults] fsr_stuck_n is given but fsr_fault is not stuck", loc);
        return 2;
    }
    return 0;
}

bool sil_faults_active(const sil_faults_t *f)
{
    bool bias = false;
    for (int i = 0; i < 3; i++)
        bias = bias || f->acc_bias_m_s2[i] != 0.0 || f->gyro_bias_rad_s[i] != 0.0 ||
               (i < 2 && f->torso_angle_bias_rad[i] != 0.0);
    return f->sensor_latency_ticks > 0 || f->command_loss_rate > 0.0 || f->fsr != SIL_FSR_OK ||
           bias || f->mass_scale != 1.0 || f->floor_friction >= 0.0;
}

/* [model]: the sole follows the profile unless given (reference: Nao.proto's foot box, the
 * plant names a conflict; motor, webots: the NAO's sole); the reference's own keys are
 * refused on the other profiles. */
static int model_finish(sil_scenario_t *sc, char *err, size_t errlen)
{
    char loc[SIL_TEXT_LEN + 16];
    uint32_t seen = sc->seen[SEC_MODEL];
    uint32_t ref_only = (1u << MK_PID_I) | (1u << MK_PID_D) | (1u << MK_CONTACT_K) | (1u << MK_CONTACT_C);
    if (!(seen & (1u << MK_SOLE)))
        sc->plant.sole = sc->plant.servo == NAO_SERVO_REFERENCE ? NAO_SOLE_WEBOTS : NAO_SOLE_NAO;
    if (sc->plant.servo == NAO_SERVO_REFERENCE) return 0;
    if (seen & ref_only) {
        where(sc, sc->section_line[SEC_MODEL], loc, sizeof loc);
        snprintf(err, errlen, "%s: [model] pid_i_scale, pid_d_scale, contact_stiffness_scale and "
                 "contact_damping_scale belong to profile = reference (this is %s)", loc,
                 nao_servo_name(sc->plant.servo));
        return 2;
    }
    return 0;
}

int sil_scenario_finish(sil_scenario_t *sc, char *err, size_t errlen)
{
    char loc[SIL_TEXT_LEN + 16];
    if (model_finish(sc, err, errlen) != 0) return 2;
    for (int s = 0; s < SEC_FIXED_COUNT; s++) {
        const key_t_ *t = scn_fixed_keys[s];
        for (int k = 0; t[k].key; k++) {
            if (!t[k].required || (sc->seen[s] & (1u << k))) continue;
            where(sc, sc->section_line[s], loc, sizeof loc);
            if (sc->section_line[s] == 0)
                snprintf(err, errlen, "%s: missing required section [%s] (with key '%s')", loc,
                         scn_fixed_names[s], t[k].key);
            else
                snprintf(err, errlen, "%s: [%s] is missing required key '%s'", loc, scn_fixed_names[s],
                         t[k].key);
            return 2;
        }
    }
    for (int i = 0; i < sc->n_push; i++) {
        sil_push_t *p = &sc->push[i];
        bool site = p->seen & (1u << PK_SITE), body = p->seen & (1u << PK_BODY),
             point = p->seen & (1u << PK_POINT);
        where(sc, p->line, loc, sizeof loc);
        for (int k = 0; scn_k_push[k].key; k++) {
            if (scn_k_push[k].required && !(p->seen & (1u << k))) {
                snprintf(err, errlen, "%s: [%s] is missing required key '%s'", loc, p->section,
                         scn_k_push[k].key);
                return 2;
            }
        }
        if (site && (body || point)) {
            snprintf(err, errlen, "%s: [%s] give either site, or body, or point (with an optional "
                     "body), not several", loc, p->section);
            return 2;
        }
        if (!site && !body && !point) {
            snprintf(err, errlen, "%s: [%s] is missing the point of application: site, body or point",
                     loc, p->section);
            return 2;
        }
        p->at = site ? SIL_AT_SITE : point ? SIL_AT_POINT : SIL_AT_BODY;
        if ((p->seen & (1u << PK_POINT_FIXED)) && !point) {
            snprintf(err, errlen, "%s: [%s] point_fixed needs a point", loc, p->section);
            return 2;
        }
        if (2.0 * p->ramp_s > p->duration_s + 1e-12) {
            snprintf(err, errlen, "%s: [%s] ramp_s (%g s) must be at most half of duration_s (%g s)",
                     loc, p->section, p->ramp_s, p->duration_s);
            return 2;
        }
        if (p->start_s >= sc->duration_s) {
            snprintf(err, errlen, "%s: [%s] start_s (%g s) is not before the end of the run "
                     "([scenario] duration_s = %g s)", loc, p->section, p->start_s, sc->duration_s);
            return 2;
        }
        if (p->duration_s < SIL_SCENARIO_TICK_S - 1e-12) {
            snprintf(err, errlen, "%s: [%s] duration_s (%g s) is shorter than one tick (%g s): the "
                     "push is held per tick", loc, p->section, p->duration_s, SIL_SCENARIO_TICK_S);
            return 2;
        }
        {
            int64_t k0, k1, n = sil_ticks_of(sc->duration_s);
            sil_push_ticks(p, &k0, &k1);
            if (k1 <= k0 || k0 >= n) {
                snprintf(err, errlen, "%s: [%s] the push (from %g s for %g s) covers no tick of the "
                         "run (ticks every %g s up to %g s): it would never act", loc, p->section,
                         p->start_s, p->duration_s, SIL_SCENARIO_TICK_S,
                         (double)(n - 1) * SIL_SCENARIO_TICK_S);
                return 2;
            }
        }
    }
    if (!sc->noise_enabled) { /* a noise setting without the noise: the run would ignore it */
        for (int k = 1; scn_fixed_keys[SEC_NOISE][k].key; k++) {
            if (!(sc->seen[SEC_NOISE] & (1u << k))) continue;
            where(sc, sc->section_line[SEC_NOISE], loc, sizeof loc);
            snprintf(err, errlen, "%s: [noise] %s is given but the noise is off: add 'enabled = on' "
                     "(or --set noise.enabled=on), or remove it", loc, scn_fixed_keys[SEC_NOISE][k].key);
            return 2;
        }
    }
    if (faults_finish(sc, err, errlen) != 0) return 2;
    if (sc->support != SIL_SUPPORT_DOUBLE && sc->support_request_s >= sc->duration_s) {
        where(sc, sc->section_line[SEC_SUPPORT], loc, sizeof loc);
        snprintf(err, errlen, "%s: [support] request_s (%g s) is not before the end of the run (%g s)",
                 loc, sc->support_request_s, sc->duration_s);
        return 2;
    }
    if (sc->garbage_s >= sc->duration_s) {
        where(sc, sc->section_line[SEC_INJECT], loc, sizeof loc);
        snprintf(err, errlen, "%s: [inject] garbage_s (%g s) is not before the end of the run (%g s)",
                 loc, sc->garbage_s, sc->duration_s);
        return 2;
    }
    if (sc->nan_s >= sc->duration_s) {
        where(sc, sc->section_line[SEC_INJECT], loc, sizeof loc);
        snprintf(err, errlen, "%s: [inject] nan_s (%g s) is not before the end of the run (%g s)",
                 loc, sc->nan_s, sc->duration_s);
        return 2;
    }
    {
        static ctl_params_t p;
        static ctl_state_t st;
        ctl_status_t rc;
        ctl_params_default(&p);
        p.cpg_enabled = sc->cpg_enabled;
        for (int i = 0; i < sc->n_override; i++)
            (void)ctl_params_set(&p, sc->override_name[i], sc->override_value[i]);
        rc = ctl_init(&p, &st);
        if (rc != CTL_OK) {
            int i = sil_scenario_rejected_override(sc);
            if (i >= 0) {
                if (sc->override_line[i] > 0) where(sc, sc->override_line[i], loc, sizeof loc);
                else snprintf(loc, sizeof loc, "--set controller.%s", sc->override_name[i]);
                snprintf(err, errlen, "%s: [controller] %s = %g is rejected by ctl_init (status %d, "
                         "CTL_ERR_PARAMS: outside the parameter's valid range, docs/controller.md)",
                         loc, sc->override_name[i], (double)sc->override_value[i], (int)rc);
            } else {
                where(sc, sc->controller_line, loc, sizeof loc);
                snprintf(err, errlen, "%s: [controller] parameters rejected by ctl_init (status %d, "
                         "CTL_ERR_PARAMS): no single override is the cause; together they are "
                         "inconsistent", loc, (int)rc);
            }
            return 2;
        }
    }
    return 0;
}

int sil_scenario_rejected_override(const sil_scenario_t *sc)
{
    static ctl_params_t p;
    static ctl_state_t st;
    for (int i = 0; i < sc->n_override; i++) {
        ctl_params_default(&p);
        p.cpg_enabled = sc->cpg_enabled;
        for (int j = 0; j < sc->n_override; j++)
            if (j != i) (void)ctl_params_set(&p, sc->override_name[j], sc->override_value[j]);
        if (ctl_init(&p, &st) == CTL_OK) return i;
    }
    return -1;
}

int64_t sil_ticks_of(double t_s)
{
    return (int64_t)llround(t_s / SIL_SCENARIO_TICK_S);
}

void sil_push_ticks(const sil_push_t *p, int64_t *k0, int64_t *k1)
{
    *k0 = sil_ticks_of(p->start_s);
    *k1 = sil_ticks_of(p->start_s + p->duration_s);
}

const char *sil_support_name(sil_support_t s)
{
    return s == SIL_SUPPORT_LEFT ? "left" : s == SIL_SUPPORT_RIGHT ? "right" : "double";
}

static void json_vec3(FILE *f, const double v[3])
{
    fputc('[', f);
    for (int i = 0; i < 3; i++) {
        if (i) fputs(", ", f);
        sil_json_num(f, v[i]);
    }
    fputc(']', f);
}

static void json_push(FILE *f, const sil_push_t *p)
{
    fputs("{\"section\": ", f);
    sil_json_str(f, p->section);
    fputs(", \"force_n\": ", f);
    json_vec3(f, p->force_n);
    if (p->at == SIL_AT_SITE) {
        fputs(", \"site\": ", f);
        sil_json_str(f, p->site);
    } else {
        fputs(", \"body\": ", f);
        sil_json_str(f, p->body);
        if (p->at == SIL_AT_POINT) {
            fputs(", \"point_m\": ", f);
            json_vec3(f, p->point_m);
            if (p->point_fixed) fputs(", \"point_fixed\": true", f);
        }
    }
    fputs(", \"start_s\": ", f);
    sil_json_num(f, p->start_s);
    fputs(", \"duration_s\": ", f);
    sil_json_num(f, p->duration_s);
    fputs(", \"ramp_s\": ", f);
    sil_json_num(f, p->ramp_s);
    fputs("}", f);
}

static void json_faults(FILE *f, const sil_faults_t *x)
{
    static const char *const fsr[] = {"none", "dead", "stuck"};
    static const char *const cells[] = {"fl", "fr", "rl", "rr"};
    fprintf(f, ", \"faults\": {\"sensor_latency_ticks\": %d, \"command_loss_rate\": ",
            x->sensor_latency_ticks);
    sil_json_num(f, x->command_loss_rate);
    fprintf(f, ", \"command_loss_seed\": %llu, \"fsr_fault\": \"%s\"",
            (unsigned long long)x->command_loss_seed, fsr[x->fsr]);
    if (x->fsr != SIL_FSR_OK) {
        fprintf(f, ", \"fsr_foot\": \"%s\", \"fsr_cell\": \"%s\"",
                x->fsr_foot == NAO_SIDE_LEFT ? "left" : "right", cells[x->fsr_cell & 3]);
        if (x->fsr == SIL_FSR_STUCK) {
            fputs(", \"fsr_stuck_n\": ", f);
            sil_json_num(f, x->fsr_stuck_n);
        }
    }
    fputs(", \"imu_acc_bias_m_s2\": ", f);
    json_vec3(f, x->acc_bias_m_s2);
    fputs(", \"imu_gyro_bias_rad_s\": ", f);
    json_vec3(f, x->gyro_bias_rad_s);
    fputs(", \"torso_angle_bias_rad\": [", f);
    sil_json_num(f, x->torso_angle_bias_rad[0]);
    fputs(", ", f);
    sil_json_num(f, x->torso_angle_bias_rad[1]);
    fputs("], \"mass_scale\": ", f);
    sil_json_num(f, x->mass_scale);
    fputs(", \"mass_body\": ", f);
    if (x->mass_body[0]) sil_json_str(f, x->mass_body);
    else fputs("null", f);
    fputs(", \"floor_friction\": ", f);
    if (x->floor_friction >= 0.0) sil_json_num(f, x->floor_friction);
    else fputs("null", f);
    fputs("}", f);
}

static void json_body(const sil_scenario_t *sc, FILE *f, bool with_file)
{
    static const char *const nan_names[] = {"none", "joint", "fsr", "acc", "gyro", "torso_angle"};
    fputs("{", f);
    if (with_file) {
        fputs("\"file\": ", f);
        sil_json_str(f, sc->file);
        fputs(", ", f);
    }
    fputs("\"name\": ", f);
    sil_json_str(f, sc->name);
    fputs(", \"description\": ", f);
    sil_json_str(f, sc->description);
    fputs(", \"duration_s\": ", f);
    sil_json_num(f, sc->duration_s);
    fprintf(f, ", \"support\": \"%s\", \"support_request_s\": ", sil_support_name(sc->support));
    sil_json_num(f, sc->support_request_s);
    fprintf(f, ", \"cpg_enabled\": %s, \"push\": ", sc->cpg_enabled ? "true" : "false");
    if (sc->n_push > 0) json_push(f, &sc->push[0]);
    else fputs("null", f);
    fputs(", \"pushes\": [", f);
    for (int i = 0; i < sc->n_push; i++) {
        if (i) fputs(", ", f);
        json_push(f, &sc->push[i]);
    }
    fprintf(f, "], \"noise\": {\"enabled\": %s, \"seed\": %llu, \"joint_rad\": ",
            sc->noise_enabled ? "true" : "false", (unsigned long long)sc->noise_seed);
    sil_json_num(f, sc->noise_joint_rad);
    fputs(", \"fsr_n\": ", f);
    sil_json_num(f, sc->noise_fsr_n);
    fputs(", \"acc_m_s2\": ", f);
    sil_json_num(f, sc->noise_acc_m_s2);
    fputs(", \"gyro_rad_s\": ", f);
    sil_json_num(f, sc->noise_gyro_rad_s);
    fputs(", \"torso_angle_rad\": ", f);
    sil_json_num(f, sc->noise_angle_rad);
    fputs("}, \"controller\": {", f);
    for (int i = 0; i < sc->n_override; i++) {
        if (i) fputs(", ", f);
        sil_json_str(f, sc->override_name[i]);
        fputs(": ", f);
        sil_json_num(f, (double)sc->override_value[i]);
    }
    fputs("}, \"bench\": {\"timeout_s\": ", f);
    sil_json_num(f, sc->timeout_s);
    fputs(", \"fall_tilt_rad\": ", f);
    sil_json_num(f, sc->fall_tilt_rad);
    fputs(", \"fall_com_z_m\": ", f);
    sil_json_num(f, sc->fall_com_z_m);
    fputs(", \"touchdown_n\": ", f);
    sil_json_num(f, sc->touchdown_n);
    fputs(", \"liftoff_n\": ", f);
    sil_json_num(f, sc->liftoff_n);
    fprintf(f, ", \"stop_on_fall\": %s", sc->stop_on_fall ? "true" : "false");
    if (sc->one_hip_yaw_pitch) fputs(", \"one_hip_yaw_pitch\": true", f); /* only when set: other run ids unchanged */
    fputs("}, \"inject\": {\"nan_s\": ", f);
    sil_json_num(f, sc->nan_s >= 0.0 ? sc->nan_s : NAN);
    if (sc->garbage_s >= 0.0) { /* only when set: the echo (and run id) of other runs is unchanged */
        fputs(", \"garbage_s\": ", f);
        sil_json_num(f, sc->garbage_s);
    }
    fprintf(f, ", \"nan_field\": \"%s\"}, \"model\": {\"profile\": \"%s\", \"stiffness_scale\": ",
            nan_names[sc->nan_field], nao_servo_name(sc->plant.servo));
    sil_json_num(f, sc->plant.stiffness_scale);
    fputs(", \"damping_scale\": ", f);
    sil_json_num(f, sc->plant.damping_scale);
    fputs(", \"torque_scale\": ", f);
    sil_json_num(f, sc->plant.torque_scale);
    fprintf(f, ", \"sole\": \"%s\", \"timestep_s\": ", nao_sole_name(sc->plant.sole));
    sil_json_num(f, sc->plant.timestep_s);
    if (sc->plant.servo == NAO_SERVO_REFERENCE) { /* only there: other runs' echo unchanged */
        fputs(", \"pid_i_scale\": ", f);
        sil_json_num(f, sc->plant.pid_i_scale);
        fputs(", \"pid_d_scale\": ", f);
        sil_json_num(f, sc->plant.pid_d_scale);
        fputs(", \"contact_stiffness_scale\": ", f);
        sil_json_num(f, sc->plant.contact_stiffness_scale);
        fputs(", \"contact_damping_scale\": ", f);
        sil_json_num(f, sc->plant.contact_damping_scale);
    }
    fputs("}", f);
    /* only with a fault: the echo (and run id) of a run without faults is unchanged */
    if (sil_faults_active(&sc->faults)) json_faults(f, &sc->faults);
    fputs("}", f);
}

void sil_scenario_json(const sil_scenario_t *sc, FILE *f)
{
    json_body(sc, f, true);
}

uint64_t sil_scenario_hash(const sil_scenario_t *sc)
{
    char *buf = NULL;
    size_t n = 0;
    uint64_t h = SIL_FNV_OFFSET;
    FILE *f = open_memstream(&buf, &n);
    if (!f) return h;
    json_body(sc, f, false);
    fclose(f);
    h = sil_fnv1a(buf, n, h);
    free(buf);
    return h;
}

