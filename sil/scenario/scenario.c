/* The resolved scenario: the defaults, loading a file or string (through the keys,
 * scenario_keys.c, which use the reader, scenario_ini.c), --set, the checks that span keys
 * and sections once everything is read (sil_scenario_finish) and the tick rounding the nodes
 * use. Its JSON record and hash: scenario_json.c. */
#define _POSIX_C_SOURCE 200809L
#include "scenario_int.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ctl.h"
#include "scenario_ini.h"

static void defaults(sil_scenario_t *sc, const char *label)
{
    const char *base, *dot;
    size_t n;
    memset(sc, 0, sizeof *sc);
    snprintf(sc->file, sizeof sc->file, "%s", label);
    base = strrchr(label, '/');
    base = base ? base + 1 : label;
    dot = strrchr(base, '.');
    n = dot ? (size_t)(dot - base) : strlen(base);
    if (n >= sizeof sc->name) n = sizeof sc->name - 1;
    memcpy(sc->name, base, n);
    sc->name[n] = '\0';
    sc->support = SIL_SUPPORT_DOUBLE;
    sc->support_request_s = 3.0;
    sc->noise_seed = 1;
    /* noise sigmas of the order of the NAO's sensor resolution (docs/sil.md) */
    sc->noise_joint_rad = 0.0015;
    sc->noise_fsr_n = 0.1;
    sc->noise_acc_m_s2 = 0.05;
    sc->noise_gyro_rad_s = 0.005;
    sc->noise_angle_rad = 0.002;
    sc->timeout_s = 10.0; /* a hang detector, not a speed check: generous for loaded hosts */
    sc->fall_tilt_rad = 0.6;
    sc->fall_com_z_m = 0.16;
    sc->touchdown_n = 2.0;
    sc->liftoff_n = 0.5;
    sc->nan_s = -1.0;
    sc->garbage_s = -1.0;
    sc->nan_field = SIL_NAN_GYRO;
    sc->faults.command_loss_seed = 1;
    sc->faults.mass_scale = 1.0;
    sc->faults.floor_friction = -1.0; /* the model's */
    {
        const nao_plant_t plant = NAO_PLANT_DEFAULT_INIT;
        sc->plant = plant;
    }
}

int sil_scenario_load(sil_scenario_t *sc, const char *path, char *err, size_t errlen)
{
    defaults(sc, path);
    return scn_load_file(sc, path, err, errlen);
}

int sil_scenario_load_string(sil_scenario_t *sc, const char *label, const char *text,
                             char *err, size_t errlen)
{
    defaults(sc, label);
    return scn_load_string(sc, text, err, errlen);
}

int sil_scenario_set(sil_scenario_t *sc, const char *assignment, char *err, size_t errlen)
{
    char buf[SIL_TEXT_LEN], msg[SIL_ERR_LEN], *eq, *dot, *value;
    if (strlen(assignment) >= sizeof buf) {
        snprintf(err, errlen, "--set %s: too long", assignment);
        return 2;
    }
    memcpy(buf, assignment, strlen(assignment) + 1);
    eq = strchr(buf, '=');
    if (!eq) {
        snprintf(err, errlen, "--set %s: expected section.key=value", assignment);
        return 2;
    }
    *eq = '\0';
    value = (char *)scn_trim_left(eq + 1);
    /* controller parameter names contain dots ("cpg.kx_m"): the section is "controller";
       otherwise the key follows the last dot ("push.side.force_n") */
    dot = strncmp(buf, "controller.", 11) == 0 ? buf + 10 : strrchr(buf, '.');
    if (!dot || dot == buf || dot[1] == '\0') {
        snprintf(err, errlen, "--set %s: expected section.key=value", assignment);
        return 2;
    }
    *dot = '\0';
    if (!scn_set(sc, buf, dot + 1, value, msg, sizeof msg)) {
        snprintf(err, errlen, "--set %s: %s", assignment, msg); /* the argument is the location */
        return 2;
    }
    return 0;
}

/* The key of "section.key=value" without the blanks around it: [*start, *start + len). */
static size_t set_key(const char *assignment, const char **start)
{
    const char *eq = strchr(assignment, '='), *end;
    const char *k = scn_trim_left(assignment);
    end = eq ? eq : assignment + strlen(assignment);
    while (end > k && (end[-1] == ' ' || end[-1] == '\t')) end--;
    *start = k;
    return (size_t)(end - k);
}

int sil_scenario_sets(sil_scenario_t *sc, const char *const *assignments, int n, char *err,
                      size_t errlen)
{
    for (int i = 0; i < n; i++) {
        const char *ki;
        const size_t li = set_key(assignments[i], &ki);
        for (int j = 0; j < i && li > 0; j++) {
            const char *kj;
            const size_t lj = set_key(assignments[j], &kj);
            if (li == lj && strncmp(ki, kj, li) == 0) {
                snprintf(err, errlen, "--set %s: %.*s is already set by --set %s (give each key once)",
                         assignments[i], (int)li, ki, assignments[j]);
                return 2;
            }
        }
        if (sil_scenario_set(sc, assignments[i], err, errlen) != 0) return 2;
    }
    return 0;
}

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

/* Every required key of the fixed sections given. */
static int required_finish(const sil_scenario_t *sc, char *err, size_t errlen)
{
    char loc[SIL_TEXT_LEN + 16];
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
    return 0;
}

/* A push's point of application (one of site, body, point) and its times. */
static int push_finish(const sil_scenario_t *sc, sil_push_t *p, char *err, size_t errlen)
{
    char loc[SIL_TEXT_LEN + 16];
    bool site = p->seen & (1u << PK_SITE), body = p->seen & (1u << PK_BODY),
         point = p->seen & (1u << PK_POINT);
    int64_t k0, k1, n = sil_ticks_of(sc->duration_s);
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
    sil_push_ticks(p, &k0, &k1);
    if (k1 <= k0 || k0 >= n) {
        snprintf(err, errlen, "%s: [%s] the push (from %g s for %g s) covers no tick of the "
                 "run (ticks every %g s up to %g s): it would never act", loc, p->section,
                 p->start_s, p->duration_s, SIL_SCENARIO_TICK_S,
                 (double)(n - 1) * SIL_SCENARIO_TICK_S);
        return 2;
    }
    return 0;
}

/* A noise setting without the noise: the run would ignore it. */
static int noise_finish(const sil_scenario_t *sc, char *err, size_t errlen)
{
    if (sc->noise_enabled) return 0;
    for (int k = 1; scn_fixed_keys[SEC_NOISE][k].key; k++) {
        char loc[SIL_TEXT_LEN + 16];
        if (!(sc->seen[SEC_NOISE] & (1u << k))) continue;
        where(sc, sc->section_line[SEC_NOISE], loc, sizeof loc);
        snprintf(err, errlen, "%s: [noise] %s is given but the noise is off: add 'enabled = on' "
                 "(or --set noise.enabled=on), or remove it", loc, scn_fixed_keys[SEC_NOISE][k].key);
        return 2;
    }
    return 0;
}

/* The times that must fall before the end of the run (< 0: not given). */
static int times_finish(const sil_scenario_t *sc, char *err, size_t errlen)
{
    const struct { int section; const char *key; double t_s; } times[] = {
        {SEC_SUPPORT, "request_s", sc->support != SIL_SUPPORT_DOUBLE ? sc->support_request_s : -1.0},
        {SEC_INJECT, "garbage_s", sc->garbage_s},
        {SEC_INJECT, "nan_s", sc->nan_s},
    };
    char loc[SIL_TEXT_LEN + 16];
    for (size_t i = 0; i < sizeof times / sizeof times[0]; i++) {
        if (times[i].t_s < sc->duration_s) continue;
        where(sc, sc->section_line[times[i].section], loc, sizeof loc);
        snprintf(err, errlen, "%s: [%s] %s (%g s) is not before the end of the run (%g s)", loc,
                 scn_fixed_names[times[i].section], times[i].key, times[i].t_s, sc->duration_s);
        return 2;
    }
    return 0;
}

/* The controller parameters with every override: accepted by ctl_init, or the override
 * that alone makes it reject them named. */
static int controller_finish(const sil_scenario_t *sc, char *err, size_t errlen)
{
    static ctl_params_t p;
    static ctl_state_t st;
    char loc[SIL_TEXT_LEN + 16];
    ctl_status_t rc;
    int i;
    ctl_params_default(&p);
    p.cpg_enabled = sc->cpg_enabled;
    for (i = 0; i < sc->n_override; i++)
        (void)ctl_params_set(&p, sc->override_name[i], sc->override_value[i]);
    rc = ctl_init(&p, &st);
    if (rc == CTL_OK) return 0;
    i = sil_scenario_rejected_override(sc);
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

int sil_scenario_finish(sil_scenario_t *sc, char *err, size_t errlen)
{
    if (model_finish(sc, err, errlen) != 0) return 2;
    if (required_finish(sc, err, errlen) != 0) return 2;
    for (int i = 0; i < sc->n_push; i++)
        if (push_finish(sc, &sc->push[i], err, errlen) != 0) return 2;
    if (noise_finish(sc, err, errlen) != 0) return 2;
    if (faults_finish(sc, err, errlen) != 0) return 2;
    if (times_finish(sc, err, errlen) != 0) return 2;
    return controller_finish(sc, err, errlen);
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
