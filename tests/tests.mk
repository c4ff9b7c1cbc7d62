# CMocka unit tests: tests/<module>/test_*.c, each one program linked with the
# sanitized host build of the firmware. Add a directory, it is picked up.
UNIT_TEST_SRCS := $(wildcard tests/firmware/test_*.c)
UNIT_TESTS     := $(patsubst tests/firmware/%.c,$(BUILD)/tests/%,$(UNIT_TEST_SRCS))

$(BUILD)/tests/test_%: tests/firmware/test_%.c $(FW_HOST_SAN_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) -std=c99 -Wall -Wextra -Werror $(HOST_OPT) $(SAN) $(FW_INC) -Itests/firmware -MMD -MP \
	  $< $(FW_HOST_SAN_LIB) -lcmocka -lm -o $@

TEST_PROGRAMS += $(UNIT_TESTS)
-include $(UNIT_TESTS:=.d)

# Other test suites contribute their own fragments.
-include tests/kin_eigen/kin_eigen.mk
-include tests/model/model.mk
-include tests/sil/sil_tests.mk
-include tests/host_tools/host_tools_tests.mk
-include tests/bench/bench.mk
-include tests/docs/docs.mk
-include tests/fuzz/fuzz.mk
-include tests/lola/lola_tests.mk

# The structure the code keeps (docs/architecture.md "The tree"): short C functions, short
# files in sil/, no sys.path edits (tests/structure/check_structure.py; under a second).
TEST_SCRIPTS += "$(PYTHON) tests/structure/check_structure.py"
