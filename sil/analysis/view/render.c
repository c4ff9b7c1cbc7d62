/* render: offscreen snapshots of the MuJoCo NAO for the SIL report.
 *
 * Loads a MuJoCo model, sets qpos either from a keyframe (--key) or from rows of a SIL
 * run's qpos.csv (--qpos with --times), renders each pose offscreen and writes ONE PNG:
 * the frames side by side, each with a label (a "snapshot strip" like the paper's
 * Figures 5 and 8).
 *
 * Headless: the OpenGL context comes from OSMesa (offscreen.c), so no X server, Xvfb or GPU
 * is needed; the scene set-up is mjscene.c's, shared with sil-video and sil-replay-view.
 *
 * The PNG is written by a small stored-deflate (uncompressed) writer (png.c). Output goes
 * to a temporary file renamed into place, so a failed run leaves nothing half-written.
 * Errors name the file (and line) and exit with status 2.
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
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mjscene.h"
#include "offscreen.h"
#include "png.h"
#include "qpos_csv.h"
#include "view_args.h"

#define RENDER_MAX_FRAMES 16
#define RENDER_MAX_LABEL 96
#define RENDER_MAX_SIDE_PX 4096
#define RENDER_GAP_PX 4
#define RENDER_LABEL_PX 28
#define RENDER_LABEL_MARGIN_PX 2   /* a label must fit the frame with this much either side */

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

static void set_times(void *p, const char *val)
{
    render_args_t *a = p;
    a->n_times = parse_list(val, a->times_s, RENDER_MAX_FRAMES, "--times");
}

static void set_views(void *p, const char *val)
{
    render_args_t *a = p;
    a->n_views = parse_list(val, a->views_deg, RENDER_MAX_FRAMES, "--views");
}

static void set_labels(void *p, const char *val)
{
    render_args_t *a = p;
    char *copy = strdup(val);
    char *save = NULL;
    if (copy == NULL) {
        die("out of memory%s%s", "", "");
    }
    for (char *tok = strtok_r(copy, ";", &save); tok != NULL; tok = strtok_r(NULL, ";", &save)) {
        if (a->n_labels >= RENDER_MAX_FRAMES) {
            die("too many labels in '%s'%s", val, "");
        }
        snprintf(a->labels[a->n_labels++], RENDER_MAX_LABEL, "%s", tok);
    }
    free(copy);
}

static void set_push(void *p, const char *val)
{
    render_args_t *a = p;
    if (parse_list(val, a->push, 5, "--push") != 5) {
        die("--push needs t_start,t_end,fx,fy,fz, got '%s'%s", val, "");
    }
    a->have_push = 1;
}

static void set_shadow(void *p, const char *val)
{
    render_args_t *a = p;
    const double px = parse_double(val, "--shadow-px");
    if (px < 64.0 || px > 8192.0 || px != floor(px)) {
        die("--shadow-px must be an integer from 64 to 8192, got '%s'%s", val, "");
    }
    a->shadow_px = (int)px;
}

static void set_info(void *p, const char *val)
{
    render_args_t *a = p;
    a->info = strcmp(val, "1") == 0;
}

static void set_lookat(void *p, const char *val)
{
    render_args_t *a = p;
    if (parse_list(val, a->lookat_m, 3, "--lookat") != 3) {
        die("--lookat needs x,y,z, got '%s'%s", val, "");
    }
    a->have_lookat = 1;
}

static void missing_value(const char *name)
{
    die("option %s needs a value%s", name, "");
}

static void unknown_option(const char *name)
{
    (void)name;
    usage();
}

#define ARG(name, kind, field) {name, kind, offsetof(render_args_t, field), NULL}
#define ARG_SET(name, fn) {name, VIEW_ARG_SET, 0, fn}
static const view_arg_t render_options[] = {
    ARG("--model", VIEW_ARG_STR, model_path),
    ARG("--out", VIEW_ARG_STR, out_path),
    ARG("--qpos", VIEW_ARG_STR, qpos_path),
    ARG("--key", VIEW_ARG_STR, key_name),
    ARG_SET("--times", set_times),
    ARG_SET("--labels", set_labels),
    ARG("--width", VIEW_ARG_INT, width_px),
    ARG("--height", VIEW_ARG_INT, height_px),
    ARG("--azimuth", VIEW_ARG_NUM, azimuth_deg),
    ARG("--elevation", VIEW_ARG_NUM, elevation_deg),
    ARG("--distance", VIEW_ARG_NUM, distance_m),
    ARG_SET("--views", set_views),
    ARG("--push-site", VIEW_ARG_STR, push_site),
    ARG_SET("--push", set_push),
    ARG_SET("--shadow-px", set_shadow),
    ARG_SET("--info", set_info),
    ARG_SET("--lookat", set_lookat),
    {NULL, VIEW_ARG_STR, 0, NULL},
};
#undef ARG
#undef ARG_SET

/* The options that go together, and the sizes. */
static void check_args(render_args_t *a)
{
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

static void parse_args(int argc, char **argv, render_args_t *a)
{
    static const view_args_spec_t spec = {render_options, parse_double, missing_value,
                                          unknown_option};
    memset(a, 0, sizeof *a);
    a->width_px = 320;
    a->height_px = 400;
    a->azimuth_deg = 90.0;
    a->elevation_deg = -8.0;
    a->distance_m = 1.3;
    view_args_parse(&spec, argc, argv, a);
    check_args(a);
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

/* The width in pixels of text in MuJoCo's normal font (what mjr_label draws). */
static int label_px(const mjrContext *con, const char *text)
{
    int px = 0;
    for (const unsigned char *p = (const unsigned char *)text; *p; p++) {
        px += (*p < 127) ? con->charWidth[*p] : con->charWidth['?'];
    }
    return px;
}

/* World-frame bounding box of every geom not on the world body. */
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

/* ------------------------------------------------------------------ strips */

#define PUSH_ARROW_M_PER_N 0.025
#define PUSH_ARROW_MIN_M 0.20

/* The GL side shared by every strip of one process: the OSMesa context and MuJoCo's scene,
 * sized and configured from the first strip's options. */
typedef struct {
    mjscene_t s;
    offscreen_t off;
    char *model_path;
    int width_px, height_px, shadow_px;
} render_gl_t;

static void gl_open(render_gl_t *g, const render_args_t *a)
{
    char err[1000] = "";
    if (mjscene_load(&g->s, a->model_path, err, (int)sizeof err) != 0) {
        die("cannot load model %s: %s", a->model_path, err);
    }
    g->model_path = strdup(a->model_path);
    g->width_px = a->width_px;
    g->height_px = a->height_px;
    g->shadow_px = a->shadow_px;
    if (g->model_path == NULL) {
        die("out of memory%s%s", "", "");
    }
    if (a->shadow_px > 0) {
        g->s.m->vis.quality.shadowsize = a->shadow_px;
    }
    const char *why = offscreen_open(&g->off, &g->s, a->width_px, a->height_px, mjFONTSCALE_150);
    if (why != NULL) {
        die("%s%s", why, "");
    }
}

static void gl_close(render_gl_t *g)
{
    mjscene_free(&g->s);
    offscreen_close(&g->off);
    free(g->model_path);
}

/* What a strip shows: the push site (or -1), and the qpos.csv rows or the keyframe. */
typedef struct {
    qpos_csv_t log;
    int key;
    int push_site;
} render_source_t;

static void source_open(const render_gl_t *g, const render_args_t *a, render_source_t *src)
{
    const mjModel *m = g->s.m;
    src->log = (qpos_csv_t){0, 0, NULL};
    src->push_site = -1;
    src->key = -1;
    if (a->push_site != NULL) {
        src->push_site = mj_name2id(m, mjOBJ_SITE, a->push_site);
        if (src->push_site < 0) {
            die("%s: no site named '%s'", a->model_path, a->push_site);
        }
    }
    if (a->qpos_path != NULL) {
        char qerr[512];
        if (qpos_csv_load(a->qpos_path, m->nq, &src->log, qerr, sizeof qerr) != 0) {
            die("%s%s", qerr, "");
        }
    } else {
        src->key = mj_name2id(m, mjOBJ_KEY, a->key_name);
        if (src->key < 0) {
            die("%s: no keyframe named '%s'", a->model_path, a->key_name);
        }
    }
}

/* Frame i's caption, drawn at the frame's top. */
static void draw_label(render_gl_t *g, const render_args_t *a, int i)
{
    const int w = a->width_px, h = a->height_px;
    char label[RENDER_MAX_LABEL];
    if (a->n_labels > 0) {
        snprintf(label, sizeof label, "%s", a->labels[i]);
    } else if (a->key_name != NULL) {
        snprintf(label, sizeof label, "keyframe %s, azimuth %.0f", a->key_name, g->s.cam.azimuth);
    } else {
        snprintf(label, sizeof label, "(%d) t = %.2f s", i + 1, a->times_s[i]);
    }
    mjrRect lab = {0, h - RENDER_LABEL_PX, w, RENDER_LABEL_PX};
    if (a->n_labels > 0 && label_px(&g->s.con, label) > w - 2 * RENDER_LABEL_MARGIN_PX) {
        /* a caption given with --labels is the caller's text: never cut it silently */
        char why[160];
        snprintf(why, sizeof why, "is %d px wide, the frame %d px: it would be cut (shorten it, "
                 "or give a wider --width)", label_px(&g->s.con, label), w);
        die("label '%s' %s", label, why);
    }
    mjr_label(lab, mjFONT_NORMAL, label, 0.15f, 0.15f, 0.15f, 0.85f, 1.0f, 1.0f, 1.0f, &g->s.con);
}

/* Frame i of the strip: pose, camera, scene (and the push arrow while the push lasts). */
static void draw_frame(render_gl_t *g, const render_args_t *a, const render_source_t *src, int i)
{
    mjscene_t *s = &g->s;
    const mjModel *m = s->m;
    if (a->qpos_path != NULL) {
        mjscene_pose(s, qpos_at(&src->log, a->times_s[i], a->qpos_path) + 1);
    } else {
        mjscene_pose(s, m->key_qpos + (size_t)src->key * (size_t)m->nq);
    }
    if (a->n_views > 0) {
        s->cam.azimuth = a->views_deg[i];
    }
    if (a->info) {
        char lab[64];
        snprintf(lab, sizeof lab, "frame %d", i + 1);
        print_robot_box(m, s->d, lab);
    }
    if (i == 0) {
        mjscene_look_at(s, a->have_lookat ? a->lookat_m : NULL);
    }
    mjrRect vp = {0, 0, a->width_px, a->height_px};
    mjscene_update(s);
    if (src->push_site >= 0 && a->qpos_path != NULL && a->times_s[i] >= a->push[0] - 1e-9 &&
        a->times_s[i] < a->push[1] - 1e-9) {
        mjscene_push_arrow(s, src->push_site, a->push + 2, PUSH_ARROW_MIN_M, 0.0, PUSH_ARROW_M_PER_N);
    }
    mjr_render(vp, &s->scn, &s->con);
    draw_label(g, a, i);
}

/* One PNG: the frames of a (a strip, or the keyframe views). */
static void render_one(render_gl_t *g, const render_args_t *a)
{
    render_source_t src;
    source_open(g, a, &src);
    mjscene_camera(&g->s, a->azimuth_deg, a->elevation_deg, a->distance_m);

    const int n = a->n_times, w = a->width_px, h = a->height_px;
    const int strip_w = n * w + (n - 1) * RENDER_GAP_PX;
    unsigned char *strip = malloc((size_t)strip_w * (size_t)h * 3u);
    if (strip == NULL) {
        die("out of memory%s%s", "", "");
    }
    memset(strip, 255, (size_t)strip_w * (size_t)h * 3u);
    for (int i = 0; i < n; i++) {
        draw_frame(g, a, &src, i);
        offscreen_read(&g->off, &g->s, strip + (size_t)i * (size_t)(w + RENDER_GAP_PX) * 3u,
                       (size_t)strip_w * 3u);
    }
    if (png_write(a->out_path, strip, strip_w, h) != 0) {
        die("cannot write %s: %s", a->out_path, strerror(errno));
    }
    free(strip);
    qpos_csv_free(&src.log);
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
