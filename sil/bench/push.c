#include "push.h"

#include <math.h>
#include <stdio.h>

int sil_push_resolve(const mjModel *m, const sil_scenario_t *sc, int i, sil_push_rt_t *rt,
                     char *err, size_t errlen)
{
    const sil_push_t *p = &sc->push[i];
    rt->site = -1;
    rt->body = -1;
    rt->local_set = false;
    sil_push_ticks(p, &rt->k0, &rt->k1);
    if (p->at == SIL_AT_SITE) {
        rt->site = mj_name2id(m, mjOBJ_SITE, p->site);
        if (rt->site < 0) {
            snprintf(err, errlen, "%s:%d: [%s] site '%s' is not in the model", sc->file,
                     p->site_line > 0 ? p->site_line : p->line, p->section, p->site);
            return -1;
        }
        rt->body = m->site_bodyid[rt->site];
    } else {
        rt->body = mj_name2id(m, mjOBJ_BODY, p->body);
        if (rt->body <= 0) { /* 0 is the world: it cannot be pushed */
            snprintf(err, errlen, "%s:%d: [%s] body '%s' is not a moving body of the model",
                     sc->file, p->body_line > 0 ? p->body_line : p->line, p->section, p->body);
            return -1;
        }
    }
    return 0;
}

double sil_push_scale(const sil_push_t *p, const sil_push_rt_t *rt, int64_t k)
{
    double t_in, t_left;
    if (k < rt->k0 || k >= rt->k1) return 0.0;
    if (!(p->ramp_s > 0.0)) return 1.0;
    t_in = ((double)(k - rt->k0) + 0.5) * SIL_PUSH_TICK_S;
    t_left = ((double)(rt->k1 - k) - 0.5) * SIL_PUSH_TICK_S;
    return fmin(1.0, fmin(t_in, t_left) / p->ramp_s);
}

void sil_push_apply(const mjModel *m, mjData *d, const sil_push_t *p, sil_push_rt_t *rt,
                    int64_t k, double f_n[3])
{
    double scale = sil_push_scale(p, rt, k), pt[3], arm[3], tq[3];
    int b = rt->body;
    (void)m;
    f_n[0] = f_n[1] = f_n[2] = 0.0;
    if (scale == 0.0) return;
    for (int j = 0; j < 3; j++) f_n[j] = scale * p->force_n[j];
    if (p->at == SIL_AT_SITE) {
        mju_copy3(pt, d->site_xpos + 3 * rt->site);
    } else if (p->at == SIL_AT_BODY) {
        mju_copy3(pt, d->xipos + 3 * b);
    } else if (p->point_fixed) { /* ODE's dBodyAddForceAtPos: the world point, every tick */
        mju_copy3(pt, p->point_m);
    } else {
        if (!rt->local_set) { /* attach the world point to the body when the push starts */
            double rel[3];
            mju_sub3(rel, p->point_m, d->xpos + 3 * b);
            mju_mulMatTVec(rt->local_m, d->xmat + 9 * b, rel, 3, 3);
            rt->local_set = true;
        }
        mju_mulMatVec(pt, d->xmat + 9 * b, rt->local_m, 3, 3);
        mju_addTo3(pt, d->xpos + 3 * b);
    }
    /* xfrc_applied acts at the body's CoM (xipos): the torque carries the lever arm */
    mju_sub3(arm, pt, d->xipos + 3 * b);
    mju_cross(tq, arm, f_n);
    mju_addTo3(d->xfrc_applied + 6 * b, f_n);
    mju_addTo3(d->xfrc_applied + 6 * b + 3, tq);
}
