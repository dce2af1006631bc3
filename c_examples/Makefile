# The C and C++ examples of the lab2car API.
#
#   make -C c_examples        build liblab2car.a (cargo, release), build/minimal
#                             (C11) and build/plan_loop (C++17)
#   make -C c_examples run    ... and run them: minimal, then the 10 Hz loop
#                             with both of its planners (IDM, constant speed)
#   make -C c_examples clean  remove c_examples/build/
#
# Linking a C program against liblab2car.a needs the system libraries of the
# Rust standard library it contains (NATIVE_LIBS below, from
# `cargo rustc -p lab2car-capi --release --crate-type staticlib -- --print native-static-libs`).

ROOT  := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))..)
SRC   := $(ROOT)/c_examples
BUILD := $(SRC)/build

CARGO ?= cargo
CC    ?= cc
CXX   ?= c++

# Cargo's target directory (honours CARGO_TARGET_DIR and .cargo/config.toml).
TARGET_DIR ?= $(shell cd '$(ROOT)' && '$(CARGO)' metadata --format-version 1 --no-deps 2>/dev/null \
                | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
ifeq ($(strip $(TARGET_DIR)),)
TARGET_DIR := $(ROOT)/target
endif
LIB := $(TARGET_DIR)/release/liblab2car.a

NATIVE_LIBS := -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc
CFLAGS_EX   := -std=c11 -Wall -Wextra -Werror -pedantic -O2 -I$(ROOT)/include $(EXTRA_CFLAGS)
CXXFLAGS_EX := -std=c++17 -Wall -Wextra -Werror -pedantic -O2 -I$(ROOT)/include $(EXTRA_CFLAGS)

.PHONY: all run clean FORCE

all: $(BUILD)/minimal $(BUILD)/plan_loop

run: $(BUILD)/minimal $(BUILD)/plan_loop
	'$(BUILD)/minimal'
	@echo
	'$(BUILD)/plan_loop' idm
	@echo
	'$(BUILD)/plan_loop' constant

# Always ask cargo: it knows whether the library is up to date.
$(LIB): FORCE
	cd '$(ROOT)' && '$(CARGO)' build --release -p lab2car-capi --target-dir '$(TARGET_DIR)'

$(BUILD):
	mkdir -p '$@'

$(BUILD)/minimal: $(SRC)/minimal.c $(ROOT)/include/lab2car.h $(LIB) $(SRC)/Makefile | $(BUILD)
	$(CC) $(CFLAGS_EX) -o '$@' '$(SRC)/minimal.c' '$(LIB)' $(NATIVE_LIBS)

$(BUILD)/plan_loop: $(SRC)/plan_loop.cpp $(ROOT)/include/lab2car.h $(ROOT)/include/lab2car.hpp $(LIB) $(SRC)/Makefile | $(BUILD)
	$(CXX) $(CXXFLAGS_EX) -o '$@' '$(SRC)/plan_loop.cpp' '$(LIB)' $(NATIVE_LIBS)

clean:
	rm -rf '$(BUILD)'

FORCE:
