/* mjscene: see mjscene.h. */
#include "mjscene.h"

#include <math.h>

#define MJSCENE_MAX_GEOMS 2000
#define MJSCENE_ARROW_WIDTH_M 0.025

int mjscene_load(mjscene_t *s, const char *path, char *err, int err_len)
{
    s->m = mj_loadXML(path, NULL, err, err_len);
    if (s->m == NULL) {
        return -1;
    }
    s->d = mj_makeData(s->m);
    return 0;
}

void mjscene_make(mjscene_t *s, int fontscale)
{
    mjv_defaultScene(&s->scn);
    mjr_defaultContext(&s->con);
    mjv_makeScene(s->m, &s->scn, MJSCENE_MAX_GEOMS);
    mjr_makeContext(s->m, &s->con, fontscale);
}

void mjscene_camera(mjscene_t *s, double azimuth_deg, double elevation_deg, double distance_m)
{
    mjv_defaultCamera(&s->cam);
    mjv_defaultOption(&s->opt);
    s->cam.type = mjCAMERA_FREE;
    s->cam.azimuth = azimuth_deg;
    s->cam.elevation = elevation_deg;
    s->cam.distance = distance_m;
}

void mjscene_pose(mjscene_t *s, const double *qpos)
{
    mju_copy(s->d->qpos, qpos, s->m->nq);
    mju_zero(s->d->qvel, s->m->nv);
    mj_forward(s->m, s->d);
}

void mjscene_look_at(mjscene_t *s, const double *lookat_m)
{
    mju_copy3(s->cam.lookat, lookat_m != NULL ? lookat_m : s->d->subtree_com);
}

void mjscene_update(mjscene_t *s)
{
    mjv_updateScene(s->m, s->d, &s->opt, NULL, &s->cam, mjCAT_ALL, &s->scn);
}

void mjscene_push_arrow(mjscene_t *s, int site, const double f_n[3], double min_m, double base_m,
                        double m_per_n)
{
    mjvScene *scn = &s->scn;
    const double mag = sqrt(f_n[0] * f_n[0] + f_n[1] * f_n[1] + f_n[2] * f_n[2]);
    if (scn->ngeom >= scn->maxgeom || !(mag > 0.0)) {
        return;
    }
    const double len = fmax(min_m, base_m + m_per_n * mag);
    const mjtNum *p = s->d->site_xpos + 3 * site;
    const float rgba[4] = {0.9f, 0.1f, 0.1f, 1.0f};
    const mjtNum zero[3] = {0.0, 0.0, 0.0};
    mjvGeom *g = scn->geoms + scn->ngeom;
    mjv_initGeom(g, mjGEOM_ARROW, zero, p, NULL, rgba);
    mjv_makeConnector(g, mjGEOM_ARROW, MJSCENE_ARROW_WIDTH_M, p[0], p[1], p[2],
                      p[0] + len * f_n[0] / mag, p[1] + len * f_n[1] / mag, p[2] + len * f_n[2] / mag);
    g->category = mjCAT_DECOR;
    scn->ngeom++;
}

void mjscene_free(mjscene_t *s)
{
    mjr_freeContext(&s->con);
    mjv_freeScene(&s->scn);
    mj_deleteData(s->d);
    mj_deleteModel(s->m);
}
