# The bench's LoLA endpoint (docs/integration.md "Tested in the bench"): sil-lola serves
# LoLA's socket and packets from the MuJoCo NAO to the robot program (build/lola/nao-cpg-lola).
#   make lola-sil     the paper's four runs at LoLA's 12 ms with the robot program in the loop,
#                     each byte-identical to sil-ctl's run at 12 ms: build/t12/lola-sil/summary.md
#   make lola-bench   (part of make bench) 10,000 packets of a standing robot: the program's
#                     time from packet received to answer sent (p50, p99, max)
SIL_LOLA := $(SIL_DIR)/sil-lola
$(SIL_OBJ)/lola_node.o: SIL_CFLAGS += -Ifirmware/platform/lola
$(SIL_OBJ)/lola_packet.o: firmware/platform/lola/lola_packet.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(LOLA_CFLAGS) -MMD -MP -c $< -o $@
$(SIL_LOLA): $(SIL_OBJ)/lola_node.o $(SIL_OBJ)/lola_packet.o $(SIL_OBJ)/ctl_adapter.o $(SIL_OBJ)/sil_msg.o \
    $(SIL_OBJ)/sil_util.o $(SIL_GEN_OBJS) $(SIL_CTL_DEPS)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) -o $@ $^ $(SIL_LCM_LIBS) $(LOLA_LIBS)
ALL_TARGETS += $(SIL_LOLA)
