/* The robot program's parameter file: one `name value` per line, `#` starts a comment.
 * Names are the controller's (ctl_params_set, docs/controller.md §9: cpg.enabled,
 * est.mass_kg, ...) or the program's own lola.* keys (lola_safety.h, docs/integration.md),
 * applied in file order over the defaults. */
#ifndef LOLA_CONFIG_H
#define LOLA_CONFIG_H

#include <stddef.h>

#include "ctl.h"
#include "lola_safety.h"

/* Sets one name. 0: done; -1: unknown name; -2: a controller value ctl_params_set refuses. */
int lola_config_set(ctl_params_t *p, lola_config_t *c, const char *name, float value);

/* Reads path over *p and *c (which hold the defaults). 0, or -1 with a one-line message
 * "PATH:LINE: what" (or "PATH: what") in err. */
int lola_config_load(const char *path, ctl_params_t *p, lola_config_t *c, char *err, size_t err_len);

#endif /* LOLA_CONFIG_H */
