/* offscreen: see offscreen.h. */
#include "offscreen.h"

#include <stdlib.h>
#include <string.h>

const char *offscreen_open(offscreen_t *o, mjscene_t *s, int width_px, int height_px, int fontscale)
{
    const int w = width_px, h = height_px;
    o->width_px = w;
    o->height_px = h;
    o->osbuf = NULL;
    o->frame = NULL;
    o->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, NULL);
    if (o->ctx == NULL) {
        return "OSMesaCreateContextExt failed (is libosmesa6 installed?)";
    }
    o->osbuf = malloc((size_t)w * (size_t)h * 4u);
    o->frame = malloc((size_t)w * (size_t)h * 3u);
    if (o->osbuf == NULL || o->frame == NULL) {
        return "out of memory";
    }
    if (!OSMesaMakeCurrent(o->ctx, o->osbuf, GL_UNSIGNED_BYTE, w, h)) {
        return "OSMesaMakeCurrent failed";
    }
    s->m->vis.global.offwidth = w;
    s->m->vis.global.offheight = h;
    mjscene_make(s, fontscale);
    mjr_setBuffer(mjFB_OFFSCREEN, &s->con);
    if (s->con.currentBuffer != mjFB_OFFSCREEN || s->con.offWidth < w || s->con.offHeight < h) {
        return "offscreen framebuffer not available";
    }
    return NULL;
}

void offscreen_read(offscreen_t *o, const mjscene_t *s, unsigned char *dst, size_t stride)
{
    const int w = o->width_px, h = o->height_px;
    const mjrRect vp = {0, 0, w, h};
    mjr_readPixels(o->frame, NULL, vp, &s->con);
    for (int r = 0; r < h; r++) { /* GL rows are bottom-up */
        memcpy(dst + (size_t)r * stride, o->frame + (size_t)(h - 1 - r) * (size_t)w * 3u,
               (size_t)w * 3u);
    }
}

void offscreen_close(offscreen_t *o)
{
    OSMesaDestroyContext(o->ctx);
    free(o->osbuf);
    free(o->frame);
}
