/* view_args: see view_args.h. */
#include "view_args.h"

#include <string.h>

static const view_arg_t *find(const view_arg_t *table, const char *name)
{
    for (const view_arg_t *o = table; o->name != NULL; o++) {
        if (strcmp(o->name, name) == 0) {
            return o;
        }
    }
    return NULL;
}

void view_args_parse(const view_args_spec_t *spec, int argc, char **argv, void *args)
{
    for (int i = 1; i < argc; i += 2) {
        const char *name = argv[i];
        if (i + 1 >= argc) {
            spec->missing(name);
            return;
        }
        const char *val = argv[i + 1];
        const view_arg_t *o = find(spec->table, name);
        if (o == NULL) {
            spec->unknown(name);
            return;
        }
        char *field = (char *)args + o->off;
        switch (o->kind) {
        case VIEW_ARG_STR: memcpy(field, &val, sizeof val); break;
        case VIEW_ARG_NUM: {
            const double v = spec->number(val, name);
            memcpy(field, &v, sizeof v);
            break;
        }
        case VIEW_ARG_INT: {
            const int v = (int)spec->number(val, name);
            memcpy(field, &v, sizeof v);
            break;
        }
        case VIEW_ARG_SET: o->set(args, val); break;
        }
    }
}
