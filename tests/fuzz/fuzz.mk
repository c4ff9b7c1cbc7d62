# libFuzzer targets (docs/sil.md "Fuzzing"), built with Debian's clang and
# -fsanitize=fuzzer,address,undefined into build/fuzz/.
#
#   make fuzz              run every target for FUZZ_SECONDS (default 60) each, starting from
#                          its saved corpus tests/fuzz/corpus/NAME/; new inputs are kept in
#                          build/fuzz/corpus/NAME/, crashes in build/fuzz/crash/NAME/
#   make fuzz FUZZ=NAME    only that target
#   make fuzz-corpus       merge build/fuzz/corpus/NAME/ into the saved corpus (minimised)
#   make test              replays every saved corpus once (tests/fuzz/replay.sh)
#
# A target is tests/fuzz/fuzz_NAME.c (LLVMFuzzerTestOneInput) plus one line below:
#   $(eval $(call FUZZ_TARGET,NAME,OTHER SOURCES,LIBRARIES))
# Sources are compiled once each with the fuzzing flags (build/fuzz/obj/); an optional
# libFuzzer dictionary tests/fuzz/NAME.dict is used by make fuzz.
##> FUZZ_SECONDS=N      with fuzz: seconds per target (default 60); FUZZ=NAME: one target
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_DIR     := $(BUILD)/fuzz
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_CFLAGS  := -std=c99 -g -O1 -D_POSIX_C_SOURCE=200809L -fsanitize=fuzzer-no-link $(FUZZ_SAN) \
                -Ifirmware $(SIL_INC) -Imodels $(SIL_LCM_CFLAGS)
FUZZ_NAMES   :=
FUZZ_FW      := $(FW_SRCS)

$(FUZZ_DIR)/obj/%.o: %.c $(SIL_GEN_STAMP)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  FUZZCC  $<")
	$(Q)$(FUZZ_CC) $(FUZZ_CFLAGS) -MMD -MP -c $< -o $@
-include $(shell find $(FUZZ_DIR)/obj -name '*.d' 2>/dev/null)

define FUZZ_TARGET
FUZZ_NAMES += $(1)
$(FUZZ_DIR)/fuzz_$(1): $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,tests/fuzz/fuzz_$(1).c $(2))
	@$$(if $(Q),echo "  FUZZLD  $$@")
	$(Q)$(FUZZ_CC) -fsanitize=fuzzer $(FUZZ_SAN) $$^ $(3) -o $$@
endef

# ---- the targets: one line each ------------------------------------------------------------
# (the two message fuzzers share the record walker tests/fuzz/msg_records.c)
$(eval $(call FUZZ_TARGET,scenario,$(SIL_SCENARIO_SRCS) sil/common/sil_util.c models/nao_sim.c $(FUZZ_FW),$(SIL_INIH_LIBS) $(SIL_MJ_LIBS) -lm))
$(eval $(call FUZZ_TARGET,ctl_step,$(FUZZ_FW),-lm))
$(eval $(call FUZZ_TARGET,ctl_msgs,tests/fuzz/msg_records.c sil/transport/sil_msg.c sil/nodes/ctl_adapter.c sil/common/sil_util.c $(SIL_GEN_SRCS) $(FUZZ_FW),$(SIL_LCM_LIBS) -lm))
$(eval $(call FUZZ_TARGET,sim_msgs,tests/fuzz/msg_records.c sil/transport/sil_msg.c $(SIL_GEN_SRCS),$(SIL_LCM_LIBS) -lm))
# the serial link of the PIL image (docs/pil.md): the wire decoder alone, and the target side
# with the whole controller behind it
$(eval $(call FUZZ_TARGET,wire,firmware/wire.c,-lm))
$(eval $(call FUZZ_TARGET,link,$(FUZZ_FW),-lm))
# ---------------------------------------------------------------------------------------------

FUZZ_BINS := $(FUZZ_NAMES:%=$(FUZZ_DIR)/fuzz_%)
FUZZ      ?= $(FUZZ_NAMES)
ALL_TARGETS  += $(FUZZ_BINS)
TEST_SCRIPTS += "sh tests/fuzz/replay.sh $(FUZZ_DIR) $(FUZZ_NAMES)"

.PHONY: fuzz fuzz-corpus
fuzz: deps $(FUZZ_BINS) ## run each libFuzzer target for FUZZ_SECONDS (default 60); FUZZ=NAME for one
	$(Q)for t in $(FUZZ); do \
	  mkdir -p $(FUZZ_DIR)/corpus/$$t $(FUZZ_DIR)/crash/$$t tests/fuzz/corpus/$$t; \
	  dict=; [ -f tests/fuzz/$$t.dict ] && dict=-dict=tests/fuzz/$$t.dict; \
	  echo "  FUZZ    $$t for $(FUZZ_SECONDS) s"; \
	  $(FUZZ_DIR)/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 $$dict \
	    -artifact_prefix=$(FUZZ_DIR)/crash/$$t/ $(FUZZ_DIR)/corpus/$$t tests/fuzz/corpus/$$t \
	    2>$(FUZZ_DIR)/$$t.log || { tail -40 $(FUZZ_DIR)/$$t.log; exit 1; }; \
	  grep -E "stat::number_of_executed_units|stat::new_units_added" $(FUZZ_DIR)/$$t.log | sed "s/^/  $$t: /"; \
	done

fuzz-corpus: deps $(FUZZ_BINS) ## merge the inputs make fuzz found into the saved corpus (tests/fuzz/corpus)
	$(Q)for t in $(FUZZ); do mkdir -p tests/fuzz/corpus/$$t $(FUZZ_DIR)/corpus/$$t; \
	  $(FUZZ_DIR)/fuzz_$$t -merge=1 tests/fuzz/corpus/$$t $(FUZZ_DIR)/corpus/$$t 2>/dev/null; \
	  echo "  $$t: $$(ls tests/fuzz/corpus/$$t | wc -l) inputs saved"; done
