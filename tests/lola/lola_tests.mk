# The NAO V6 program and the tick as a build choice (docs/integration.md): unit tests of the
# ramps, watchdog and parameter file; the tick test at 10 ms and, through a build of the
# 12 ms tree (build/t12/), at LoLA's 12 ms; the packet decoder against packets built with
# python3-msgpack; the packet faults against the 12 ms program behind sil-lola --bench; and
# one byte-identity run (tests/sil/smoke.ini, sil-ctl against the program behind sil-lola, with
# malformed LCM messages to both at 0.5 s: each node rejects them, never acts on them).
LOLA_TEST_DIR := $(BUILD)/tests/lola
LOLA_TEST_CFLAGS := -std=gnu11 -Wall -Wextra -Werror $(HOST_OPT) $(FW_INC) -Ifirmware/platform/lola

$(LOLA_TEST_DIR)/test_lola_safety: tests/lola/test_lola_safety.c firmware/platform/lola/lola_safety.c \
    firmware/platform/lola/lola_config.c $(wildcard firmware/platform/lola/*.h) $(FW_HOST_SAN_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(LOLA_TEST_CFLAGS) $(SAN) tests/lola/test_lola_safety.c firmware/platform/lola/lola_safety.c \
	  firmware/platform/lola/lola_config.c $(FW_HOST_SAN_LIB) -lcmocka -lm -o $@

# the tick test: at 10 ms with the sanitized library; at 12 ms against build/t12/
$(BUILD)/tests/lola/test_tick: tests/lola/test_tick.c $(if $(filter 10000,$(CTL_TICK_US)),$(FW_HOST_SAN_LIB),$(FW_HOST_LIB))
	@mkdir -p $(@D)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(LOLA_TEST_CFLAGS) $(if $(filter 10000,$(CTL_TICK_US)),$(SAN)) $^ -lcmocka -lm -o $@

$(LOLA_TEST_DIR)/lola-decode: tests/lola/lola_decode.c firmware/platform/lola/lola_packet.c \
    $(wildcard firmware/platform/lola/*.h)
	@mkdir -p $(@D)
	$(Q)$(CC) $(LOLA_TEST_CFLAGS) $(SAN) tests/lola/lola_decode.c firmware/platform/lola/lola_packet.c \
	  $(LOLA_LIBS) -o $@

ifeq ($(CTL_TICK_US),10000)
# The 12 ms tree, built by a make of its own (one, so that its objects are made once).
LOLA_T12 := build/t12
LOLA_T12_TARGETS := $(LOLA_T12)/tests/lola/test_tick $(LOLA_T12)/lola/nao-cpg-lola $(LOLA_T12)/sil/sil-lola
.PHONY: lola-t12-build
lola-t12-build: ## (part of make test) the 12 ms tree's tick test, NAO V6 program and LoLA endpoint, in build/t12/
	$(Q)$(MAKE) --no-print-directory CTL_TICK_US=12000 $(LOLA_T12_TARGETS)
$(LOLA_T12_TARGETS): lola-t12-build ;

TEST_PROGRAMS += $(LOLA_TEST_DIR)/test_lola_safety $(BUILD)/tests/lola/test_tick $(LOLA_T12)/tests/lola/test_tick
TEST_SCRIPTS  += "$(PYTHON) tests/lola/packets.py $(LOLA_TEST_DIR)/lola-decode $(LOLA_TEST_DIR)/packets" \
                 "$(PYTHON) tests/lola/faults.py $(LOLA_T12)/sil/sil-lola $(LOLA_T12)/lola/nao-cpg-lola $(LOLA_TEST_DIR)/faults" \
                 "SIL_BIN_DIR=$(CURDIR)/$(SIL_DIR) SIL_SCENE=$(CURDIR)/$(SIL_SCENE) PYTHON=$(PYTHON) LOLA_SET=inject.garbage_s=0.5 sh sil/nodes/lola-check tests/sil/smoke.ini $(LOLA_TEST_DIR)/identity"
ALL_TARGETS   += $(LOLA_TEST_DIR)/lola-decode
test: $(LOLA_T12_TARGETS) $(LOLA_TEST_DIR)/lola-decode $(SIL_LOLA) $(LOLA_BIN)
endif
-include $(wildcard $(LOLA_TEST_DIR)/*.d)
