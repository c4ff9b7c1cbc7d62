/* Scenario reader: libinih does the INI syntax; this file reads the file or string, counts
 * lines (Debian's libinih is built without line numbers in the handler), sees section
 * headers before the handler does, rejects over-long lines instead of letting them split,
 * and hands each key to scn_apply (scenario_keys.c). Every message names file:line. */
#define _POSIX_C_SOURCE 200809L
#include "scenario_int.h"

#include <errno.h>
#include <fcntl.h>
#include <ini.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sil_util.h"

void scn_fail(ctx_t *c, const char *fmt, const char *a, const char *b, const char *d)
{
    char msg[SIL_ERR_LEN / 2];
    if (c->failed) return;
    snprintf(msg, sizeof msg, fmt, a, b, d);
    snprintf(c->err, sizeof c->err, "%s:%d: %s", c->sc->file, c->line, msg);
    c->failed = true;
}

const char *scn_trim_left(const char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    return s;
}

/* Called by the reader for every "[...]" line, before libinih sees it. */
static void section_header(ctx_t *c, const char *s)
{
    const char *end = strchr(s, ']');
    char name[SIL_NAME_LEN];
    size_t n;
    int i;
    if (!end) return; /* libinih reports the syntax error */
    n = (size_t)(end - s - 1);
    if (n >= sizeof name) {
        scn_fail(c, "section name too long", "", "", "");
        return;
    }
    memcpy(name, s + 1, n);
    name[n] = '\0';
    i = scn_find_fixed(name);
    if (i >= 0) {
        if (c->sc->section_line[i] != 0) {
            scn_fail(c, "section [%s] appears twice", name, "", "");
            return;
        }
        c->sc->section_line[i] = c->line;
    } else if (strcmp(name, "controller") == 0) {
        if (c->sc->controller_line != 0) {
            scn_fail(c, "section [%s] appears twice", name, "", "");
            return;
        }
        c->sc->controller_line = c->line;
    } else if (scn_is_push_section(name)) {
        if (scn_find_push(c->sc, name) >= 0) {
            scn_fail(c, "section [%s] appears twice", name, "", "");
            return;
        }
        if (scn_add_push(c->sc, name, c->line) < 0) scn_fail(c, "too many push sections (at most 4)", "", "", "");
    } else {
        scn_fail(c, "unknown section [%s] (known: scenario, support, cpg, push, push.LABEL, noise, "
                "controller, bench, inject, model, faults)", name, "", "");
    }
}

/* libinih reader: one line per call, counted. */
static char *reader(char *str, int num, void *stream)
{
    ctx_t *c = stream;
    size_t n = 0, cap = (size_t)num - 1;
    bool eol = false, any = false;
    int ch;
    if (c->failed) return NULL;
    while (!eol) {
        if (c->f) ch = fgetc(c->f);
        else ch = c->text[c->pos] ? (unsigned char)c->text[c->pos++] : EOF;
        if (ch == EOF) break;
        if (++c->bytes > SIL_SCENARIO_MAX_BYTES) {
            c->line++;
            scn_fail(c, "the file is longer than %s bytes: not a scenario", "65536", "", "");
            return NULL;
        }
        if (ch == '\0') {
            c->line++;
            scn_fail(c, "a NUL byte: not a text file", "", "", "");
            return NULL;
        }
        any = true;
        if (ch == '\n') eol = true;
        if (n < cap) str[n++] = (char)ch;
        else if (!eol) n = cap + 1; /* mark overflow, keep consuming */
    }
    if (!any) return NULL;
    c->line++;
    c->sc->n_lines = c->line;
    if (n > cap) {
        scn_fail(c, "line too long (at most 196 characters)", "", "", "");
        return NULL;
    }
    str[n] = '\0';
    if (*scn_trim_left(str) == '[') section_header(c, scn_trim_left(str));
    return c->failed ? NULL : str;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    ctx_t *c = user;
    if (c->failed) return 0;
    return scn_apply(c, section, name, value, false) ? 1 : 0;
}

/* ---- public ---------------------------------------------------------------------------- */

static void defaults(sil_scenario_t *sc, const char *label)
{
    const char *base, *dot;
    size_t n;
    memset(sc, 0, sizeof *sc);
    snprintf(sc->file, sizeof sc->file, "%s", label);
    base = strrchr(label, '/');
    base = base ? base + 1 : label;
    dot = strrchr(base, '.');
    n = dot ? (size_t)(dot - base) : strlen(base);
    if (n >= sizeof sc->name) n = sizeof sc->name - 1;
    memcpy(sc->name, base, n);
    sc->name[n] = '\0';
    sc->support = SIL_SUPPORT_DOUBLE;
    sc->support_request_s = 3.0;
    sc->noise_seed = 1;
    /* noise sigmas of the order of the NAO's sensor resolution (docs/sil.md) */
    sc->noise_joint_rad = 0.0015;
    sc->noise_fsr_n = 0.1;
    sc->noise_acc_m_s2 = 0.05;
    sc->noise_gyro_rad_s = 0.005;
    sc->noise_angle_rad = 0.002;
    sc->timeout_s = 10.0; /* a hang detector, not a speed check: generous for loaded hosts */
    sc->fall_tilt_rad = 0.6;
    sc->fall_com_z_m = 0.16;
    sc->touchdown_n = 2.0;
    sc->liftoff_n = 0.5;
    sc->nan_s = -1.0;
    sc->garbage_s = -1.0;
    sc->nan_field = SIL_NAN_GYRO;
    sc->faults.command_loss_seed = 1;
    sc->faults.mass_scale = 1.0;
    sc->faults.floor_friction = -1.0; /* the model's */
    {
        const nao_plant_t plant = NAO_PLANT_DEFAULT_INIT;
        sc->plant = plant;
    }
}

static int run_parse(sil_scenario_t *sc, ctx_t *c, char *err, size_t errlen)
{
    int rc;
    c->sc = sc;
    ini_allow_multiline = false;      /* an indented line is a line of its own */
    ini_stop_on_first_error = true;
    rc = ini_parse_stream(reader, c, handler, c);
    if (c->failed) {
        snprintf(err, errlen, "%s", c->err);
        return 2;
    }
    if (rc > 0) {
        snprintf(err, errlen, "%s:%d: syntax error (expected '[section]', 'key = value' or a "
                 "comment starting with ';' or '#')", sc->file, rc);
        return 2;
    }
    if (rc != 0) {
        snprintf(err, errlen, "%s: cannot parse (libinih error %d)", sc->file, rc);
        return 2;
    }
    return 0;
}

int sil_scenario_load(sil_scenario_t *sc, const char *path, char *err, size_t errlen)
{
    static ctx_t c;
    int rc;
    struct stat st;
    int fd;
    defaults(sc, path);
    memset(&c, 0, sizeof c);
    /* O_NONBLOCK: opening a FIFO must not wait for a writer; the check below refuses it */
    fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return 2;
    }
    /* a regular file of bounded size: not a device (/dev/zero), a FIFO or a folder */
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        snprintf(err, errlen, "%s: not a regular file", path);
        close(fd);
        return 2;
    }
    c.f = fdopen(fd, "r");
    if (!c.f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        close(fd);
        return 2;
    }
    if (st.st_size > SIL_SCENARIO_MAX_BYTES) {
        snprintf(err, errlen, "%s: %lld bytes, more than a scenario may have (%d)", path,
                 (long long)st.st_size, SIL_SCENARIO_MAX_BYTES);
        fclose(c.f);
        return 2;
    }
    rc = run_parse(sc, &c, err, errlen);
    fclose(c.f);
    return rc;
}

int sil_scenario_load_string(sil_scenario_t *sc, const char *label, const char *text,
                             char *err, size_t errlen)
{
    static ctx_t c;
    defaults(sc, label);
    memset(&c, 0, sizeof c);
    c.text = text;
    return run_parse(sc, &c, err, errlen);
}

int sil_scenario_set(sil_scenario_t *sc, const char *assignment, char *err, size_t errlen)
{
    static ctx_t c;
    char buf[SIL_TEXT_LEN], *eq, *dot, *value;
    if (strlen(assignment) >= sizeof buf) {
        snprintf(err, errlen, "--set %s: too long", assignment);
        return 2;
    }
    memcpy(buf, assignment, strlen(assignment) + 1);
    eq = strchr(buf, '=');
    if (!eq) {
        snprintf(err, errlen, "--set %s: expected section.key=value", assignment);
        return 2;
    }
    *eq = '\0';
    value = (char *)scn_trim_left(eq + 1);
    /* controller parameter names contain dots ("cpg.kx_m"): the section is "controller";
       otherwise the key follows the last dot ("push.side.force_n") */
    dot = strncmp(buf, "controller.", 11) == 0 ? buf + 10 : strrchr(buf, '.');
    if (!dot || dot == buf || dot[1] == '\0') {
        snprintf(err, errlen, "--set %s: expected section.key=value", assignment);
        return 2;
    }
    *dot = '\0';
    memset(&c, 0, sizeof c);
    c.sc = sc;
    if (!scn_apply(&c, buf, dot + 1, value, true)) {
        /* scn_fail() wrote "file:0: msg"; restate with the --set argument as the location */
        size_t skip = strlen(sc->file) + 4; /* "FILE:0: " */
        snprintf(err, errlen, "--set %s: %s", assignment,
                 strlen(c.err) > skip ? c.err + skip : c.err);
        return 2;
    }
    return 0;
}


/* The key of "section.key=value" without the blanks around it: [*start, *start + len). */
static size_t set_key(const char *assignment, const char **start)
{
    const char *eq = strchr(assignment, '='), *end;
    const char *k = scn_trim_left(assignment);
    end = eq ? eq : assignment + strlen(assignment);
    while (end > k && (end[-1] == ' ' || end[-1] == '\t')) end--;
    *start = k;
    return (size_t)(end - k);
}

int sil_scenario_sets(sil_scenario_t *sc, const char *const *assignments, int n, char *err,
                      size_t errlen)
{
    for (int i = 0; i < n; i++) {
        const char *ki;
        const size_t li = set_key(assignments[i], &ki);
        for (int j = 0; j < i && li > 0; j++) {
            const char *kj;
            const size_t lj = set_key(assignments[j], &kj);
            if (li == lj && strncmp(ki, kj, li) == 0) {
                snprintf(err, errlen, "--set %s: %.*s is already set by --set %s (give each key once)",
                         assignments[i], (int)li, ki, assignments[j]);
                return 2;
            }
        }
        if (sil_scenario_set(sc, assignments[i], err, errlen) != 0) return 2;
    }
    return 0;
}
