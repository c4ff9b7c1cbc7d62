/* sil-video: the frames of a SIL run's video, rendered offscreen, as raw RGB for ffmpeg.
 *
 * Loads a MuJoCo model and a run's qpos.csv, then for each line of a frame list renders the
 * robot at that time (the nearest qpos row), draws the push as a red arrow from the push
 * site along the force, writes up to three captions, and writes the frame to --out
 * (default stdout): width x height x 3 bytes, RGB, top row first, i.e. the input of
 * `ffmpeg -f rawvideo -pix_fmt rgb24 -s WxH -i -`. sil/analysis/nao_sil/report/video.py drives it.
 *
 * Headless, like render.c: OSMesa (software GL, offscreen.c), MuJoCo's offscreen framebuffer;
 * the scene set-up is mjscene.c's.
 *
 * usage:
 *   sil-video --model scene.xml --qpos qpos.csv --frames frames.tsv [--out FILE|-]
 *             [--width 480] [--height 400] [--azimuth 90] [--elevation -8] [--distance 1.3]
 *             [--lookat x,y,z] [--push-site SITE]
 * frames.tsv: one frame per line, tab-separated: t_s, fx_n, fy_n, fz_n (the push at that
 * time, world frame; 0 0 0 for none), then up to three captions: top left, top right,
 * bottom left (a literal \n in a caption breaks the line). Camera angles in degrees, as in
 * render.c; the look-at point defaults to the robot's CoM in the first frame and stays
 * fixed. Errors name the file and line; exit status 2. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mjscene.h"
#include "offscreen.h"
#include "qpos_csv.h"
#include "view_args.h"

#define VIDEO_MAX_SIDE_PX 2048
#define VIDEO_CAPTIONS 3
#define VIDEO_CAPTION_LEN 512
#define VIDEO_ARROW_BASE_M 0.30 /* arrow length 0.30 m + 0.02 m/N: a 5 N push still shows */
#define VIDEO_ARROW_M_PER_N 0.02
#define VIDEO_SHADOW_PX 1024 /* shadow map 1024 (the model's 4096) and no multisampling (4): */
#define VIDEO_MSAA 0         /* a quarter of the CPU per frame (the shadow pass dominates a   */
                             /* software frame); edges a little harder at 480 px, shadows  */
                             /* the same to the eye                                        */
#define VIDEO_SLICES 16 /* capsules and spheres in 16 slices and 8 stacks (MuJoCo's 28, 16): */
#define VIDEO_STACKS 8  /* a quarter fewer CPU seconds a frame, the same picture at 480 px    */

typedef struct {
    const char *model_path, *qpos_path, *frames_path, *out_path, *push_site;
    int width_px, height_px;
    double azimuth_deg, elevation_deg, distance_m;
    double lookat_m[3];
    int have_lookat;
} video_args_t;

static void die(const char *what, const char *detail)
{
    fprintf(stderr, "sil-video: %s%s%s\n", what, detail[0] ? ": " : "", detail);
    exit(2);
}

static double parse_double(const char *s, const char *what)
{
    char *end = NULL;
    errno = 0;
    const double v = strtod(s, &end);
    if (end == s || *end != '\0' || errno != 0 || !isfinite(v)) {
        die(what, s);
    }
    return v;
}

/* "bad --width: VALUE" */
static double parse_option_number(const char *val, const char *name)
{
    char what[64];
    snprintf(what, sizeof what, "bad %s", name);
    return parse_double(val, what);
}

static void missing_value(const char *name)
{
    die("option needs a value", name);
}

static void usage(void)
{
    fprintf(stderr, "usage: sil-video --model FILE.xml --qpos qpos.csv --frames frames.tsv "
                    "[--out FILE|-]\n"
                    "                 [--width PX] [--height PX] [--azimuth DEG] [--elevation DEG]"
                    " [--distance M]\n"
                    "                 [--lookat x,y,z] [--push-site SITE]\n");
    exit(2);
}

static void unknown_option(const char *name)
{
    (void)name;
    usage();
}

static void set_lookat(void *p, const char *val)
{
    video_args_t *a = p;
    char *end = NULL;
    const char *s = val;
    for (int k = 0; k < 3; k++) {
        errno = 0;
        a->lookat_m[k] = strtod(s, &end);
        if (end == s || errno != 0 || !isfinite(a->lookat_m[k]) || *end != (k < 2 ? ',' : '\0')) {
            die("--lookat needs x,y,z", val);
        }
        s = end + 1;
    }
    a->have_lookat = 1;
}

#define ARG(name, kind, field) {name, kind, offsetof(video_args_t, field), NULL}
static const view_arg_t video_options[] = {
    ARG("--model", VIEW_ARG_STR, model_path),
    ARG("--qpos", VIEW_ARG_STR, qpos_path),
    ARG("--frames", VIEW_ARG_STR, frames_path),
    ARG("--out", VIEW_ARG_STR, out_path),
    ARG("--push-site", VIEW_ARG_STR, push_site),
    ARG("--width", VIEW_ARG_INT, width_px),
    ARG("--height", VIEW_ARG_INT, height_px),
    ARG("--azimuth", VIEW_ARG_NUM, azimuth_deg),
    ARG("--elevation", VIEW_ARG_NUM, elevation_deg),
    ARG("--distance", VIEW_ARG_NUM, distance_m),
    {"--lookat", VIEW_ARG_SET, 0, set_lookat},
    {NULL, VIEW_ARG_STR, 0, NULL},
};
#undef ARG

static void parse_args(int argc, char **argv, video_args_t *a)
{
    static const view_args_spec_t spec = {video_options, parse_option_number, missing_value,
                                          unknown_option};
    memset(a, 0, sizeof *a);
    a->out_path = "-";
    a->width_px = 480;
    a->height_px = 400;
    a->azimuth_deg = 90.0;
    a->elevation_deg = -8.0;
    a->distance_m = 1.3;
    view_args_parse(&spec, argc, argv, a);
    if (a->model_path == NULL || a->qpos_path == NULL || a->frames_path == NULL) {
        usage();
    }
    /* yuv420p (what players decode) needs even sides */
    if (a->width_px < 16 || a->height_px < 16 || a->width_px > VIDEO_MAX_SIDE_PX ||
        a->height_px > VIDEO_MAX_SIDE_PX || a->width_px % 2 != 0 || a->height_px % 2 != 0) {
        die("frame size out of range (even, 16..2048 px per side)", "");
    }
    if (!(a->distance_m > 0.0)) {
        die("--distance must be positive", "");
    }
}

/* One frame of the list. */
typedef struct {
    double t_s;
    double force_n[3];
    char caption[VIDEO_CAPTIONS][VIDEO_CAPTION_LEN];
} frame_t;

/* Parse one line of the frame list; returns 0, or -1 with a reason in why. */
static int parse_frame(char *line, frame_t *fr, const char **why)
{
    char *fields[4 + VIDEO_CAPTIONS];
    int n = 0;
    size_t len = strlen(line);
    while (len > 0 && (line[len - 1] == '\n' || line[len - 1] == '\r')) {
        line[--len] = '\0';
    }
    for (char *p = line; n < 4 + VIDEO_CAPTIONS;) {
        fields[n++] = p;
        char *tab = strchr(p, '\t');
        if (tab == NULL) {
            break;
        }
        *tab = '\0';
        p = tab + 1;
    }
    if (n < 4) {
        *why = "needs t_s, fx, fy, fz (tab-separated)";
        return -1;
    }
    double v[4];
    for (int k = 0; k < 4; k++) {
        char *end = NULL;
        errno = 0;
        v[k] = strtod(fields[k], &end);
        if (end == fields[k] || *end != '\0' || errno != 0 || !isfinite(v[k])) {
            *why = "t_s, fx, fy, fz must be finite numbers";
            return -1;
        }
    }
    fr->t_s = v[0];
    for (int k = 0; k < 3; k++) {
        fr->force_n[k] = v[k + 1];
    }
    for (int c = 0; c < VIDEO_CAPTIONS; c++) {
        char *dst = fr->caption[c];
        size_t o = 0;
        if (4 + c < n) {
            for (const char *s = fields[4 + c]; *s != '\0' && o + 1 < VIDEO_CAPTION_LEN; s++) {
                if (s[0] == '\\' && s[1] == 'n') {
                    dst[o++] = '\n';
                    s++;
                } else {
                    dst[o++] = *s;
                }
            }
        }
        dst[o] = '\0';
    }
    return 0;
}

/* The model, the run's qpos.csv, the push site, the frame list and the output. */
typedef struct {
    mjscene_t s;
    offscreen_t off;
    qpos_csv_t log;
    int push_site;
    FILE *frames, *out;
} video_t;

static void video_open(video_t *v, const video_args_t *a)
{
    char err[1000] = "";
    if (mjscene_load(&v->s, a->model_path, err, (int)sizeof err) != 0) {
        die(a->model_path, err);
    }
    if (qpos_csv_load(a->qpos_path, v->s.m->nq, &v->log, err, sizeof err) != 0) {
        die(err, "");
    }
    v->push_site = -1;
    if (a->push_site != NULL) {
        v->push_site = mj_name2id(v->s.m, mjOBJ_SITE, a->push_site);
        if (v->push_site < 0) {
            die("the model has no site named", a->push_site);
        }
    }
    v->frames = fopen(a->frames_path, "r");
    if (v->frames == NULL) {
        die(a->frames_path, strerror(errno));
    }
    v->out = strcmp(a->out_path, "-") == 0 ? stdout : fopen(a->out_path, "wb");
    if (v->out == NULL) {
        die(a->out_path, strerror(errno));
    }
    mjModel *m = v->s.m;
    m->vis.quality.shadowsize = VIDEO_SHADOW_PX;
    m->vis.quality.offsamples = VIDEO_MSAA;
    m->vis.quality.numslices = VIDEO_SLICES;
    m->vis.quality.numstacks = VIDEO_STACKS;
    const char *why = offscreen_open(&v->off, &v->s, a->width_px, a->height_px, mjFONTSCALE_100);
    if (why != NULL) {
        die(why, "");
    }
    v->s.scn.flags[mjRND_REFLECTION] = 0; /* the floor's faint reflection: a fifth of the cost */
    mjscene_camera(&v->s, a->azimuth_deg, a->elevation_deg, a->distance_m);
}

/* Draw frame fr (the first: n_frames 0) into rgb, top row first. */
static void draw_frame(video_t *v, const video_args_t *a, const frame_t *fr, int n_frames,
                       const char *where, unsigned char *rgb)
{
    const int r = qpos_csv_nearest(&v->log, fr->t_s);
    if (r < 0) {
        die(where, "time outside the run's qpos.csv");
    }
    mjscene_pose(&v->s, qpos_csv_row(&v->log, r) + 1);
    if (n_frames == 0) {
        mjscene_look_at(&v->s, a->have_lookat ? a->lookat_m : NULL);
    }
    mjrRect vp = {0, 0, a->width_px, a->height_px};
    mjscene_update(&v->s);
    if (v->push_site >= 0) {
        mjscene_push_arrow(&v->s, v->push_site, fr->force_n, 0.0, VIDEO_ARROW_BASE_M,
                           VIDEO_ARROW_M_PER_N);
    }
    mjr_render(vp, &v->s.scn, &v->s.con);
    static const int grid[VIDEO_CAPTIONS] = {mjGRID_TOPLEFT, mjGRID_TOPRIGHT, mjGRID_BOTTOMLEFT};
    for (int c = 0; c < VIDEO_CAPTIONS; c++) {
        if (fr->caption[c][0] != '\0') {
            mjr_overlay(mjFONT_NORMAL, grid[c], vp, fr->caption[c], NULL, &v->s.con);
        }
    }
    offscreen_read(&v->off, &v->s, rgb, (size_t)a->width_px * 3u);
}

int main(int argc, char **argv)
{
    video_args_t a;
    parse_args(argc, argv, &a);
    video_t v;
    video_open(&v, &a);
    const size_t frame_len = (size_t)a.width_px * (size_t)a.height_px * 3u;
    unsigned char *rgb = malloc(frame_len);
    if (rgb == NULL) {
        die("out of memory", "");
    }
    char *line = NULL;
    size_t cap = 0;
    int line_no = 0, n_frames = 0;
    frame_t fr;
    while (getline(&line, &cap, v.frames) > 0) {
        line_no++;
        const char *why = NULL;
        char where[1100];
        snprintf(where, sizeof where, "%s: line %d", a.frames_path, line_no);
        if (parse_frame(line, &fr, &why) != 0) {
            die(where, why);
        }
        draw_frame(&v, &a, &fr, n_frames, where, rgb);
        if (fwrite(rgb, 1, frame_len, v.out) != frame_len) {
            die(strcmp(a.out_path, "-") == 0 ? "cannot write a frame to stdout (did ffmpeg stop?)"
                                             : a.out_path, strerror(errno));
        }
        n_frames++;
    }
    free(line);
    fclose(v.frames);
    if (n_frames == 0) {
        die(a.frames_path, "no frames");
    }
    if (fflush(v.out) != 0 || (v.out != stdout && fclose(v.out) != 0)) {
        die(a.out_path, strerror(errno));
    }
    free(rgb);
    qpos_csv_free(&v.log);
    mjscene_free(&v.s);
    offscreen_close(&v.off);
    return 0;
}
