# ringclimb — top-level build.  `make test` is the one test command (`make test-fast` its quick
# tier); `make bench` prints figures.
SHELL := /bin/bash
.DEFAULT_GOAL := all

PYTHON_SYS ?= python3
VENV       := .venv
PY         := $(VENV)/bin/python
STAMP      := $(VENV)/.installed
TARGET     ?= host

CC         ?= cc
BUILD      := build
HOST_DIR   := $(BUILD)/host
SAN_DIR    := $(BUILD)/host-san

# Warnings are errors everywhere.  The core must build with -mgeneral-regs-only on x86, which
# proves it contains no floating point (the compiler refuses any FP register use).
WARN       := -std=c11 -Wall -Wextra -Werror -Wconversion -Wshadow -Wdouble-promotion -Wundef \
              -Wstrict-prototypes -Wmissing-prototypes -Wvla
CORE_FLAGS := $(WARN) -ffreestanding -fno-builtin -nostdinc -isystem firmware/include-freestanding \
              -Ifirmware/src -Ifirmware/gen -Ifirmware/test
X86_NOFP   := -mgeneral-regs-only
OPT        := -O2
SAN        := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1

CORE_SRC   := $(sort $(wildcard firmware/src/*.c) $(wildcard firmware/gen/*.c))
TEST_SRC   := $(sort $(wildcard firmware/test/*.c))
CORE_HDR   := $(wildcard firmware/src/*.h) $(wildcard firmware/gen/*.h) $(wildcard firmware/test/*.h)
POSIX_SRC  := $(sort $(wildcard firmware/port/posix/*.c))
POSIX_HDR  := $(wildcard firmware/port/posix/*.h)
POSIX_FLAGS:= $(WARN) -D_GNU_SOURCE -Ifirmware/src -Ifirmware/gen -Ifirmware/port/posix \
              -Ifirmware/port/sim
# The simulation's I/O frames (one implementation of the core's rc_io.h), shared by the POSIX
# and the Cortex-M4 ports: freestanding like the core, built with the core's flags.
SIM_SRC    := $(sort $(wildcard firmware/port/sim/*.c))
SIM_HDR    := $(wildcard firmware/port/sim/*.h)
LAYERING_OK:= $(BUILD)/layering.ok

.PHONY: all venv firmware firmware-host firmware-san test test-fast bench demo lint clean distclean

all: firmware

# ---------------------------------------------------------------- Python environment
$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON_SYS) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	@touch $@

venv: $(STAMP)

# ---------------------------------------------------------------- firmware (host build)
ifeq ($(TARGET),host)
firmware: firmware-host
else ifeq ($(TARGET),cortex-m4)
firmware: firmware-cortex-m4
else
firmware:
	@echo "unknown TARGET=$(TARGET) (host or cortex-m4)" >&2; exit 2
endif

firmware-host: $(HOST_DIR)/ringfw $(HOST_DIR)/libringcore.so $(LAYERING_OK)
firmware-san: $(SAN_DIR)/ringfw $(SAN_DIR)/libringcore.so $(LAYERING_OK)

# The core's layering (firmware/check_layering.py): no include cycle, no uses cycle between its
# modules (rc_node uses rc_ring, never the reverse), no port header and no simulation frame.
$(LAYERING_OK): firmware/check_layering.py $(wildcard firmware/src/*.c firmware/src/*.h)
	@mkdir -p $(@D)
	$(PYTHON_SYS) firmware/check_layering.py
	@touch $@

CORE_OBJ_HOST := $(patsubst %.c,$(HOST_DIR)/obj/%.o,$(CORE_SRC))
CORE_OBJ_PIC  := $(patsubst %.c,$(HOST_DIR)/pic/%.o,$(CORE_SRC) $(TEST_SRC))
CORE_OBJ_SAN  := $(patsubst %.c,$(SAN_DIR)/obj/%.o,$(CORE_SRC))
TEST_OBJ_SAN  := $(patsubst %.c,$(SAN_DIR)/obj/%.o,$(TEST_SRC))
POSIX_OBJ_HOST:= $(patsubst %.c,$(HOST_DIR)/obj/%.o,$(POSIX_SRC) $(SIM_SRC))
POSIX_OBJ_SAN := $(patsubst %.c,$(SAN_DIR)/obj/%.o,$(POSIX_SRC) $(SIM_SRC))

define core_rules
$(HOST_DIR)/obj/firmware/$(1)/%.o: firmware/$(1)/%.c $(CORE_HDR) Makefile
	@mkdir -p $$(@D)
	$(CC) $(CORE_FLAGS) $(X86_NOFP) $(OPT) -c $$< -o $$@
$(HOST_DIR)/pic/firmware/$(1)/%.o: firmware/$(1)/%.c $(CORE_HDR) Makefile
	@mkdir -p $$(@D)
	$(CC) $(CORE_FLAGS) $(X86_NOFP) $(OPT) -fPIC -c $$< -o $$@
$(SAN_DIR)/obj/firmware/$(1)/%.o: firmware/$(1)/%.c $(CORE_HDR) Makefile
	@mkdir -p $$(@D)
	$(CC) $(CORE_FLAGS) $(X86_NOFP) $(SAN) -fPIC -c $$< -o $$@
endef
$(eval $(call core_rules,src))
$(eval $(call core_rules,gen))
$(eval $(call core_rules,test))

$(HOST_DIR)/obj/firmware/port/posix/%.o: firmware/port/posix/%.c $(CORE_HDR) $(POSIX_HDR) $(SIM_HDR) \
                                         Makefile
	@mkdir -p $(@D)
	$(CC) $(POSIX_FLAGS) $(OPT) -c $< -o $@
$(SAN_DIR)/obj/firmware/port/posix/%.o: firmware/port/posix/%.c $(CORE_HDR) $(POSIX_HDR) $(SIM_HDR) \
                                        Makefile
	@mkdir -p $(@D)
	$(CC) $(POSIX_FLAGS) $(SAN) -c $< -o $@
$(HOST_DIR)/obj/firmware/port/sim/%.o: firmware/port/sim/%.c $(CORE_HDR) $(SIM_HDR) Makefile
	@mkdir -p $(@D)
	$(CC) $(CORE_FLAGS) -Ifirmware/port/sim $(X86_NOFP) $(OPT) -c $< -o $@
$(SAN_DIR)/obj/firmware/port/sim/%.o: firmware/port/sim/%.c $(CORE_HDR) $(SIM_HDR) Makefile
	@mkdir -p $(@D)
	$(CC) $(CORE_FLAGS) -Ifirmware/port/sim $(X86_NOFP) $(SAN) -c $< -o $@

$(HOST_DIR)/ringfw: $(CORE_OBJ_HOST) $(POSIX_OBJ_HOST)
	$(CC) $^ -o $@
$(HOST_DIR)/libringcore.so: $(CORE_OBJ_PIC)
	$(CC) -shared $^ -o $@
$(SAN_DIR)/ringfw: $(CORE_OBJ_SAN) $(POSIX_OBJ_SAN)
	$(CC) -fsanitize=address,undefined $^ -o $@
$(SAN_DIR)/libringcore.so: $(CORE_OBJ_SAN) $(TEST_OBJ_SAN)
	$(CC) -shared -fsanitize=address,undefined $^ -o $@

# ---------------------------------------------------------------- tests and figures
# The tests load the sanitizer build of the core into Python; ASan must then be the first
# library in the process, hence LD_PRELOAD.  Leak checking is off: CPython keeps its arenas.
ASAN_RT    := $(shell $(CC) -print-file-name=libasan.so)
SAN_ENV    := LD_PRELOAD=$(ASAN_RT) ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 \
              UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
              RINGCLIMB_CORE=$(SAN_DIR)/libringcore.so RINGCLIMB_FW=$(SAN_DIR)/ringfw
PYTEST_ARGS ?=
PY_PATHS   := ringclimb host hil protocol tests firmware/fuzz/make_corpus.py

test: $(STAMP) firmware-host firmware-san
	$(PY) -m ruff check $(PY_PATHS)
	$(PY) -m ringclimb.protocol.generate --check
	$(SAN_ENV) $(PY) -m pytest -q $(PYTEST_ARGS)

# The fast tier: ruff, the generated-code check and the tests but the slow tiers (pyproject's
# markers: climbs in the loop, the Cortex-M4 under QEMU, the wheel build, other tests of
# seconds), in two workers; no target build, no fuzz pass.  About 50 s on 2 cores.
FAST_MARKERS := not (climb or target or wheel or slow)
test-fast: $(STAMP) firmware-host firmware-san
	$(PY) -m ruff check $(PY_PATHS)
	$(PY) -m ringclimb.protocol.generate --check
	$(SAN_ENV) $(PY) -m pytest -q -n 2 -m "$(FAST_MARKERS)" $(PYTEST_ARGS)

bench: $(STAMP) firmware-host
	@mkdir -p $(BUILD)/bench
	RINGCLIMB_CORE=$(HOST_DIR)/libringcore.so RINGCLIMB_FW=$(HOST_DIR)/ringfw \
	  $(PY) -m ringclimb.hil.bench --out $(BUILD)/bench

# The main job: build everything and climb in the loop (report in build/sim/).
demo: $(STAMP) firmware-host
	$(PY) -m ringclimb sim --out $(BUILD)/sim

lint: $(STAMP)
	$(PY) -m ruff check $(PY_PATHS)

clean:
	rm -rf $(BUILD)

distclean: clean
	rm -rf $(VENV)

-include mk/*.mk
