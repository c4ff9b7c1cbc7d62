/* view_args: the command line of render, sil-video and sil-replay-view, each from one table
 * of its options. Every option takes one value ("--name VALUE"); each program keeps its own
 * messages (the callbacks below print them and exit). */
#ifndef SIL_VIEW_ARGS_H
#define SIL_VIEW_ARGS_H

#include <stddef.h>

typedef enum {
    VIEW_ARG_STR, /* const char *: the value itself                        */
    VIEW_ARG_NUM, /* double: spec->number(value, name)                      */
    VIEW_ARG_INT, /* int: (int)spec->number(value, name)                    */
    VIEW_ARG_SET  /* set(args, value): the program parses the value itself  */
} view_arg_kind_t;

typedef struct {
    const char *name; /* "--model"; NULL ends the table */
    view_arg_kind_t kind;
    size_t off; /* offsetof the field in the program's arguments (STR, NUM, INT) */
    void (*set)(void *args, const char *val);
} view_arg_t;

typedef struct {
    const view_arg_t *table;
    double (*number)(const char *val, const char *name); /* the number, or exits (NULL:   */
                                                         /* the table has no NUM or INT)  */
    void (*missing)(const char *name);                   /* an option without a value: exits */
    void (*unknown)(const char *name);                   /* not in the table: exits */
} view_args_spec_t;

/* Apply argv[1..argc-1] to args (defaults set before) in order. */
void view_args_parse(const view_args_spec_t *spec, int argc, char **argv, void *args);

#endif
