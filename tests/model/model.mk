# Model tests (tests/model/): C programs linked with MuJoCo, the nao_sim wrapper and the
# sanitized firmware host library. The FK test needs firmware/kin.c (kinematics engineer);
# it is built and run as soon as that file exists.
MODEL_TEST_NAMES := test_model_static test_model_stand
ifneq ($(wildcard firmware/kin.c),)
MODEL_TEST_NAMES += test_model_fk test_model_single test_model_rigid test_model_plants test_model_reference
endif
MODEL_TESTS := $(addprefix $(BUILD)/tests/model/,$(MODEL_TEST_NAMES))

$(BUILD)/tests/model/test_model_%: tests/model/test_model_%.c tests/model/model_test.h \
    $(NAO_SIM_SAN_LIB) $(FW_HOST_SAN_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) -std=c99 -Wall -Wextra -Werror $(HOST_OPT) $(SAN) $(NAO_SIM_CFLAGS) -Itests/model \
	  $< $(NAO_SIM_SAN_LIB) $(FW_HOST_SAN_LIB) $(MUJOCO_LIBS) -o $@

TEST_PROGRAMS += $(MODEL_TESTS)

# `make model-push-probe`: how the baseline (servos holding the stance, no controller)
# treats pushes at the torso CoM, and its sensitivity to kp and to the torque limit.
MODEL_PUSH_PROBE := $(BUILD)/tests/model/push_probe
$(MODEL_PUSH_PROBE): tests/model/push_probe.c $(NAO_SIM_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) -std=c99 -Wall -Wextra -Werror $(HOST_OPT) $(NAO_SIM_CFLAGS) $< $(NAO_SIM_LIB) $(MUJOCO_LIBS) -o $@

.PHONY: model-push-probe
model-push-probe: deps $(MODEL_PUSH_PROBE) ## push the servo-held model without a controller (docs/model.md)
	$(Q)for f in 10 12 14 15; do $(MODEL_PUSH_PROBE) $(NAO_SIM_SCENE) $$f; done
	$(Q)for k in 0.5 2; do for f in 10 15; do $(MODEL_PUSH_PROBE) $(NAO_SIM_SCENE) $$f $$k; done; done
	$(Q)$(MODEL_PUSH_PROBE) $(NAO_SIM_SCENE) 15 1 stall
TEST_SCRIPTS += "sh tests/model/view.sh"
