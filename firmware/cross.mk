# Cross build of the firmware for a Cortex-M4F, its static checks and stack report.
# Included by firmware/firmware.mk. See docs/firmware_build.md.
#
#   make firmware         build/arm/firmware.elf, sizes, object check, stack report
#   make fw-objcheck      no heap / stdio / mutable data in any firmware object (host + arm)
#   make cppcheck         cppcheck over firmware/
#
# libopencm3 style: CROSS_PREFIX selects the toolchain, every tool is derived from it.
CROSS_PREFIX ?= arm-none-eabi-
ARM_CC      := $(CROSS_PREFIX)gcc
ARM_NM      := $(CROSS_PREFIX)nm
ARM_SIZE    := $(CROSS_PREFIX)size
ARM_OBJDUMP := $(CROSS_PREFIX)objdump
HOST_NM     ?= nm
CPPCHECK    ?= cppcheck

ARM_DIR   := $(BUILD)/arm
CHECK_DIR := $(BUILD)/check
ARM_ARCH  := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
# -fno-math-errno: the firmware never reads errno, so sqrtf becomes one vsqrt.f32.
ARM_CFLAGS := $(FW_WARN) $(ARM_ARCH) -Os -g -ffunction-sections -fdata-sections \
              -fno-common -fno-math-errno -fstack-usage -fcallgraph-info=su
ARM_DEFS    :=
# The stack report: one tick, and the whole chain from reset.
STACK_ROOT  := ctl_step

PLAT_SRCS     := $(wildcard firmware/platform/*.c)
PLAT_HDRS     := $(wildcard firmware/platform/*.h)
FW_ARM_OBJS   := $(patsubst firmware/%.c,$(ARM_DIR)/firmware/%.o,$(FW_SRCS))
PLAT_ARM_OBJS := $(patsubst firmware/platform/%.c,$(ARM_DIR)/platform/%.o,$(PLAT_SRCS))
ARM_LDSCRIPT  := firmware/platform/cm4f.ld
ARM_ELF       := $(ARM_DIR)/firmware.elf
ARM_MAP       := $(ARM_DIR)/firmware.map
STACK_REPORT  := $(ARM_DIR)/stack_report.txt
FW_TOOLS      := firmware/platform/tools
OBJCHECK_OK   := $(CHECK_DIR)/fw-objcheck.ok
CPPCHECK_OK   := $(CHECK_DIR)/cppcheck.ok

# Rebuild every arm object when the flags change.
ARM_FLAGS_FILE := $(ARM_DIR)/.flags
ARM_FLAGS_SIG  := $(ARM_CC) $(ARM_CFLAGS) $(ARM_DEFS)
$(ARM_FLAGS_FILE): fw-cross-force
	@mkdir -p $(@D)
	@echo '$(ARM_FLAGS_SIG)' | cmp -s - $@ || echo '$(ARM_FLAGS_SIG)' > $@

$(ARM_DIR)/firmware/%.o: firmware/%.c $(ARM_FLAGS_FILE)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  ARM-CC  $<")
	$(Q)$(ARM_CC) $(ARM_CFLAGS) $(ARM_DEFS) $(FW_INC) -MMD -MP -c $< -o $@

$(ARM_DIR)/platform/%.o: firmware/platform/%.c $(ARM_FLAGS_FILE)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  ARM-CC  $<")
	$(Q)$(ARM_CC) $(ARM_CFLAGS) $(ARM_DEFS) $(FW_INC) -Ifirmware/platform -MMD -MP -c $< -o $@

# newlib-nano for libm only: the image must not define any heap or stdio function
# (checked below with fw_objcheck.sh --linked).
$(ARM_ELF): $(FW_ARM_OBJS) $(PLAT_ARM_OBJS) $(ARM_LDSCRIPT)
	@$(if $(Q),echo "  ARM-LD  $@")
	$(Q)$(ARM_CC) $(ARM_ARCH) -T$(ARM_LDSCRIPT) -nostartfiles --specs=nano.specs \
	  -Wl,--gc-sections -Wl,--fatal-warnings -Wl,-Map=$(ARM_MAP) \
	  $(PLAT_ARM_OBJS) $(FW_ARM_OBJS) -lm -o $@

# Worst-case stack of one tick, from the .ci/.su files of the arm objects and, for library
# functions, the ELF's prologues.
$(STACK_REPORT): $(ARM_ELF) $(FW_TOOLS)/stack_depth.py
	$(Q)$(PYTHON) $(FW_TOOLS)/stack_depth.py --root $(STACK_ROOT) --root Reset_Handler \
	  --elf $(ARM_ELF) --objdump $(ARM_OBJDUMP) --out $@ \
	  $(FW_ARM_OBJS:.o=.ci) $(PLAT_ARM_OBJS:.o=.ci) > /dev/null

# Allocation / stdio / mutable-data check of every firmware object, host and arm.
$(OBJCHECK_OK): $(FW_HOST_OBJS) $(FW_ARM_OBJS) $(FW_TOOLS)/fw_objcheck.sh
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CHECK   firmware objects (heap, stdio, mutable data)")
	$(Q)sh $(FW_TOOLS)/fw_objcheck.sh --nm $(HOST_NM) $(FW_HOST_OBJS) \
	  --nm $(ARM_NM) $(FW_ARM_OBJS)
	$(Q)touch $@

# cppcheck over firmware/ (modules and platform). Inline suppressions only, each with a
# comment saying why; --cppcheck-build-dir keeps re-runs incremental.
CPPCHECK_FLAGS := --enable=warning,style,performance,portability --std=c99 \
  --error-exitcode=1 --inline-suppr --quiet -Ifirmware -Ifirmware/platform \
  -Ifirmware/platform/stm32f405 -Itests/bench \
  --cppcheck-build-dir=$(CHECK_DIR)/cppcheck-cache
# Also the code that runs on the emulated target (qemu_main.c, the bench stream).
CPPCHECK_EXTRA := $(wildcard firmware/platform/qemu/*.c) tests/bench/bench_stream.c tests/bench/bench_stream.h
$(CPPCHECK_OK): $(FW_SRCS) $(FW_HDRS) $(PLAT_SRCS) $(PLAT_HDRS) $(CPPCHECK_EXTRA) \
    $(wildcard firmware/platform/stm32f405/*.[ch]) $(wildcard firmware/platform/lola/*.[ch])
	@mkdir -p $(CHECK_DIR)/cppcheck-cache
	@$(if $(Q),echo "  CPPCHK  firmware/")
	$(Q)$(CPPCHECK) $(CPPCHECK_FLAGS) firmware/ tests/bench/bench_stream.c
	$(Q)touch $@

# Emulated run: the same arm firmware objects, driven by the bench stream on QEMU's
# netduinoplus2 (Cortex-M4F), compared with the host build (tests/bench/bench_ctl_arm.sh,
# run by make test and make bench). Test scaffolding only: not part of firmware.elf.
QEMU      ?= qemu-system-arm
QEMU_DIR  := $(ARM_DIR)/qemu
QEMU_ELF  := $(QEMU_DIR)/firmware-qemu.elf
QEMU_OBJS := $(QEMU_DIR)/qemu_main.o $(QEMU_DIR)/bench_stream.o

$(QEMU_DIR)/%.o: firmware/platform/qemu/%.c $(ARM_FLAGS_FILE)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  ARM-CC  $<")
	$(Q)$(ARM_CC) $(ARM_CFLAGS) $(FW_INC) -Ifirmware/platform -Itests/bench -MMD -MP -c $< -o $@

$(QEMU_DIR)/%.o: tests/bench/%.c $(ARM_FLAGS_FILE)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  ARM-CC  $<")
	$(Q)$(ARM_CC) $(ARM_CFLAGS) $(FW_INC) -Itests/bench -MMD -MP -c $< -o $@

$(QEMU_ELF): $(QEMU_OBJS) $(FW_ARM_OBJS) $(ARM_DIR)/platform/startup.o $(ARM_LDSCRIPT)
	@$(if $(Q),echo "  ARM-LD  $@")
	$(Q)$(ARM_CC) $(ARM_ARCH) -T$(ARM_LDSCRIPT) -nostartfiles --specs=nano.specs \
	  -Wl,--gc-sections -Wl,--fatal-warnings -Wl,-Map=$(QEMU_DIR)/firmware-qemu.map \
	  $(ARM_DIR)/platform/startup.o $(QEMU_OBJS) $(FW_ARM_OBJS) -lm -o $@

# Processor-in-the-loop image (docs/pil.md): the firmware modules, the serial link
# (firmware/link.c, firmware/wire.c) and the STM32F405 USART1 driver, run by sil-pil under
# QEMU's netduinoplus2 with serial0 on the bridge's socket. The image has no semihosting:
# the same binary would run on a board (after its clock set-up, see docs/pil.md).
PIL_ARM_DIR  := $(ARM_DIR)/pil
PIL_ELF      := $(PIL_ARM_DIR)/firmware-pil.elf
PIL_PLAT_SRCS := $(wildcard firmware/platform/stm32f405/*.c)
PIL_PLAT_OBJS := $(patsubst firmware/platform/stm32f405/%.c,$(PIL_ARM_DIR)/%.o,$(PIL_PLAT_SRCS))

$(PIL_ARM_DIR)/%.o: firmware/platform/stm32f405/%.c $(ARM_FLAGS_FILE)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  ARM-CC  $<")
	$(Q)$(ARM_CC) $(ARM_CFLAGS) $(FW_INC) -Ifirmware/platform -Ifirmware/platform/stm32f405 \
	  -MMD -MP -c $< -o $@

$(PIL_ELF): $(PIL_PLAT_OBJS) $(FW_ARM_OBJS) $(ARM_DIR)/platform/startup.o $(ARM_LDSCRIPT)
	@$(if $(Q),echo "  ARM-LD  $@")
	$(Q)$(ARM_CC) $(ARM_ARCH) -T$(ARM_LDSCRIPT) -nostartfiles --specs=nano.specs \
	  -Wl,--gc-sections -Wl,--fatal-warnings -Wl,-Map=$(PIL_ARM_DIR)/firmware-pil.map \
	  $(ARM_DIR)/platform/startup.o $(PIL_PLAT_OBJS) $(FW_ARM_OBJS) -lm -o $@
	$(Q)sh $(FW_TOOLS)/fw_objcheck.sh --linked --nm $(ARM_NM) $@ > /dev/null

# Worst-case stack of the PIL image: a received byte through to ctl_step, and the ISR.
PIL_STACK_REPORT := $(PIL_ARM_DIR)/stack_report.txt
$(PIL_STACK_REPORT): $(PIL_ELF) $(FW_TOOLS)/stack_depth.py
	$(Q)$(PYTHON) $(FW_TOOLS)/stack_depth.py --root link_rx_byte --root USART1_IRQHandler \
	  --root Reset_Handler --elf $(PIL_ELF) --objdump $(ARM_OBJDUMP) --out $@ \
	  $(FW_ARM_OBJS:.o=.ci) $(PIL_PLAT_OBJS:.o=.ci) $(ARM_DIR)/platform/startup.ci > /dev/null

.PHONY: firmware fw-objcheck cppcheck fw-cross-force
fw-cross-force:

fw-objcheck: deps $(OBJCHECK_OK) ## no heap, stdio or mutable data in any firmware object (host and arm)
cppcheck: deps $(CPPCHECK_OK) ## cppcheck over firmware/

firmware: deps $(ARM_ELF) $(OBJCHECK_OK) $(STACK_REPORT) ## cross-compile for a Cortex-M4F: build/arm/firmware.elf, sizes, checks, stack report
	@echo "firmware: $(ARM_ELF) (Cortex-M4F, bare-metal main running ctl_step at 100 Hz)"
	$(Q)$(ARM_SIZE) $(ARM_ELF)
	$(Q)sh $(FW_TOOLS)/fw_objcheck.sh --linked --nm $(ARM_NM) $(ARM_ELF)
	@echo "firmware: no heap, stdio or mutable data in the firmware objects (host and arm)"
	@cat $(STACK_REPORT)

CHECK_TARGETS += $(OBJCHECK_OK) $(CPPCHECK_OK)

# The sizes and stack figures docs/firmware_build.md quotes are written there by
# `make docs-numbers`; make test checks they match the build (docs_numbers.py --check).
DOCS_NUMBERS = $(PYTHON) $(FW_TOOLS)/docs_numbers.py --elf $(ARM_ELF) --map $(ARM_MAP) \
  --stack-report $(STACK_REPORT) --size $(ARM_SIZE) docs/firmware_build.md
.PHONY: docs-numbers
docs-numbers: deps $(ARM_ELF) $(STACK_REPORT) ## rewrite the generated numbers in docs/ (firmware_build.md sizes, stack)
	$(Q)$(DOCS_NUMBERS)
ALL_TARGETS  += $(ARM_ELF) $(STACK_REPORT)
TEST_SCRIPTS += "$(DOCS_NUMBERS) --check"
TEST_SCRIPTS  += $(FW_TOOLS)/test_fw_checks.sh

-include $(FW_ARM_OBJS:.o=.d) $(PLAT_ARM_OBJS:.o=.d) $(QEMU_OBJS:.o=.d) $(PIL_PLAT_OBJS:.o=.d)
