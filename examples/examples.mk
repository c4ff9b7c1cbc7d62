# examples/: a host program that links the INSTALLED library through pkg-config, the way
# a robot integrator would (docs/integration.md). make test installs into a staging
# prefix under build/, builds replay_frames against it and runs it on a recorded run
# (tests/examples/test_replay_frames.sh).
EX_DIR     := $(BUILD)/examples
EX_STAGE   := $(CURDIR)/$(EX_DIR)/stage
EX_STAMP   := $(EX_DIR)/stage/.installed
EX_REPLAY  := $(EX_DIR)/replay_frames

$(EX_STAMP): $(FW_HOST_LIB) $(INSTALL_HDRS) mk/nao-cpg.pc.in mk/install.mk
	@$(if $(Q),echo "  INSTALL $(EX_DIR)/stage")
	$(call nao_cpg_install,$(EX_STAGE),$(EX_STAGE))
	$(Q)touch $@

$(EX_REPLAY): examples/replay_frames.c $(EX_STAMP)
	@$(if $(Q),echo "  CC      $@ (pkg-config nao-cpg)")
	$(Q)$(CC) -std=c99 -pedantic -Wall -Wextra -Werror -O2 $< \
	  $$(PKG_CONFIG_PATH=$(EX_STAGE)/lib/pkgconfig pkg-config --cflags --libs nao-cpg) -o $@

ALL_TARGETS  += $(EX_REPLAY)
TEST_SCRIPTS += "SIL_BIN_DIR=$(CURDIR)/$(SIL_DIR) SIL_SCENE=$(CURDIR)/$(SIL_SCENE) sh tests/examples/test_replay_frames.sh $(EX_REPLAY) $(SIL_REPLAY) $(BUILD)/tests/examples"
# make install with a relative and a ~/ PREFIX, and the ones it refuses (tests/examples/test_install.sh)
TEST_SCRIPTS += "MAKE=$(MAKE) CC=$(CC) sh tests/examples/test_install.sh $(BUILD)/tests/install"
