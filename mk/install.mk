# `make install PREFIX=/usr/local` (docs/integration.md): the host build of the firmware as
# $(PREFIX)/lib/libnao-cpg.a (= build/host/libfirmware.a), its headers in
# $(PREFIX)/include/nao-cpg/ and $(PREFIX)/lib/pkgconfig/nao-cpg.pc. DESTDIR is honoured.
# (The cross toolchain is CROSS_PREFIX, firmware/cross.mk.)
# PREFIX is made absolute, since nao-cpg.pc records it: `~` and `~/...` (which /bin/sh hands
# to make unexpanded after `PREFIX=`) are $(HOME), a relative PREFIX is taken from where make
# runs; `~user/...`, an empty PREFIX and one with blanks are refused.
PREFIX          ?= /usr/local
NAO_CPG_VERSION := 0.1.0
INSTALL_HDRS    := $(FW_HDRS)
INSTALL_PREFIX_BAD := $(strip $(if $(strip $(PREFIX)),,PREFIX is empty) \
  $(if $(word 2,$(PREFIX)),PREFIX '$(PREFIX)' holds a blank) \
  $(if $(filter ~%,$(filter-out ~ ~/%,$(PREFIX))),PREFIX '$(PREFIX)': ~user is not expanded here; give the folder))
INSTALL_PREFIX  := $(abspath $(patsubst ~/%,$(HOME)/%,$(patsubst ~,$(HOME),$(strip $(PREFIX)))))

# $(call nao_cpg_install,ROOT,PREFIX): copy the library, headers and .pc (prefix=PREFIX) under ROOT.
define nao_cpg_install
	$(Q)mkdir -p $(1)/lib/pkgconfig $(1)/include/nao-cpg
	$(Q)install -m 644 $(FW_HOST_LIB) $(1)/lib/libnao-cpg.a
	$(Q)install -m 644 $(INSTALL_HDRS) $(1)/include/nao-cpg/
	$(Q)sed -e 's|@PREFIX@|$(2)|' -e 's|@VERSION@|$(NAO_CPG_VERSION)|' mk/nao-cpg.pc.in \
	  > $(1)/lib/pkgconfig/nao-cpg.pc.tmp && mv $(1)/lib/pkgconfig/nao-cpg.pc.tmp $(1)/lib/pkgconfig/nao-cpg.pc
endef

.PHONY: install
install: $(FW_HOST_LIB) ## install libnao-cpg.a, headers, nao-cpg.pc under PREFIX (/usr/local)
	@$(if $(INSTALL_PREFIX_BAD),echo "make install: $(INSTALL_PREFIX_BAD)" >&2; exit 2,:)
	$(call nao_cpg_install,$(DESTDIR)$(INSTALL_PREFIX),$(INSTALL_PREFIX))
	@echo "  installed $(DESTDIR)$(INSTALL_PREFIX)/lib/libnao-cpg.a, include/nao-cpg/, lib/pkgconfig/nao-cpg.pc"
