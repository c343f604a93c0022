# tests/fuzz/fuzz.mk -- libFuzzer targets for pmopt's input readers,
# included from the Makefile ('-include tests/fuzz/fuzz.mk'; it uses the
# Makefile's INCS, WARN, SUNLIBS and BUILD).
#
#   make fuzz FUZZ_S=600   build every target, run each for FUZZ_S seconds
#                          (FUZZ_PAR=2: two targets at a time)
#   make fuzz-smoke        the same, a few seconds per target (make test)
#   make fuzz-deps         install clang + libclang-rt-14-dev when missing
#                          (scripts/install-deps.sh fuzz)
#   make memcheck          a short campaign, pick, codegen, simulate and bad
#                          inputs under valgrind memcheck (tests/fuzz/memcheck.sh)
#
# Targets (tests/fuzz/fuzz_<name>.c, seeds in tests/fuzz/corpus/<name>/):
#   cfg     common/cfg.h      cfg_parse_string, a table with every key type
#   config  campaign/config/config.h  pmopt_config_load (through a scratch file)
#   cycle   plant/cycle.h     cycle_parse_csv
#   params  campaign/runfiles/params_io.h  pmopt_params_read + write/read round trip
#   front   campaign/runfiles/front_io.h   pmopt_front_parse
#   pick    campaign/runfiles/pick.h       --by parser + selection rules on a fuzzed front
#   manifest campaign/runfiles/manifest.h  run_manifest_parse + write/read round trip
#   rig     emulate/rig.h     emu_rig_load (the rig file, emulator and rig-sim modes)
#   scpi    emulate/instrument.h  rig-sim's command interpreter on a byte stream
#
# Each target is built with clang -fsanitize=fuzzer,address,undefined -g -O1.
# The library sources are compiled with the same sanitizers (fuzzer-no-link)
# into $(FUZZ_DIR)/obj and archived, so each fuzzer links only the objects
# it needs.  A run works on a copy of the seed corpus,
# $(FUZZ_DIR)/corpus-<name> (new seeds are added, what the fuzzer found is
# kept between runs); the repository is never written.  A crash leaves
# $(FUZZ_DIR)/crash-<name>-* and fails the make (xargs exits non-zero when
# a run does); add such an input to
# tests/fuzz/corpus/<name>/ as a regression once it is fixed.

FUZZ_CC      ?= clang
FUZZ_S       ?= 600
FUZZ_SMOKE_S ?= 5
FUZZ_MAX_LEN ?= 16384
FUZZ_DIR     ?= build/fuzz
FUZZ_PAR     ?= 1
FUZZ_NAMES   := cfg config cycle params front pick manifest rig scpi
FUZZ_STAMP   := build/.fuzz-deps-ok

FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=undefined \
                -fno-omit-frame-pointer
# Warnings as the Makefile's, without -Werror for the library objects: a
# clang-only warning in someone's module must not stop the fuzzers (gcc
# builds with -Werror are the gate); the harnesses themselves use -Werror.
FUZZ_WARN    := $(filter-out -Werror,$(WARN))
FUZZ_CFLAGS  := -g -O1 $(FUZZ_SAN) -fsanitize=fuzzer-no-link $(FUZZ_WARN) $(INCS) -MMD -MP
FUZZ_LIB_SRC := $(wildcard common/*.c plant/*.c controller/*.c) \
                campaign/config/config.c campaign/config/design.c \
                campaign/runfiles/params_io.c campaign/runfiles/front_io.c \
                campaign/runfiles/pick.c campaign/runfiles/manifest.c \
                emulate/rig.c emulate/instrument.c emulate/scpi.c
FUZZ_LIB_OBJ := $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,$(FUZZ_LIB_SRC))
FUZZ_LIB     := $(FUZZ_DIR)/libpmopt_fuzz.a
FUZZ_BINS    := $(patsubst %,$(FUZZ_DIR)/fuzz_%,$(FUZZ_NAMES))
FUZZ_OPTS    := -max_len=$(FUZZ_MAX_LEN) -timeout=10 -rss_limit_mb=1024 -print_final_stats=1
FUZZ_ENV     := ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
                UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

.PHONY: fuzz fuzz-smoke fuzz-build fuzz-deps memcheck

# The fuzzers compile the library's headers, which come with the base
# packages: their install (the Makefile's DEPS_STAMP) comes first, and the
# two apt-get runs never overlap.
fuzz-deps: $(FUZZ_STAMP)
$(FUZZ_STAMP): scripts/install-deps.sh | $(DEPS_STAMP)
	@sh scripts/install-deps.sh fuzz
	@mkdir -p $(@D) && touch $@

$(FUZZ_DIR)/obj/controller/%.o: controller/%.c tests/fuzz/fuzz.mk | $(FUZZ_STAMP)
	@mkdir -p $(@D)
	$(FUZZ_CC) -std=c99 $(FUZZ_CFLAGS) -c $< -o $@

$(FUZZ_DIR)/obj/%.o: %.c tests/fuzz/fuzz.mk | $(FUZZ_STAMP)
	@mkdir -p $(@D)
	$(FUZZ_CC) -std=c11 $(FUZZ_CFLAGS) -c $< -o $@

$(FUZZ_LIB): $(FUZZ_LIB_OBJ)
	rm -f $@ && ar rcs $@ $^

$(FUZZ_DIR)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_util.h $(FUZZ_LIB) | $(FUZZ_STAMP)
	$(FUZZ_CC) -std=c11 -g -O1 $(FUZZ_SAN) -fsanitize=fuzzer \
	  $(WARN) $(INCS) $< $(FUZZ_LIB) $(SUNLIBS) -linih -lm -o $@

fuzz-build: $(FUZZ_BINS)

# tests/fuzz/run.sh refreshes the working corpus from the seeds, fuzzes,
# logs to $(FUZZ_DIR)/fuzz_NAME.log and prints the executions (or the crash).
fuzz: $(FUZZ_BINS)
	@printf '%s\n' $(FUZZ_NAMES) | $(FUZZ_ENV) xargs -P $(FUZZ_PAR) -I NAME \
	  sh tests/fuzz/run.sh NAME $(FUZZ_S) $(FUZZ_DIR) $(FUZZ_OPTS)

fuzz-smoke: $(FUZZ_BINS)
	@printf '%s\n' $(FUZZ_NAMES) | $(FUZZ_ENV) xargs -P $(FUZZ_PAR) -I NAME \
	  sh tests/fuzz/run.sh NAME $(FUZZ_SMOKE_S) $(FUZZ_DIR) $(FUZZ_OPTS)

# valgrind and ASan exclude each other: this runs the normal build.
memcheck: $(PMOPT) | $(FUZZ_STAMP)
	@sh tests/fuzz/memcheck.sh $(PMOPT) $(FUZZ_DIR)/memcheck
