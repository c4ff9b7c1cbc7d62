/* render: offscreen snapshots of the MuJoCo NAO for the SIL report.
 *
 * Loads a MuJoCo model, sets qpos either from a keyframe (--key) or from rows of a SIL
 * run's qpos.csv (--qpos with --times), renders each pose offscreen and writes ONE PNG:
 * the frames side by side, each with a label (a "snapshot strip" like the paper's
 * Figures 5 and 8).
 *
 * Headless: the OpenGL context comes from OSMesa (Mesa's software renderer, Debian's
 * libosmesa6), so no X server, Xvfb or GPU is needed. MuJoCo 2.2.2 loads its GL entry
 * points at run time (it asks OSMesaGetProcAddress), and renders into its own offscreen
 * framebuffer (mjFB_OFFSCREEN) sized from the frame size given here.
 *
 * The PNG is written by a small stored-deflate (uncompressed) writer: no zlib, no
 * lodepng. Output goes to a temporary file renamed into place, so a failed run leaves
 * nothing half-written. Errors name the file (and line) and exit with status 2.
 *
 * usage:
 *   render --model scene.xml --out strip.png --qpos qpos.csv --times 3.0,3.5,4.2
 *          [--labels "a;b;c"] [--width 320] [--height 400]   (a --labels caption wider
 *          than its frame is refused, exit 2: it would be cut)
 *          [--azimuth 90] [--elevation -8] [--distance 1.3] [--lookat x,y,z]
 *   render --model scene.xml --out stand.png --key stance [--views 150,180,90] [...]
 *   --push-site SITE --push t0,t1,fx,fy,fz draws the push (world force, N) as a red arrow
 *   from the site along the force in the frames with t0 <= t < t1.
 *   --info 1 prints the robot's world bounding box (geoms off the world body) and CoM
 *   per frame, to compare the model's proportions with the NAO's.
 *   --shadow-px N sets the shadow map's side (default: the model's <quality shadowsize>);
 *   the shadow pass is most of a software frame's cost and grows with its area.
 *   render --batch FILE renders one PNG per line of FILE, each line the options above
 *   separated by tabs; every line names the same --model, --width, --height and
 *   --shadow-px (one GL context serves them all: Mesa compiles its shaders once, which is
 *   most of a single strip's cost). Errors name FILE:LINE; the PNGs of the lines before
 *   an error are written.
 * Camera angles in degrees (MuJoCo's free camera: azimuth 90 looks along +y, so +x
 * is to the image's right; azimuth 180 looks along -x, +y to the right). The look-at
 * point defaults to the whole-body CoM of the first frame and stays fixed, so motion
 * shows against the floor. qpos.csv: a header row, then t_s and the nq qpos values per
 * row; each requested time takes the nearest row (it must lie within the log). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include "qpos_csv.h"

#define RENDER_MAX_FRAMES 16
#define RENDER_MAX_LABEL 96
#define RENDER_MAX_SIDE_PX 4096
#define RENDER_GAP_PX 4
#define RENDER_LABEL_PX 28
#define RENDER_LABEL_MARGIN_PX 2   /* a label must fit the frame with this much either side */
#define PNG_STORED_BLOCK 65535u

typedef struct {
    const char *model_path;
    const char *out_path;
    const char *qpos_path;
    const char *key_name;
    double times_s[RENDER_MAX_FRAMES];
    int n_times;
    char labels[RENDER_MAX_FRAMES][RENDER_MAX_LABEL];
    int n_labels;
    int width_px, height_px;
    double azimuth_deg, elevation_deg, distance_m;
    double lookat_m[3];
    int have_lookat;
    double views_deg[RENDER_MAX_FRAMES]; /* --key only: one frame per camera azimuth */
    int n_views;
    int info;                            /* print the robot's bounding box            */
    int shadow_px;                       /* shadow map side, 0: the model's           */
    const char *push_site;               /* draw the push as an arrow onto this site   */
    double push[5];                      /* t_start_s, t_end_s, fx, fy, fz (N, world)  */
    int have_push;
} render_args_t;


/* With --batch: "FILE:LINE: " of the strip being rendered, put before every error. */
static char die_where[1100] = "";

static void die(const char *fmt, const char *a, const char *b)
{
    fprintf(stderr, "render: %s", die_where);
    fprintf(stderr, fmt, a, b);
    fputc('\n', stderr);
    exit(2);
}

/* ------------------------------------------------------------------ PNG writer */

static uint32_t crc_table[256];

static void crc_init(void)
{
    for (uint32_t n = 0; n < 256u; n++) {
        uint32_t c = n;
        for (int k = 0; k < 8; k++) {
            c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
        }
        crc_table[n] = c;
    }
}

static uint32_t crc_update(uint32_t crc, const unsigned char *buf, size_t len)
{
    for (size_t i = 0; i < len; i++) {
        crc = crc_table[(crc ^ buf[i]) & 0xFFu] ^ (crc >> 8);
    }
    return crc;
}

static void put_be32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v >> 24);
    p[1] = (unsigned char)(v >> 16);
    p[2] = (unsigned char)(v >> 8);
    p[3] = (unsigned char)v;
}

static int write_chunk(FILE *f, const char type[4], const unsigned char *data, size_t len)
{
    unsigned char hdr[8];
    unsigned char crc_be[4];
    put_be32(hdr, (uint32_t)len);
    memcpy(hdr + 4, type, 4);
    uint32_t crc = crc_update(0xFFFFFFFFu, hdr + 4, 4);
    crc = crc_update(crc, data, len) ^ 0xFFFFFFFFu;
    put_be32(crc_be, crc);
    return fwrite(hdr, 1, 8, f) == 8 && (len == 0 || fwrite(data, 1, len, f) == len) &&
           fwrite(crc_be, 1, 4, f) == 4;
}

/* rgb: height rows top to bottom, 3 bytes per pixel. Returns 0 on success. */
static int png_write(const char *path, const unsigned char *rgb, int width, int height)
{
    const size_t row_len = (size_t)width * 3u + 1u; /* filter byte + pixels */
    const size_t raw_len = row_len * (size_t)height;
    const size_t n_blocks = raw_len / PNG_STORED_BLOCK + 1u;
    const size_t z_len = 2u + raw_len + 5u * n_blocks + 4u;
    unsigned char *raw = malloc(raw_len);
    unsigned char *z = malloc(z_len);
    if (raw == NULL || z == NULL) {
        free(raw);
        free(z);
        return -1;
    }
    for (int r = 0; r < height; r++) {
        raw[(size_t)r * row_len] = 0; /* filter: none */
        memcpy(raw + (size_t)r * row_len + 1u, rgb + (size_t)r * (size_t)width * 3u,
               (size_t)width * 3u);
    }
    /* zlib stream of stored deflate blocks */
    size_t zi = 0;
    z[zi++] = 0x78;
    z[zi++] = 0x01;
    uint32_t s1 = 1u, s2 = 0u;
    for (size_t i = 0; i < raw_len; i++) {
        s1 = (s1 + raw[i]) % 65521u;
        s2 = (s2 + s1) % 65521u;
    }
    size_t pos = 0;
    for (size_t b = 0; b < n_blocks; b++) {
        size_t len = raw_len - pos;
        if (len > PNG_STORED_BLOCK) {
            len = PNG_STORED_BLOCK;
        }
        const int last = (b + 1u == n_blocks);
        z[zi++] = (unsigned char)(last ? 1 : 0);
        z[zi++] = (unsigned char)(len & 0xFFu);
        z[zi++] = (unsigned char)(len >> 8);
        z[zi++] = (unsigned char)(~len & 0xFFu);
        z[zi++] = (unsigned char)((~len >> 8) & 0xFFu);
        memcpy(z + zi, raw + pos, len);
        zi += len;
        pos += len;
    }
    put_be32(z + zi, (s2 << 16) | s1);
    zi += 4;

    unsigned char ihdr[13];
    put_be32(ihdr, (uint32_t)width);
    put_be32(ihdr + 4, (uint32_t)height);
    ihdr[8] = 8;  /* bit depth */
    ihdr[9] = 2;  /* colour type: RGB */
    ihdr[10] = 0; /* deflate */
    ihdr[11] = 0; /* adaptive filtering */
    ihdr[12] = 0; /* no interlace */

    size_t tmp_len = strlen(path) + 8u;
    char *tmp = malloc(tmp_len);
    FILE *f = NULL;
    int ok = 0;
    if (tmp != NULL) {
        snprintf(tmp, tmp_len, "%s.tmp", path);
        f = fopen(tmp, "wb");
    }
    if (f != NULL) {
        static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
        ok = fwrite(sig, 1, 8, f) == 8 && write_chunk(f, "IHDR", ihdr, sizeof ihdr) &&
             write_chunk(f, "IDAT", z, zi) && write_chunk(f, "IEND", NULL, 0);
        ok = (fclose(f) == 0) && ok;
        if (ok) {
            ok = rename(tmp, path) == 0;
        }
        if (!ok) {
            remove(tmp);
        }
    }
    free(tmp);
    free(raw);
    free(z);
    return ok ? 0 : -1;
}

/* ------------------------------------------------------------------ arguments */

static double parse_double(const char *s, const char *what)
{
    char *end = NULL;
    errno = 0;
    double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno != 0 || !isfinite(v)) {
        die("bad number '%s' for %s", s, what);
    }
    return v;
}

static int parse_list(const char *s, double *out, int max_n, const char *what)
{
    char *copy = strdup(s);
    int n = 0;
    if (copy == NULL) {
        die("out of memory%s%s", "", "");
    }
    char *save = NULL;
    for (char *tok = strtok_r(copy, ",", &save); tok != NULL; tok = strtok_r(NULL, ",", &save)) {
        if (n >= max_n) {
            die("too many values in %s (%s)", what, s);
        }
        out[n++] = parse_double(tok, what);
    }
    free(copy);
    return n;
}

static void usage(void)
{
    fprintf(stderr,
            "usage: render --model FILE.xml --out FILE.png (--key NAME | --qpos qpos.csv "
            "--times t1,t2,..)\n"
            "              [--labels \"l1;l2;..\"] [--width PX] [--height PX]\n"
            "              [--azimuth DEG] [--elevation DEG] [--distance M] [--lookat x,y,z]\n"
            "              [--shadow-px N]\n");
    exit(2);
}

static void parse_args(int argc, char **argv, render_args_t *a)
{
    memset(a, 0, sizeof *a);
    a->width_px = 320;
    a->height_px = 400;
    a->azimuth_deg = 90.0;
    a->elevation_deg = -8.0;
    a->distance_m = 1.3;
    for (int i = 1; i < argc; i++) {
        const char *opt = argv[i];
        if (i + 1 >= argc) {
            die("option %s needs a value%s", opt, "");
        }
        const char *val = argv[++i];
        if (strcmp(opt, "--model") == 0) {
            a->model_path = val;
        } else if (strcmp(opt, "--out") == 0) {
            a->out_path = val;
        } else if (strcmp(opt, "--qpos") == 0) {
            a->qpos_path = val;
        } else if (strcmp(opt, "--key") == 0) {
            a->key_name = val;
        } else if (strcmp(opt, "--times") == 0) {
            a->n_times = parse_list(val, a->times_s, RENDER_MAX_FRAMES, "--times");
        } else if (strcmp(opt, "--labels") == 0) {
            char *copy = strdup(val);
            char *save = NULL;
            if (copy == NULL) {
                die("out of memory%s%s", "", "");
            }
            for (char *tok = strtok_r(copy, ";", &save); tok != NULL;
                 tok = strtok_r(NULL, ";", &save)) {
                if (a->n_labels >= RENDER_MAX_FRAMES) {
                    die("too many labels in '%s'%s", val, "");
                }
                snprintf(a->labels[a->n_labels++], RENDER_MAX_LABEL, "%s", tok);
            }
            free(copy);
        } else if (strcmp(opt, "--width") == 0) {
            a->width_px = (int)parse_double(val, "--width");
        } else if (strcmp(opt, "--height") == 0) {
            a->height_px = (int)parse_double(val, "--height");
        } else if (strcmp(opt, "--azimuth") == 0) {
            a->azimuth_deg = parse_double(val, "--azimuth");
        } else if (strcmp(opt, "--elevation") == 0) {
            a->elevation_deg = parse_double(val, "--elevation");
        } else if (strcmp(opt, "--distance") == 0) {
            a->distance_m = parse_double(val, "--distance");
        } else if (strcmp(opt, "--views") == 0) {
            a->n_views = parse_list(val, a->views_deg, RENDER_MAX_FRAMES, "--views");
        } else if (strcmp(opt, "--push-site") == 0) {
            a->push_site = val;
        } else if (strcmp(opt, "--push") == 0) {
            if (parse_list(val, a->push, 5, "--push") != 5) {
                die("--push needs t_start,t_end,fx,fy,fz, got '%s'%s", val, "");
            }
            a->have_push = 1;
        } else if (strcmp(opt, "--shadow-px") == 0) {
            const double px = parse_double(val, "--shadow-px");
            if (px < 64.0 || px > 8192.0 || px != floor(px)) {
                die("--shadow-px must be an integer from 64 to 8192, got '%s'%s", val, "");
            }
            a->shadow_px = (int)px;
        } else if (strcmp(opt, "--info") == 0) {
            a->info = strcmp(val, "1") == 0;
        } else if (strcmp(opt, "--lookat") == 0) {
            if (parse_list(val, a->lookat_m, 3, "--lookat") != 3) {
                die("--lookat needs x,y,z, got '%s'%s", val, "");
            }
            a->have_lookat = 1;
        } else {
            usage();
        }
    }
    if (a->model_path == NULL || a->out_path == NULL) {
        usage();
    }
    if ((a->key_name == NULL) == (a->qpos_path == NULL)) {
        die("give exactly one of --key or --qpos%s%s", "", "");
    }
    if (a->qpos_path != NULL && a->n_times < 1) {
        die("--qpos needs --times t1,t2,...%s%s", "", "");
    }
    if ((a->push_site != NULL) != (a->have_push != 0)) {
        die("--push and --push-site go together%s%s", "", "");
    }
    if (a->n_views > 0 && a->key_name == NULL) {
        die("--views goes with --key%s%s", "", "");
    }
    if (a->key_name != NULL) {
        a->n_times = a->n_views > 0 ? a->n_views : 1;
    }
    if (a->n_labels != 0 && a->n_labels != a->n_times) {
        die("--labels has a different count than the frames%s%s", "", "");
    }
    if (a->width_px < 16 || a->height_px < 16 || a->width_px * a->n_times > RENDER_MAX_SIDE_PX ||
        a->height_px > RENDER_MAX_SIDE_PX) {
        die("frame size out of range (16..%s px per side, total)%s", "4096", "");
    }
    if (!(a->distance_m > 0.0)) {
        die("--distance must be positive%s%s", "", "");
    }
}

/* ------------------------------------------------------------------ qpos.csv */

/* Row nearest to t_s (qpos_csv.h); dies if t_s lies outside the log by more than one tick. */
static const double *qpos_at(const qpos_csv_t *log, double t_s, const char *path)
{
    const int r = qpos_csv_nearest(log, t_s);
    if (r < 0) {
        char msg[96];
        snprintf(msg, sizeof msg, "time %.3f s outside the log (%.3f .. %.3f s)", t_s,
                 qpos_csv_row(log, 0)[0], qpos_csv_row(log, log->n_rows - 1)[0]);
        die("%s: %s", path, msg);
    }
    return qpos_csv_row(log, r);
}

/* ------------------------------------------------------------------ robot size */

/* Half-extent of geom g along world axis k (exact for the primitive shapes; the bounding
 * sphere for meshes and height fields). */
static double geom_half_extent(const mjModel *m, const mjData *d, int g, int k)
{
    const mjtNum *R = d->geom_xmat + 9 * g; /* columns: the geom's axes in world */
    const mjtNum *sz = m->geom_size + 3 * g;
    const double az = fabs(R[3 * k + 2]);
    switch (m->geom_type[g]) {
    case mjGEOM_SPHERE:
        return sz[0];
    case mjGEOM_CAPSULE:
        return sz[0] + sz[1] * az;
    case mjGEOM_CYLINDER:
        return sz[0] * sqrt(fmax(0.0, 1.0 - az * az)) + sz[1] * az;
    case mjGEOM_BOX:
        return sz[0] * fabs(R[3 * k]) + sz[1] * fabs(R[3 * k + 1]) + sz[2] * az;
    case mjGEOM_ELLIPSOID:
        return sqrt(pow(sz[0] * R[3 * k], 2) + pow(sz[1] * R[3 * k + 1], 2) + pow(sz[2] * az, 2));
    default:
        return m->geom_rbound[g];
    }
}

/* World-frame bounding box of every geom not on the world body. */
/* The width in pixels of text in MuJoCo's normal font (what mjr_label draws). */
static int label_px(const mjrContext *con, const char *text)
{
    int px = 0;
    for (const unsigned char *p = (const unsigned char *)text; *p; p++) {
        px += (*p < 127) ? con->charWidth[*p] : con->charWidth['?'];
    }
    return px;
}

static void print_robot_box(const mjModel *m, const mjData *d, const char *label)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int g = 0; g < m->ngeom; g++) {
        if (m->geom_bodyid[g] == 0) {
            continue;
        }
        for (int k = 0; k < 3; k++) {
            const double e = geom_half_extent(m, d, g, k);
            lo[k] = fmin(lo[k], d->geom_xpos[3 * g + k] - e);
            hi[k] = fmax(hi[k], d->geom_xpos[3 * g + k] + e);
        }
    }
    printf("%s: robot bounding box (m, world): x %.4f .. %.4f (%.4f), y %.4f .. %.4f (%.4f), "
           "z %.4f .. %.4f (%.4f); CoM (%.4f, %.4f, %.4f)\n",
           label, lo[0], hi[0], hi[0] - lo[0], lo[1], hi[1], hi[1] - lo[1], lo[2], hi[2],
           hi[2] - lo[2], d->subtree_com[0], d->subtree_com[1], d->subtree_com[2]);
}

/* ------------------------------------------------------------------ push arrow */

#define PUSH_ARROW_M_PER_N 0.025
#define PUSH_ARROW_MIN_M 0.20
#define PUSH_ARROW_WIDTH_M 0.025

/* Append a red arrow from site `site` along the force f (world): the tail marks the point
 * of application (drawn the other way, ending at the site, it would hide inside the body
 * for a push on the shoulder from within). */
static void add_push_arrow(const mjData *d, mjvScene *scn, int site, const double f[3])
{
    const double mag = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (scn->ngeom >= scn->maxgeom || !(mag > 0.0)) {
        return;
    }
    const double len = fmax(PUSH_ARROW_MIN_M, PUSH_ARROW_M_PER_N * mag);
    const mjtNum *p = d->site_xpos + 3 * site;
    const float rgba[4] = {0.9f, 0.1f, 0.1f, 1.0f};
    const mjtNum zero[3] = {0.0, 0.0, 0.0};
    mjvGeom *g = scn->geoms + scn->ngeom;
    mjv_initGeom(g, mjGEOM_ARROW, zero, p, NULL, rgba);
    mjv_makeConnector(g, mjGEOM_ARROW, PUSH_ARROW_WIDTH_M, p[0], p[1], p[2],
                      p[0] + len * f[0] / mag, p[1] + len * f[1] / mag, p[2] + len * f[2] / mag);
    g->category = mjCAT_DECOR;
    scn->ngeom++;
}

/* ------------------------------------------------------------------ main */

/* The GL side shared by every strip of one process: OSMesa context, MuJoCo's scene and
 * render context, sized and configured from the first strip's options. */
typedef struct {
    mjModel *m;
    mjData *d;
    OSMesaContext ctx;
    unsigned char *osbuf;
    mjvScene scn;
    mjrContext con;
    char *model_path;
    int width_px, height_px, shadow_px;
} render_gl_t;

static void gl_open(render_gl_t *g, const render_args_t *a)
{
    char err[1000] = "";
    g->m = mj_loadXML(a->model_path, NULL, err, (int)sizeof err);
    if (g->m == NULL) {
        die("cannot load model %s: %s", a->model_path, err);
    }
    g->d = mj_makeData(g->m);
    g->model_path = strdup(a->model_path);
    g->width_px = a->width_px;
    g->height_px = a->height_px;
    g->shadow_px = a->shadow_px;
    if (g->model_path == NULL) {
        die("out of memory%s%s", "", "");
    }

    /* GL context: OSMesa, software, no display. MuJoCo renders to its own FBO. */
    g->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, NULL);
    if (g->ctx == NULL) {
        die("OSMesaCreateContextExt failed (is libosmesa6 installed?)%s%s", "", "");
    }
    const int w = a->width_px, h = a->height_px;
    g->osbuf = malloc((size_t)w * (size_t)h * 4u);
    if (g->osbuf == NULL || !OSMesaMakeCurrent(g->ctx, g->osbuf, GL_UNSIGNED_BYTE, w, h)) {
        die("OSMesaMakeCurrent failed%s%s", "", "");
    }
    g->m->vis.global.offwidth = w;
    g->m->vis.global.offheight = h;
    if (a->shadow_px > 0) {
        g->m->vis.quality.shadowsize = a->shadow_px;
    }
    mjv_defaultScene(&g->scn);
    mjr_defaultContext(&g->con);
    mjv_makeScene(g->m, &g->scn, 2000);
    mjr_makeContext(g->m, &g->con, mjFONTSCALE_150);
    mjr_setBuffer(mjFB_OFFSCREEN, &g->con);
    if (g->con.currentBuffer != mjFB_OFFSCREEN || g->con.offWidth < w || g->con.offHeight < h) {
        die("offscreen framebuffer not available%s%s", "", "");
    }
}

static void gl_close(render_gl_t *g)
{
    mjr_freeContext(&g->con);
    mjv_freeScene(&g->scn);
    OSMesaDestroyContext(g->ctx);
    free(g->osbuf);
    free(g->model_path);
    mj_deleteData(g->d);
    mj_deleteModel(g->m);
}

/* One PNG: the frames of a (a strip, or the keyframe views). */
static void render_one(render_gl_t *g, const render_args_t *a)
{
    mjModel *m = g->m;
    mjData *d = g->d;
    qpos_csv_t log = {0, 0, NULL};
    int push_site = -1;
    int key = -1;
    if (a->push_site != NULL) {
        push_site = mj_name2id(m, mjOBJ_SITE, a->push_site);
        if (push_site < 0) {
            die("%s: no site named '%s'", a->model_path, a->push_site);
        }
    }
    if (a->qpos_path != NULL) {
        char qerr[512];
        if (qpos_csv_load(a->qpos_path, m->nq, &log, qerr, sizeof qerr) != 0) {
            die("%s%s", qerr, "");
        }
    } else {
        key = mj_name2id(m, mjOBJ_KEY, a->key_name);
        if (key < 0) {
            die("%s: no keyframe named '%s'", a->model_path, a->key_name);
        }
    }
    const int w = a->width_px, h = a->height_px;
    mjvCamera cam;
    mjvOption opt;
    mjv_defaultCamera(&cam);
    mjv_defaultOption(&opt);
    cam.type = mjCAMERA_FREE;
    cam.azimuth = a->azimuth_deg;
    cam.elevation = a->elevation_deg;
    cam.distance = a->distance_m;

    const int n = a->n_times;
    const int strip_w = n * w + (n - 1) * RENDER_GAP_PX;
    unsigned char *strip = malloc((size_t)strip_w * (size_t)h * 3u);
    unsigned char *frame = malloc((size_t)w * (size_t)h * 3u);
    if (strip == NULL || frame == NULL) {
        die("out of memory%s%s", "", "");
    }
    memset(strip, 255, (size_t)strip_w * (size_t)h * 3u);

    for (int i = 0; i < n; i++) {
        if (a->qpos_path != NULL) {
            const double *row = qpos_at(&log, a->times_s[i], a->qpos_path);
            mju_copy(d->qpos, row + 1, m->nq);
        } else {
            mju_copy(d->qpos, m->key_qpos + (size_t)key * (size_t)m->nq, m->nq);
        }
        mju_zero(d->qvel, m->nv);
        mj_forward(m, d);
        if (a->n_views > 0) {
            cam.azimuth = a->views_deg[i];
        }
        if (a->info) {
            char lab[64];
            snprintf(lab, sizeof lab, "frame %d", i + 1);
            print_robot_box(m, d, lab);
        }
        if (i == 0) {
            if (a->have_lookat) {
                mju_copy3(cam.lookat, a->lookat_m);
            } else {
                /* subtree_com of the world body: the CoM of every moving body (the
                 * world body itself has no mass), i.e. the robot's CoM. */
                mju_copy3(cam.lookat, d->subtree_com);
            }
        }
        mjrRect vp = {0, 0, w, h};
        mjv_updateScene(m, d, &opt, NULL, &cam, mjCAT_ALL, &g->scn);
        if (push_site >= 0 && a->qpos_path != NULL && a->times_s[i] >= a->push[0] - 1e-9 &&
            a->times_s[i] < a->push[1] - 1e-9) {
            add_push_arrow(d, &g->scn, push_site, a->push + 2);
        }
        mjr_render(vp, &g->scn, &g->con);
        char label[RENDER_MAX_LABEL];
        if (a->n_labels > 0) {
            snprintf(label, sizeof label, "%s", a->labels[i]);
        } else if (a->key_name != NULL) {
            snprintf(label, sizeof label, "keyframe %s, azimuth %.0f", a->key_name, cam.azimuth);
        } else {
            snprintf(label, sizeof label, "(%d) t = %.2f s", i + 1, a->times_s[i]);
        }
        mjrRect lab = {0, h - RENDER_LABEL_PX, w, RENDER_LABEL_PX};
        if (a->n_labels > 0 && label_px(&g->con, label) > w - 2 * RENDER_LABEL_MARGIN_PX) {
            /* a caption given with --labels is the caller's text: never cut it silently */
            char why[160];
            snprintf(why, sizeof why, "is %d px wide, the frame %d px: it would be cut (shorten it, "
                     "or give a wider --width)", label_px(&g->con, label), w);
            die("label '%s' %s", label, why);
        }
        mjr_label(lab, mjFONT_NORMAL, label, 0.15f, 0.15f, 0.15f, 0.85f, 1.0f, 1.0f, 1.0f, &g->con);
        mjr_readPixels(frame, NULL, vp, &g->con);
        for (int r = 0; r < h; r++) { /* GL rows are bottom-up; PNG rows top-down */
            memcpy(strip + ((size_t)r * (size_t)strip_w + (size_t)i * (size_t)(w + RENDER_GAP_PX)) * 3u,
                   frame + (size_t)(h - 1 - r) * (size_t)w * 3u, (size_t)w * 3u);
        }
    }
    if (png_write(a->out_path, strip, strip_w, h) != 0) {
        die("cannot write %s: %s", a->out_path, strerror(errno));
    }
    free(frame);
    free(strip);
    qpos_csv_free(&log);
}

#define RENDER_BATCH_MAX_ARGS 64

/* --batch FILE: one strip per line (tab-separated options), one GL context for all. */
static int run_batch(const char *path)
{
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        die("cannot open %s: %s", path, strerror(errno));
    }
    render_gl_t g;
    int have_gl = 0, line_no = 0, n_done = 0;
    char *line = NULL;
    size_t cap = 0;
    ssize_t len;
    while ((len = getline(&line, &cap, f)) > 0) {
        line_no++;
        snprintf(die_where, sizeof die_where, "%s:%d: ", path, line_no);
        while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r')) {
            line[--len] = '\0';
        }
        if (len == 0) {
            continue;
        }
        char *argv[RENDER_BATCH_MAX_ARGS + 1];
        int argc = 0;
        argv[argc++] = "render";
        char *save = NULL;
        for (char *tok = strtok_r(line, "\t", &save); tok != NULL; tok = strtok_r(NULL, "\t", &save)) {
            if (argc >= RENDER_BATCH_MAX_ARGS) {
                die("more than %s options on one line%s", "63", "");
            }
            argv[argc++] = tok;
        }
        argv[argc] = NULL;
        render_args_t a;
        parse_args(argc, argv, &a);
        if (!have_gl) {
            gl_open(&g, &a);
            have_gl = 1;
        } else if (strcmp(a.model_path, g.model_path) != 0 || a.width_px != g.width_px ||
                   a.height_px != g.height_px || a.shadow_px != g.shadow_px) {
            die("every line must give the first line's --model, --width, --height and "
                "--shadow-px (%s%s)", g.model_path, "");
        }
        render_one(&g, &a);
        n_done++;
    }
    if (ferror(f)) {
        die("cannot read %s: %s", path, strerror(errno));
    }
    free(line);
    fclose(f);
    die_where[0] = '\0';
    if (n_done == 0) {
        die("%s: no lines%s", path, "");
    }
    gl_close(&g);
    return 0;
}

int main(int argc, char **argv)
{
    crc_init();
    if (argc >= 2 && strcmp(argv[1], "--batch") == 0) {
        if (argc != 3) {
            die("usage: render --batch FILE (one strip's options per line, tab-separated)%s%s", "", "");
        }
        return run_batch(argv[2]);
    }
    render_args_t a;
    parse_args(argc, argv, &a);
    render_gl_t g;
    gl_open(&g, &a);
    render_one(&g, &a);
    gl_close(&g);
    return 0;
}
