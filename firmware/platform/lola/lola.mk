# firmware/platform/lola/: the controller on a NAO V6 through LoLA (docs/integration.md).
#   build/lola/nao-cpg-lola     the robot program: x86-64 Linux, statically linked (one file
#                               to copy onto the robot); make CTL_TICK_US=12000 lola builds
#                               it at LoLA's 12 ms tick into build/t12/lola/
# The platform code uses msgpack-c (Debian libmsgpack-dev) and POSIX; the controller is the
# host library of the firmware (build/host/libfirmware.a), compiled with its strict flags.
LOLA_DIR    := $(BUILD)/lola
LOLA_BIN    := $(LOLA_DIR)/nao-cpg-lola
LOLA_SRCS   := firmware/platform/lola/lola_packet.c firmware/platform/lola/lola_safety.c \
               firmware/platform/lola/lola_config.c
LOLA_CFLAGS := -std=gnu11 -O2 -g -Wall -Wextra -Werror -Wshadow -Wconversion -Wdouble-promotion \
               -Wstrict-prototypes -Wmissing-prototypes $(FW_INC) -Ifirmware/platform/lola
LOLA_LIBS   := $(or $(shell pkg-config --libs msgpack 2>/dev/null),-lmsgpackc) -lpthread -lm
LOLA_OBJS   := $(patsubst firmware/platform/lola/%.c,$(LOLA_DIR)/obj/%.o,$(LOLA_SRCS))

$(LOLA_DIR)/obj/%.o: firmware/platform/lola/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(LOLA_CFLAGS) -MMD -MP -c $< -o $@

$(LOLA_BIN): $(LOLA_DIR)/obj/lola_main.o $(LOLA_OBJS) $(FW_HOST_LIB)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -static -o $@ $^ $(LOLA_LIBS)

ALL_TARGETS += $(LOLA_BIN)
-include $(wildcard $(LOLA_DIR)/obj/*.d)

.PHONY: lola
lola: deps $(LOLA_BIN) ## the NAO V6 program (LoLA): build/lola/nao-cpg-lola; CTL_TICK_US=12000 for LoLA's 12 ms: build/t12/lola/
	@echo "lola: $(LOLA_BIN) (tick $(CTL_TICK_US) us; static x86-64: copy it to the robot, docs/integration.md)"
