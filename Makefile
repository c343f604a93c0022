# pmopt -- build, test, bench, run.  Objects under $(BUILD); nothing is built
# into the source tree.  The targets that run something (test, run, bench,
# ...: RUN_GOALS below) first run 'deps', scripts/install-deps.sh, which
# installs the Debian packages that are missing (apt-get update first) and
# does nothing when all are present; every compile of such a make waits for
# it.  A plain build ('make', 'make all') never calls apt or dpkg.

CC      ?= cc
BUILD   ?= build
CFLAGS  ?= -O2 -g
LDEXTRA ?=
WARN    := -Wall -Wextra -Werror -pedantic -Wshadow -Wstrict-prototypes \
           -Wmissing-prototypes -Wwrite-strings -Wvla -Wundef
# One include path per layer, so that an include against the direction of
# the dependencies (cli -> campaign -> {baselines, nsga2, emulate, plant,
# controller, codegen} -> common; emulate -> {plant, controller}) does not
# compile; 'make layers' proves it.  campaign/ is split into rooms by kind,
# each a layer of its own, bottom to top: config/ (the configuration and its
# overrides) -> runfiles/ (the run directory's file formats) -> sim/ (the
# closed loop, the campaign problem, the front's account) -> report/ (the
# reports and plots, and the results they read) -> workflows/ (the
# commands' work); a room sees the rooms below it.  A layer's variable is
# INC_ and its folder with '/' as '_'.
INC_common     := -Icommon
INC_controller := -Icontroller
INC_plant      := -Icommon -Iplant
INC_nsga2      := -Icommon -Insga2
# fmu/: the FMI wrapper compiled into the FMUs that 'pmopt fmu' writes (not
# linked into pmopt); codegen/ reads its variable list (pmfmu_vars.h)
INC_fmu        := -Icontroller -Ifmu
INC_codegen    := -Icommon -Icontroller -Ifmu -Icodegen
INC_baselines  := -Icommon -Iplant -Ibaselines
INC_emulate    := -Icommon -Icontroller -Iplant -Iemulate
INC_campaign_below     := -Icommon -Icontroller -Iplant -Insga2 -Icodegen -Ibaselines -Iemulate
INC_campaign_config    := $(INC_campaign_below) -Icampaign/config
INC_campaign_runfiles  := $(INC_campaign_config) -Icampaign/runfiles
INC_campaign_sim       := $(INC_campaign_runfiles) -Icampaign/sim
INC_campaign_report    := $(INC_campaign_sim) -Icampaign/report
INC_campaign_workflows := $(INC_campaign_report) -Icampaign/workflows
# what a layer above campaign/ sees of it: every room
INC_campaign   := $(INC_campaign_workflows)
INC_cli        := $(INC_campaign) -Icli
# mpi/ (pmopt-mpi only, 'make mpi'): the campaign's evaluations over MPI ranks
INC_mpi        := $(INC_campaign) -Impi
CAMPAIGN_ROOMS := config runfiles sim report workflows
LAYERS         := common controller fmu plant nsga2 codegen baselines emulate \
                  $(addprefix campaign/,$(CAMPAIGN_ROOMS)) cli mpi
layer_var = INC_$(subst /,_,$(1))
# tests and benchmarks see every layer
INCS    := $(INC_cli)
LAYER_INC = $(INC_cli)
$(foreach l,$(LAYERS),$(eval $(BUILD)/obj/$(l)/%.o: LAYER_INC = $($(call layer_var,$(l)))))
$(BUILD)/obj/tests/%.o: LAYER_INC = $(INC_cli) -Itests
$(BUILD)/obj/bench/%.o: LAYER_INC = $(INC_cli) -Itests
ALL_CFLAGS  = -std=c11 $(WARN) $(CFLAGS) -fopenmp $(LAYER_INC) -MMD -MP
CTRL_CFLAGS = -std=c99 $(WARN) $(CFLAGS) $(INC_controller) -MMD -MP
SUNLIBS := -lsundials_cvode -lsundials_nvecserial -lsundials_sunmatrixdense \
           -lsundials_sunlinsoldense
LDLIBS  := $(SUNLIBS) -linih -lzip -lmatio -fopenmp -lm

# The Debian packages are listed in scripts/install-deps.sh (groups base,
# mpi, fuzz, valgrind).
DEPS_STAMP ?= build/.deps-ok
RUN_GOALS  := deps test test-loaded run durability patterns bench asan cross layers valgrind \
              mpi pil pil-build pil-bench fuzz fuzz-smoke fuzz-build fuzz-deps memcheck
# Order-only prerequisite of every compile when a goal runs something: the
# packages are in place before the first compiler starts, at any -j.
NEED_DEPS  := $(if $(filter $(RUN_GOALS),$(MAKECMDGOALS)),$(DEPS_STAMP))

COMMON_SRC := $(wildcard common/*.c)
PLANT_SRC  := $(wildcard plant/*.c)
CTRL_SRC   := $(wildcard controller/*.c)
# The firmware links the core only; pm_meta.c is host metadata (pm.h).
CTRL_META_SRC := controller/pm_meta.c
CTRL_CORE_SRC := $(filter-out $(CTRL_META_SRC),$(CTRL_SRC))
NSGA2_SRC  := $(wildcard nsga2/*.c)
CG_SRC     := $(wildcard codegen/*.c)
BASE_SRC   := $(wildcard baselines/*.c)
EMU_SRC    := $(wildcard emulate/*.c)
CAMP_SRC   := $(wildcard $(addsuffix /*.c,$(addprefix campaign/,$(CAMPAIGN_ROOMS))))
# The sources an FMU is compiled from, embedded in pmopt ('pmopt fmu'):
# the controller's firmware core and headers and the FMI wrapper of fmu/.
FMU_SRC    := $(wildcard fmu/*.c fmu/*.h)
# the closed-loop FMU's plant: the fast plant, the vehicle and what they call
FMU_PLANT  := $(addprefix plant/,plant_fast.c plant_params.c battery.c supercap.c fuelcell.c \
                dcdc.c rc_branch.c vehicle.c cycle.c plant_fast.h plant_params.h battery.h \
                supercap.h fuelcell.h dcdc.h rc_branch.h vehicle.h cycle.h) \
              $(addprefix common/,lut.c pmo_status.c pmo_io.c pmo_util.c lut.h pmo_status.h \
                pmo_io.h pmo_util.h cfg.h units.h)
FMU_EMBED  := $(CTRL_CORE_SRC) $(wildcard controller/*.h) $(FMU_SRC) $(FMU_PLANT)
FMU_GEN    := $(BUILD)/gen/fmu_sources.c
CLI_SRC    := $(filter-out cli/main.c cli/main_mpi.c,$(wildcard cli/*.c))
TEST_SRC   := $(wildcard tests/unit/test_*.c tests/system/test_*.c)
BENCH_SRC  := $(wildcard bench/bench_*.c)

obj = $(patsubst %.c,$(BUILD)/obj/%.o,$(1))
LIB_OBJS  := $(call obj,$(COMMON_SRC) $(PLANT_SRC) $(NSGA2_SRC) $(CG_SRC) $(BASE_SRC) \
                        $(EMU_SRC) $(CAMP_SRC) $(CLI_SRC)) $(BUILD)/obj/gen/fmu_sources.o
CTRL_OBJS := $(call obj,$(CTRL_SRC))
LIBPMOPT  := $(BUILD)/libpmopt.a
TESTS     := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
BENCHES   := $(patsubst bench/%.c,$(BUILD)/bench/%,$(BENCH_SRC))
PMOPT     := $(BUILD)/pmopt

.SECONDARY:
.PHONY: durability test-loaded all deps test bench run asan valgrind clean cross layers patterns golden

all: $(PMOPT) $(TESTS) $(BENCHES)

# Installs only what is missing; the stamp makes the check free afterwards
# (and is redone when the script, and so possibly its lists, changes).
deps: $(DEPS_STAMP)
$(DEPS_STAMP): scripts/install-deps.sh
	@sh scripts/install-deps.sh base
	@mkdir -p $(@D) && touch $@

$(BUILD)/obj/controller/%.o: controller/%.c Makefile | $(NEED_DEPS)
	@mkdir -p $(@D)
	$(CC) $(CTRL_CFLAGS) -c $< -o $@

$(BUILD)/obj/%.o: %.c Makefile | $(NEED_DEPS)
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

$(FMU_GEN): $(FMU_EMBED) scripts/embed.sh Makefile
	@mkdir -p $(@D)
	sh scripts/embed.sh $@ $(FMU_EMBED)

$(BUILD)/obj/gen/fmu_sources.o: $(FMU_GEN) Makefile | $(NEED_DEPS)
	@mkdir -p $(@D)
	$(CC) -std=c11 $(WARN) $(CFLAGS) $(INC_campaign) -MMD -MP -c $< -o $@

$(LIBPMOPT): $(LIB_OBJS) $(CTRL_OBJS)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(PMOPT): $(call obj,cli/main.c) $(LIBPMOPT)
	$(CC) $(CFLAGS) -fopenmp $< $(LIBPMOPT) $(LDLIBS) $(LDEXTRA) -o $@

$(BUILD)/tests/%: $(call obj,tests/%.c) $(LIBPMOPT)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -fopenmp $< $(LIBPMOPT) $(LDLIBS) -lcmocka $(LDEXTRA) -o $@

$(BUILD)/bench/%: $(call obj,bench/%.c) $(LIBPMOPT)
	@mkdir -p $(@D)
	$(CC) $(CFLAGS) -fopenmp $< $(LIBPMOPT) $(LDLIBS) $(LDEXTRA) -o $@

# The FMI project's reference simulator, the independent client of
# tests/system/test_fmu.c: built from the shared third-party folder beside the
# repository (its Debian build dependencies are in DEB_PKGS).
FMUSIM_DIR ?= ../shared/third_party
FMUSIM     := $(BUILD)/fmusim/fmusim
$(FMUSIM): | $(DEPS_STAMP)
	@[ -f $(FMUSIM_DIR)/build-fmusim.sh ] || { echo "fmusim: no $(FMUSIM_DIR)/build-fmusim.sh (expected the shared third-party tools beside the repository; FMUSIM_DIR=DIR names another place)"; exit 1; }
	@bash $(FMUSIM_DIR)/build-fmusim.sh $(abspath $(@D)) > /dev/null && echo "fmusim: built $@"

# Every test executable runs from the repository root with PMOPT pointing at
# the program; a failing test stops the run with a non-zero status.
# The fuzz targets' smoke run (a few seconds each, tests/fuzz/fuzz.mk) is part
# of 'make test'; 'make asan' runs the suite again without it (the fuzzers
# are built with the sanitizers already).
FUZZ_SMOKE ?= fuzz-smoke
test: deps all cross layers $(FUZZ_SMOKE) $(FMUSIM)
	@if command -v $(MPICC) >/dev/null 2>&1; then $(MAKE) --no-print-directory mpi || exit 1; fi
	@pass=0; fail=0; failed=""; for t in $(TESTS); do \
	  echo "== $$t"; \
	  if PMOPT=$(abspath $(PMOPT)) PMOPT_MPI=$(abspath $(PMOPT_MPI)) FMUSIM=$(abspath $(FMUSIM)) BUILD=$(BUILD) PMOPT_CFLAGS="$(CFLAGS)" $$t; then pass=$$((pass+1)); \
	  else fail=$$((fail+1)); failed="$$failed $$t"; fi; \
	done; \
	[ -z "$$failed" ] || echo "failed test programs:$$failed"; \
	echo "tests: $$pass passed, $$fail failed"; [ $$fail -eq 0 ]

# pmopt-mpi: pmopt on the ranks of an MPI job (README "On a cluster"), built
# with mpicc from the same library plus mpi/ and cli/main_mpi.c; the plain
# build above never sees MPI.  Installs OpenMPI when mpicc is missing (it
# normally comes with libsundials-dev; install-deps.sh's group mpi).  'make
# test' builds it and runs tests/system/test_mpi.c on it when mpicc is
# present.
MPICC        ?= mpicc
MPI_STAMP    := build/.deps-mpi-ok
PMOPT_MPI    := $(BUILD)/pmopt-mpi
MPI_OBJS     := $(patsubst %.c,$(BUILD)/mpi/obj/%.o,$(wildcard mpi/*.c) cli/main_mpi.c)
$(MPI_STAMP): scripts/install-deps.sh | $(DEPS_STAMP)
	@command -v $(MPICC) >/dev/null 2>&1 || sh scripts/install-deps.sh mpi
	@mkdir -p $(@D) && touch $@
$(BUILD)/mpi/obj/mpi/%.o: LAYER_INC = $(INC_mpi)
$(BUILD)/mpi/obj/cli/%.o: LAYER_INC = $(INC_cli) -Impi
$(BUILD)/mpi/obj/%.o: %.c Makefile | $(NEED_DEPS) $(MPI_STAMP)
	@mkdir -p $(@D)
	$(MPICC) $(ALL_CFLAGS) -c $< -o $@
$(PMOPT_MPI): $(MPI_OBJS) $(LIBPMOPT)
	$(MPICC) $(CFLAGS) -fopenmp $(MPI_OBJS) $(LIBPMOPT) $(LDLIBS) $(LDEXTRA) -o $@
.PHONY: mpi
mpi: deps $(MPI_STAMP) $(PMOPT_MPI)

# Every benchmark runs even when one fails (bench_emulate fails on a
# deadline miss, which a shared VM gives); the failures are listed at the end.
bench: deps all
	@failed=; for b in $(BENCHES); do echo "== $$b"; $$b || failed="$$failed $$b"; done; \
	  echo "== bench/bench_run.sh"; bench/bench_run.sh $(PMOPT) $(BUILD)/bench_run || failed="$$failed bench_run"; \
	  if [ -n "$$failed" ]; then echo "bench: failed:$$failed"; exit 1; fi

# The controller's firmware core alone, for a Cortex-M4F, double and float
# builds (-DPM_FIRMWARE_ONLY: the host metadata of pm_meta.c is neither
# declared nor linked): proves it needs nothing but itself; then the
# timer-ISR integration example (controller/example/) with a header
# generated from configs/nonoptimal.ini; then checks with nm that no object
# references an allocator, stdio or exit symbol (newlib's reentrant _r
# variants and glibc's _chk ones included).  tests/system/test_cross.c runs the
# same check on the host objects and checks that the firmware objects hold
# no metadata.
CROSS_CC    := arm-none-eabi-gcc
CROSS_NM    := arm-none-eabi-nm
CROSS_FLAGS := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -std=c99 \
               -pedantic -Werror -Wall -Wextra -O2
CROSS_WARN  := -Wshadow -Wstrict-prototypes -Wmissing-prototypes -Wwrite-strings -Wvla \
               -Wundef -Wconversion -Wdouble-promotion -Wcast-qual
CROSS_FORBIDDEN := malloc calloc realloc reallocarray free aligned_alloc posix_memalign \
    memalign valloc pvalloc sbrk _sbrk _malloc_r _calloc_r _realloc_r _free_r \
    printf fprintf sprintf snprintf vprintf vfprintf vsprintf vsnprintf dprintf \
    iprintf fiprintf siprintf sniprintf _printf_r _fprintf_r _sprintf_r _snprintf_r \
    _vfprintf_r _iprintf_r __printf_chk __fprintf_chk __sprintf_chk __snprintf_chk \
    __vfprintf_chk __vsnprintf_chk puts fputs putchar fputc putc _puts_r _putchar_r \
    fopen fdopen freopen fclose fwrite fread fflush fseek ftell fgetc fgets getc \
    getchar gets scanf fscanf sscanf perror _fopen_r _fwrite_r \
    exit _exit _Exit abort atexit
CROSS_EXAMPLE_SRC := $(wildcard controller/example/*.c)
cross: deps $(PMOPT)
	@mkdir -p $(BUILD)/cross/float $(BUILD)/cross/example && rm -f $(BUILD)/cross/*.o $(BUILD)/cross/*/*.o $(BUILD)/cross/*/*/*.o
	@set -e; for f in $(CTRL_CORE_SRC); do \
	  $(CROSS_CC) $(CROSS_FLAGS) $(CROSS_WARN) -DPM_FIRMWARE_ONLY -Icontroller -c $$f -o $(BUILD)/cross/$$(basename $$f .c).o; \
	  $(CROSS_CC) $(CROSS_FLAGS) $(CROSS_WARN) -DPM_FIRMWARE_ONLY -DPM_REAL_FLOAT -Icontroller -c $$f -o $(BUILD)/cross/float/$$(basename $$f .c).o; \
	done; echo "cross: the controller's firmware core builds for cortex-m4, double and float ($(words $(CTRL_CORE_SRC)) files)"
	@mkdir -p $(BUILD)/cross/example/float
	@$(PMOPT) codegen configs/nonoptimal.ini --out $(BUILD)/cross/example/pm_params_example.h --symbol pm_example_set
	@$(PMOPT) codegen configs/nonoptimal.ini --out $(BUILD)/cross/example/float/pm_params_example.h --symbol pm_example_set --real float
	@set -e; for f in $(CROSS_EXAMPLE_SRC); do \
	  $(CROSS_CC) $(CROSS_FLAGS) $(CROSS_WARN) -DPM_FIRMWARE_ONLY -Icontroller -Icontroller/example -I$(BUILD)/cross/example \
	    -c $$f -o $(BUILD)/cross/example/$$(basename $$f .c).o; \
	  $(CROSS_CC) $(CROSS_FLAGS) $(CROSS_WARN) -DPM_FIRMWARE_ONLY -DPM_REAL_FLOAT -Icontroller -Icontroller/example \
	    -I$(BUILD)/cross/example/float -c $$f -o $(BUILD)/cross/example/float/$$(basename $$f .c).o; \
	done; echo "cross: controller/example/ builds for cortex-m4, double and float ($(words $(CROSS_EXAMPLE_SRC)) files)"
	@bad=$$($(CROSS_NM) -u $(BUILD)/cross/*.o $(BUILD)/cross/*/*.o $(BUILD)/cross/*/*/*.o | awk '$$1 == "U" { print $$2 }' | sort -u | \
	  grep -Fx $(foreach s,$(CROSS_FORBIDDEN),-e $(s)) || true); \
	if [ -n "$$bad" ]; then echo "cross: controller/ references forbidden symbols:" $$bad; exit 1; fi; \
	echo "cross: no allocator, stdio or exit symbol referenced ($(words $(CROSS_FORBIDDEN)) names checked)"

# The layer check: with each layer's own include path, the public header of
# every layer it must not depend on is not found (a back-edge fails to
# compile), and the headers it may use are.  Layers are listed bottom-up; a
# layer may use the ones its INC_ names.
layer_check = hdr=$$(ls $(2)/*.h 2>/dev/null | head -n 1); if [ -n "$$hdr" ]; then \
  want=$(if $(filter -I$(2),$($(call layer_var,$(1)))),ok,fail); \
  if printf '\#include "%s"\n' $$(basename $$hdr) | \
     $(CC) -std=c11 -fsyntax-only $($(call layer_var,$(1))) -x c - >/dev/null 2>&1; then got=ok; else got=fail; fi; \
  if [ $$want != $$got ]; then echo "layers: $(1) including $$hdr: $$got (expected $$want)"; fail=1; fi; \
  fi;
layers: deps
	@fail=0; $(foreach l,$(LAYERS),$(foreach h,$(LAYERS),$(call layer_check,$(l),$(h)))) \
	[ $$fail -eq 0 ] && echo "layers: each of the $(words $(LAYERS)) layers sees only its own and the layers below it"

# 'make print-VAR' prints the variable VAR (tests/system/test_layers.c reads
# LAYERS and each layer's include path this way).
print-%:
	@echo '$($*)'

# The main job: a campaign on the paper's reference set-up (about two minutes
# on two cores), its knee picked and generated as a C header, with the knee's
# closed loop simulated for the plots (scripts/run.sh; RUN_OPTS, RUN_BUDGET
# and RUN_CONFIG given on the command line reach it).  RUN_DIR is started
# afresh each time.
RUN_DIR ?= $(BUILD)/run
run: deps all
	@PMOPT=$(PMOPT) RUN_DIR=$(RUN_DIR) sh scripts/run.sh

# The sustaining formulation on the reference vehicle and NEDC
# (configs/durability.ini, scripts/durability.sh): fuel against the fuel
# cell's degradation with charge sustenance a constraint; about two minutes.
DURABILITY_DIR ?= $(BUILD)/durability
durability: deps all
	@PMOPT=$(PMOPT) DURABILITY_DIR=$(DURABILITY_DIR) sh scripts/durability.sh

# Regenerates tests/golden/expected/, the outputs tests/system/test_golden.c
# compares byte for byte (tests/golden/golden.sh says what runs and what is
# masked): only for an intentional output change, committed with the reason.
golden: all
	sh tests/golden/golden.sh $(PMOPT) tests/golden/expected

# The suite with two other CPU-bound processes running (the load the tests
# must stand): two busy loops, stopped when the suite ends either way.
test-loaded:
	@sh -c 'while :; do :; done' & a=$$!; sh -c 'while :; do :; done' & b=$$!; \
	  $(MAKE) test; rc=$$?; kill $$a $$b; exit $$rc

# Drive patterns (README "Drive patterns", scripts/patterns.sh): classes from
# the training cycles, one campaign per class on its training segments
# (seeded with the set tuned on the NEDC alone, which gets the same budget),
# the multi-set header, and the evaluation of both controllers and the DP per
# cycle, held-out cycles included.  A reduced budget (three to four minutes
# on two cores); the README's figures come from PATTERNS_BUDGET='--pop 100
# --generations 100'.  PATTERNS_CYCLES_DIR, PATTERNS_TRAIN, PATTERNS_HELDOUT,
# PATTERNS_BUDGET, PATTERNS_OPTS and PATTERNS_DP given on the command line
# reach the script.
PATTERNS_DIR ?= $(BUILD)/patterns
patterns: deps all
	@PMOPT=$(PMOPT) PATTERNS_DIR=$(PATTERNS_DIR) sh scripts/patterns.sh

# make install (PREFIX, DESTDIR): the program, its man pages (rendered
# from the commands' option tables, 'pmopt help --man': scripts/manpages.sh), the configurations, the
# controller's firmware sources and headers (to build a firmware), a host
# library of the controller (core, multi-set and metadata; the double build)
# and its pkg-config file 'pmopt-controller'.  tests/system/test_install.c
# installs into a temporary DESTDIR and builds a program against it.
PREFIX  ?= /usr/local
DESTDIR ?=
BINDIR  := $(PREFIX)/bin
LIBDIR  := $(PREFIX)/lib
INCDIR  := $(PREFIX)/include/pmopt
DATADIR := $(PREFIX)/share/pmopt
MANDIR  := $(PREFIX)/share/man/man1
CTRL_LIB := $(BUILD)/libpmopt-controller.a
MAN_STAMP := $(BUILD)/man/.done
$(CTRL_LIB): $(CTRL_OBJS)
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^
$(MAN_STAMP): $(PMOPT) scripts/manpages.sh
	@rm -rf $(@D) && sh scripts/manpages.sh $(PMOPT) $(@D) && touch $@
.PHONY: install
install: $(PMOPT) $(CTRL_LIB) $(MAN_STAMP)
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(LIBDIR)/pkgconfig $(DESTDIR)$(INCDIR) \
	  $(DESTDIR)$(DATADIR)/controller/example $(DESTDIR)$(DATADIR)/configs $(DESTDIR)$(MANDIR)
	install -m 755 $(PMOPT) $(DESTDIR)$(BINDIR)/pmopt
	install -m 644 $(CTRL_LIB) $(DESTDIR)$(LIBDIR)/
	install -m 644 $(wildcard controller/*.h) $(DESTDIR)$(INCDIR)/
	install -m 644 $(CTRL_SRC) $(wildcard controller/*.h) controller/MISRA.md $(DESTDIR)$(DATADIR)/controller/
	install -m 644 $(wildcard controller/example/*) $(DESTDIR)$(DATADIR)/controller/example/
	install -m 644 $(wildcard configs/*.ini) $(DESTDIR)$(DATADIR)/configs/
	install -m 644 $(wildcard $(BUILD)/man/*.1) $(DESTDIR)$(MANDIR)/
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@VERSION@|'"$$($(PMOPT) --version | sed 's/^pmopt //')"'|' \
	  scripts/pmopt-controller.pc.in > $(DESTDIR)$(LIBDIR)/pkgconfig/pmopt-controller.pc
	@echo "install: $(DESTDIR)$(PREFIX) (pkg-config: pmopt-controller)"

asan:
	$(MAKE) test BUILD=build/asan FUZZ_SMOKE= CFLAGS='-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined'

# Short campaigns (pop 4, 1 generation; a failing dynamic plant; a resume
# with 2 threads) under valgrind memcheck, leaks counted as errors: about
# half a minute.  Not part of 'make test' (valgrind and ASan exclude each
# other).  Installs valgrind when it is missing.
valgrind: deps $(PMOPT)
	@command -v valgrind >/dev/null 2>&1 || sh scripts/install-deps.sh valgrind
	@sh tests/valgrind_campaign.sh $(PMOPT) $(BUILD)/valgrind

clean:
	rm -rf build

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)

-include tests/fuzz/fuzz.mk
-include tests/pil/pil.mk
