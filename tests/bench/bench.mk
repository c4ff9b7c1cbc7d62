# make bench: cost of one controller tick (host ns, callgrind instructions) and the cross
# build's size. Not part of make test. See docs/firmware_build.md. Quick by default (the
# callgrind mean over the stream); BENCH_FULL=1: every tick's count (a minute or more).
BENCH_CTL     := $(BUILD)/bench/bench_ctl
BENCH_CTL_TXT := $(BUILD)/bench/bench_ctl.txt

$(BENCH_CTL): tests/bench/bench_ctl.c tests/bench/bench_stream.c $(FW_HOST_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $@")
	$(Q)$(CC) -std=c99 -O2 -g -Wall -Wextra -Werror -Wconversion -Wdouble-promotion $(FW_INC) -MMD -MP \
	  tests/bench/bench_ctl.c tests/bench/bench_stream.c $(FW_HOST_LIB) -lm -o $@

.PHONY: bench-ctl
bench-ctl: deps $(BENCH_CTL) $(ARM_ELF) ## (part of bench) controller tick cost: host ns, callgrind instructions (BENCH_FULL=1: of every tick), arm size
	$(Q)sh tests/bench/bench_ctl.sh $(BENCH_CTL) $(ARM_ELF) $(ARM_SIZE) $(BENCH_CTL_TXT) $(BENCH_MODE)

# The cross build on an emulated Cortex-M4F: same commands as the host build, and its
# Thumb-2 instruction count per tick. Also a test (about 2 s).
BENCH_ARM_DIR := $(BUILD)/bench/arm
.PHONY: bench-ctl-arm
bench-ctl-arm: deps $(QEMU_ELF) $(BENCH_CTL) ## (part of bench) the arm build on QEMU vs the host, instructions per tick
	$(Q)sh tests/bench/bench_ctl_arm.sh $(QEMU) $(QEMU_ELF) $(BENCH_CTL) $(BENCH_ARM_DIR)

BENCH_TARGETS += bench-ctl bench-ctl-arm
ALL_TARGETS   += $(QEMU_ELF) $(BENCH_CTL)
TEST_SCRIPTS  += "sh tests/bench/bench_ctl_arm.sh $(QEMU) $(QEMU_ELF) $(BENCH_CTL) $(BUILD)/tests/bench_arm"
-include $(BENCH_CTL).d

# make bench's two modes: the quick default and BENCH_FULL=1 (tests/bench/test_bench_modes.sh)
TEST_SCRIPTS += "MAKE=$(MAKE) sh tests/bench/test_bench_modes.sh"
