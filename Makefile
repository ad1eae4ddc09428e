# SPDX-License-Identifier: Apache-2.0
# Entry points. `make demo` first, `make test` second (README). Every target that needs Debian
# packages installs the missing ones through scripts/deps.sh first.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
DATA ?=
DEMO_OUT ?= out/demo

.PHONY: all deps configure build test test-rtl test-rtl-full bench-rtl demo bench bench-engine bench-accuracy bench-link soak-link lint lint-rtl synth synth-stages format clean fuzz synth-board bench-flash cross test-arm package test-sanitize eval-sweep

all: build

deps:
	@bash scripts/deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The RTL regression alone (it is also part of `make test`).
test-rtl: build
	@cd $(BUILD) && ctest --output-on-failure -R 'Rtl'

# The full RTL matrix: every F (1, 2, 4, 8) x D (32, 64, 128) x census window Verilated in its own
# build folder (GLASSES_RTL_FULL; hours of Verilator builds), then the RTL tests on all of them.
test-rtl-full: deps
	@cmake -S . -B $(BUILD)/rtl-full -G Ninja -DCMAKE_BUILD_TYPE=Release -DGLASSES_RTL=ON -DGLASSES_RTL_FULL=ON $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(BUILD)/rtl-full -j $(JOBS) --target test_rtl test_rtl_sva test_rtl_registers
	@cd $(BUILD)/rtl-full && ctest --output-on-failure -R 'Rtl'

bench-rtl: build
	@$(BUILD)/bin/bench_rtl_speed

# The newcomer's first command: installs the demo's packages only (deps.sh demo), builds only the
# development `glasses` (no tests, no RTL) in its own folder, then runs it on shipped data.
DEMO_BUILD ?= $(BUILD)/demo
demo:
	@bash scripts/demo.sh $(DEMO_BUILD) $(DEMO_OUT)

# ARM device builds (cmake/toolchain-*.cmake, Debian multiarch, tests under qemu-user; README,
# "Deploying on an Odroid"). `make test-arm` compares the test list with x86's device build.
ARCH ?=
CROSS_ARCH = $(or $(ARCH),arm64)
PACKAGE_ARCH = $(or $(ARCH),$(shell dpkg --print-architecture))
cross:
	@bash scripts/deps.sh cross --arch $(CROSS_ARCH)
	@bash tests/deploy/test_arm.sh build $(CROSS_ARCH) $(abspath $(BUILD))/cross-$(CROSS_ARCH)
test-arm:
	@bash scripts/deps.sh test cross --arch $(CROSS_ARCH)
	@bash tests/deploy/test_arm.sh test $(CROSS_ARCH) $(abspath $(BUILD))/cross-$(CROSS_ARCH) \
	  $(abspath $(BUILD))/device-x86-list
# The Debian package (packaging/): $(BUILD)/package-ARCH/package/glasses_VERSION_ARCH.deb.
package:
	@bash scripts/deps.sh test $(if $(filter-out $(shell dpkg --print-architecture),$(PACKAGE_ARCH)),cross --arch $(PACKAGE_ARCH))
	@bash packaging/make_package.sh $(PACKAGE_ARCH) $(abspath $(BUILD))/package-$(PACKAGE_ARCH)

bench: build
	@$(BUILD)/bin/bench_stereo_speed --benchmark_counters_tabular=true
	@if [ -x $(BUILD)/bin/bench_ground ]; then $(BUILD)/bin/bench_ground; fi
	@if [ -x $(BUILD)/bin/bench_host ]; then $(BUILD)/bin/bench_host; fi

# Every table of the README's fast-engine speed section (SGBM ratios, two-thread ceiling, targets).
bench-engine: build
	@scripts/bench_engine.sh $(BUILD)

# The host's side of the link: 752x480 disparity at 60 fps through parser and frame ring.
bench-link: build
	@$(BUILD)/bin/bench_link --benchmark_counters_tabular=true

# An hour of 320x240 frames at 20 fps (72,000, unpaced) with random faults through the device
# model: every frame delivered bit-exact or counted (a 2,000-frame version runs in `make test`).
soak-link: build
	@$(BUILD)/bin/soak_link --frames 72000

# A full XC6SLX75 bitstream written and read back through the emulated glasses (libusb, umockdev;
# several minutes), then a power cut at every operation of a 64 KiB image's update.
bench-flash: build
	@umockdev-wrapper $(BUILD)/bin/bench_flash_device
	@umockdev-wrapper $(BUILD)/bin/bench_flash_device --power-cuts 0

# The evaluation sweep (docs/simulator.md, "Sweep"): both sweep walks over the whole grid (116 walks
# of 20 s, 46,400 frames at 320x240: 438 s of CPU, 49 min on the loaded shared machine). The table to
# stdout, everything to $(EVAL_SWEEP_JSON). EVAL_SWEEP_SIZE=752x480 renders at the sensor's native
# size (EVAL_SWEEP_RIG=CALIB.yaml with any calibration's rig). `make test` runs the quick subset
# (evaluate_sweep_test).
EVAL_SWEEP_JSON ?= $(BUILD)/eval-sweep.json
EVAL_SWEEP_RIG ?=
EVAL_SWEEP_SIZE ?=
eval-sweep: build
	@$(BUILD)/bin/glasses sim evaluate --sweep full --scenario sim/scenarios/sweep_free.yaml \
	  sim/scenarios/sweep_obstacles.yaml --json $(EVAL_SWEEP_JSON) \
	  $(if $(EVAL_SWEEP_RIG),--rig-calibration $(EVAL_SWEEP_RIG)) \
	  $(if $(EVAL_SWEEP_SIZE),--size $(EVAL_SWEEP_SIZE))

bench-accuracy: build
	@$(BUILD)/bin/bench_accuracy $(if $(DATA),--data $(DATA),) --json $(BUILD)/accuracy.json

lint: build
	@bash scripts/lint.sh $(BUILD)

lint-rtl: deps
	@bash scripts/lint-rtl.sh

synth: deps
	@SYNTH_OUT=$(CURDIR)/$(BUILD)/synth bash scripts/synth.sh
# Resources per stage against the folding F (hierarchical synthesis; SYNTH_STAGES='640x480_D64 1 2 4').
SYNTH_STAGES ?= 640x480_D64 1 2 4
synth-stages: deps
	@SYNTH_OUT=$(CURDIR)/$(BUILD)/synth-stages bash scripts/synth_stages.sh $(SYNTH_STAGES)
synth-board: deps ; @SYNTH_OUT=$(CURDIR)/$(BUILD)/synth-board bash scripts/synth_board.sh

# libFuzzer targets (tests/fuzz/README.md): clang build in $(FUZZ_BUILD), each target FUZZ_RUNS inputs
# (at most FUZZ_TIME s); prints executions, exec/s, coverage and crashes per target.
FUZZ_BUILD ?= $(CURDIR)/$(BUILD)/fuzz
FUZZ_RUNS ?= 100000
FUZZ_TIME ?= 3600
fuzz: deps
	@bash scripts/fuzz.sh --build $(FUZZ_BUILD) --runs $(FUZZ_RUNS) --time $(FUZZ_TIME)

# ASan+UBSan build of the whole suite (RTL off) and a TSan run of the threaded parts, in
# $(BUILD)/asan and $(BUILD)/tsan (scripts/sanitize.sh; README, "Sanitizers and faults").
# Not part of `make test`: it takes longer than the CI budget leaves (README).
test-sanitize:
	@bash scripts/deps.sh test
	@bash scripts/sanitize.sh --asan-build $(abspath $(BUILD))/asan --tsan-build $(abspath $(BUILD))/tsan --jobs $(JOBS)

format:
	@git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format -i

clean:
	@rm -rf $(BUILD) out
