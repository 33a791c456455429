# tempo: experiments and checks. `make demo` runs the main job, `make test` builds and runs the tests.
# Both install the Debian packages they need first (scripts/setup.sh; a no-op when all are there).

PYTHON ?= /usr/bin/python3
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release
OUT ?= out
BIN = $(BUILD)/apps

.PHONY: all setup build test demo bench clean

all: build

setup:
	@scripts/setup.sh

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_FLAGS) -DTEMPO_PYTHON=$(PYTHON)

build: setup $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure

# The main job. Today it stops at what exists: the simulated pair under bilateral control on a scripted
# press-and-stroke motion (tracking and force errors as JSON, the 1 kHz log as HDF5 and a plot). The
# recorder, training and evaluation stages join it as they land (README, "Status").
demo: build
	@mkdir -p $(OUT)/demo
	$(BIN)/tempo-bilateral --config data/configs/sim.json --out $(OUT)/demo/bilateral.h5 | tee $(OUT)/demo/bilateral.json
	$(PYTHON) scripts/plot_responses.py $(OUT)/demo/bilateral.h5 $(OUT)/demo/bilateral_
	@echo "demo: results in $(OUT)/demo/"

bench: build
	@mkdir -p $(OUT)/bench
	$(BUILD)/bench/bench_sim --benchmark_format=json --benchmark_out=$(OUT)/bench/bench_sim.json --benchmark_out_format=json > /dev/null
	$(PYTHON) scripts/bench_table.py $(OUT)/bench/bench_sim.json

clean:
	rm -rf $(BUILD) $(OUT)
