/* The resolved scenario as the run record's JSON object ("scenario" in run.json) and its
 * hash (part of the run id). Objects whose members are numbers in a row are written from a
 * table of (key, field); the members written only when set keep the record (and the run id)
 * of the runs that do not use them unchanged. */
#define _POSIX_C_SOURCE 200809L
#include "scenario.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sil_util.h"

typedef struct {
    const char *key;
    size_t off; /* of a double in the object written */
} jnum_t;

#define SCN(f) {#f, offsetof(sil_scenario_t, f)}
#define PLANT(f) {#f, offsetof(sil_scenario_t, plant.f)}
#define PUN(f) {#f, offsetof(sil_push_t, f)}

static const jnum_t j_push_times[] = {PUN(start_s), PUN(duration_s), PUN(ramp_s)};
static const jnum_t j_noise[] = {
    {"joint_rad", offsetof(sil_scenario_t, noise_joint_rad)},
    {"fsr_n", offsetof(sil_scenario_t, noise_fsr_n)},
    {"acc_m_s2", offsetof(sil_scenario_t, noise_acc_m_s2)},
    {"gyro_rad_s", offsetof(sil_scenario_t, noise_gyro_rad_s)},
    {"torso_angle_rad", offsetof(sil_scenario_t, noise_angle_rad)}};
static const jnum_t j_bench[] = {SCN(timeout_s), SCN(fall_tilt_rad), SCN(fall_com_z_m),
                                 SCN(touchdown_n), SCN(liftoff_n)};
static const jnum_t j_model_scales[] = {PLANT(stiffness_scale), PLANT(damping_scale),
                                        PLANT(torque_scale)};
/* the reference plant's own (written only for it) */
static const jnum_t j_model_reference[] = {PLANT(pid_i_scale), PLANT(pid_d_scale),
                                           PLANT(contact_stiffness_scale),
                                           PLANT(contact_damping_scale)};

#define JN(t) t, sizeof t / sizeof t[0]

/* '"key": value' for each of the n numbers t of base, separated by ", " (and preceded by
 * one if lead). */
static void json_nums(FILE *f, const void *base, const jnum_t *t, size_t n, bool lead)
{
    for (size_t i = 0; i < n; i++) {
        double v;
        memcpy(&v, (const char *)base + t[i].off, sizeof v);
        fprintf(f, "%s\"%s\": ", lead || i ? ", " : "", t[i].key);
        sil_json_num(f, v);
    }
}

static void json_vec(FILE *f, const double *v, int n)
{
    fputc('[', f);
    for (int i = 0; i < n; i++) {
        if (i) fputs(", ", f);
        sil_json_num(f, v[i]);
    }
    fputc(']', f);
}

static const char *json_bool(bool b)
{
    return b ? "true" : "false";
}

static void json_push(FILE *f, const sil_push_t *p)
{
    fputs("{\"section\": ", f);
    sil_json_str(f, p->section);
    fputs(", \"force_n\": ", f);
    json_vec(f, p->force_n, 3);
    if (p->at == SIL_AT_SITE) {
        fputs(", \"site\": ", f);
        sil_json_str(f, p->site);
    } else {
        fputs(", \"body\": ", f);
        sil_json_str(f, p->body);
        if (p->at == SIL_AT_POINT) {
            fputs(", \"point_m\": ", f);
            json_vec(f, p->point_m, 3);
            if (p->point_fixed) fputs(", \"point_fixed\": true", f);
        }
    }
    json_nums(f, p, JN(j_push_times), true);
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
    json_vec(f, x->acc_bias_m_s2, 3);
    fputs(", \"imu_gyro_bias_rad_s\": ", f);
    json_vec(f, x->gyro_bias_rad_s, 3);
    fputs(", \"torso_angle_bias_rad\": ", f);
    json_vec(f, x->torso_angle_bias_rad, 2);
    fputs(", \"mass_scale\": ", f);
    sil_json_num(f, x->mass_scale);
    fputs(", \"mass_body\": ", f);
    if (x->mass_body[0]) sil_json_str(f, x->mass_body);
    else fputs("null", f);
    fputs(", \"floor_friction\": ", f);
    if (x->floor_friction >= 0.0) sil_json_num(f, x->floor_friction);
    else fputs("null", f);
    fputs("}", f);
}

/* "noise", "controller", "bench", "inject" and "model", each an object. */
static void json_sections(const sil_scenario_t *sc, FILE *f)
{
    static const char *const nan_names[] = {"none", "joint", "fsr", "acc", "gyro", "torso_angle"};
    fprintf(f, ", \"noise\": {\"enabled\": %s, \"seed\": %llu", json_bool(sc->noise_enabled),
            (unsigned long long)sc->noise_seed);
    json_nums(f, sc, JN(j_noise), true);
    fputs("}, \"controller\": {", f);
    for (int i = 0; i < sc->n_override; i++) {
        if (i) fputs(", ", f);
        sil_json_str(f, sc->override_name[i]);
        fputs(": ", f);
        sil_json_num(f, (double)sc->override_value[i]);
    }
    fputs("}, \"bench\": {", f);
    json_nums(f, sc, JN(j_bench), false);
    fprintf(f, ", \"stop_on_fall\": %s", json_bool(sc->stop_on_fall));
    if (sc->one_hip_yaw_pitch) fputs(", \"one_hip_yaw_pitch\": true", f); /* only when set */
    fputs("}, \"inject\": {\"nan_s\": ", f);
    sil_json_num(f, sc->nan_s >= 0.0 ? sc->nan_s : NAN);
    if (sc->garbage_s >= 0.0) { /* only when set */
        fputs(", \"garbage_s\": ", f);
        sil_json_num(f, sc->garbage_s);
    }
    fprintf(f, ", \"nan_field\": \"%s\"}, \"model\": {\"profile\": \"%s\"",
            nan_names[sc->nan_field], nao_servo_name(sc->plant.servo));
    json_nums(f, sc, JN(j_model_scales), true);
    fprintf(f, ", \"sole\": \"%s\", \"timestep_s\": ", nao_sole_name(sc->plant.sole));
    sil_json_num(f, sc->plant.timestep_s);
    if (sc->plant.servo == NAO_SERVO_REFERENCE) json_nums(f, sc, JN(j_model_reference), true);
    fputs("}", f);
}

static void json_body(const sil_scenario_t *sc, FILE *f, bool with_file)
{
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
    fprintf(f, ", \"cpg_enabled\": %s, \"push\": ", json_bool(sc->cpg_enabled));
    if (sc->n_push > 0) json_push(f, &sc->push[0]);
    else fputs("null", f);
    fputs(", \"pushes\": [", f);
    for (int i = 0; i < sc->n_push; i++) {
        if (i) fputs(", ", f);
        json_push(f, &sc->push[i]);
    }
    fputs("]", f);
    json_sections(sc, f);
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
