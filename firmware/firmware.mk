# Firmware sources: every firmware/*.c is a module (platform mains live in firmware/platform/).
FW_SRCS    := $(wildcard firmware/*.c)
FW_HDRS    := $(wildcard firmware/*.h)
# Host library of the firmware, with sanitizers (tests) and without (tools, SIL, bench).
FW_HOST_SAN_OBJS := $(patsubst firmware/%.c,$(BUILD)/host-san/firmware/%.o,$(FW_SRCS))
FW_HOST_OBJS     := $(patsubst firmware/%.c,$(BUILD)/host/firmware/%.o,$(FW_SRCS))
FW_HOST_SAN_LIB  := $(BUILD)/host-san/libfirmware.a
FW_HOST_LIB      := $(BUILD)/host/libfirmware.a

$(BUILD)/host-san/firmware/%.o: firmware/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC(san) $<")
	$(Q)$(CC) $(FW_WARN) $(HOST_OPT) $(SAN) $(FW_INC) -MMD -MP -c $< -o $@

$(BUILD)/host/firmware/%.o: firmware/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(FW_WARN) -O2 -g $(FW_INC) -MMD -MP -c $< -o $@

$(FW_HOST_SAN_LIB): $(FW_HOST_SAN_OBJS)
	$(Q)rm -f $@ && ar rcs $@ $^

$(FW_HOST_LIB): $(FW_HOST_OBJS)
	$(Q)rm -f $@ && ar rcs $@ $^

ALL_TARGETS += $(FW_HOST_LIB) $(FW_HOST_SAN_LIB)

-include $(FW_HOST_SAN_OBJS:.o=.d) $(FW_HOST_OBJS:.o=.d)

# Cross build, allocation check, stack report, cppcheck: firmware/cross.mk.
-include firmware/cross.mk
-include firmware/platform/lola/lola.mk
