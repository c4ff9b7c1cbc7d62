/* mjscene: what the programs that show a run share, on MuJoCo's own rendering (mjv_/mjr_):
 * the model and its data, the scene and render context, the free camera, a pose from a
 * qpos row, and the push arrow. No windowing or GL library here: the caller makes a GL
 * context current first (offscreen.h for OSMesa; the viewer's GLFW window). */
#ifndef SIL_MJSCENE_H
#define SIL_MJSCENE_H

#include <mujoco/mujoco.h>

typedef struct {
    mjModel *m;
    mjData *d;
    mjvScene scn;
    mjrContext con;
    mjvCamera cam;
    mjvOption opt;
} mjscene_t;

/* Load the model at path and make its data. Returns 0, or -1 with MuJoCo's message in err. */
int mjscene_load(mjscene_t *s, const char *path, char *err, int err_len);

/* The scene (2000 geoms) and the render context at fontscale (mjFONTSCALE_*), for the GL
 * context that is current. */
void mjscene_make(mjscene_t *s, int fontscale);

/* MuJoCo's default visual options and a free camera at these angles (degrees) and distance. */
void mjscene_camera(mjscene_t *s, double azimuth_deg, double elevation_deg, double distance_m);

/* Set qpos (nq values), zero qvel, mj_forward. */
void mjscene_pose(mjscene_t *s, const double *qpos);

/* Aim the camera at lookat_m, or (NULL) at the robot's CoM: subtree_com of the world body,
 * the CoM of every moving body (the world body itself has no mass). */
void mjscene_look_at(mjscene_t *s, const double *lookat_m);

/* mjv_updateScene with every category, for the current pose and camera. */
void mjscene_update(mjscene_t *s);

/* Append a red arrow from site `site` along the world force f_n (N) to the scene, of length
 * max(min_m, base_m + m_per_n * |f|), so that a small push still shows outside the body;
 * nothing for a zero force or a full scene. The tail marks the point of application (drawn
 * the other way, ending at the site, it would hide inside the body for a push on the
 * shoulder from within). */
void mjscene_push_arrow(mjscene_t *s, int site, const double f_n[3], double min_m, double base_m,
                        double m_per_n);

/* Free the render context, the scene, the data and the model. */
void mjscene_free(mjscene_t *s);

#endif
