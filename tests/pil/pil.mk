# tests/pil/pil.mk -- processor-in-the-loop on QEMU, included from the
# Makefile ('-include tests/pil/pil.mk'; it uses the Makefile's BUILD,
# PMOPT, LIBPMOPT, ALL_CFLAGS, LDLIBS, CROSS_CC, CROSS_FLAGS, CROSS_WARN).
#
#   make pil         the whole NEDC (120 000 samples + a 2 800-sample tail
#                    that visits all 14 modes) on the emulated Cortex-M4F,
#                    double build bit-exact against the host, float build's
#                    deviation, both closed loops; one verdict line at the end
#   make pil-build   the images, the generated headers and the host driver
#                    (make test depends on it; tests/system/test_pil.c runs a
#                    shortened version, or skips when qemu is missing)
#   make pil-bench   target figures for make bench: size, stack, instructions
#
# PIL_PARAMS picks the parameter set (default: the non-optimal set), e.g.
#   make pil PIL_PARAMS=build/run/picked_knee.ini
# The images: tests/pil/pil_startup.c (vector table, reset), pil_semihost.c
# (semihosting I/O), pil_target.c (the streaming loop), pil_link.ld (memory
# map of mps2-an386), controller/ pm_ctrl.c pm_modes.c pm_valid.c (the
# firmware core only, -DPM_FIRMWARE_ONLY) and the generated header; linked
# with newlib-nano (memcpy, memset) and libgcc (soft-float double).

PIL_DIR      ?= $(BUILD)/pil
PIL_PARAMS   ?= configs/nonoptimal.ini
PIL_CONFIG   ?= configs/reference.ini
PIL_QEMU     ?= $(shell command -v qemu-system-arm 2>/dev/null || echo /usr/bin/qemu-system-arm)
PIL_SHIFT    ?= 8
CROSS_SIZE   ?= arm-none-eabi-size
PIL_CORE_SRC := controller/pm_ctrl.c controller/pm_modes.c controller/pm_valid.c
PIL_TGT_SRC  := tests/pil/pil_startup.c tests/pil/pil_semihost.c tests/pil/pil_target.c
PIL_TGT_DEPS := $(PIL_TGT_SRC) tests/pil/pil_proto.h tests/pil/pil_semihost.h \
                tests/pil/pil_link.ld tests/pil/pil.mk $(PIL_CORE_SRC) $(wildcard controller/*.h)
# The firmware's flags: those of 'make cross', the core only, sections so
# that the linker drops what nothing calls, stack use per function.
PIL_TGT_CFLAGS = $(CROSS_FLAGS) $(CROSS_WARN) -DPM_FIRMWARE_ONLY -ffunction-sections \
                 -fdata-sections -Icontroller -Itests/pil -I$(PIL_DIR)
PIL_LDFLAGS    = --specs=nano.specs -nostartfiles -Wl,--gc-sections -T tests/pil/pil_link.ld

.PHONY: pil pil-build pil-bench

$(PIL_DIR)/pil_set.h: $(PIL_PARAMS) $(PMOPT)
	@mkdir -p $(@D)
	$(PMOPT) codegen $(PIL_PARAMS) --out $@ --symbol pil_set

$(PIL_DIR)/pil_set_f32.h: $(PIL_PARAMS) $(PMOPT)
	@mkdir -p $(@D)
	$(PMOPT) codegen $(PIL_PARAMS) --out $@ --symbol pil_set --real float

$(PIL_DIR)/pil_double.elf: $(PIL_TGT_DEPS) $(PIL_DIR)/pil_set.h | $(NEED_DEPS)
	$(CROSS_CC) $(PIL_TGT_CFLAGS) '-DPIL_PARAMS_HEADER="pil_set.h"' $(PIL_LDFLAGS) \
	  $(PIL_TGT_SRC) $(PIL_CORE_SRC) -o $@

$(PIL_DIR)/pil_float.elf: $(PIL_TGT_DEPS) $(PIL_DIR)/pil_set_f32.h | $(NEED_DEPS)
	$(CROSS_CC) $(PIL_TGT_CFLAGS) -DPM_REAL_FLOAT '-DPIL_PARAMS_HEADER="pil_set_f32.h"' \
	  $(PIL_LDFLAGS) $(PIL_TGT_SRC) $(PIL_CORE_SRC) -o $@

# The firmware core alone, for the size and stack figures (-fstack-usage
# writes one .su file per object next to it).
$(PIL_DIR)/core-%/stamp: $(PIL_CORE_SRC) $(wildcard controller/*.h) tests/pil/pil.mk | $(NEED_DEPS)
	@mkdir -p $(@D)
	@set -e; for f in $(PIL_CORE_SRC); do \
	  $(CROSS_CC) $(CROSS_FLAGS) $(CROSS_WARN) -DPM_FIRMWARE_ONLY $(if $(filter float,$*),-DPM_REAL_FLOAT) \
	    -fstack-usage -Icontroller -c $$f -o $(@D)/$$(basename $$f .c).o; done
	@touch $@

$(PIL_DIR)/pil_host: tests/pil/pil_host.c tests/pil/pil_proto.h $(LIBPMOPT) tests/pil/pil.mk
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -Itests/pil $< $(LIBPMOPT) $(LDLIBS) $(LDEXTRA) -o $@

pil-build: $(PIL_DIR)/pil_double.elf $(PIL_DIR)/pil_float.elf $(PIL_DIR)/pil_host \
           $(PIL_DIR)/core-double/stamp $(PIL_DIR)/core-float/stamp

# 'make test' builds what tests/system/test_pil.c runs.
test: pil-build

pil: all pil-build
	@test -x $(PIL_QEMU) || { echo "pil: $(PIL_QEMU) missing (make deps installs qemu-system-arm)"; exit 1; }
	$(PIL_DIR)/pil_host run $(PIL_CONFIG) $(PIL_PARAMS) --qemu $(PIL_QEMU) \
	  --double $(PIL_DIR)/pil_double.elf --float $(PIL_DIR)/pil_float.elf \
	  --work $(PIL_DIR)/run --samples 0 --closed-loop --icount-shift $(PIL_SHIFT)

# Target figures (make bench): code and data size of the firmware core,
# stack use per function (-fstack-usage) and measured on the target, and
# the instructions per pm_step call over the NEDC (a replay, no closed loop).
bench: pil-bench
pil-bench: pil-build
	@echo "== target (Cortex-M4F, arm-none-eabi-gcc -O2): firmware core, arm-none-eabi-size"
	@for b in double float; do echo "-- $$b build"; \
	  $(CROSS_SIZE) -t $(PIL_DIR)/core-$$b/*.o | sed 's#$(PIL_DIR)/core-[a-z]*/##'; done
	@echo "-- the generated parameter set (.rodata): $$($(CROSS_NM) -S -t d $(PIL_DIR)/pil_double.elf | \
	  awk '$$4 == "pil_set_params" { print $$2 + 0 " B double" }'), $$($(CROSS_NM) -S -t d \
	  $(PIL_DIR)/pil_float.elf | awk '$$4 == "pil_set_params" { print $$2 + 0 " B float" }')"
	@echo "== stack per function (-fstack-usage, bytes; libgcc's soft-float helpers not included)"
	@for b in double float; do echo "-- $$b build"; cat $(PIL_DIR)/core-$$b/*.su | \
	  sed 's#^.*/##' | awk '{ printf "   %-32s %5s %s\n", $$1, $$2, $$3 }'; done
	@if [ -x $(PIL_QEMU) ]; then \
	  echo "== on the target (QEMU mps2-an386, -icount shift=$(PIL_SHIFT)): NEDC replay"; \
	  $(PIL_DIR)/pil_host run $(PIL_CONFIG) $(PIL_PARAMS) --qemu $(PIL_QEMU) \
	    --double $(PIL_DIR)/pil_double.elf --float $(PIL_DIR)/pil_float.elf \
	    --work $(PIL_DIR)/bench --samples 0 --tail 0 --icount-shift $(PIL_SHIFT) | \
	    grep -E '^(pil: target|pil: float replay|insn_|float_insn|stack_|float_stack|pil: PASS|pil: FAIL)'; \
	else echo "== $(PIL_QEMU) missing: no instruction counts (make deps installs qemu-system-arm)"; fi
