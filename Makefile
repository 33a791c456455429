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

# The main job. Today it stops at what exists: demonstrations recorded by simulated bilateral
# teleoperation (a small grid: A, B, C at a fast and a slow completion time, two each), judged, with plots
# of the letters and of the responses, and the pair's bilateral check on a scripted press-and-stroke
# motion. Training, autonomous operation and evaluation join it as they land (README, "Status").
demo: build
	@mkdir -p $(OUT)/demo
	$(BIN)/tempo-record --config data/configs/record-demo.json --out $(OUT)/demo/demos.h5 > $(OUT)/demo/record.json
	$(PYTHON) scripts/summarise_record.py $(OUT)/demo/record.json
	$(PYTHON) scripts/plot_letters.py $(OUT)/demo/demos.h5 $(OUT)/demo/letters.png
	$(PYTHON) scripts/plot_responses.py $(OUT)/demo/demos.h5 $(OUT)/demo/responses_ --demos demo_0 demo_4 demo_8
	$(BIN)/tempo-bilateral --config data/configs/sim.json --out $(OUT)/demo/bilateral.h5 > $(OUT)/demo/bilateral.json
	$(PYTHON) scripts/plot_responses.py $(OUT)/demo/bilateral.h5 $(OUT)/demo/bilateral_
	@echo "demo: results in $(OUT)/demo/ (record.json, demos.h5, letters.png, responses_*.png, bilateral.*)"

bench: build
	@mkdir -p $(OUT)/bench
	$(BUILD)/bench/bench_sim --benchmark_format=json --benchmark_out=$(OUT)/bench/bench_sim.json --benchmark_out_format=json > /dev/null
	$(PYTHON) scripts/bench_table.py $(OUT)/bench/bench_sim.json

clean:
	rm -rf $(BUILD) $(OUT)
