# C and C++ tests of the lab2car C ABI.
#
#   make -C ffi_tests check    build liblab2car.a (cargo, release), build the
#                              six tests (test_ffi.c/.cpp: baseline API;
#                              test_maneuver.c/.cpp: l2c_init and
#                              l2c_extract_maneuver; test_plan.c/.cpp: l2c_plan
#                              and l2c_solve_mpc) with ASan + UBSan, run all
#   make -C ffi_tests clean    remove ffi_tests/build/
#
# Variables: CARGO (set by `cargo test`, else `cargo`), CC, CXX,
# EXTRA_CFLAGS (e.g. -DNDEBUG; -DL2C_OPEN_DEFECTS_FAIL turns the NOTE lines
# of test_plan's open library defects into failures), TARGET_DIR (cargo's
# target directory; by default asked from `cargo metadata`, so that
# CARGO_TARGET_DIR and .cargo/config.toml are honoured).

ROOT  := $(abspath $(dir $(lastword $(MAKEFILE_LIST)))..)
SRC   := $(ROOT)/ffi_tests
BUILD := $(SRC)/build

CARGO ?= cargo
CC    ?= cc
CXX   ?= c++

TARGET_DIR ?= $(shell cd '$(ROOT)' && '$(CARGO)' metadata --format-version 1 --no-deps 2>/dev/null \
                | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
ifeq ($(strip $(TARGET_DIR)),)
TARGET_DIR := $(ROOT)/target
endif
LIB    := $(TARGET_DIR)/release/liblab2car.a
SO     := $(TARGET_DIR)/release/liblab2car.so
HEADER := $(ROOT)/include/lab2car.h

# System libraries the Rust std inside the static library needs, from
# `cargo rustc -p lab2car-capi --release --crate-type staticlib -- --print native-static-libs`.
NATIVE_LIBS := -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc

SAN      := -fsanitize=address,undefined -fno-sanitize-recover=all
WARN     := -Wall -Wextra -Werror -pedantic
CFLAGS_T := -std=c11 $(WARN) $(SAN) -g -I$(ROOT)/include $(EXTRA_CFLAGS)
CXXFLAGS_T := -std=c++17 $(WARN) $(SAN) -g -I$(ROOT)/include $(EXTRA_CFLAGS)

# Leak checking needs ptrace, which some containers forbid; the library
# never allocates, so nothing is lost by turning it off.
ASAN_OPTIONS  ?= detect_leaks=0:halt_on_error=1
UBSAN_OPTIONS ?= print_stacktrace=1:halt_on_error=1
export ASAN_OPTIONS UBSAN_OPTIONS

.PHONY: check lib clean FORCE

TESTS := test_ffi_c test_ffi_cpp test_maneuver_c test_maneuver_cpp test_plan_c test_plan_cpp test_hpp_cpp

check: $(addprefix $(BUILD)/,$(TESTS))
	@echo "== exported symbols of liblab2car.so: only l2c_*, and every function of the header =="
	@bad=$$(nm -D --defined-only '$(SO)' | awk '{print $$3}' | grep -v '^l2c_' || true); \
	if [ -n "$$bad" ]; then echo "liblab2car.so exports symbols outside l2c_*:"; echo "$$bad"; exit 1; fi; \
	for f in $$(grep -o '^[a-z0-9_ ]*[ *]\(l2c_[a-z_0-9]*\)(' '$(HEADER)' | grep -o 'l2c_[a-z_0-9]*(' | tr -d '('); do \
	    nm -D --defined-only '$(SO)' | awk '{print $$3}' | grep -qx "$$f" || { echo "liblab2car.so lacks $$f"; exit 1; }; \
	done; echo "ok: only l2c_* exported, every header function present"
	@echo "== C11 test (test_ffi.c) =="
	@status=0; \
	'$(BUILD)/test_ffi_c' || { echo "test_ffi_c FAILED (exit $$?)"; status=1; }; \
	echo "== C++17 test (test_ffi.cpp) =="; \
	'$(BUILD)/test_ffi_cpp' || { echo "test_ffi_cpp FAILED (exit $$?)"; status=1; }; \
	echo "== C11 test (test_maneuver.c) =="; \
	'$(BUILD)/test_maneuver_c' || { echo "test_maneuver_c FAILED (exit $$?)"; status=1; }; \
	echo "== C++17 test (test_maneuver.cpp) =="; \
	'$(BUILD)/test_maneuver_cpp' || { echo "test_maneuver_cpp FAILED (exit $$?)"; status=1; }; \
	echo "== C11 test (test_plan.c) =="; \
	'$(BUILD)/test_plan_c' || { echo "test_plan_c FAILED (exit $$?)"; status=1; }; \
	echo "== C++17 test (test_plan.cpp) =="; \
	'$(BUILD)/test_plan_cpp' || { echo "test_plan_cpp FAILED (exit $$?)"; status=1; }; \
	echo "== C++17 wrapper test (test_hpp.cpp) =="; \
	'$(BUILD)/test_hpp_cpp' || { echo "test_hpp_cpp FAILED (exit $$?)"; status=1; }; \
	exit $$status

lib: $(LIB)

# Always ask cargo: it knows whether the library is up to date.
$(LIB): FORCE
	cd '$(ROOT)' && '$(CARGO)' build --release -p lab2car-capi --target-dir '$(TARGET_DIR)'

$(BUILD):
	mkdir -p '$@'

$(BUILD)/test_ffi_c: $(SRC)/test_ffi.c $(SRC)/check.h $(HEADER) $(LIB) $(SRC)/Makefile | $(BUILD)
	$(CC) $(CFLAGS_T) -o '$@' '$(SRC)/test_ffi.c' '$(LIB)' $(NATIVE_LIBS)

$(BUILD)/test_ffi_cpp: $(SRC)/test_ffi.cpp $(HEADER) $(LIB) $(SRC)/Makefile | $(BUILD)
	$(CXX) $(CXXFLAGS_T) -o '$@' '$(SRC)/test_ffi.cpp' '$(LIB)' $(NATIVE_LIBS)

$(BUILD)/test_maneuver_c: $(SRC)/test_maneuver.c $(SRC)/check.h $(HEADER) $(LIB) $(SRC)/Makefile | $(BUILD)
	$(CC) $(CFLAGS_T) -o '$@' '$(SRC)/test_maneuver.c' '$(LIB)' $(NATIVE_LIBS)

$(BUILD)/test_maneuver_cpp: $(SRC)/test_maneuver.cpp $(HEADER) $(LIB) $(SRC)/Makefile | $(BUILD)
	$(CXX) $(CXXFLAGS_T) -o '$@' '$(SRC)/test_maneuver.cpp' '$(LIB)' $(NATIVE_LIBS)

$(BUILD)/test_plan_c: $(SRC)/test_plan.c $(SRC)/check.h $(HEADER) $(LIB) $(SRC)/Makefile | $(BUILD)
	$(CC) $(CFLAGS_T) -o '$@' '$(SRC)/test_plan.c' '$(LIB)' $(NATIVE_LIBS)

$(BUILD)/test_plan_cpp: $(SRC)/test_plan.cpp $(HEADER) $(LIB) $(SRC)/Makefile | $(BUILD)
	$(CXX) $(CXXFLAGS_T) -o '$@' '$(SRC)/test_plan.cpp' '$(LIB)' $(NATIVE_LIBS)

$(BUILD)/test_hpp_cpp: $(SRC)/test_hpp.cpp $(SRC)/check.h $(HEADER) $(ROOT)/include/lab2car.hpp $(LIB) $(SRC)/Makefile | $(BUILD)
	$(CXX) $(CXXFLAGS_T) -fno-exceptions -o '$@' '$(SRC)/test_hpp.cpp' '$(LIB)' $(NATIVE_LIBS)

clean:
	rm -rf '$(BUILD)'

FORCE:
