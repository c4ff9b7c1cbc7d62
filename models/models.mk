# models/: the MuJoCo NAO (nao.xml, scene.xml) and its host C wrapper nao_sim.c.
#
# NAO_SIM_LIB      build/models/libnao_sim.a      (no sanitizers; SIL node, tools, bench)
# NAO_SIM_SAN_LIB  build/models/san/libnao_sim.a  (ASan/UBSan; tests)
# Link either with:  $(NAO_SIM_LIB) $(FW_HOST_LIB) $(MUJOCO_LIBS)   and compile with
# $(NAO_SIM_CFLAGS) (= -Ifirmware -Imodels).
NAO_SIM_SCENE   := models/scene.xml
NAO_SIM_CFLAGS  := $(FW_INC) -Imodels
MUJOCO_LIBS     := -lmujoco -lm
NAO_SIM_WARN    := -std=c99 -pedantic -Wall -Wextra -Werror -Wshadow -Wconversion -Wdouble-promotion \
                   -Wstrict-prototypes -Wmissing-prototypes
NAO_SIM_LIB     := $(BUILD)/models/libnao_sim.a
NAO_SIM_SAN_LIB := $(BUILD)/models/san/libnao_sim.a

$(BUILD)/models/nao_sim.o: models/nao_sim.c models/nao_sim.h models/nao_plant.h firmware/ctl_io.h firmware/nao_joints.h
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(NAO_SIM_WARN) $(HOST_OPT) $(NAO_SIM_CFLAGS) -c $< -o $@

$(BUILD)/models/san/nao_sim.o: models/nao_sim.c models/nao_sim.h models/nao_plant.h firmware/ctl_io.h firmware/nao_joints.h
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC(san) $<")
	$(Q)$(CC) $(NAO_SIM_WARN) $(HOST_OPT) $(SAN) $(NAO_SIM_CFLAGS) -c $< -o $@

$(NAO_SIM_LIB): $(BUILD)/models/nao_sim.o
	$(Q)rm -f $@ && ar rcs $@ $^

$(NAO_SIM_SAN_LIB): $(BUILD)/models/san/nao_sim.o
	$(Q)rm -f $@ && ar rcs $@ $^

ALL_TARGETS += $(NAO_SIM_LIB) $(NAO_SIM_SAN_LIB)

# `make view`: MuJoCo's simulate viewer (Debian libmujoco-samples) on the scene. It runs in
# build/view/, where MuJoCo writes its MUJOCO_LOG.TXT (never into the source tree).
MUJOCO_SIMULATE ?= /usr/bin/mujoco-simulate
.PHONY: view
view: deps ## open the MuJoCo model in the simulate viewer (needs a display)
	@if [ -z "$$DISPLAY" ]; then \
	  echo "make view: DISPLAY is not set, so there is no X display to open $(MUJOCO_SIMULATE) on."; \
	  echo "  Run it from a desktop session (or ssh -X), or render offscreen instead."; exit 1; \
	elif [ ! -x "$(MUJOCO_SIMULATE)" ]; then \
	  echo "make view: $(MUJOCO_SIMULATE) not found (Debian package libmujoco-samples; make deps)."; exit 1; \
	else \
	  mkdir -p $(BUILD)/view && cd $(BUILD)/view && \
	  { $(MUJOCO_SIMULATE) $(abspath $(NAO_SIM_SCENE)) || { rc=$$?; \
	    echo "make view: $(MUJOCO_SIMULATE) failed (exit $$rc); its log: $(BUILD)/view/MUJOCO_LOG.TXT"; exit $$rc; }; }; \
	fi
