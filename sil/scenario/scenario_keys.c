/* Scenario keys: one table per section (type, range, required), values checked against
 * them (scenario_values.c), [controller] entries checked by ctl_params_set, and the sections
 * a file may have. Reading a scenario is the reader (scenario_ini.c, below) handing each
 * header and key to this file's sink. Adding a key is one table entry (and its field in
 * sil_scenario_t). */
#define _POSIX_C_SOURCE 200809L
#include "scenario_int.h"

#include <ctype.h>
#include <math.h>
#include <string.h>

#include "ctl.h"
#include "scenario_ini.h"

/* ---- key tables ------------------------------------------------------------------------ */

static const key_t_ k_scenario[] = {
    {"name", K_STRING, SC(name), SIL_NAME_LEN, 0, 0, false, false},
    {"description", K_STRING, SC(description), SIL_TEXT_LEN, 0, 0, false, false},
    {"duration_s", K_DOUBLE, SC(duration_s), 0, 0.0, 600.0, true, true},
    {NULL, K_DOUBLE, 0, 0, 0, 0, false, false}};
static const key_t_ k_support[] = {
    {"mode", K_SUPPORT, SC(support), 0, 0, 0, false, true},
    {"request_s", K_DOUBLE, SC(support_request_s), 0, 0.0, 600.0, false, false},
    {NULL, K_DOUBLE, 0, 0, 0, 0, false, false}};
static const key_t_ k_cpg[] = {
    {"enabled", K_BOOL, SC(cpg_enabled), 0, 0, 0, false, true},
    {NULL, K_DOUBLE, 0, 0, 0, 0, false, false}};
static const key_t_ k_noise[] = {
    {"enabled", K_BOOL, SC(noise_enabled), 0, 0, 0, false, false},
    {"seed", K_U64, SC(noise_seed), 0, 0, 0, false, false},
    {"joint_rad", K_DOUBLE, SC(noise_joint_rad), 0, 0.0, 0.5, false, false},
    {"fsr_n", K_DOUBLE, SC(noise_fsr_n), 0, 0.0, 50.0, false, false},
    {"acc_m_s2", K_DOUBLE, SC(noise_acc_m_s2), 0, 0.0, 50.0, false, false},
    {"gyro_rad_s", K_DOUBLE, SC(noise_gyro_rad_s), 0, 0.0, 10.0, false, false},
    {"torso_angle_rad", K_DOUBLE, SC(noise_angle_rad), 0, 0.0, 0.5, false, false},
    {NULL, K_DOUBLE, 0, 0, 0, 0, false, false}};
static const key_t_ k_bench[] = {
    {"timeout_s", K_DOUBLE, SC(timeout_s), 0, 0.0, 120.0, true, false},
    {"fall_tilt_rad", K_DOUBLE, SC(fall_tilt_rad), 0, 0.0, 3.2, true, false},
    {"fall_com_z_m", K_DOUBLE, SC(fall_com_z_m), 0, 0.0, 1.0, false, false},
    {"touchdown_n", K_DOUBLE, SC(touchdown_n), 0, 0.0, 100.0, true, false},
    {"liftoff_n", K_DOUBLE, SC(liftoff_n), 0, 0.0, 100.0, true, false},
    {"stop_on_fall", K_BOOL, SC(stop_on_fall), 0, 0, 0, false, false},
    {"one_hip_yaw_pitch", K_BOOL, SC(one_hip_yaw_pitch), 0, 0, 0, false, false},
    {NULL, K_DOUBLE, 0, 0, 0, 0, false, false}};
static const key_t_ k_inject[] = {
    {"nan_s", K_DOUBLE, SC(nan_s), 0, 0.0, 600.0, false, false},
    {"nan_field", K_NANFIELD, SC(nan_field), 0, 0, 0, false, false},
    {"garbage_s", K_DOUBLE, SC(garbage_s), 0, 0.0, 600.0, false, false},
    {NULL, K_DOUBLE, 0, 0, 0, 0, false, false}};
static const key_t_ k_model[] = {
    {"profile", K_SERVO, SC(plant.servo), 0, 0, 0, false, false},
    {"stiffness_scale", K_DOUBLE, SC(plant.stiffness_scale), 0, 0.0, 100.0, true, false},
    {"damping_scale", K_DOUBLE, SC(plant.damping_scale), 0, 0.0, 100.0, true, false},
    {"torque_scale", K_DOUBLE, SC(plant.torque_scale), 0, 0.0, 100.0, true, false},
    {"sole", K_SOLE, SC(plant.sole), 0, 0, 0, false, false},
    {"timestep_s", K_DOUBLE, SC(plant.timestep_s), 0, 0.0, 0.01, false, false},
    {"pid_i_scale", K_DOUBLE, SC(plant.pid_i_scale), 0, 0.0, 100.0, false, false},
    {"pid_d_scale", K_DOUBLE, SC(plant.pid_d_scale), 0, 0.0, 100.0, false, false},
    {"contact_stiffness_scale", K_DOUBLE, SC(plant.contact_stiffness_scale), 0, 0.0, 100.0, true, false},
    {"contact_damping_scale", K_DOUBLE, SC(plant.contact_damping_scale), 0, 0.0, 100.0, true, false},
    {NULL, K_DOUBLE, 0, 0, 0, 0, false, false}};
/* in FK_* order (scenario_int.h) */
static const key_t_ k_faults[] = {
    {"sensor_latency_ticks", K_INT, SC(faults.sensor_latency_ticks), 0, 0, SIL_MAX_LATENCY_TICKS, false, false},
    {"command_loss_rate", K_DOUBLE, SC(faults.command_loss_rate), 0, 0.0, 1.0, false, false},
    {"command_loss_seed", K_U64, SC(faults.command_loss_seed), 0, 0, 0, false, false},
    {"fsr_fault", K_FSRFAULT, SC(faults.fsr), 0, 0, 0, false, false},
    {"fsr_foot", K_SIDE, SC(faults.fsr_foot), 0, 0, 0, false, false},
    {"fsr_cell", K_FSRCELL, SC(faults.fsr_cell), 0, 0, 0, false, false},
    {"fsr_stuck_n", K_DOUBLE, SC(faults.fsr_stuck_n), 0, 0.0, 500.0, false, false},
    {"imu_acc_bias_m_s2", K_VEC3, SC(faults.acc_bias_m_s2), 0, -50.0, 50.0, false, false},
    {"imu_gyro_bias_rad_s", K_VEC3, SC(faults.gyro_bias_rad_s), 0, -10.0, 10.0, false, false},
    {"torso_angle_bias_rad", K_VEC2, SC(faults.torso_angle_bias_rad), 0, -0.5, 0.5, false, false},
    {"mass_scale", K_DOUBLE, SC(faults.mass_scale), 0, 0.0, 10.0, true, false},
    {"mass_body", K_STRING, SC(faults.mass_body), SIL_NAME_LEN, 0, 0, false, false},
    {"floor_friction", K_DOUBLE, SC(faults.floor_friction), 0, 0.0, 10.0, true, false},
    {NULL, K_DOUBLE, 0, 0, 0, 0, false, false}};
const key_t_ scn_k_push[] = {
    {"force_n", K_VEC3, PU(force_n), 0, -500.0, 500.0, false, true},
    {"site", K_STRING, PU(site), SIL_NAME_LEN, 0, 0, false, false},
    {"body", K_STRING, PU(body), SIL_NAME_LEN, 0, 0, false, false},
    {"point", K_VEC3, PU(point_m), 0, -10.0, 10.0, false, false},
    {"start_s", K_DOUBLE, PU(start_s), 0, 0.0, 600.0, false, true},
    {"duration_s", K_DOUBLE, PU(duration_s), 0, 0.0, 60.0, true, true},
    {"ramp_s", K_DOUBLE, PU(ramp_s), 0, 0.0, 30.0, false, false},
    {"point_fixed", K_BOOL, PU(point_fixed), 0, 0, 0, false, false},
    {NULL, K_DOUBLE, 0, 0, 0, 0, false, false}};

/* Controller parameters a scenario section owns: one setting, one place. A [controller]
 * entry or --set controller.NAME for these is an error naming the section's key. */
static const struct { const char *param, *owner; } owned_params[] = {
    {"cpg.enabled", "[cpg] enabled"},
};


const char *const scn_fixed_names[SEC_FIXED_COUNT] = {"scenario", "support", "cpg", "noise",
                                                         "bench", "inject", "model", "faults"};
const key_t_ *const scn_fixed_keys[SEC_FIXED_COUNT] = {k_scenario, k_support, k_cpg, k_noise,
                                                          k_bench, k_inject, k_model, k_faults};


/* The parse context of one load or --set. */
typedef struct {
    sil_scenario_t *sc;
    scn_reader_t r;     /* the reader, or (--set) only the location: line 0 */
    scn_sink_t sink;
    int key_line[SEC_FIXED_COUNT][16];
    int push_key_line[SIL_MAX_PUSHES][16];
} ctx_t;

/* ---- sections -------------------------------------------------------------------------- */

static bool valid_label(const char *s, size_t n)
{
    if (n == 0) return false;
    for (size_t i = 0; i < n; i++)
        if (!(isalnum((unsigned char)s[i]) || s[i] == '_' || s[i] == '-')) return false;
    return true;
}

static int find_fixed(const char *name)
{
    for (int i = 0; i < SEC_FIXED_COUNT; i++)
        if (strcmp(name, scn_fixed_names[i]) == 0) return i;
    return -1;
}

static bool is_push_section(const char *name)
{
    if (strcmp(name, "push") == 0) return true;
    return strncmp(name, "push.", 5) == 0 && valid_label(name + 5, strlen(name + 5));
}

static int find_push(const sil_scenario_t *sc, const char *name)
{
    for (int i = 0; i < sc->n_push; i++)
        if (strcmp(sc->push[i].section, name) == 0) return i;
    return -1;
}

static int add_push(sil_scenario_t *sc, const char *name, int line)
{
    sil_push_t *p;
    if (sc->n_push >= SIL_MAX_PUSHES) return -1;
    p = &sc->push[sc->n_push];
    memset(p, 0, sizeof *p);
    snprintf(p->section, sizeof p->section, "%s", name);
    snprintf(p->body, sizeof p->body, "torso");
    p->line = line;
    return sc->n_push++;
}

/* The reader's sink: a "[name]" header, known and given once. */
static void on_section(void *user, scn_reader_t *r, const char *name)
{
    ctx_t *c = user;
    sil_scenario_t *sc = c->sc;
    int i = find_fixed(name);
    int *first = i >= 0 ? &sc->section_line[i]
               : strcmp(name, "controller") == 0 ? &sc->controller_line : NULL;
    if (first) {
        if (*first != 0) scn_fail(r, "section [%s] appears twice", name, "", "");
        else *first = r->line;
    } else if (is_push_section(name)) {
        if (find_push(sc, name) >= 0) scn_fail(r, "section [%s] appears twice", name, "", "");
        else if (add_push(sc, name, r->line) < 0) scn_fail(r, "too many push sections (at most 4)", "", "", "");
    } else {
        scn_fail(r, "unknown section [%s] (known: scenario, support, cpg, push, push.LABEL, noise, "
                "controller, bench, inject, model, faults)", name, "", "");
    }
}

/* ---- keys ------------------------------------------------------------------------------ */

static int find_key(const key_t_ *t, const char *key)
{
    for (int i = 0; t[i].key; i++)
        if (strcmp(t[i].key, key) == 0) return i;
    return -1;
}

static void list_keys(const key_t_ *t, char *buf, size_t len)
{
    size_t n = 0;
    buf[0] = '\0';
    for (int i = 0; t[i].key && n < len; i++)
        n += (size_t)snprintf(buf + n, len - n, "%s%s", i ? ", " : "", t[i].key);
}

/* key = value of a section with the key table t into base: known, once in a file (seen,
 * key_line: the section's), a valid value. The key's index, or -1 (failed). */
static int apply_key(ctx_t *c, const char *section, const key_t_ *t, void *base, uint32_t *seen,
                     int *key_line, const char *key, const char *value, bool from_set)
{
    char msg[SIL_ERR_LEN / 2];
    int k = find_key(t, key);
    if (k < 0) {
        char keys[200];
        list_keys(t, keys, sizeof keys);
        scn_fail(&c->r, "unknown key '%s' in [%s] (known: %s)", key, section, keys);
        return -1;
    }
    if (!from_set && (*seen & (1u << k))) {
        snprintf(msg, sizeof msg, "duplicate key '%s' in [%s] (first at line %d)", key, section,
                 key_line[k]);
        scn_fail(&c->r, "%s", msg, "", "");
        return -1;
    }
    if (!scn_set_value(&t[k], base, value, msg, sizeof msg)) {
        scn_fail(&c->r, "[%s] %s", section, msg, "");
        return -1;
    }
    *seen |= 1u << k;
    if (!from_set) key_line[k] = c->r.line;
    return k;
}

static bool apply_fixed(ctx_t *c, int s, const char *key, const char *value, bool from_set)
{
    sil_scenario_t *sc = c->sc;
    int k = apply_key(c, scn_fixed_names[s], scn_fixed_keys[s], sc, &sc->seen[s], c->key_line[s],
                      key, value, from_set);
    if (k < 0) return false;
    if (s == SEC_FAULTS && k == FK_MASS_BODY) sc->faults.mass_body_line = from_set ? -1 : c->r.line;
    if (from_set && sc->section_line[s] == 0) sc->section_line[s] = -1;
    return true;
}

static bool apply_push(ctx_t *c, const char *section, const char *key, const char *value,
                       bool from_set)
{
    sil_scenario_t *sc = c->sc;
    int p = find_push(sc, section), k;
    if (p < 0 && from_set) p = add_push(sc, section, -1);
    if (p < 0) {
        scn_fail(&c->r, "too many push sections (at most 4)", "", "", "");
        return false;
    }
    k = apply_key(c, section, scn_k_push, &sc->push[p], &sc->push[p].seen, c->push_key_line[p],
                  key, value, from_set);
    if (k < 0) return false;
    if (k == PK_SITE) sc->push[p].site_line = from_set ? -1 : c->r.line;
    if (k == PK_BODY) sc->push[p].body_line = from_set ? -1 : c->r.line;
    return true;
}

/* [controller] NAME = value: a parameter ctl_params_set knows and accepts the value of, not
 * one a scenario section owns. */
static bool check_param(ctx_t *c, const char *key, const char *value, bool from_set, double *v)
{
    static ctl_params_t probe;
    if (strlen(key) >= SIL_NAME_LEN) {
        scn_fail(&c->r, "[controller] parameter name '%s' too long", key, "", "");
        return false;
    }
    for (size_t o = 0; o < sizeof owned_params / sizeof owned_params[0]; o++) {
        if (strcmp(key, owned_params[o].param) == 0) {
            scn_fail(&c->r, "[controller] %s is set by %s (one setting, one place): use that key%s",
                     key, owned_params[o].owner, from_set ? " (--set cpg.enabled=off)" : "");
            return false;
        }
    }
    ctl_params_default(&probe);
    if (ctl_params_set(&probe, key, 0.0f) != 0) {
        scn_fail(&c->r, "[controller] unknown controller parameter '%s' (not known to ctl_params_set)",
                 key, "", "");
        return false;
    }
    if (!scn_parse_double(value, v) || fabs(*v) > 3.0e38) {
        scn_fail(&c->r, "[controller] %s must be a finite number, got '%s'", key, value, "");
        return false;
    }
    if (ctl_params_set(&probe, key, (float)*v) != 0) {
        scn_fail(&c->r, "[controller] %s: value '%s' rejected by ctl_params_set (out of the field's range)",
                 key, value, "");
        return false;
    }
    return true;
}

static bool apply_controller(ctx_t *c, const char *key, const char *value, bool from_set)
{
    sil_scenario_t *sc = c->sc;
    double v;
    int i;
    if (!check_param(c, key, value, from_set, &v)) return false;
    for (i = 0; i < sc->n_override; i++)
        if (strcmp(sc->override_name[i], key) == 0) break;
    if (i < sc->n_override && !from_set) {
        char first[16];
        snprintf(first, sizeof first, "%d", sc->override_line[i]);
        scn_fail(&c->r, "duplicate key '%s' in [controller] (first at line %s)", key, first, "");
        return false;
    }
    if (i == sc->n_override) {
        if (sc->n_override >= SIL_MAX_OVERRIDES) {
            scn_fail(&c->r, "too many [controller] overrides (at most 32)", "", "", "");
            return false;
        }
        sc->n_override++;
        snprintf(sc->override_name[i], SIL_NAME_LEN, "%s", key);
    }
    sc->override_value[i] = (float)v;
    sc->override_line[i] = from_set ? -1 : c->r.line;
    if (from_set && sc->controller_line == 0) sc->controller_line = -1;
    return true;
}

/* Apply section.key = value (from_set: a --set, which may repeat a file's key). */
static bool apply(ctx_t *c, const char *section, const char *key, const char *value, bool from_set)
{
    int s = find_fixed(section);
    if (section[0] == '\0') {
        scn_fail(&c->r, "'%s' outside any section", key, "", "");
        return false;
    }
    if (s >= 0) return apply_fixed(c, s, key, value, from_set);
    if (is_push_section(section)) return apply_push(c, section, key, value, from_set);
    if (strcmp(section, "controller") == 0) return apply_controller(c, key, value, from_set);
    scn_fail(&c->r, "unknown section [%s]", section, "", "");
    return false;
}

/* ---- reading --------------------------------------------------------------------------- */

/* The reader's sink: a key of the file. */
static bool on_key(void *user, scn_reader_t *r, const char *section, const char *key,
                   const char *value)
{
    (void)r;
    return apply(user, section, key, value, false);
}

static ctx_t *begin(sil_scenario_t *sc)
{
    static ctx_t c;
    memset(&c, 0, sizeof c);
    c.sc = sc;
    c.sink.user = &c;
    c.sink.section = on_section;
    c.sink.key = on_key;
    scn_reader_init(&c.r, sc->file, &c.sink);
    return &c;
}

int scn_load_file(sil_scenario_t *sc, const char *path, char *err, size_t errlen)
{
    ctx_t *c = begin(sc);
    int rc = scn_read_file(&c->r, path, err, errlen);
    sc->n_lines = c->r.n_lines;
    return rc;
}

int scn_load_string(sil_scenario_t *sc, const char *text, char *err, size_t errlen)
{
    ctx_t *c = begin(sc);
    int rc = scn_read_string(&c->r, text, err, errlen);
    sc->n_lines = c->r.n_lines;
    return rc;
}

bool scn_set(sil_scenario_t *sc, const char *section, const char *key, const char *value,
             char *msg, size_t len)
{
    ctx_t *c = begin(sc);
    if (apply(c, section, key, value, true)) return true;
    snprintf(msg, len, "%s", scn_message(&c->r));
    return false;
}
