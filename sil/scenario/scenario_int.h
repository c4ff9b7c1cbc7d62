/* Private to the scenario parser: the keys layer as the resolved scenario (scenario.c, above
 * it) uses it: the key tables and their types (scenario_keys.c), a value checked for its key
 * (scenario_values.c), and reading a scenario into sil_scenario_t (the keys driving the
 * reader, scenario_ini.h, below them). */
#ifndef SIL_SCENARIO_INT_H
#define SIL_SCENARIO_INT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "scenario.h"

typedef enum {
    K_DOUBLE, K_VEC3, K_BOOL, K_STRING, K_U64, K_SUPPORT, K_NANFIELD, K_SERVO, K_SOLE,
    K_INT, K_VEC2, K_FSRFAULT, K_SIDE, K_FSRCELL
} kind_t;

typedef struct {
    const char *key;
    kind_t kind;
    size_t off;      /* offset in sil_scenario_t (fixed sections) or sil_push_t (push)    */
    size_t size;     /* K_STRING buffer size                                               */
    double lo, hi;   /* K_DOUBLE, K_INT, K_VEC2/3 per component: lo <= v <= hi (lo_open: lo < v) */
    bool lo_open;
    bool required;
} key_t_;

#define SC(f) offsetof(sil_scenario_t, f)
#define PU(f) offsetof(sil_push_t, f)

/* [model] keys, in k_model order (scenario_keys.c) */
enum { MK_PROFILE, MK_STIFFNESS, MK_DAMPING, MK_TORQUE, MK_SOLE, MK_TIMESTEP, MK_PID_I, MK_PID_D,
       MK_CONTACT_K, MK_CONTACT_C };
enum { SEC_SCENARIO, SEC_SUPPORT, SEC_CPG, SEC_NOISE, SEC_BENCH, SEC_INJECT, SEC_MODEL, SEC_FAULTS,
       SEC_FIXED_COUNT };
/* [faults] keys, in table order (scenario_keys.c) */
enum { FK_LATENCY, FK_LOSS_RATE, FK_LOSS_SEED, FK_FSR, FK_FSR_FOOT, FK_FSR_CELL, FK_FSR_STUCK,
       FK_ACC_BIAS, FK_GYRO_BIAS, FK_ANGLE_BIAS, FK_MASS_SCALE, FK_MASS_BODY, FK_FRICTION };

enum { PK_FORCE, PK_SITE, PK_BODY, PK_POINT, PK_START, PK_DURATION, PK_RAMP, PK_POINT_FIXED };

/* The key tables (scenario_keys.c): one per fixed section, in SEC_* order, and [push*]. */
extern const char *const scn_fixed_names[SEC_FIXED_COUNT];
extern const key_t_ *const scn_fixed_keys[SEC_FIXED_COUNT];
extern const key_t_ scn_k_push[];

/* scenario_values.c: a decimal number (the one grammar of every value), and a value
 * checked against its key's entry and stored at base + k->off; false with the reason in msg. */
bool scn_parse_double(const char *s, double *out);
bool scn_set_value(const key_t_ *k, void *base, const char *value, char *msg, size_t len);

/* Read path or text into sc (its defaults set, sc->file the name in messages): every header
 * and key checked against the tables. 0, or 2 with a "file:line: ..." message in err. */
int scn_load_file(sil_scenario_t *sc, const char *path, char *err, size_t errlen);
int scn_load_string(sil_scenario_t *sc, const char *text, char *err, size_t errlen);
/* --set section.key = value, checked as a file's line is (a repeat replaces the value).
 * true, or false with the message (without a location) in msg. */
bool scn_set(sil_scenario_t *sc, const char *section, const char *key, const char *value,
             char *msg, size_t len);

#endif /* SIL_SCENARIO_INT_H */
