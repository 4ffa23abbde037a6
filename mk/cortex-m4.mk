# ringclimb — Cortex-M4 target build, included by the top-level Makefile (`-include mk/*.mk`).
#
#   make firmware TARGET=cortex-m4   (= make firmware-cortex-m4)
#       the core and the port (firmware/port/cortex-m4) with arm-none-eabi-gcc into
#       build/cortex-m4/:  ringcore.elf (node core image: sizing, console under qemu),
#       kernels.elf (kernel-vector test image), replay.elf (a recorded HIL run's frames through
#       the node core: hil/target/replay.py), their .map/.lst, sizes.txt, symbols.txt, and
#       obj/**.su (-fstack-usage) and obj/**.ci (-fcallgraph-info=su).
#       The build fails when the core or an image uses floating point, the heap, or any libc or
#       libgcc symbol outside the allowed lists (firmware/port/cortex-m4/check_symbols.sh), when
#       ringcore.elf exceeds the node budgets (flash 32 KiB, static RAM 8 KiB), and when the
#       core's layering does not hold (firmware/check_layering.py, as for the host build).
#   make test-target    the target tests (tests/test_target*.py) alone
#   make bench-target   build/bench/target.json and the instructions-per-interval plot
#
# `make test` and `make bench` pick these up through target-if-present / bench-target below:
# with the toolchain missing, the build step prints a loud warning and the tests report the skip
# (a failure under CI=true).
#
# Same warnings and freestanding flags as the host build (WARN, CORE_FLAGS of the Makefile).

ARM_PREFIX   ?= arm-none-eabi-
ARM_CC       := $(ARM_PREFIX)gcc
ARM_NM       := $(ARM_PREFIX)nm
ARM_OBJDUMP  := $(ARM_PREFIX)objdump
ARM_SIZE     := $(ARM_PREFIX)size
QEMU_ARM     ?= qemu-system-arm

CM4_DIR      := $(BUILD)/cortex-m4
CM4_PORT     := firmware/port/cortex-m4
CM4_ARCH     := -mcpu=cortex-m4 -mthumb -mfloat-abi=soft
# The per-interval kernels are built for speed, everything else (console, protocol, gait
# sequencing, generated pack/unpack) for size: the node must fit 32 KiB of flash.  The beam-aware
# centring (rc_centring) is built for size too: -Os is both smaller and, with its inline
# branch-free roundings, no slower there than -O2 (measured under qemu -icount).
CM4_OPT      ?= -O2
CM4_OPT_SIZE ?= -Os
CM4_HOT      := rc_fixed rc_vec rc_fit rc_ik rc_pose
# The console's line editing and echo (RC_CONSOLE_EDIT, rc_console.h) take 196 B of flash that
# the node image does not have yet (32,764 of 32,768 B used): the target images leave them out
# until the flash is freed (CM4_CONSOLE_EDIT=1 builds them in).
CM4_CONSOLE_EDIT ?= 0
CM4_BASE     := $(CORE_FLAGS) $(CM4_ARCH) -g -ffunction-sections -fdata-sections \
                -fstack-usage -fcallgraph-info=su -DRC_CONSOLE_EDIT=$(CM4_CONSOLE_EDIT)
CM4_CFLAGS   := $(CM4_BASE) $(CM4_OPT)
CM4_PFLAGS   := $(CM4_CFLAGS) -I$(CM4_PORT) -Ifirmware/port/sim
CM4_LDFLAGS  := $(CM4_ARCH) -nostdlib -nostartfiles -Wl,--gc-sections -Wl,--no-warn-rwx-segments \
                -T $(CM4_PORT)/mps2-an386.ld
CM4_LIBS     := -lgcc

# Node budgets (issue #5) enforced by the link of ringcore.elf; CM4_BUDGET=0 turns them off.
CM4_BUDGET        ?= 1
CM4_FLASH_BUDGET  := 32768
CM4_RAM_BUDGET    := 8192
CM4_NODE_STACK    := 4096
CM4_KV_STACK      := 16384
ifeq ($(CM4_BUDGET),1)
CM4_NODE_BUDGET := -Wl,--defsym=__flash_budget=$(CM4_FLASH_BUDGET) \
                   -Wl,--defsym=__ram_budget=$(CM4_RAM_BUDGET)
endif

CM4_PORT_HDR := $(wildcard $(CM4_PORT)/*.h)
CM4_CORE_OBJ := $(patsubst %.c,$(CM4_DIR)/obj/%.o,$(CORE_SRC))
CM4_TEST_OBJ := $(patsubst %.c,$(CM4_DIR)/obj/%.o,$(TEST_SRC))
CM4_COMMON   := startup rc_cm4_clock rc_cm4 rc_semihost rc_cm4_libc
CM4_COMMON_OBJ := $(addprefix $(CM4_DIR)/obj/$(CM4_PORT)/,$(addsuffix .o,$(CM4_COMMON)))
# the simulation's I/O frames (firmware/port/sim, shared with the POSIX port): the node's I/O in
# the node and replay images
CM4_SIM_OBJ  := $(patsubst %.c,$(CM4_DIR)/obj/%.o,$(SIM_SRC))
CM4_NODE_OBJ := $(CM4_CORE_OBJ) $(CM4_COMMON_OBJ) $(CM4_SIM_OBJ) \
                $(CM4_DIR)/obj/$(CM4_PORT)/node_main.o
CM4_KV_OBJ   := $(CM4_CORE_OBJ) $(CM4_TEST_OBJ) $(CM4_COMMON_OBJ) \
                $(CM4_DIR)/obj/$(CM4_PORT)/kernels_main.o
CM4_RP_OBJ   := $(CM4_CORE_OBJ) $(CM4_COMMON_OBJ) $(CM4_SIM_OBJ) \
                $(CM4_DIR)/obj/$(CM4_PORT)/replay_main.o
CM4_IMAGES   := $(CM4_DIR)/ringcore.elf $(CM4_DIR)/kernels.elf $(CM4_DIR)/replay.elf

.PHONY: firmware-cortex-m4 target-if-present test-target bench-target

firmware-cortex-m4: $(CM4_IMAGES) $(CM4_DIR)/symbols.txt $(CM4_DIR)/sizes.txt $(LAYERING_OK)

# ---------------------------------------------------------------- compile
$(CM4_DIR)/obj/firmware/src/%.o: firmware/src/%.c $(CORE_HDR) mk/cortex-m4.mk
	@mkdir -p $(@D)
	$(ARM_CC) $(CM4_BASE) $(if $(filter $(CM4_HOT),$*),$(CM4_OPT),$(CM4_OPT_SIZE)) -c $< -o $@
$(CM4_DIR)/obj/firmware/gen/%.o: firmware/gen/%.c $(CORE_HDR) mk/cortex-m4.mk
	@mkdir -p $(@D)
	$(ARM_CC) $(CM4_BASE) $(CM4_OPT_SIZE) -c $< -o $@
$(CM4_DIR)/obj/firmware/test/%.o: firmware/test/%.c $(CORE_HDR) mk/cortex-m4.mk
	@mkdir -p $(@D)
	$(ARM_CC) $(CM4_CFLAGS) -c $< -o $@
# the simulation's I/O: frame handling like the core's protocol code, built for size
$(CM4_DIR)/obj/firmware/port/sim/%.o: firmware/port/sim/%.c $(CORE_HDR) $(SIM_HDR) mk/cortex-m4.mk
	@mkdir -p $(@D)
	$(ARM_CC) $(CM4_BASE) -Ifirmware/port/sim $(CM4_OPT_SIZE) -c $< -o $@
# the port's mem* must not be turned back into calls to themselves
$(CM4_DIR)/obj/$(CM4_PORT)/rc_cm4_libc.o: $(CM4_PORT)/rc_cm4_libc.c mk/cortex-m4.mk
	@mkdir -p $(@D)
	$(ARM_CC) $(CM4_PFLAGS) -fno-tree-loop-distribute-patterns -c $< -o $@
$(CM4_DIR)/obj/$(CM4_PORT)/%.o: $(CM4_PORT)/%.c $(CORE_HDR) $(CM4_PORT_HDR) $(SIM_HDR) \
                                 mk/cortex-m4.mk
	@mkdir -p $(@D)
	$(ARM_CC) $(CM4_PFLAGS) -c $< -o $@
$(CM4_DIR)/obj/$(CM4_PORT)/%.o: $(CM4_PORT)/%.S $(CM4_PORT_HDR) mk/cortex-m4.mk
	@mkdir -p $(@D)
	$(ARM_CC) $(CM4_ARCH) -I$(CM4_PORT) -g -c $< -o $@

# ---------------------------------------------------------------- link
$(CM4_DIR)/ringcore.elf: $(CM4_NODE_OBJ) $(CM4_PORT)/mps2-an386.ld
	$(ARM_CC) $(CM4_LDFLAGS) $(CM4_NODE_BUDGET) -Wl,--defsym=__stack_size=$(CM4_NODE_STACK) \
	  -Wl,-Map=$(@:.elf=.map) $(CM4_NODE_OBJ) $(CM4_LIBS) -o $@
	$(ARM_OBJDUMP) -d $@ > $(@:.elf=.lst)
# The replay image is not a product image: no flash budget; the node's stack reserve, so that
# the painted high-water mark of a replay measures the node (2 KiB budget) without faulting.
$(CM4_DIR)/replay.elf: $(CM4_RP_OBJ) $(CM4_PORT)/mps2-an386.ld
	$(ARM_CC) $(CM4_LDFLAGS) -Wl,--defsym=__stack_size=$(CM4_NODE_STACK) \
	  -Wl,-Map=$(@:.elf=.map) $(CM4_RP_OBJ) $(CM4_LIBS) -o $@
	$(ARM_OBJDUMP) -d $@ > $(@:.elf=.lst)
$(CM4_DIR)/kernels.elf: $(CM4_KV_OBJ) $(CM4_PORT)/mps2-an386.ld
	$(ARM_CC) $(CM4_LDFLAGS) -Wl,--defsym=__stack_size=$(CM4_KV_STACK) \
	  -Wl,-Map=$(@:.elf=.map) $(CM4_KV_OBJ) $(CM4_LIBS) -o $@
	$(ARM_OBJDUMP) -d $@ > $(@:.elf=.lst)

# ---------------------------------------------------------------- proofs and figures
# What the firmware does not use (fails the build): see check_symbols.sh.
$(CM4_DIR)/symbols.txt: $(CM4_IMAGES) $(CM4_PORT)/check_symbols.sh
	NM=$(ARM_NM) OBJDUMP=$(ARM_OBJDUMP) sh $(CM4_PORT)/check_symbols.sh \
	  $(CM4_CORE_OBJ) -- $(CM4_TEST_OBJ) $(CM4_COMMON_OBJ) $(CM4_SIM_OBJ) \
	  $(CM4_DIR)/obj/$(CM4_PORT)/*_main.o \
	  -- $(CM4_IMAGES) > $@.tmp
	@mv $@.tmp $@
	@tail -n 1 $@

$(CM4_DIR)/sizes.txt: $(CM4_IMAGES)
	$(ARM_SIZE) -A $(CM4_IMAGES) > $@
	@$(ARM_SIZE) -B $(CM4_IMAGES)

# ---------------------------------------------------------------- hooks for make test / bench
target-if-present:
	@if command -v $(ARM_CC) >/dev/null 2>&1 && command -v $(QEMU_ARM) >/dev/null 2>&1; then \
	  $(MAKE) --no-print-directory firmware-cortex-m4; \
	else \
	  echo "************************************************************************" >&2; \
	  echo "* WARNING: $(ARM_CC) or $(QEMU_ARM) not found: the Cortex-M4 build and" >&2; \
	  echo "* its emulated tests are SKIPPED (a failure under CI=true).  Install the" >&2; \
	  echo "* Debian packages gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm." >&2; \
	  echo "************************************************************************" >&2; \
	fi

test: target-if-present

test-target: $(STAMP) firmware-host firmware-san target-if-present
	$(SAN_ENV) $(PY) -m pytest -q $(PYTEST_ARGS) tests/test_target_build.py \
	  tests/test_target_kernels.py tests/test_target_replay.py

bench: bench-target

bench-target: $(STAMP) firmware-host target-if-present
	@mkdir -p $(BUILD)/bench
	RINGCLIMB_CORE=$(HOST_DIR)/libringcore.so $(PY) -m ringclimb.hil.target.bench --out $(BUILD)/bench
