/* sil-replay-view: play a SIL run's qpos.csv in a window (GLFW + MuJoCo's own renderer).
 *
 * usage: sil-replay-view --model scene.xml --qpos RUN/qpos.csv [--ticks RUN/ticks.csv]
 *                        [--push-site SITE] [--speed X] [--start S] [--frames N]
 *
 * Keys: space pause / resume (at the end: play again), right arrow one tick forward and
 * left arrow one tick back (both pause), up / down arrow (or + / -) speed x2 / /2,
 * home back to the start, escape or q quit. Mouse: left drag rotates the camera, right
 * drag moves it, scroll zooms (as in MuJoCo's simulate). With --ticks and --push-site the
 * push of each tick (ticks.csv push_f{x,y,z}_n, world frame) is drawn as a red arrow from
 * the site along the force, as in the report's snapshots and videos. --frames N draws N
 * frames and exits (for tests, under Xvfb); --start S begins at S seconds. `make replay RUN=build/sil/<run>` runs it.
 *
 * Without a display it says so and exits 1; bad input: a message naming the file (and line),
 * exit 2. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <GLFW/glfw3.h>
#include <mujoco/mujoco.h>

#include "mjscene.h"
#include "qpos_csv.h"
#include "view_args.h"

#define VIEW_ARROW_BASE_M 0.30 /* as sil-video */
#define VIEW_ARROW_M_PER_N 0.02
#define VIEW_SPEED_MIN 1.0 / 64.0
#define VIEW_SPEED_MAX 64.0

typedef struct {
    mjscene_t s; /* model, data, camera, scene and render context */
    qpos_csv_t qpos;
    int n_push;          /* rows of push, 0 without --ticks */
    double *push;        /* n_push x 4: t_s, fx, fy, fz */
    int push_site;
    double t_s, speed;
    int paused;
    int button_left, button_right;
    double last_x, last_y;
} view_t;

static view_t V; /* GLFW callbacks carry no user pointer of ours but the window's */

static void die(int status, const char *what, const char *detail)
{
    fprintf(stderr, "sil-replay-view: %s%s%s\n", what, detail[0] ? ": " : "", detail);
    exit(status);
}

/* ticks.csv: the t_s and push_f{x,y,z}_n columns, found by name in the header. */
static void load_push(const char *path, view_t *v)
{
    static const char *const names[4] = {"t_s", "push_fx_n", "push_fy_n", "push_fz_n"};
    int col[4] = {-1, -1, -1, -1};
    char msg[256];
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        die(2, path, strerror(errno));
    }
    char *line = NULL;
    size_t cap = 0;
    if (getline(&line, &cap, f) <= 0) {
        die(2, path, "empty file (no header row)");
    }
    int c = 0;
    for (char *save = NULL, *tok = strtok_r(line, ",\r\n", &save); tok != NULL;
         tok = strtok_r(NULL, ",\r\n", &save), c++) {
        for (int k = 0; k < 4; k++) {
            if (strcmp(tok, names[k]) == 0) {
                col[k] = c;
            }
        }
    }
    for (int k = 0; k < 4; k++) {
        if (col[k] < 0) {
            snprintf(msg, sizeof msg, "%s: line 1", path);
            die(2, msg, "no column named t_s, push_fx_n, push_fy_n or push_fz_n");
        }
    }
    size_t rows_cap = 1024;
    v->push = malloc(rows_cap * 4u * sizeof(double));
    if (v->push == NULL) {
        die(2, "out of memory", "");
    }
    int line_no = 1;
    while (getline(&line, &cap, f) > 0) {
        line_no++;
        if ((size_t)v->n_push == rows_cap) {
            rows_cap *= 2;
            double *grown = realloc(v->push, rows_cap * 4u * sizeof(double));
            if (grown == NULL) {
                die(2, "out of memory", "");
            }
            v->push = grown;
        }
        double *row = v->push + (size_t)v->n_push * 4u;
        int found = 0;
        const char *p = line;
        for (c = 0; *p != '\0' && found < 4; c++) {
            for (int k = 0; k < 4; k++) {
                if (col[k] == c) {
                    char *end = NULL;
                    row[k] = strtod(p, &end);
                    if (end == p || !isfinite(row[k])) {
                        snprintf(msg, sizeof msg, "%s: line %d, column %d", path, line_no, c + 1);
                        die(2, msg, "not a finite number");
                    }
                    found++;
                }
            }
            const char *comma = strchr(p, ',');
            if (comma == NULL) {
                break;
            }
            p = comma + 1;
        }
        if (found < 4) {
            snprintf(msg, sizeof msg, "%s: line %d", path, line_no);
            die(2, msg, "too few fields");
        }
        v->n_push++;
    }
    free(line);
    fclose(f);
}

/* The push at time t_s: the tick row nearest to it (ticks.csv rows are 10 ms apart). */
static const double *push_at(const view_t *v, double t_s)
{
    if (v->n_push == 0) {
        return NULL;
    }
    const double t0 = v->push[0];
    const double dt = v->n_push > 1 ? (v->push[(size_t)(v->n_push - 1) * 4u] - t0) / (v->n_push - 1) : 1.0;
    long i = lround((t_s - t0) / dt);
    if (i < 0 || i >= v->n_push) {
        return NULL;
    }
    return v->push + (size_t)i * 4u + 1u;
}

static double t_first(const view_t *v) { return qpos_csv_row(&v->qpos, 0)[0]; }
static double t_last(const view_t *v) { return qpos_csv_row(&v->qpos, v->qpos.n_rows - 1)[0]; }
static double t_tick(const view_t *v)
{
    return v->qpos.n_rows > 1 ? (t_last(v) - t_first(v)) / (v->qpos.n_rows - 1) : 0.01;
}

static void step_rows(view_t *v, int n)
{
    int r = qpos_csv_nearest(&v->qpos, v->t_s) + n;
    r = r < 0 ? 0 : r >= v->qpos.n_rows ? v->qpos.n_rows - 1 : r;
    v->t_s = qpos_csv_row(&v->qpos, r)[0];
    v->paused = 1;
}

static void on_key(GLFWwindow *w, int key, int scancode, int act, int mods)
{
    (void)scancode;
    (void)mods;
    if (act != GLFW_PRESS && act != GLFW_REPEAT) {
        return;
    }
    switch (key) {
    case GLFW_KEY_SPACE:
        if (V.paused && V.t_s >= t_last(&V)) {
            V.t_s = t_first(&V);
        }
        V.paused = !V.paused;
        break;
    case GLFW_KEY_RIGHT: step_rows(&V, 1); break;
    case GLFW_KEY_LEFT: step_rows(&V, -1); break;
    case GLFW_KEY_UP:
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: V.speed = fmin(VIEW_SPEED_MAX, V.speed * 2.0); break;
    case GLFW_KEY_DOWN:
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: V.speed = fmax(VIEW_SPEED_MIN, V.speed / 2.0); break;
    case GLFW_KEY_HOME: V.t_s = t_first(&V); break;
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: glfwSetWindowShouldClose(w, GLFW_TRUE); break;
    default: break;
    }
}

static void on_button(GLFWwindow *w, int button, int act, int mods)
{
    (void)button;
    (void)act;
    (void)mods;
    V.button_left = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    V.button_right = glfwGetMouseButton(w, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    glfwGetCursorPos(w, &V.last_x, &V.last_y);
}

static void on_move(GLFWwindow *w, double x, double y)
{
    const double dx = x - V.last_x, dy = y - V.last_y;
    V.last_x = x;
    V.last_y = y;
    if (!V.button_left && !V.button_right) {
        return;
    }
    int width, height;
    glfwGetWindowSize(w, &width, &height);
    const int shift = glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                      glfwGetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
    int action;
    if (V.button_right) {
        action = shift ? mjMOUSE_MOVE_H : mjMOUSE_MOVE_V;
    } else {
        action = shift ? mjMOUSE_ROTATE_H : mjMOUSE_ROTATE_V;
    }
    mjv_moveCamera(V.s.m, action, dx / height, dy / height, &V.s.scn, &V.s.cam);
}

static void on_scroll(GLFWwindow *w, double xoff, double yoff)
{
    (void)w;
    (void)xoff;
    mjv_moveCamera(V.s.m, mjMOUSE_ZOOM, 0.0, -0.05 * yoff, &V.s.scn, &V.s.cam);
}

static void on_glfw_error(int code, const char *text)
{
    (void)code;
    fprintf(stderr, "sil-replay-view: GLFW: %s\n", text);
}

/* ------------------------------------------------------------------ arguments */

#define VIEW_USAGE "sil-replay-view --model scene.xml --qpos qpos.csv [--ticks ticks.csv] " \
                   "[--push-site SITE] [--speed X] [--start S] [--frames N]"

typedef struct {
    const char *model, *qpos, *ticks, *site;
    double speed, start_s;
    long frames;
} replay_args_t;

static void set_site(void *p, const char *val)
{
    replay_args_t *a = p;
    a->site = val[0] ? val : NULL;
}

static void set_speed(void *p, const char *val)
{
    replay_args_t *a = p;
    char *end = NULL;
    a->speed = strtod(val, &end);
    if (end == val || *end != '\0' || !(a->speed >= VIEW_SPEED_MIN && a->speed <= VIEW_SPEED_MAX)) {
        die(2, "--speed must be a number from 1/64 to 64", val);
    }
}

static void set_start(void *p, const char *val)
{
    replay_args_t *a = p;
    char *end = NULL;
    a->start_s = strtod(val, &end);
    if (end == val || *end != '\0' || !isfinite(a->start_s)) {
        die(2, "--start must be a time in seconds", val);
    }
}

static void set_frames(void *p, const char *val)
{
    replay_args_t *a = p;
    char *end = NULL;
    a->frames = strtol(val, &end, 10);
    if (end == val || *end != '\0' || a->frames < 1) {
        die(2, "--frames must be a positive count", val);
    }
}

static void missing_value(const char *name)
{
    die(2, "option needs a value", name);
}

static void unknown_option(const char *name)
{
    die(2, "unknown option (usage: " VIEW_USAGE ")", name);
}

#define ARG_STR(name, field) {name, VIEW_ARG_STR, offsetof(replay_args_t, field), NULL}
#define ARG_SET(name, fn) {name, VIEW_ARG_SET, 0, fn}
static const view_arg_t replay_options[] = {
    ARG_STR("--model", model),
    ARG_STR("--qpos", qpos),
    ARG_STR("--ticks", ticks),
    ARG_SET("--push-site", set_site),
    ARG_SET("--speed", set_speed),
    ARG_SET("--start", set_start),
    ARG_SET("--frames", set_frames),
    {NULL, VIEW_ARG_STR, 0, NULL},
};
#undef ARG_STR
#undef ARG_SET

static void parse_args(int argc, char **argv, replay_args_t *a)
{
    static const view_args_spec_t spec = {replay_options, NULL, missing_value, unknown_option};
    memset(a, 0, sizeof *a);
    a->speed = 1.0;
    a->start_s = -INFINITY;
    a->frames = -1;
    view_args_parse(&spec, argc, argv, a);
    if (a->model == NULL || a->qpos == NULL) {
        die(2, "usage", VIEW_USAGE);
    }
}

/* ------------------------------------------------------------------ main */

/* The model, the run's qpos.csv and (with --ticks and --push-site) its pushes. */
static void load_run(const replay_args_t *a)
{
    char err[1000] = "";
    if (mjscene_load(&V.s, a->model, err, (int)sizeof err) != 0) {
        die(2, a->model, err);
    }
    if (qpos_csv_load(a->qpos, V.s.m->nq, &V.qpos, err, sizeof err) != 0) {
        die(2, err, "");
    }
    V.push_site = -1;
    if (a->start_s != -INFINITY && qpos_csv_nearest(&V.qpos, a->start_s) < 0) {
        die(2, "--start lies outside the run", a->qpos);
    }
    if (a->ticks != NULL && a->site != NULL) {
        V.push_site = mj_name2id(V.s.m, mjOBJ_SITE, a->site);
        if (V.push_site < 0) {
            die(2, "the model has no site named", a->site);
        }
        load_push(a->ticks, &V);
    }
}

/* The window, its GL context current; exits 1 without a display. */
static GLFWwindow *open_window(void)
{
    const char *display = getenv("DISPLAY"), *wayland = getenv("WAYLAND_DISPLAY");
    if ((display == NULL || !display[0]) && (wayland == NULL || !wayland[0])) {
        die(1, "DISPLAY is not set, so there is no display to open the viewer on",
            "run it from a desktop session (or ssh -X), or watch the run's video (make sil-videos)");
    }
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit()) {
        die(1, "cannot initialise GLFW (no usable display?)", display ? display : "");
    }
    glfwWindowHint(GLFW_SAMPLES, 4);
    GLFWwindow *win = glfwCreateWindow(960, 720, "sil-replay-view", NULL, NULL);
    if (win == NULL) {
        glfwTerminate();
        die(1, "cannot open a window (no OpenGL on this display?)", display ? display : "");
    }
    glfwMakeContextCurrent(win);
    glfwSwapInterval(1);
    glfwSetKeyCallback(win, on_key);
    glfwSetMouseButtonCallback(win, on_button);
    glfwSetCursorPosCallback(win, on_move);
    glfwSetScrollCallback(win, on_scroll);
    return win;
}

/* The pose at V.t_s, its push, and the status and help overlays. */
static void draw(GLFWwindow *win)
{
    static const char *help = "space  pause / play\nright / left  step one tick\nup / down  speed x2 / /2\n"
                              "home  restart\nmouse  rotate, move (right), zoom (scroll)\nesc  quit";
    char status[200];
    const int r = qpos_csv_nearest(&V.qpos, V.t_s);
    mjscene_pose(&V.s, qpos_csv_row(&V.qpos, r < 0 ? 0 : r) + 1);

    mjrRect vp = {0, 0, 0, 0};
    glfwGetFramebufferSize(win, &vp.width, &vp.height);
    mjscene_update(&V.s);
    const double *f = push_at(&V, V.t_s);
    if (f != NULL && V.push_site >= 0) {
        mjscene_push_arrow(&V.s, V.push_site, f, 0.0, VIEW_ARROW_BASE_M, VIEW_ARROW_M_PER_N);
    }
    mjr_render(vp, &V.s.scn, &V.s.con);
    snprintf(status, sizeof status, "t = %.2f s of %.2f s (tick %.0f ms)\nspeed %gx%s%s", V.t_s,
             t_last(&V), 1e3 * t_tick(&V), V.speed, V.paused ? "   PAUSED" : "",
             f != NULL && (f[0] != 0.0 || f[1] != 0.0 || f[2] != 0.0) ? "   PUSH" : "");
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, vp, status, NULL, &V.s.con);
    mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, vp, help, NULL, &V.s.con);
}

int main(int argc, char **argv)
{
    replay_args_t a;
    parse_args(argc, argv, &a);
    load_run(&a);
    GLFWwindow *win = open_window();
    mjscene_make(&V.s, mjFONTSCALE_150);
    /* start looking at the robot from the side, like the videos of an x push */
    mjscene_pose(&V.s, qpos_csv_row(&V.qpos, 0) + 1);
    mjscene_camera(&V.s, 120.0, -12.0, 1.6);
    mjscene_look_at(&V.s, NULL);

    V.t_s = a.start_s == -INFINITY ? t_first(&V) : a.start_s;
    V.speed = a.speed;
    V.paused = 0;
    double wall = glfwGetTime();
    long drawn = 0;
    while (!glfwWindowShouldClose(win) && (a.frames < 0 || drawn < a.frames)) {
        const double now = glfwGetTime();
        if (!V.paused) {
            V.t_s += (now - wall) * V.speed;
            if (V.t_s >= t_last(&V)) {
                V.t_s = t_last(&V);
                V.paused = 1;
            }
        }
        wall = now;
        draw(win);
        glfwSwapBuffers(win);
        glfwPollEvents();
        drawn++;
    }

    mjscene_free(&V.s);
    glfwDestroyWindow(win);
    glfwTerminate();
    qpos_csv_free(&V.qpos);
    free(V.push);
    return 0;
}
