/* Pushes of a scenario applied to the MuJoCo model: force profile per 10 ms tick and the
 * resulting body wrench in xfrc_applied (force at the body's CoM plus the lever-arm torque
 * of the point of application). */
#ifndef SIL_PUSH_H
#define SIL_PUSH_H

#include <mujoco/mujoco.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "scenario.h"

#define SIL_PUSH_TICK_S SIL_SCENARIO_TICK_S

typedef struct {
    int body;            /* body the force acts on                                    */
    int site;            /* SIL_AT_SITE: site id, else -1                              */
    double local_m[3];   /* SIL_AT_POINT: the point in the body frame (set at start)   */
    bool local_set;
    int64_t k0, k1;      /* active on ticks k0 <= k < k1 (start, end rounded to ticks) */
} sil_push_rt_t;

/* Look up the push's site or body in the model; 0, or -1 with a message (file:line). */
int sil_push_resolve(const mjModel *m, const sil_scenario_t *sc, int i, sil_push_rt_t *rt,
                     char *err, size_t errlen);

/* Profile value (0..1) held during tick k: the value at the middle of the tick, so that
 * the impulse over the push equals |F| (duration - ramp). */
double sil_push_scale(const sil_push_t *p, const sil_push_rt_t *rt, int64_t k);

/* Add the push's wrench for tick k to d->xfrc_applied; the force applied into f_n (world).
 * The point of application is taken from the current state (mj_forward/mj_step done). */
void sil_push_apply(const mjModel *m, mjData *d, const sil_push_t *p, sil_push_rt_t *rt,
                    int64_t k, double f_n[3]);

#endif /* SIL_PUSH_H */
