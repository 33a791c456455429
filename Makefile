# tempo: experiments and checks. `make demo` runs the main job, `make test` builds and runs the tests.
# Both install the Debian packages they need first (scripts/setup.sh; a no-op when all are there).

PYTHON ?= /usr/bin/python3
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release
OUT ?= out
BIN = $(BUILD)/apps

.PHONY: all setup build test demo bench bench-train clean

all: build

setup:
	@scripts/setup.sh

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_FLAGS) -DTEMPO_PYTHON=$(PYTHON)

build: setup $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure

# The main job: the pipeline on a small default config. Demonstrations recorded by simulated bilateral
# teleoperation (A, B, C at a fast and a slow completion time, two each), judged and plotted; the pair's
# bilateral check; the training set; a short training of one variant with its loss curve; the model's
# offline (teacher-forced) predictions on the validation split. Autonomous operation and the trial grid join
# it as they land (README, "Status").
demo: build
	@mkdir -p $(OUT)/demo
	$(BIN)/tempo-record --config data/configs/record-demo.json --out $(OUT)/demo/demos.h5 > $(OUT)/demo/record.json
	$(PYTHON) scripts/summarise_record.py $(OUT)/demo/record.json
	$(PYTHON) scripts/plot_letters.py $(OUT)/demo/demos.h5 $(OUT)/demo/letters.png
	$(PYTHON) scripts/plot_responses.py $(OUT)/demo/demos.h5 $(OUT)/demo/responses_ --demos demo_0 demo_4 demo_8
	$(BIN)/tempo-bilateral --config data/configs/sim.json --out $(OUT)/demo/bilateral.h5 > $(OUT)/demo/bilateral.json
	$(PYTHON) scripts/plot_responses.py $(OUT)/demo/bilateral.h5 $(OUT)/demo/bilateral_
	$(BIN)/tempo-prepare --config data/configs/prepare.json --in $(OUT)/demo/demos.h5 --out $(OUT)/demo/dataset.h5 > $(OUT)/demo/prepare.json
	$(BIN)/tempo-train --config data/configs/train-demo.json --data $(OUT)/demo/dataset.h5 --out $(OUT)/demo/si-tl > $(OUT)/demo/train.json
	$(PYTHON) scripts/plot_training.py $(OUT)/demo/training.png $(OUT)/demo/si-tl
	$(BIN)/tempo-evaluate offline --model $(OUT)/demo/si-tl/model.h5 --data $(OUT)/demo/dataset.h5 --out $(OUT)/demo/offline.h5 > $(OUT)/demo/offline.json
	@cat $(OUT)/demo/offline.json
	@echo "demo: results in $(OUT)/demo/ (record.json, demos.h5, letters.png, responses_*.png, bilateral.*, dataset.h5, si-tl/, training.png, offline.*)"

bench: build
	@mkdir -p $(OUT)/bench
	$(BUILD)/bench/bench_sim --benchmark_format=json --benchmark_out=$(OUT)/bench/bench_sim.json --benchmark_out_format=json > /dev/null
	$(PYTHON) scripts/bench_table.py $(OUT)/bench/bench_sim.json

# One training iteration of the paper's configuration in tempo-train and in PyTorch from Python, same
# dataset (the 90 default demonstrations), same run (bench/bench_train.sh).
$(OUT)/bench/demos.h5: | build
	@mkdir -p $(OUT)/bench
	$(BIN)/tempo-record --quiet --out $@ > /dev/null
$(OUT)/bench/dataset.h5: $(OUT)/bench/demos.h5
	$(BIN)/tempo-prepare --in $< --out $@ > /dev/null
bench-train: build $(OUT)/bench/dataset.h5
	bash bench/bench_train.sh $(BIN) $(PYTHON) $(OUT)/bench/dataset.h5

clean:
	rm -rf $(BUILD) $(OUT)
