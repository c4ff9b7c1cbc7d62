/* Scenario values: one number grammar for every value, and a value parsed and checked
 * against its key's table entry (kind, range) and stored in its field. Used by the keys
 * (scenario_keys.c); the reader's scn_trim_left is below it. */
#define _POSIX_C_SOURCE 200809L
#include "scenario_int.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "scenario_ini.h"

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

bool scn_parse_double(const char *s, double *out)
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

static bool in_range(const key_t_ *k, double v)
{
    return (k->lo_open ? v > k->lo : v >= k->lo) && v <= k->hi;
}

/* K_DOUBLE, K_INT, K_VEC2, K_VEC3: n numbers, each in the key's range. */
static bool set_number(const key_t_ *k, char *dst, const char *value, char *msg, size_t len)
{
    const int n = k->kind == K_VEC3 ? 3 : k->kind == K_VEC2 ? 2 : 1;
    double v[3];
    bool ok = n == 1 ? scn_parse_double(value, &v[0]) : parse_vec(value, v, n);
    if (ok && k->kind == K_INT) ok = v[0] == floor(v[0]);
    for (int i = 0; ok && i < n; i++) ok = in_range(k, v[i]);
    if (!ok) {
        const char *fmt = k->kind == K_VEC3 ? "%s must be three numbers 'x y z', each in [%g, %g], got '%s'"
                        : k->kind == K_VEC2 ? "%s must be two numbers 'roll pitch', each in [%g, %g], got '%s'"
                        : k->kind == K_INT ? "%s must be an integer in [%g, %g], got '%s'"
                        : k->lo_open ? "%s must be a number in (%g, %g], got '%s'"
                        : "%s must be a number in [%g, %g], got '%s'";
        snprintf(msg, len, fmt, k->key, k->lo, k->hi, value);
        return false;
    }
    if (k->kind == K_INT) {
        const int i = (int)v[0];
        memcpy(dst, &i, sizeof i);
    } else {
        memcpy(dst, v, (size_t)n * sizeof v[0]);
    }
    return true;
}

/* The kinds that are one of a list of names, stored in an enum (or int) field: names[i] is
 * first + i, or the model's own parser (nao_plant.h) gives the value. */
typedef struct {
    kind_t kind;
    const char *const *names;
    int n, first;
    int (*parse)(const char *name);
    const char *expect; /* the names, for the message */
} name_kind_t;

static const char *const fsr_faults[] = {"none", "dead", "stuck"};
static const char *const sides[] = {"left", "right"};
static const char *const cells[] = {"fl", "fr", "rl", "rr"};
static const char *const supports[] = {"double", "left", "right"};
static const char *const nan_fields[] = {"joint", "fsr", "acc", "gyro", "torso_angle"};

static const name_kind_t name_kinds[] = {
    {K_FSRFAULT, fsr_faults, 3, SIL_FSR_OK, NULL, "none, dead or stuck"},
    {K_SIDE, sides, 2, 0, NULL, "left or right"},
    {K_FSRCELL, cells, 4, 0, NULL, "fl, fr, rl or rr (front-left, front-right, rear-left, rear-right)"},
    {K_SUPPORT, supports, 3, SIL_SUPPORT_DOUBLE, NULL, "double, left or right"},
    {K_NANFIELD, nan_fields, 5, SIL_NAN_JOINT, NULL, "joint, fsr, acc, gyro or torso_angle"},
    {K_SERVO, NULL, 0, 0, nao_servo_parse, "motor, webots or reference"},
    {K_SOLE, NULL, 0, 0, nao_sole_parse, "nao or webots"},
};

/* The fields set_name stores into are int-sized enums (a compile-time check). */
typedef char scn_enums_are_ints[sizeof(sil_fsr_fault_t) == sizeof(int) && sizeof(sil_support_t) == sizeof(int)
                                && sizeof(sil_nan_field_t) == sizeof(int) && sizeof(nao_servo_law_t) == sizeof(int)
                                && sizeof(nao_sole_t) == sizeof(int) ? 1 : -1];

static bool set_name(const key_t_ *k, char *dst, const char *value, char *msg, size_t len)
{
    for (size_t t = 0; t < sizeof name_kinds / sizeof name_kinds[0]; t++) {
        const name_kind_t *nk = &name_kinds[t];
        int v = -1;
        if (nk->kind != k->kind) continue;
        if (nk->parse) v = nk->parse(value);
        for (int i = 0; i < nk->n && v < 0; i++)
            if (strcmp(value, nk->names[i]) == 0) v = nk->first + i;
        if (v < 0) {
            snprintf(msg, len, "%s must be %s, got '%s'", k->key, nk->expect, value);
            return false;
        }
        memcpy(dst, &v, sizeof v);
        return true;
    }
    return false;
}

static bool set_bool(const key_t_ *k, char *dst, const char *value, char *msg, size_t len)
{
    static const char *const yes[] = {"on", "true", "yes", "1"};
    static const char *const no[] = {"off", "false", "no", "0"};
    for (int i = 0; i < 4; i++) {
        const bool v = strcmp(value, yes[i]) == 0;
        if (v || strcmp(value, no[i]) == 0) {
            memcpy(dst, &v, sizeof v);
            return true;
        }
    }
    snprintf(msg, len, "%s must be on or off, got '%s'", k->key, value);
    return false;
}

static bool set_string(const key_t_ *k, char *dst, const char *value, char *msg, size_t len)
{
    if (strlen(value) >= k->size || value[0] == '\0') {
        snprintf(msg, len, "%s must be 1 to %zu characters, got '%s'", k->key, k->size - 1, value);
        return false;
    }
    memcpy(dst, value, strlen(value) + 1);
    return true;
}

static bool set_u64(const key_t_ *k, char *dst, const char *value, char *msg, size_t len)
{
    char *end;
    unsigned long long v;
    uint64_t u;
    errno = 0;
    /* decimal only: "010" is ten, not eight; "0x10" is an error */
    v = strtoull(value, &end, 10);
    if (!isdigit((unsigned char)value[0]) || end == value || *end != '\0' || errno == ERANGE) {
        snprintf(msg, len, "%s must be a decimal unsigned integer (0 to 18446744073709551615), "
                 "got '%s'", k->key, value);
        return false;
    }
    u = (uint64_t)v;
    memcpy(dst, &u, sizeof u);
    return true;
}

bool scn_set_value(const key_t_ *k, void *base, const char *value, char *msg, size_t len)
{
    char *dst = (char *)base + k->off;
    switch (k->kind) {
    case K_DOUBLE:
    case K_INT:
    case K_VEC2:
    case K_VEC3: return set_number(k, dst, value, msg, len);
    case K_BOOL: return set_bool(k, dst, value, msg, len);
    case K_STRING: return set_string(k, dst, value, msg, len);
    case K_U64: return set_u64(k, dst, value, msg, len);
    default: return set_name(k, dst, value, msg, len);
    }
}
