# ringclimb — fuzz harnesses (libFuzzer), included by the top-level Makefile (`-include mk/*.mk`).
#
#   make fuzz             every harness for FUZZ_TIME seconds (default 60) in fork mode, one job at
#                         a time; working corpus build/fuzz/corpus/<harness>/ (seeded from the
#                         committed firmware/fuzz/corpus/<harness>/), crashes and hangs in
#                         build/fuzz/artifacts/<harness>/.  FUZZ_HARNESSES=node limits the run.
#   make fuzz-short       the pass `make test` runs: every harness over its committed corpus, then
#                         FUZZ_SHORT_TIME seconds (default 2) of fuzzing each
#   make fuzz-build       build/fuzz/fuzz_<harness>
#
# Harnesses and what they check: docs/fuzzing.md.  The code under test is compiled from the same
# sources and with the same warnings as the firmware, plus ASan, UBSan (no recovery) and
# libFuzzer's coverage; clang is required (Debian package `clang`: clang 14 has libFuzzer).  With
# no clang that links -fsanitize=fuzzer, `make test` prints a loud warning and skips the pass (a
# failure under CI=true).

FUZZ_CC          ?= clang
FUZZ_TIME        ?= 60
FUZZ_SHORT_TIME  ?= 2
FUZZ_HARNESSES   ?= console text sc_proto can_io node e2e
FUZZ_DIR         := $(BUILD)/fuzz
FUZZ_SRC         := firmware/fuzz
FUZZ_SAN         := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer \
                    -g -O1
FUZZ_CORE_FLAGS  := $(CORE_FLAGS) $(FUZZ_SAN) -fsanitize=fuzzer-no-link
FUZZ_POSIX_FLAGS := $(POSIX_FLAGS) $(FUZZ_SAN) -fsanitize=fuzzer-no-link
FUZZ_H_FLAGS     := $(WARN) -D_GNU_SOURCE -Ifirmware/src -Ifirmware/gen -Ifirmware/port/posix \
                    -Ifirmware/port/sim -I$(FUZZ_SRC) $(FUZZ_SAN) -fsanitize=fuzzer-no-link
FUZZ_OBJ         := $(FUZZ_DIR)/obj
FUZZ_CORE_OBJ    := $(patsubst %.c,$(FUZZ_OBJ)/%.o,$(CORE_SRC))
FUZZ_POSIX_OBJ   := $(FUZZ_OBJ)/firmware/port/posix/sc_proto.o $(FUZZ_OBJ)/firmware/port/posix/can_io.o \
                    $(patsubst %.c,$(FUZZ_OBJ)/%.o,$(SIM_SRC))
FUZZ_BINS        := $(addprefix $(FUZZ_DIR)/fuzz_,$(FUZZ_HARNESSES))
# libFuzzer options for every run: inputs up to 4 KiB, a hang is an input that runs 10 s
FUZZ_OPTS        := -max_len=4096 -timeout=10 -rss_limit_mb=1024 -print_final_stats=1

.PHONY: fuzz fuzz-short fuzz-build fuzz-if-present fuzz-cc-check

# does $(FUZZ_CC) link a libFuzzer target with the sanitizers?
FUZZ_PROBE = mkdir -p $(FUZZ_DIR) && command -v $(FUZZ_CC) >/dev/null 2>&1 && \
  printf 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n);\nint LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n) { (void)d; (void)n; return 0; }\n' \
    > $(FUZZ_DIR)/probe.c && \
  $(FUZZ_CC) -fsanitize=fuzzer,address,undefined $(FUZZ_DIR)/probe.c -o $(FUZZ_DIR)/probe \
    >/dev/null 2>&1

fuzz-cc-check:
	@if ! { $(FUZZ_PROBE); }; then \
	  echo "error: $(FUZZ_CC) cannot build libFuzzer targets (-fsanitize=fuzzer): install the" \
	       "Debian package clang, or set FUZZ_CC" >&2; exit 1; \
	fi

fuzz-build: $(FUZZ_BINS)

$(FUZZ_OBJ)/firmware/src/%.o: firmware/src/%.c $(CORE_HDR) mk/fuzz.mk
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CORE_FLAGS) -c $< -o $@
$(FUZZ_OBJ)/firmware/gen/%.o: firmware/gen/%.c $(CORE_HDR) mk/fuzz.mk
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CORE_FLAGS) -c $< -o $@
$(FUZZ_OBJ)/firmware/port/posix/%.o: firmware/port/posix/%.c $(CORE_HDR) $(POSIX_HDR) mk/fuzz.mk
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_POSIX_FLAGS) -c $< -o $@
$(FUZZ_OBJ)/firmware/port/sim/%.o: firmware/port/sim/%.c $(CORE_HDR) $(SIM_HDR) mk/fuzz.mk
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CORE_FLAGS) -Ifirmware/port/sim -c $< -o $@
$(FUZZ_OBJ)/$(FUZZ_SRC)/%.o: $(FUZZ_SRC)/%.c $(FUZZ_SRC)/fuzz_common.h $(CORE_HDR) $(POSIX_HDR) \
                             $(SIM_HDR) mk/fuzz.mk
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_H_FLAGS) -c $< -o $@

$(FUZZ_DIR)/fuzz_%: $(FUZZ_OBJ)/$(FUZZ_SRC)/fuzz_%.o $(FUZZ_CORE_OBJ) $(FUZZ_POSIX_OBJ)
	$(FUZZ_CC) -fsanitize=fuzzer,address,undefined $^ -o $@

# the dictionary of a harness, if it has one
fuzz_dict = $(if $(wildcard $(FUZZ_SRC)/$(1).dict),-dict=$(FUZZ_SRC)/$(1).dict)

fuzz: fuzz-cc-check $(FUZZ_BINS)
	@fail=0; \
	for h in $(FUZZ_HARNESSES); do \
	  mkdir -p $(FUZZ_DIR)/corpus/$$h $(FUZZ_DIR)/artifacts/$$h; \
	  echo "== fuzz $$h: $(FUZZ_TIME) s (log $(FUZZ_DIR)/$$h.log)"; \
	  if $(FUZZ_DIR)/fuzz_$$h -fork=1 -ignore_crashes=0 -ignore_timeouts=0 -ignore_ooms=0 \
	       -max_total_time=$(FUZZ_TIME) $(FUZZ_OPTS) $(call fuzz_dict,$$h) \
	       -artifact_prefix=$(FUZZ_DIR)/artifacts/$$h/ \
	       $(FUZZ_DIR)/corpus/$$h $(FUZZ_SRC)/corpus/$$h > $(FUZZ_DIR)/$$h.log 2>&1; then \
	    grep -E '^(#[0-9]+|stat::)' $(FUZZ_DIR)/$$h.log | tail -n 4; \
	  else \
	    tail -n 40 $(FUZZ_DIR)/$$h.log; fail=1; \
	    echo "** fuzz $$h FAILED: artifacts in $(FUZZ_DIR)/artifacts/$$h/" >&2; \
	  fi; \
	done; exit $$fail

# every input of the committed corpus, then a few seconds of new inputs (a fresh working corpus,
# so the pass does not depend on earlier runs; a fixed seed, so it is repeatable)
fuzz-short: fuzz-cc-check $(FUZZ_BINS)
	@fail=0; \
	for h in $(FUZZ_HARNESSES); do \
	  rm -rf $(FUZZ_DIR)/short/$$h; mkdir -p $(FUZZ_DIR)/short/$$h $(FUZZ_DIR)/artifacts/$$h; \
	  if $(FUZZ_DIR)/fuzz_$$h -seed=1 -max_total_time=$(FUZZ_SHORT_TIME) $(FUZZ_OPTS) \
	       $(call fuzz_dict,$$h) -artifact_prefix=$(FUZZ_DIR)/artifacts/$$h/ \
	       $(FUZZ_DIR)/short/$$h $(FUZZ_SRC)/corpus/$$h > $(FUZZ_DIR)/short/$$h.log 2>&1; then \
	    echo "fuzz $$h: ok, $$(ls $(FUZZ_SRC)/corpus/$$h | wc -l) corpus inputs," \
	         "$$(sed -n 's/^stat::number_of_executed_units: *//p' $(FUZZ_DIR)/short/$$h.log) runs"; \
	  else \
	    tail -n 40 $(FUZZ_DIR)/short/$$h.log; fail=1; \
	    echo "** fuzz $$h FAILED: artifacts in $(FUZZ_DIR)/artifacts/$$h/" >&2; \
	  fi; \
	done; exit $$fail

fuzz-if-present:
	@if { $(FUZZ_PROBE); }; then \
	  $(MAKE) --no-print-directory fuzz-short; \
	else \
	  echo "************************************************************************" >&2; \
	  echo "* WARNING: $(FUZZ_CC) with libFuzzer (-fsanitize=fuzzer) not found: the" >&2; \
	  echo "* fuzz harnesses are NOT built and their short pass is SKIPPED.  Install" >&2; \
	  echo "* the Debian package clang (clang 14 or later).  A failure under CI=true." >&2; \
	  echo "************************************************************************" >&2; \
	  if [ "$$CI" = "true" ]; then exit 1; fi; \
	fi

test: fuzz-if-present

# keep the objects between builds (they are intermediate files of the pattern rules)
.SECONDARY: $(FUZZ_CORE_OBJ) $(FUZZ_POSIX_OBJ) \
            $(patsubst %,$(FUZZ_OBJ)/$(FUZZ_SRC)/fuzz_%.o,$(FUZZ_HARNESSES))
