# Build the Jeri-Mun firmware with plain avr-gcc against Debian's arduino-core-avr (Uno).
#
#   make -C firmware            both sketches + the simavr harness, prints flash/RAM use
#   make -C firmware host       the host tests (g++ with ASan/UBSan) of the protocol + validator
#   make -C firmware config     only the generated geometry/calibration header
#   make -C firmware BAUD=38400 a slave for an HC-05 set to 38400 (AT+UART=38400,0,0); the
#                               default 9600 is the HC-05's factory baud
#
# Packages: gcc-avr avr-libc arduino-core-avr (sketches), libsimavr-dev libsimavrparts1
# libelf-dev (harness), g++ (host tests).
ARDUINO_DIR ?= /usr/share/arduino/hardware/arduino/avr
PYTHON      ?= $(if $(wildcard ../.venv/bin/python),../.venv/bin/python,python3)
BAUD        ?= 9600
BUILD       ?= build
MCU          = atmega328p
F_CPU        = 16000000L
FLASH_LIMIT  = 28672
RAM_LIMIT    = 1536

ROOT        := $(abspath ..)
ARM_JSON    ?= $(ROOT)/jerimun/data/arm.json
CAL_JSON    ?= $(ROOT)/jerimun/data/calibration.json
LIB         := libraries/JerimunCore/src
CONFIG_H    := $(LIB)/jm_config.h

CC  = avr-gcc
CXX = avr-g++
AR  = avr-gcc-ar
CORE_DIR = $(ARDUINO_DIR)/cores/arduino
VARIANT  = $(ARDUINO_DIR)/variants/standard
EEPROM_DIR = $(ARDUINO_DIR)/libraries/EEPROM/src

# DECIMAL_DIG: Debian's core 1.8.7 does not compile with gcc-avr 5.4 without it.
DEFS   = -mmcu=$(MCU) -DF_CPU=$(F_CPU) -DARDUINO=10807 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR \
         -DDECIMAL_DIG=9 -DJM_BAUD=$(BAUD)UL $(EXTRA_DEFS)
INCS   = -I$(CORE_DIR) -I$(VARIANT) -I$(EEPROM_DIR) -I$(LIB)
COMMON = -Os -g -ffunction-sections -fdata-sections -flto -MMD $(DEFS) $(INCS)
CFLAGS   = $(COMMON) -std=gnu11 -w
CXXFLAGS = $(COMMON) -std=gnu++11 -fno-exceptions -fno-threadsafe-statics -fpermissive
WARN     = -Wall -Wextra -Wno-unused-parameter
LDFLAGS  = -mmcu=$(MCU) -Os -flto -fuse-linker-plugin -Wl,--gc-sections

CORE_SRC = $(wildcard $(CORE_DIR)/*.c) $(wildcard $(CORE_DIR)/*.cpp) $(wildcard $(CORE_DIR)/*.S)
CORE_OBJ = $(patsubst $(CORE_DIR)/%,$(BUILD)/core/%.o,$(CORE_SRC))
LIB_SRC  = $(wildcard $(LIB)/*.cpp)
LIB_HDR  = $(wildcard $(LIB)/*.h) $(CONFIG_H)

SLAVE_SRC  = $(wildcard jerimun_slave/*.cpp)
MASTER_SRC = $(wildcard jerimun_master/*.cpp)

SIM_CFLAGS = -O2 -Wall -Wextra -std=gnu11 -I/usr/include/simavr
SIM_LIBS   = -lsimavrparts -lsimavr -lpthread -lutil -lm

HOST_CXX   = g++
HOST_FLAGS = -std=c++17 -O1 -g -Wall -Wextra -Werror -fsanitize=address,undefined \
             -fno-sanitize-recover=all -fno-omit-frame-pointer -I$(LIB) -Ihost -DJM_HOST=1

.PHONY: all config slave master sim host sizes clean
all: slave master sim sizes

config: $(CONFIG_H)
$(CONFIG_H): tools/gen_config.py $(ARM_JSON) $(wildcard $(CAL_JSON))
	$(PYTHON) tools/gen_config.py --arm $(ARM_JSON) --calibration $(CAL_JSON) -o $@

slave:  $(BUILD)/jerimun_slave.hex
master: $(BUILD)/jerimun_master.hex
sim:    $(BUILD)/jerimun_sim

$(BUILD)/core/%.c.o: $(CORE_DIR)/%.c
	@mkdir -p $(dir $@)
	$(CC) -c $(CFLAGS) $< -o $@
$(BUILD)/core/%.cpp.o: $(CORE_DIR)/%.cpp
	@mkdir -p $(dir $@)
	$(CXX) -c $(CXXFLAGS) -w $< -o $@
$(BUILD)/core/%.S.o: $(CORE_DIR)/%.S
	@mkdir -p $(dir $@)
	$(CC) -c -x assembler-with-cpp $(COMMON) $< -o $@
$(BUILD)/core.a: $(CORE_OBJ)
	$(AR) rcs $@ $^

# A sketch: its .ino compiled as C++ with Arduino.h in front (as the IDE does), its own
# .cpp files, and the shared library; the core archive last.
define SKETCH
$(BUILD)/$(1)/%.o: $(1)/% $(LIB_HDR) | $(CONFIG_H)
	@mkdir -p $$(dir $$@)
	$(CXX) -c $(CXXFLAGS) $(WARN) -x c++ -include Arduino.h $$< -o $$@
$(BUILD)/$(1)/lib/%.o: $(LIB)/% $(LIB_HDR) | $(CONFIG_H)
	@mkdir -p $$(dir $$@)
	$(CXX) -c $(CXXFLAGS) $(WARN) $$< -o $$@
$(BUILD)/$(1).elf: $(BUILD)/$(1)/$(1).ino.o $(patsubst $(1)/%,$(BUILD)/$(1)/%.o,$(2)) \
                   $(patsubst $(LIB)/%,$(BUILD)/$(1)/lib/%.o,$(LIB_SRC)) $(BUILD)/core.a
	$(CC) $(LDFLAGS) -o $$@ $$^ -lm
endef
$(eval $(call SKETCH,jerimun_slave,$(SLAVE_SRC)))
$(eval $(call SKETCH,jerimun_master,$(MASTER_SRC)))

$(BUILD)/%.hex: $(BUILD)/%.elf
	avr-objcopy -O ihex -R .eeprom $< $@

# flash = .text + .data (the initialised data is stored in flash too); RAM = .data + .bss
sizes: $(BUILD)/jerimun_slave.elf $(BUILD)/jerimun_master.elf
	@for elf in $^; do \
	  set -- $$(avr-size -A $$elf | awk '$$1==".text"{t=$$2} $$1==".data"{d=$$2} $$1==".bss"{b=$$2} END{print t+d, d+b}'); \
	  printf '%-22s flash %5d / %d bytes   RAM %4d / %d bytes\n' $$(basename $$elf .elf) $$1 $(FLASH_LIMIT) $$2 $(RAM_LIMIT); \
	  if [ $$1 -gt $(FLASH_LIMIT) ] || [ $$2 -gt $(RAM_LIMIT) ]; then echo "error: $$elf is over budget"; exit 1; fi; \
	done

$(BUILD)/jerimun_sim: sim/jerimun_sim.c
	@mkdir -p $(BUILD)
	gcc $(SIM_CFLAGS) $< -o $@ $(SIM_LIBS)

# Host tests: the same protocol/validation sources, compiled for the PC with sanitizers.
HOST_SRC = $(filter-out $(LIB)/jm_platform_avr.cpp,$(LIB_SRC))
$(BUILD)/host/%: host/%.cpp $(HOST_SRC) $(LIB_HDR) | $(CONFIG_H)
	@mkdir -p $(dir $@)
	$(HOST_CXX) $(HOST_FLAGS) $< $(HOST_SRC) -o $@ -lm
host: $(BUILD)/host/check_poses $(BUILD)/host/fuzz_frames $(BUILD)/host/motion_steps

clean:
	rm -rf $(BUILD) $(CONFIG_H)

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
