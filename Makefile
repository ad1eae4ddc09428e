# SPDX-License-Identifier: Apache-2.0
# Entry points. `make demo` first, `make test` second (README). Every target that needs Debian
# packages installs the missing ones through scripts/deps.sh first.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
DATA ?=
DEMO_OUT ?= out/demo

.PHONY: all deps configure build test test-rtl bench-rtl demo bench bench-accuracy lint lint-rtl synth format clean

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

bench-rtl: build
	@$(BUILD)/bin/bench_rtl_speed

demo: build
	@bash scripts/demo.sh $(BUILD) $(DEMO_OUT)

bench: build
	@$(BUILD)/bin/bench_stereo_speed --benchmark_counters_tabular=true
	@if [ -x $(BUILD)/bin/bench_ground ]; then $(BUILD)/bin/bench_ground; fi

bench-accuracy: build
	@$(BUILD)/bin/bench_accuracy $(if $(DATA),--data $(DATA),) --json $(BUILD)/accuracy.json

lint: build
	@bash scripts/lint.sh $(BUILD)

lint-rtl: deps
	@bash scripts/lint-rtl.sh

synth: deps
	@SYNTH_OUT=$(CURDIR)/$(BUILD)/synth bash scripts/synth.sh

format:
	@git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format -i

clean:
	@rm -rf $(BUILD) out
