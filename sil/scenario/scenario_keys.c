/* Scenario keys: one table per section (type, range, required), values parsed and checked
 * against them, [controller] entries checked by ctl_params_set. Adding a key is one table
 * entry (and its field in sil_scenario_t). */
#define _POSIX_C_SOURCE 200809L
#include "scenario_int.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ctl.h"
#include "sil_util.h"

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


/* ---- sections -------------------------------------------------------------------------- */

static bool valid_label(const char *s, size_t n)
{
    if (n == 0) return false;
    for (size_t i = 0; i < n; i++)
        if (!(isalnum((unsigned char)s[i]) || s[i] == '_' || s[i] == '-')) return false;
    return true;
}

int scn_find_fixed(const char *name)
{
    for (int i = 0; i < SEC_FIXED_COUNT; i++)
        if (strcmp(name, scn_fixed_names[i]) == 0) return i;
    return -1;
}

bool scn_is_push_section(const char *name)
{
    if (strcmp(name, "push") == 0) return true;
    return strncmp(name, "push.", 5) == 0 && valid_label(name + 5, strlen(name + 5));
}

int scn_find_push(const sil_scenario_t *sc, const char *name)
{
    for (int i = 0; i < sc->n_push; i++)
        if (strcmp(sc->push[i].section, name) == 0) return i;
    return -1;
}

int scn_add_push(sil_scenario_t *sc, const char *name, int line)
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

/* ---- values ---------------------------------------------------------------------------- */

/* The end of the decimal number at p ([+-] digits [. digits] [e [+-] digits], or
 * [+-] . digits [e ...]), or p if there is none. One number grammar for every value:
 * strtod alone would also take hex ("0x10" = 16), "inf" and "nan". */
static const char *decimal_end(const char *p)
{
    const char *q = p, *digits;
    if (*q == '+' || *q == '-') q++;
    digits = q;
    while (*q >= '0' && *q <= '9') q++;
    if (*q == '.') {
        q++;
        while (*q >= '0' && *q <= '9') q++;
    }
    if (q == digits || (q == digits + 1 && *digits == '.')) return p;
    if (*q == 'e' || *q == 'E') {
        const char *e = q + 1;
        if (*e == '+' || *e == '-') e++;
        if (*e >= '0' && *e <= '9') {
            while (*e >= '0' && *e <= '9') e++;
            q = e;
        }
    }
    return q;
}

/* strtod over exactly the decimal number at p: false if there is none or strtod reads
 * another extent (hex, inf, nan), or it is out of range. */
static bool strtod_decimal(const char *p, double *v, const char **endp)
{
    const char *want = decimal_end(p);
    char *end;
    if (want == p) return false;
    errno = 0;
    *v = strtod(p, &end);
    if (end != want || errno == ERANGE || !isfinite(*v)) return false;
    *endp = end;
    return true;
}

static bool parse_double(const char *s, double *out)
{
    const char *end;
    double v;
    s = scn_trim_left(s);
    if (!strtod_decimal(s, &v, &end)) return false;
    end = scn_trim_left(end);
    if (*end != '\0') return false;
    *out = v;
    return true;
}

static bool parse_vec(const char *s, double *v, int n)
{
    const char *p = s;
    for (int i = 0; i < n; i++) {
        const char *end;
        p = scn_trim_left(p);
        if (!strtod_decimal(p, &v[i], &end)) return false;
        p = end;
        if (i < n - 1 && *p == ',') p++;
    }
    return *scn_trim_left(p) == '\0';
}

/* value as one of names[0..n-1]: its index, or -1 */
static int parse_name(const char *value, const char *const *names, int n)
{
    for (int i = 0; i < n; i++)
        if (strcmp(value, names[i]) == 0) return i;
    return -1;
}

static bool parse_bool(const char *s, bool *out)
{
    static const char *const yes[] = {"on", "true", "yes", "1"};
    static const char *const no[] = {"off", "false", "no", "0"};
    for (int i = 0; i < 4; i++) {
        if (strcmp(s, yes[i]) == 0) { *out = true; return true; }
        if (strcmp(s, no[i]) == 0) { *out = false; return true; }
    }
    return false;
}

static bool in_range(const key_t_ *k, double v)
{
    return (k->lo_open ? v > k->lo : v >= k->lo) && v <= k->hi;
}

/* Set one key; msg receives the reason on failure. */
static bool set_value(const key_t_ *k, void *base, const char *value, char *msg, size_t len)
{
    char *dst = (char *)base + k->off;
    const char *range_fmt = k->lo_open ? "%s must be a number in (%g, %g], got '%s'"
                                       : "%s must be a number in [%g, %g], got '%s'";
    switch (k->kind) {
    case K_DOUBLE: {
        double v;
        if (!parse_double(value, &v) || !in_range(k, v)) {
            snprintf(msg, len, range_fmt, k->key, k->lo, k->hi, value);
            return false;
        }
        memcpy(dst, &v, sizeof v);
        return true;
    }
    case K_VEC3: {
        double v[3];
        if (!parse_vec(value, v, 3) || !in_range(k, v[0]) || !in_range(k, v[1]) || !in_range(k, v[2])) {
            snprintf(msg, len, "%s must be three numbers 'x y z', each in [%g, %g], got '%s'",
                     k->key, k->lo, k->hi, value);
            return false;
        }
        memcpy(dst, v, sizeof v);
        return true;
    }
    case K_VEC2: {
        double v[2];
        if (!parse_vec(value, v, 2) || !in_range(k, v[0]) || !in_range(k, v[1])) {
            snprintf(msg, len, "%s must be two numbers 'roll pitch', each in [%g, %g], got '%s'",
                     k->key, k->lo, k->hi, value);
            return false;
        }
        memcpy(dst, v, sizeof v);
        return true;
    }
    case K_INT: {
        double v;
        int i;
        if (!parse_double(value, &v) || v != floor(v) || !in_range(k, v)) {
            snprintf(msg, len, "%s must be an integer in [%g, %g], got '%s'", k->key, k->lo, k->hi,
                     value);
            return false;
        }
        i = (int)v;
        memcpy(dst, &i, sizeof i);
        return true;
    }
    case K_FSRFAULT:
    case K_SIDE:
    case K_FSRCELL: {
        static const char *const faults[] = {"none", "dead", "stuck"};
        static const char *const sides[] = {"left", "right"};
        static const char *const cells[] = {"fl", "fr", "rl", "rr"};
        int i = k->kind == K_FSRFAULT ? parse_name(value, faults, 3)
              : k->kind == K_SIDE ? parse_name(value, sides, 2) : parse_name(value, cells, 4);
        if (i < 0) {
            snprintf(msg, len, "%s must be %s, got '%s'", k->key,
                     k->kind == K_FSRFAULT ? "none, dead or stuck"
                     : k->kind == K_SIDE ? "left or right"
                     : "fl, fr, rl or rr (front-left, front-right, rear-left, rear-right)", value);
            return false;
        }
        if (k->kind == K_FSRFAULT) {
            sil_fsr_fault_t e = (sil_fsr_fault_t)i;
            memcpy(dst, &e, sizeof e);
        } else {
            memcpy(dst, &i, sizeof i);
        }
        return true;
    }
    case K_BOOL: {
        bool v;
        if (!parse_bool(value, &v)) {
            snprintf(msg, len, "%s must be on or off, got '%s'", k->key, value);
            return false;
        }
        memcpy(dst, &v, sizeof v);
        return true;
    }
    case K_STRING:
        if (strlen(value) >= k->size || value[0] == '\0') {
            snprintf(msg, len, "%s must be 1 to %zu characters, got '%s'", k->key, k->size - 1, value);
            return false;
        }
        memcpy(dst, value, strlen(value) + 1);
        return true;
    case K_U64: {
        char *end;
        unsigned long long v;
        errno = 0;
        /* decimal only: "010" is ten, not eight; "0x10" is an error */
        v = strtoull(value, &end, 10);
        if (!isdigit((unsigned char)value[0]) || end == value || *end != '\0' || errno == ERANGE) {
            snprintf(msg, len, "%s must be a decimal unsigned integer (0 to 18446744073709551615), "
                     "got '%s'", k->key, value);
            return false;
        }
        {
            uint64_t u = (uint64_t)v;
            memcpy(dst, &u, sizeof u);
        }
        return true;
    }
    case K_SUPPORT: {
        sil_support_t v;
        if (strcmp(value, "double") == 0) v = SIL_SUPPORT_DOUBLE;
        else if (strcmp(value, "left") == 0) v = SIL_SUPPORT_LEFT;
        else if (strcmp(value, "right") == 0) v = SIL_SUPPORT_RIGHT;
        else {
            snprintf(msg, len, "%s must be double, left or right, got '%s'", k->key, value);
            return false;
        }
        memcpy(dst, &v, sizeof v);
        return true;
    }
    case K_SERVO:
    case K_SOLE: {
        int v = k->kind == K_SERVO ? nao_servo_parse(value) : nao_sole_parse(value);
        if (v < 0) {
            snprintf(msg, len, "%s must be %s, got '%s'", k->key,
                     k->kind == K_SERVO ? "motor, webots or reference" : "nao or webots", value);
            return false;
        }
        if (k->kind == K_SERVO) {
            nao_servo_law_t e = (nao_servo_law_t)v;
            memcpy(dst, &e, sizeof e);
        } else {
            nao_sole_t e = (nao_sole_t)v;
            memcpy(dst, &e, sizeof e);
        }
        return true;
    }
    case K_NANFIELD: {
        static const char *const names[] = {"joint", "fsr", "acc", "gyro", "torso_angle"};
        for (int i = 0; i < 5; i++) {
            if (strcmp(value, names[i]) == 0) {
                sil_nan_field_t v = (sil_nan_field_t)(SIL_NAN_JOINT + i);
                memcpy(dst, &v, sizeof v);
                return true;
            }
        }
        snprintf(msg, len, "%s must be joint, fsr, acc, gyro or torso_angle, got '%s'", k->key, value);
        return false;
    }
    }
    return false;
}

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

/* Apply section.key = value. line_slot: where to remember the line (NULL for --set). */
bool scn_apply(ctx_t *c, const char *section, const char *key, const char *value, bool from_set)
{
    sil_scenario_t *sc = c->sc;
    char msg[SIL_ERR_LEN / 2], keys[200];
    int s = scn_find_fixed(section);
    if (section[0] == '\0') {
        scn_fail(c, "'%s' outside any section", key, "", "");
        return false;
    }
    if (s >= 0) {
        const key_t_ *t = scn_fixed_keys[s];
        int k = find_key(t, key);
        if (k < 0) {
            list_keys(t, keys, sizeof keys);
            scn_fail(c, "unknown key '%s' in [%s] (known: %s)", key, section, keys);
            return false;
        }
        if (!from_set && (sc->seen[s] & (1u << k))) {
            snprintf(msg, sizeof msg, "duplicate key '%s' in [%s] (first at line %d)", key, section,
                     c->key_line[s][k]);
            scn_fail(c, "%s", msg, "", "");
            return false;
        }
        if (!set_value(&t[k], sc, value, msg, sizeof msg)) {
            scn_fail(c, "[%s] %s", section, msg, "");
            return false;
        }
        sc->seen[s] |= 1u << k;
        if (s == SEC_FAULTS && k == FK_MASS_BODY) sc->faults.mass_body_line = from_set ? -1 : c->line;
        if (!from_set) c->key_line[s][k] = c->line;
        else if (sc->section_line[s] == 0) sc->section_line[s] = -1;
        return true;
    }
    if (scn_is_push_section(section)) {
        int p = scn_find_push(sc, section), k;
        if (p < 0 && from_set) p = scn_add_push(sc, section, -1);
        if (p < 0) {
            scn_fail(c, "too many push sections (at most 4)", "", "", "");
            return false;
        }
        k = find_key(scn_k_push, key);
        if (k < 0) {
            list_keys(scn_k_push, keys, sizeof keys);
            scn_fail(c, "unknown key '%s' in [%s] (known: %s)", key, section, keys);
            return false;
        }
        if (!from_set && (sc->push[p].seen & (1u << k))) {
            snprintf(msg, sizeof msg, "duplicate key '%s' in [%s] (first at line %d)", key, section,
                     c->push_key_line[p][k]);
            scn_fail(c, "%s", msg, "", "");
            return false;
        }
        if (!set_value(&scn_k_push[k], &sc->push[p], value, msg, sizeof msg)) {
            scn_fail(c, "[%s] %s", section, msg, "");
            return false;
        }
        sc->push[p].seen |= 1u << k;
        if (!from_set) c->push_key_line[p][k] = c->line;
        if (k == PK_SITE) sc->push[p].site_line = from_set ? -1 : c->line;
        if (k == PK_BODY) sc->push[p].body_line = from_set ? -1 : c->line;
        return true;
    }
    if (strcmp(section, "controller") == 0) {
        static ctl_params_t probe;
        double v;
        int i;
        if (strlen(key) >= SIL_NAME_LEN) {
            scn_fail(c, "[controller] parameter name '%s' too long", key, "", "");
            return false;
        }
        for (size_t o = 0; o < sizeof owned_params / sizeof owned_params[0]; o++) {
            if (strcmp(key, owned_params[o].param) == 0) {
                scn_fail(c, "[controller] %s is set by %s (one setting, one place): use that key%s",
                     key, owned_params[o].owner, from_set ? " (--set cpg.enabled=off)" : "");
                return false;
            }
        }
        ctl_params_default(&probe);
        if (ctl_params_set(&probe, key, 0.0f) != 0) {
            scn_fail(c, "[controller] unknown controller parameter '%s' (not known to ctl_params_set)",
                 key, "", "");
            return false;
        }
        if (!parse_double(value, &v) || fabs(v) > 3.0e38) {
            scn_fail(c, "[controller] %s must be a finite number, got '%s'", key, value, "");
            return false;
        }
        if (ctl_params_set(&probe, key, (float)v) != 0) {
            scn_fail(c, "[controller] %s: value '%s' rejected by ctl_params_set (out of the field's range)",
                 key, value, "");
            return false;
        }
        for (i = 0; i < sc->n_override; i++)
            if (strcmp(sc->override_name[i], key) == 0) break;
        if (i < sc->n_override && !from_set) {
            char first[16];
            snprintf(first, sizeof first, "%d", sc->override_line[i]);
            scn_fail(c, "duplicate key '%s' in [controller] (first at line %s)", key, first, "");
            return false;
        }
        if (i == sc->n_override) {
            if (sc->n_override >= SIL_MAX_OVERRIDES) {
                scn_fail(c, "too many [controller] overrides (at most 32)", "", "", "");
                return false;
            }
            sc->n_override++;
            snprintf(sc->override_name[i], SIL_NAME_LEN, "%s", key);
        }
        sc->override_value[i] = (float)v;
        sc->override_line[i] = from_set ? -1 : c->line;
        if (from_set && sc->controller_line == 0) sc->controller_line = -1;
        return true;
    }
    scn_fail(c, "unknown section [%s]", section, "", "");
    return false;
}

