# The HIL plant's compiled hot paths (float64 simulator code, not firmware): a shared library
# loaded by hil/plant/native.py with ctypes.  Built with the host firmware, so `make firmware`,
# `make test`, `make demo` and `make bench` all have it.
PLANT_LIB   := $(HOST_DIR)/libplantgeo.so
PLANT_SRC   := $(wildcard hil/plant/native/*.c) firmware/gen/ringclimb.c firmware/src/rc_e2e.c
PLANT_FLAGS := -std=c11 -Wall -Wextra -Werror -Wconversion -Wshadow -Wstrict-prototypes \
               -Wmissing-prototypes -Wvla -O2 -fPIC -fno-fast-math -Ifirmware/gen -Ifirmware/src

.PHONY: plant-native
plant-native: $(PLANT_LIB)
firmware-host: $(PLANT_LIB)

$(PLANT_LIB): $(PLANT_SRC) $(wildcard hil/plant/native/*.h) firmware/gen/ringclimb.h firmware/src/rc_e2e.h mk/plant.mk
	@mkdir -p $(@D)
	$(CC) $(PLANT_FLAGS) -shared $(PLANT_SRC) -o $@ -lm
