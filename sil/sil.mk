# sil/: the lockstep LCM SIL bench (docs/sil.md; docs/architecture.md "The tree").
# This file holds what every folder of the bench shares (build folders, compiler flags, the
# one object rule) and includes one fragment per folder, lowest first:
#   sil/transport/transport.mk  the .lcm types and their generated code (C, Java, Python)
#   sil/common/common.mk        the host utilities every node links
#   sil/scenario/scenario.mk    the scenario parser
#   sil/nodes/nodes.mk          what stands for a controller: sil-ctl, sil-pil, sil-lola,
#                               sil-replay; make pil, lola-sil
#   sil/bench/bench.mk          sil-sim, the lockstep simulator node (it links sil-ctl's
#                               handlers for --inproc); make sil's runs, sil-bench,
#                               step-check, plant-map
#   sil/analysis/analysis.mk    what drives and reads runs (the nao_sil Python package, the
#                               report, videos, sweeps, tuning, inspection tools)

SIL_DIR      := $(BUILD)/sil
SIL_GEN      := $(SIL_DIR)/gen
SIL_OBJ      := $(SIL_DIR)/obj
SIL_GEN_STAMP := $(SIL_GEN)/.stamp  # lcm-gen has written the C message code (transport.mk)

# LCM's .pc file requires glib's development files only for LCM's own glib-based API,
# which the bench does not use; fall back to plain -llcm when pkg-config cannot resolve it.
SIL_LCM_CFLAGS := $(shell pkg-config --cflags lcm 2>/dev/null)
SIL_LCM_LIBS   := $(or $(shell pkg-config --libs lcm 2>/dev/null),-llcm)
SIL_INIH_LIBS  := $(or $(shell pkg-config --libs inih 2>/dev/null),-linih)
SIL_MJ_LIBS    := -lmujoco

# The controller (every firmware/ source, as the host library) and the model wrapper
# (models/models.mk) are linked as they are; the scene is the model's.
SIL_CTL_INC      := $(FW_INC)
SIL_CTL_DEPS     := $(FW_HOST_LIB)
SIL_CTL_SAN_DEPS := $(FW_HOST_SAN_LIB)
SIL_SIM_DEPS     := $(NAO_SIM_LIB)
SIL_SCENE        ?= $(or $(NAO_SIM_SCENE),models/scene.xml)
SIL_SCENE_DEPS   := $(wildcard models/*.xml)

# Every C folder of the bench is on the include path: a source names a header by its name.
SIL_C_DIRS := sil/common sil/transport sil/scenario sil/bench sil/nodes
SIL_INC    := $(addprefix -I,$(SIL_C_DIRS)) -I$(SIL_GEN)
SIL_CFLAGS := -std=c99 -O2 -g -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wno-format-truncation \
              $(SIL_INC) $(SIL_CTL_INC) -Imodels -Ifirmware $(SIL_LCM_CFLAGS)
SIL_LIBS   := $(SIL_LCM_LIBS) $(SIL_INIH_LIBS) $(SIL_MJ_LIBS) -lm

# The bench's two programs (bench.mk, nodes.mk): every run needs both.
SIL_SIM  := $(SIL_DIR)/sil-sim
SIL_CTL  := $(SIL_DIR)/sil-ctl
SIL_BINS := $(SIL_SIM) $(SIL_CTL)

# The Python package that drives and reads runs (sil/analysis/nao_sil/): a run is redone when
# the part that starts the nodes changes (the command sil-run, the supervisor run.py and
# run_*.py, and layout.py), not when a reader of runs does.
SIL_RUN_CMD  := sil/analysis/sil-run
SIL_RUN_DEPS := $(SIL_RUN_CMD) $(addprefix sil/analysis/nao_sil/,__init__.py layout.py run.py) \
                $(wildcard sil/analysis/nao_sil/run_*.py)

# One object rule for every folder: build/sil/obj/<folder>/<name>.o from sil/<folder>/<name>.c.
$(SIL_OBJ)/%.o: sil/%.c $(SIL_GEN_STAMP)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(SIL_CFLAGS) -MMD -MP -c $< -o $@

include sil/transport/transport.mk
include sil/common/common.mk
include sil/scenario/scenario.mk
include sil/nodes/nodes.mk
include sil/bench/bench.mk
include sil/analysis/analysis.mk

-include $(wildcard $(SIL_OBJ)/*/*.d)
