/* sil-video: the frames of a SIL run's video, rendered offscreen, as raw RGB for ffmpeg.
 *
 * Loads a MuJoCo model and a run's qpos.csv, then for each line of a frame list renders the
 * robot at that time (the nearest qpos row), draws the push as a red arrow from the push
 * site along the force, writes up to three captions, and writes the frame to --out
 * (default stdout): width x height x 3 bytes, RGB, top row first, i.e. the input of
 * `ffmpeg -f rawvideo -pix_fmt rgb24 -s WxH -i -`. sil/analysis/nao_sil/report/video.py drives it.
 *
 * Headless, like render.c: OSMesa (software GL), MuJoCo's offscreen framebuffer.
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
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include "qpos_csv.h"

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

static void usage(void)
{
    fprintf(stderr, "usage: sil-video --model FILE.xml --qpos qpos.csv --frames frames.tsv "
                    "[--out FILE|-]\n"
                    "                 [--width PX] [--height PX] [--azimuth DEG] [--elevation DEG]"
                    " [--distance M]\n"
                    "                 [--lookat x,y,z] [--push-site SITE]\n");
    exit(2);
}

static void parse_args(int argc, char **argv, video_args_t *a)
{
    memset(a, 0, sizeof *a);
    a->out_path = "-";
    a->width_px = 480;
    a->height_px = 400;
    a->azimuth_deg = 90.0;
    a->elevation_deg = -8.0;
    a->distance_m = 1.3;
    for (int i = 1; i < argc; i += 2) {
        const char *opt = argv[i];
        if (i + 1 >= argc) {
            die("option needs a value", opt);
        }
        const char *val = argv[i + 1];
        if (strcmp(opt, "--model") == 0) {
            a->model_path = val;
        } else if (strcmp(opt, "--qpos") == 0) {
            a->qpos_path = val;
        } else if (strcmp(opt, "--frames") == 0) {
            a->frames_path = val;
        } else if (strcmp(opt, "--out") == 0) {
            a->out_path = val;
        } else if (strcmp(opt, "--push-site") == 0) {
            a->push_site = val;
        } else if (strcmp(opt, "--width") == 0) {
            a->width_px = (int)parse_double(val, "bad --width");
        } else if (strcmp(opt, "--height") == 0) {
            a->height_px = (int)parse_double(val, "bad --height");
        } else if (strcmp(opt, "--azimuth") == 0) {
            a->azimuth_deg = parse_double(val, "bad --azimuth");
        } else if (strcmp(opt, "--elevation") == 0) {
            a->elevation_deg = parse_double(val, "bad --elevation");
        } else if (strcmp(opt, "--distance") == 0) {
            a->distance_m = parse_double(val, "bad --distance");
        } else if (strcmp(opt, "--lookat") == 0) {
            char *end = NULL;
            const char *p = val;
            for (int k = 0; k < 3; k++) {
                errno = 0;
                a->lookat_m[k] = strtod(p, &end);
                if (end == p || errno != 0 || !isfinite(a->lookat_m[k]) ||
                    *end != (k < 2 ? ',' : '\0')) {
                    die("--lookat needs x,y,z", val);
                }
                p = end + 1;
            }
            a->have_lookat = 1;
        } else {
            usage();
        }
    }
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

int main(int argc, char **argv)
{
    video_args_t a;
    parse_args(argc, argv, &a);

    char err[1000] = "";
    mjModel *m = mj_loadXML(a.model_path, NULL, err, (int)sizeof err);
    if (m == NULL) {
        die(a.model_path, err);
    }
    mjData *d = mj_makeData(m);
    qpos_csv_t log;
    if (qpos_csv_load(a.qpos_path, m->nq, &log, err, sizeof err) != 0) {
        die(err, "");
    }
    int push_site = -1;
    if (a.push_site != NULL) {
        push_site = mj_name2id(m, mjOBJ_SITE, a.push_site);
        if (push_site < 0) {
            die("the model has no site named", a.push_site);
        }
    }
    FILE *frames = fopen(a.frames_path, "r");
    if (frames == NULL) {
        die(a.frames_path, strerror(errno));
    }
    FILE *out = strcmp(a.out_path, "-") == 0 ? stdout : fopen(a.out_path, "wb");
    if (out == NULL) {
        die(a.out_path, strerror(errno));
    }

    OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, NULL);
    if (ctx == NULL) {
        die("OSMesaCreateContextExt failed (is libosmesa6 installed?)", "");
    }
    const int w = a.width_px, h = a.height_px;
    unsigned char *osbuf = malloc((size_t)w * (size_t)h * 4u);
    unsigned char *frame = malloc((size_t)w * (size_t)h * 3u);
    unsigned char *flipped = malloc((size_t)w * (size_t)h * 3u);
    if (osbuf == NULL || frame == NULL || flipped == NULL) {
        die("out of memory", "");
    }
    if (!OSMesaMakeCurrent(ctx, osbuf, GL_UNSIGNED_BYTE, w, h)) {
        die("OSMesaMakeCurrent failed", "");
    }
    m->vis.global.offwidth = w;
    m->vis.global.offheight = h;
    m->vis.quality.shadowsize = VIDEO_SHADOW_PX;
    m->vis.quality.offsamples = VIDEO_MSAA;
    m->vis.quality.numslices = VIDEO_SLICES;
    m->vis.quality.numstacks = VIDEO_STACKS;

    mjvScene scn;
    mjvCamera cam;
    mjvOption opt;
    mjrContext con;
    mjv_defaultScene(&scn);
    mjv_defaultCamera(&cam);
    mjv_defaultOption(&opt);
    mjr_defaultContext(&con);
    mjv_makeScene(m, &scn, 2000);
    mjr_makeContext(m, &con, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &con);
    if (con.currentBuffer != mjFB_OFFSCREEN || con.offWidth < w || con.offHeight < h) {
        die("offscreen framebuffer not available", "");
    }
    scn.flags[mjRND_REFLECTION] = 0; /* the floor's faint reflection: a fifth of the cost */
    cam.type = mjCAMERA_FREE;
    cam.azimuth = a.azimuth_deg;
    cam.elevation = a.elevation_deg;
    cam.distance = a.distance_m;

    char *line = NULL;
    size_t cap = 0;
    int line_no = 0, n_frames = 0;
    frame_t fr;
    while (getline(&line, &cap, frames) > 0) {
        line_no++;
        const char *why = NULL;
        char where[1100];
        snprintf(where, sizeof where, "%s: line %d", a.frames_path, line_no);
        if (parse_frame(line, &fr, &why) != 0) {
            die(where, why);
        }
        const int r = qpos_csv_nearest(&log, fr.t_s);
        if (r < 0) {
            die(where, "time outside the run's qpos.csv");
        }
        mju_copy(d->qpos, qpos_csv_row(&log, r) + 1, m->nq);
        mju_zero(d->qvel, m->nv);
        mj_forward(m, d);
        if (n_frames == 0) {
            if (a.have_lookat) {
                mju_copy3(cam.lookat, a.lookat_m);
            } else {
                mju_copy3(cam.lookat, d->subtree_com); /* the robot's CoM (world body massless) */
            }
        }
        mjrRect vp = {0, 0, w, h};
        mjv_updateScene(m, d, &opt, NULL, &cam, mjCAT_ALL, &scn);
        if (push_site >= 0) {
            qpos_csv_push_arrow(d, &scn, push_site, fr.force_n, VIDEO_ARROW_BASE_M,
                                VIDEO_ARROW_M_PER_N);
        }
        mjr_render(vp, &scn, &con);
        static const int grid[VIDEO_CAPTIONS] = {mjGRID_TOPLEFT, mjGRID_TOPRIGHT, mjGRID_BOTTOMLEFT};
        for (int c = 0; c < VIDEO_CAPTIONS; c++) {
            if (fr.caption[c][0] != '\0') {
                mjr_overlay(mjFONT_NORMAL, grid[c], vp, fr.caption[c], NULL, &con);
            }
        }
        mjr_readPixels(frame, NULL, vp, &con);
        for (int y = 0; y < h; y++) { /* GL rows are bottom-up */
            memcpy(flipped + (size_t)y * (size_t)w * 3u, frame + (size_t)(h - 1 - y) * (size_t)w * 3u,
                   (size_t)w * 3u);
        }
        if (fwrite(flipped, 1, (size_t)w * (size_t)h * 3u, out) != (size_t)w * (size_t)h * 3u) {
            die(strcmp(a.out_path, "-") == 0 ? "cannot write a frame to stdout (did ffmpeg stop?)"
                                             : a.out_path, strerror(errno));
        }
        n_frames++;
    }
    free(line);
    fclose(frames);
    if (n_frames == 0) {
        die(a.frames_path, "no frames");
    }
    if (fflush(out) != 0 || (out != stdout && fclose(out) != 0)) {
        die(a.out_path, strerror(errno));
    }

    free(flipped);
    free(frame);
    qpos_csv_free(&log);
    mjr_freeContext(&con);
    mjv_freeScene(&scn);
    OSMesaDestroyContext(ctx);
    free(osbuf);
    mj_deleteData(d);
    mj_deleteModel(m);
    return 0;
}
