# Makefile — the front door: make, make run, make test, make bench, make asan, make fuzz. CMake does the building.
BOARD     ?= host-sim
BUILD_DIR ?= build
ASAN_DIR  ?= build-asan
JOBS      ?= $(shell nproc 2>/dev/null || echo 2)
WERROR    ?= ON
CMAKE_ARGS ?=

.PHONY: all deps configure build run test asan bench boards lint arm-check fuzz clean

all: build

deps:
	@ci/deps.sh

configure: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHC_BOARD=$(BOARD) -DHC_WERROR=$(WERROR) $(CMAKE_ARGS) >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

run: build
	exec $(BUILD_DIR)/headcount run --board board/$(BOARD) $(ARGS)

test: build
	ci/check_firmware_includes.sh
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS) --timeout 900

asan: deps
	@cmake -S . -B $(ASAN_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DHC_BOARD=$(BOARD) -DHC_WERROR=$(WERROR) -DHC_SANITIZE=ON -DHC_BUILD_BENCH=OFF $(CMAKE_ARGS) >/dev/null
	@cmake --build $(ASAN_DIR) -j $(JOBS) --target hc_unit_tests headcount
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(ASAN_DIR) --output-on-failure -j $(JOBS) -L unit -LE alloc --timeout 900

# Every other board's profile must compile too (the firmware binary only; its tests run on host-sim).
boards: deps
	@for b in $$(ls board); do [ "$$b" = "$(BOARD)" ] && continue; \
	  echo "== board $$b"; \
	  cmake -S . -B build-board-$$b -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHC_BOARD=$$b -DHC_WERROR=$(WERROR) -DHC_BUILD_BENCH=OFF $(CMAKE_ARGS) >/dev/null && \
	  cmake --build build-board-$$b -j $(JOBS) --target headcount || exit 1; done

bench: build
	@ci/bench.sh $(BUILD_DIR)

lint:
	ci/check_firmware_includes.sh

# The vision core bit-identical on aarch64 (cross-built, run under qemu) and x86-64: ci/arm_check.sh.
arm-check:
	ci/arm_check.sh

# libFuzzer + ASan/UBSan harnesses (tests/fuzz/) for everything that parses outside bytes, FUZZ_SECONDS (60) each: ci/fuzz.sh.
fuzz:
	ci/fuzz.sh

clean:
	rm -rf $(BUILD_DIR) $(ASAN_DIR) build-board-*
