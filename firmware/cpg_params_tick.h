/* The CPG parameter header designed for the build's tick (CTL_TICK_US, ctl_io.h): each is
 * made by `make params` at its tick (host_tools/host_tools.mk) and states the step it was
 * designed for; ctl.c refuses to build when that is not the tick. */
#ifndef FIRMWARE_CPG_PARAMS_TICK_H
#define FIRMWARE_CPG_PARAMS_TICK_H

#include "ctl_io.h"

#if CTL_TICK_US == 12000
#include "cpg_params_12ms.h"
#else
#include "cpg_params.h"
#endif

#endif /* FIRMWARE_CPG_PARAMS_TICK_H */
