# SIL bench tests (docs/sil.md "Tests"): CMocka unit tests of the scenario parser and the
# protocol helpers, and shell tests that run the two nodes in private network namespaces.
SIL_TEST_DIR := $(BUILD)/tests/sil
SIL_TEST_CFLAGS := -std=c99 -Wall -Wextra -Werror -Wno-format-truncation $(HOST_OPT) $(SAN) $(SIL_INC) \
                   $(SIL_CTL_INC) -Ifirmware -Imodels

# The scenario parser reads the [model] section with models/nao_plant.h (header only, no MuJoCo).
$(SIL_TEST_DIR)/test_scenario: tests/sil/test_scenario.c $(SIL_SCENARIO_SRCS) sil/common/sil_util.c \
    models/nao_plant.h $(SIL_GEN_STAMP) $(SIL_CTL_SAN_DEPS)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(SIL_TEST_CFLAGS) tests/sil/test_scenario.c $(SIL_SCENARIO_SRCS) sil/common/sil_util.c \
	  $(SIL_CTL_SAN_DEPS) -lcmocka $(SIL_INIH_LIBS) -lm -o $@

$(SIL_TEST_DIR)/test_sil_proto: tests/sil/test_sil_proto.c sil/bench/sil_rng.c sil/transport/sil_msg.c \
    $(SIL_GEN_OBJS)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(SIL_TEST_CFLAGS) tests/sil/test_sil_proto.c sil/bench/sil_rng.c sil/transport/sil_msg.c \
	  $(SIL_GEN_OBJS) -lcmocka $(SIL_LCM_LIBS) -lm -o $@

$(SIL_TEST_DIR)/test_push: tests/sil/test_push.c sil/bench/push.c $(SIL_SCENARIO_SRCS) sil/common/sil_util.c \
    models/nao_plant.h $(SIL_GEN_STAMP) $(SIL_CTL_SAN_DEPS)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(SIL_TEST_CFLAGS) tests/sil/test_push.c sil/bench/push.c $(SIL_SCENARIO_SRCS) sil/common/sil_util.c \
	  $(SIL_CTL_SAN_DEPS) -lcmocka $(SIL_INIH_LIBS) $(SIL_MJ_LIBS) -lm -o $@

# The misbehaving controller of the lockstep tests.
SIL_FAULT_CTL := $(SIL_TEST_DIR)/fault-ctl
$(SIL_FAULT_CTL): tests/sil/fault_ctl.c $(SIL_MSG_OBJ) $(SIL_UTIL_OBJ) $(SIL_GEN_OBJS)
	@mkdir -p $(@D)
	$(Q)$(CC) $(SIL_CFLAGS) $^ $(SIL_LCM_LIBS) -lm -o $@

TEST_PROGRAMS += $(SIL_TEST_DIR)/test_scenario $(SIL_TEST_DIR)/test_sil_proto $(SIL_TEST_DIR)/test_push
ALL_TARGETS   += $(SIL_FAULT_CTL)
SIL_TEST_ENV  := SIL_BIN_DIR=$(CURDIR)/$(SIL_DIR) SIL_SCENE=$(CURDIR)/$(SIL_SCENE) \
                 SIL_FAULT_CTL=$(CURDIR)/$(SIL_FAULT_CTL) SIL_TEST_OUT=$(CURDIR)/$(SIL_TEST_DIR) \
                 PYTHON=$(PYTHON)
TEST_SCRIPTS  += "$(SIL_TEST_ENV) sh tests/sil/smoke.sh" \
                 "$(SIL_TEST_ENV) sh tests/sil/lockstep.sh" \
                 "$(SIL_TEST_ENV) sh tests/sil/nan.sh" \
                 "$(SIL_TEST_ENV) sh tests/sil/cli.sh" \
                 "$(SIL_TEST_ENV) sh tests/sil/unpriv.sh" \
                 "$(SIL_TEST_ENV) sh tests/sil/supervise.sh" \
                 "$(SIL_TEST_ENV) sh tests/sil/reject.sh" \
                 "$(SIL_TEST_ENV) sh tests/sil/paper_claims.sh" \
                 "$(SIL_TEST_ENV) sh tests/sil/faults.sh" \
                 "$(SIL_TEST_ENV) PIL_ELF=$(CURDIR)/$(PIL_ELF) QEMU=$(QEMU) sh tests/sil/pil.sh"
