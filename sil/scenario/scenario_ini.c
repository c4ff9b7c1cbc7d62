/* Scenario reader: libinih does the INI syntax; this file reads the file or string, counts
 * lines (Debian's libinih is built without line numbers in the handler), sees section
 * headers before the handler does, rejects over-long lines instead of letting them split,
 * and hands each header and each key to its caller's sink (scenario_keys.c, above it). Every
 * message names file:line. */
#define _POSIX_C_SOURCE 200809L
#include "scenario_ini.h"

#include <errno.h>
#include <fcntl.h>
#include <ini.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

void scn_fail(scn_reader_t *r, const char *fmt, const char *a, const char *b, const char *d)
{
    char msg[SIL_ERR_LEN / 2];
    if (r->failed) return;
    snprintf(msg, sizeof msg, fmt, a, b, d);
    snprintf(r->err, sizeof r->err, "%s:%d: %s", r->file, r->line, msg);
    r->failed = true;
}

const char *scn_message(const scn_reader_t *r)
{
    size_t skip = (size_t)snprintf(NULL, 0, "%s:%d: ", r->file, r->line);
    return strlen(r->err) > skip ? r->err + skip : r->err;
}

const char *scn_trim_left(const char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    return s;
}

void scn_reader_init(scn_reader_t *r, const char *file, const scn_sink_t *sink)
{
    memset(r, 0, sizeof *r);
    r->file = file;
    r->sink = sink;
}

/* Called by the reader for every "[...]" line, before libinih sees it. */
static void section_header(scn_reader_t *r, const char *s)
{
    const char *end = strchr(s, ']');
    char name[SIL_NAME_LEN];
    size_t n;
    if (!end) return; /* libinih reports the syntax error */
    n = (size_t)(end - s - 1);
    if (n >= sizeof name) {
        scn_fail(r, "section name too long", "", "", "");
        return;
    }
    memcpy(name, s + 1, n);
    name[n] = '\0';
    r->sink->section(r->sink->user, r, name);
}

/* libinih reader: one line per call, counted. */
static char *reader(char *str, int num, void *stream)
{
    scn_reader_t *r = stream;
    size_t n = 0, cap = (size_t)num - 1;
    bool eol = false, any = false;
    int ch;
    if (r->failed) return NULL;
    while (!eol) {
        if (r->f) ch = fgetc(r->f);
        else ch = r->text[r->pos] ? (unsigned char)r->text[r->pos++] : EOF;
        if (ch == EOF) break;
        if (++r->bytes > SIL_SCENARIO_MAX_BYTES) {
            r->line++;
            scn_fail(r, "the file is longer than %s bytes: not a scenario", "65536", "", "");
            return NULL;
        }
        if (ch == '\0') {
            r->line++;
            scn_fail(r, "a NUL byte: not a text file", "", "", "");
            return NULL;
        }
        any = true;
        if (ch == '\n') eol = true;
        if (n < cap) str[n++] = (char)ch;
        else if (!eol) n = cap + 1; /* mark overflow, keep consuming */
    }
    if (!any) return NULL;
    r->line++;
    r->n_lines = r->line;
    if (n > cap) {
        scn_fail(r, "line too long (at most 196 characters)", "", "", "");
        return NULL;
    }
    str[n] = '\0';
    if (*scn_trim_left(str) == '[') section_header(r, scn_trim_left(str));
    return r->failed ? NULL : str;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    scn_reader_t *r = user;
    if (r->failed) return 0;
    return r->sink->key(r->sink->user, r, section, name, value) ? 1 : 0;
}

static int run_parse(scn_reader_t *r, char *err, size_t errlen)
{
    int rc;
    ini_allow_multiline = false;      /* an indented line is a line of its own */
    ini_stop_on_first_error = true;
    rc = ini_parse_stream(reader, r, handler, r);
    if (r->failed) {
        snprintf(err, errlen, "%s", r->err);
        return 2;
    }
    if (rc > 0) {
        snprintf(err, errlen, "%s:%d: syntax error (expected '[section]', 'key = value' or a "
                 "comment starting with ';' or '#')", r->file, rc);
        return 2;
    }
    if (rc != 0) {
        snprintf(err, errlen, "%s: cannot parse (libinih error %d)", r->file, rc);
        return 2;
    }
    return 0;
}

int scn_read_file(scn_reader_t *r, const char *path, char *err, size_t errlen)
{
    int rc;
    struct stat st;
    int fd;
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
    r->f = fdopen(fd, "r");
    if (!r->f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        close(fd);
        return 2;
    }
    if (st.st_size > SIL_SCENARIO_MAX_BYTES) {
        snprintf(err, errlen, "%s: %lld bytes, more than a scenario may have (%d)", path,
                 (long long)st.st_size, SIL_SCENARIO_MAX_BYTES);
        fclose(r->f);
        return 2;
    }
    rc = run_parse(r, err, errlen);
    fclose(r->f);
    r->f = NULL;
    return rc;
}

int scn_read_string(scn_reader_t *r, const char *text, char *err, size_t errlen)
{
    r->text = text;
    return run_parse(r, err, errlen);
}
