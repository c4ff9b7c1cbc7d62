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

# ---- make lola-sil, lola-bench, tick-claims: at LoLA's tick, in its own build tree ---------------
LOLA_SIL_TICK_US := 12000
LOLA_SIL_RUN_ENV := SIL_BIN_DIR=$(CURDIR)/$(SIL_DIR) SIL_SCENE=$(CURDIR)/$(SIL_SCENE) PYTHON=$(PYTHON) \
                    LOLA_PROGRAM=$(CURDIR)/$(LOLA_BIN)
.PHONY: lola-sil lola-bench tick-claims
ifeq ($(CTL_TICK_US),$(LOLA_SIL_TICK_US))
lola-sil: deps $(SIL_BINS) $(SIL_LOLA) $(LOLA_BIN) ## the paper's four runs at 12 ms with the NAO V6 program in the loop, each byte-identical to sil-ctl: build/t12/lola-sil/summary.md
	$(Q)mkdir -p $(BUILD)/lola-sil
	$(Q)rc=0; for r in $(SIL_PAPER_RUNS); do \
	  $(LOLA_SIL_RUN_ENV) sh sil/lola-check sil/scenarios/$$r.ini $(BUILD)/lola-sil/$$r || rc=1; done; \
	  $(PYTHON) sil/lola_summary.py $(BUILD)/lola-sil $(SIL_PAPER_RUNS) || rc=1; exit $$rc

lola-bench: deps $(SIL_LOLA) $(LOLA_BIN) ## (part of bench) the NAO V6 program's time from packet received to answer sent, 10,000 packets at 12 ms
	$(Q)mkdir -p $(BUILD)/lola-bench
	$(Q)$(SIL_LOLA) --quiet --program $(LOLA_BIN) --bench 10000 --report $(BUILD)/lola-bench/lola.json
	@$(PYTHON) -c 'import json,os,sys; r=json.load(open(sys.argv[1])); l=r["latency_us"]; \
	  print("lola-bench: %d packets at %d us: received -> answered p50 %.1f us, p99 %.1f us, max %.1f us (%.1f %% of the tick); load average %.2f over 1 min on %d cores" \
	  % (l["n"], r["tick_us"], l["p50"], l["p99"], l["max"], 100 * l["max"] / r["tick_us"], os.getloadavg()[0], os.cpu_count()))' $(BUILD)/lola-bench/lola.json
else
lola-sil:
	$(Q)$(MAKE) --no-print-directory CTL_TICK_US=$(LOLA_SIL_TICK_US) lola-sil
lola-bench:
	$(Q)$(MAKE) --no-print-directory CTL_TICK_US=$(LOLA_SIL_TICK_US) lola-bench
endif
BENCH_TARGETS += lola-bench

ifeq ($(CTL_TICK_US),10000)
tick-claims: deps ## the paper's claims at 10 ms and at 12 ms side by side (make sil-runs at both): build/t12/tick_claims.md
	$(Q)$(MAKE) --no-print-directory sil-runs
	$(Q)$(MAKE) --no-print-directory CTL_TICK_US=12000 sil-runs
	$(Q)$(PYTHON) sil/tools/tick_claims.py $(SIL_DIR) build/t12/sil build/t12/tick_claims.md
endif
