/* The scenario reader (scenario_ini.c), private to the scenario parser: INI lines, section
 * headers, the size and line limits, "FILE:LINE: message" errors and trimming. It knows no
 * section or key: it hands each section header and each key = value to its caller's sink
 * (scenario_keys.c), which is above it. */
#ifndef SIL_SCENARIO_INI_H
#define SIL_SCENARIO_INI_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "scenario.h"

#define SIL_SCENARIO_MAX_BYTES 65536 /* a scenario is a few hundred bytes */

typedef struct scn_reader scn_reader_t;

/* What the reader hands on, in file order. Each may fail with scn_fail(r, ...); the reader
 * stops at the first failure. */
typedef struct {
    void *user;
    /* a "[name]" header, before libinih (and the keys that follow) see it */
    void (*section)(void *user, scn_reader_t *r, const char *name);
    /* section.key = value, at line r->line; false: failed */
    bool (*key)(void *user, scn_reader_t *r, const char *section, const char *key,
                const char *value);
} scn_sink_t;

/* One read of a file or string (or, with no source, the location of a --set: line 0). */
struct scn_reader {
    const char *file;        /* the name messages give                          */
    const scn_sink_t *sink;
    FILE *f;                 /* file source, or                                  */
    const char *text;        /* string source                                    */
    size_t pos;
    int line;                /* line the reader returned last (1-based)          */
    int n_lines;             /* lines handed to libinih so far                   */
    long bytes;              /* read so far (bounded by SIL_SCENARIO_MAX_BYTES)   */
    char err[SIL_ERR_LEN];   /* the first failure: "file:line: msg"              */
    bool failed;
};

/* A reader of file (the name in messages) handing on to sink. */
void scn_reader_init(scn_reader_t *r, const char *file, const scn_sink_t *sink);
/* Read path (a regular file of at most SIL_SCENARIO_MAX_BYTES) or text. 0, or 2 with a
 * "file:line: ..." message in err. */
int scn_read_file(scn_reader_t *r, const char *path, char *err, size_t errlen);
int scn_read_string(scn_reader_t *r, const char *text, char *err, size_t errlen);

/* The first failure, as "file:line: msg" (fmt takes three strings); later ones are dropped. */
void scn_fail(scn_reader_t *r, const char *fmt, const char *a, const char *b, const char *d);
/* The failure's msg without its "file:line: " location. */
const char *scn_message(const scn_reader_t *r);
const char *scn_trim_left(const char *s);

#endif /* SIL_SCENARIO_INI_H */
