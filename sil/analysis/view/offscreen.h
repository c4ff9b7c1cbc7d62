/* offscreen: headless rendering for render and sil-video. The OpenGL context comes from
 * OSMesa (Mesa's software renderer, Debian's libosmesa6), so no X server, Xvfb or GPU is
 * needed; MuJoCo 2.2.2 loads its GL entry points at run time (it asks
 * OSMesaGetProcAddress) and renders into its own offscreen framebuffer (mjFB_OFFSCREEN),
 * sized here from the frame size. */
#ifndef SIL_OFFSCREEN_H
#define SIL_OFFSCREEN_H

#include <stddef.h>

#include <GL/osmesa.h>

#include "mjscene.h"

typedef struct {
    OSMesaContext ctx;
    unsigned char *osbuf; /* OSMesa's own buffer (MuJoCo draws into its FBO instead) */
    unsigned char *frame; /* the last frame read, GL rows (bottom-up), 3 bytes a pixel */
    int width_px, height_px;
} offscreen_t;

/* Make an OSMesa context of width_px x height_px current, size the model's offscreen
 * buffer to it, make s's scene and render context (mjscene_make, at fontscale) and select
 * MuJoCo's offscreen framebuffer. The model's vis.quality (shadow map, samples, slices) is
 * the caller's, set before. Returns NULL, or what failed. */
const char *offscreen_open(offscreen_t *o, mjscene_t *s, int width_px, int height_px, int fontscale);

/* Read the frame just drawn into dst, top row first (RGB), row r at dst + r * stride. */
void offscreen_read(offscreen_t *o, const mjscene_t *s, unsigned char *dst, size_t stride);

/* Destroy the context and free the buffers (after mjscene_free, which needs the context). */
void offscreen_close(offscreen_t *o);

#endif
