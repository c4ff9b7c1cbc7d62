/* Private to the scenario parser (scenario_ini.c, scenario_keys.c, scenario.c): the key
 * tables' types, the parse context, and the functions the three files share. */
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
#define SIL_SCENARIO_MAX_BYTES 65536 /* a scenario is a few hundred bytes */

/* The key tables (scenario_keys.c): one per fixed section, in SEC_* order, and [push*]. */
extern const char *const scn_fixed_names[SEC_FIXED_COUNT];
extern const key_t_ *const scn_fixed_keys[SEC_FIXED_COUNT];
extern const key_t_ scn_k_push[];

/* The parse context of one load or --set. */
typedef struct {
    sil_scenario_t *sc;
    FILE *f;            /* file source, or                                  */
    const char *text;   /* string source                                    */
    size_t pos;
    int line;           /* line the reader returned last (1-based)          */
    long bytes;         /* read so far (bounded by SIL_SCENARIO_MAX_BYTES)   */
    char err[SIL_ERR_LEN];
    bool failed;
    int key_line[SEC_FIXED_COUNT][16];
    int push_key_line[SIL_MAX_PUSHES][16];
} ctx_t;


/* scenario_ini.c: the first failure, as "file:line: msg" (fmt takes three strings). */
void scn_fail(ctx_t *c, const char *fmt, const char *a, const char *b, const char *d);
const char *scn_trim_left(const char *s);

/* scenario_keys.c: the sections, and section.key = value checked against its table. */
int scn_find_fixed(const char *name);
bool scn_is_push_section(const char *name);
int scn_find_push(const sil_scenario_t *sc, const char *name);
int scn_add_push(sil_scenario_t *sc, const char *name, int line);
bool scn_apply(ctx_t *c, const char *section, const char *key, const char *value, bool from_set);

#endif /* SIL_SCENARIO_INT_H */
