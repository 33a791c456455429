# tempo: experiments and checks. `make demo` runs the main job, `make test` builds and runs the tests.
# Both install the Debian packages they need first (scripts/setup.sh; a no-op when all are there).

PYTHON ?= /usr/bin/python3
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release
OUT ?= out
BIN = $(BUILD)/apps

.PHONY: all setup build test test-sanitize lint fuzz demo reproduce reproduce-figures reproduce-paper reproduce-jobs reproduce-slurm study study-slurm study-status bench bench-train clean

all: build

setup:
	@scripts/setup.sh

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_FLAGS) -DTEMPO_PYTHON=$(PYTHON)

build: setup $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure

# The whole test suite under AddressSanitizer and UndefinedBehaviorSanitizer, in a build of its own.
test-sanitize: setup
	cmake -S . -B $(BUILD)-asan -G Ninja -DTEMPO_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTEMPO_BUILD_BENCH=OFF \
	  -DTEMPO_PYTHON=$(PYTHON)
	cmake --build $(BUILD)-asan -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir $(BUILD)-asan -j $(JOBS) --output-on-failure

# clang-tidy (Debian's) over lib/ and apps/ with the checks of .clang-tidy (parameter names as declared,
# narrowing, use after move); every finding an error.
lint: build
	@scripts/setup.sh clang-tidy
	run-clang-tidy -p $(BUILD) -quiet -j $(JOBS) "$(CURDIR)/(lib|apps)/"

# libFuzzer on the config loaders, the CSV import and the UDP device packets (fuzz/), under ASan and UBSan,
# FUZZ_SECONDS per target, in a clang build of its own without libtorch. Seeds: the shipped and the bad
# configs, small CSV logs (fuzz/seeds/csv, cut from tests/tools/make_csv.py's), one packet of each kind
# (fuzz/seeds/packet, written from docs/devices.md's layout); what it finds goes to build-fuzz/.
FUZZ_SECONDS ?= 120
fuzz:
	@scripts/setup.sh clang libclang-rt-dev
	cmake -S . -B build-fuzz -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DTEMPO_FUZZ=ON \
	  -DCMAKE_BUILD_TYPE=RelWithDebInfo
	cmake --build build-fuzz -j $(JOBS)
	@mkdir -p build-fuzz/corpus/config build-fuzz/corpus/csv
	build-fuzz/fuzz/fuzz_config -max_total_time=$(FUZZ_SECONDS) -artifact_prefix=build-fuzz/ \
	  build-fuzz/corpus/config data/configs data/robots $(wildcard tests/bad_configs/*)
	build-fuzz/fuzz/fuzz_csv_import -max_total_time=$(FUZZ_SECONDS) -artifact_prefix=build-fuzz/ \
	  build-fuzz/corpus/csv fuzz/seeds/csv
	@mkdir -p build-fuzz/corpus/packet
	build-fuzz/fuzz/fuzz_device_packet -max_total_time=$(FUZZ_SECONDS) -artifact_prefix=build-fuzz/ \
	  build-fuzz/corpus/packet fuzz/seeds/packet

# The main job: the pipeline on a small default config. Demonstrations recorded by simulated bilateral
# teleoperation (A, B, C at a fast and a slow completion time, two each), judged and plotted; the pair's
# bilateral check; the training set; a short training of one variant with its loss curve; the model's
# offline (teacher-forced) predictions on the validation split; one autonomous rollout (A at 3 s); the model
# and the baseline (the demonstrations played back) on a small trial grid, with its table and figures.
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
	$(BIN)/tempo-run --model $(OUT)/demo/si-tl/model.h5 --task A --time 3 --out $(OUT)/demo/rollout_A_3s.h5 > $(OUT)/demo/rollout_A_3s.json
	rm -rf $(OUT)/demo/evaluate  # a rerun's model is a new one: its grid starts afresh
	$(BIN)/tempo-evaluate --config data/configs/evaluate-demo.json --model $(OUT)/demo/si-tl/model.h5 --baseline $(OUT)/demo/demos.h5 --out $(OUT)/demo/evaluate
	$(PYTHON) scripts/plot_evaluation.py $(OUT)/demo/evaluate
	@echo "demo: results in $(OUT)/demo/ (record.json, demos.h5, letters.png, responses_*.png, bilateral.*, dataset.h5, si-tl/, training.png, offline.*, rollout_A_3s.*, evaluate/)"

# The experiment: the 90 demonstrations of the steady operator (data/configs/record.json), the four variants
# trained with the recommended recipe (data/configs/train.json on the dataset of data/configs/prepare.json:
# docs/autonomy.md) for each seed of SEEDS (independent trainings, run in parallel under make -j), each
# variant's seeds run as one ensemble
# ($(RESULTS)/models/<variant>/ensemble.json, the mean of their predictions), told the completion time by a
# time map fitted on a calibration grid (SI-TI, SL-TL, SL-TI: timed.json), the full grid with extrapolation
# (sharded over JOBS processes and merged, the replica stiffened in autonomy: data/configs/run.json), the
# table and the figures, all in $(RESULTS). With one seed the model itself is judged.
# `make reproduce-paper` is the paper's exact configuration (8 x 50, whole sequences, a fixed model rate, one
# seed; the operator's minimum-jerk strokes and the demonstrations' gains in autonomy) into results/paper/.
# Any other configuration runs the same way (RECORD_CONFIG, PREPARE_CONFIG, TRAIN_CONFIG, EVALUATE_CONFIG,
# SEEDS, VARIANTS, RESULTS).
RESULTS ?= results/reproduce
VARIANTS = SI-TI SL-TL SI-TL SL-TI
SEEDS ?= 1 2
RECORD_CONFIG ?= data/configs/record.json
PREPARE_CONFIG ?= data/configs/prepare.json
TRAIN_CONFIG ?= data/configs/train.json
EVALUATE_CONFIG ?= data/configs/evaluate.json
TRAIN_THREADS ?= 1
SHARDS = $(shell seq 0 $$(($(JOBS) - 1)))
# One folder per shard of a JOBS-way split; its `complete` stamp is made when its grid finished (a killed
# shard leaves a partial trials.json and no stamp, so the next make resumes it).
SHARD_STAMPS = $(foreach k,$(SHARDS),$(RESULTS)/evaluate/shard_$(k)_of_$(JOBS)/complete)
# The variant's seeds as one model: the ensemble of its seeds, or with one seed its model.
ifeq ($(words $(SEEDS)),1)
trained = $(RESULTS)/models/$(1)/s$(SEEDS)/model.h5
else
trained = $(RESULTS)/models/$(1)/ensemble.json
endif
# The variants told another completion time than the one asked for, by a time map fitted on the calibration
# grid (CALIBRATE_CONFIG, under the same run config as EVALUATE_CONFIG's; scripts/fit_time_map.py,
# docs/results/study-time-map.md): $(RESULTS)/models/<variant>/timed.json. Empty: none.
TIME_MAP_VARIANTS ?= SI-TI SL-TL SL-TI
CALIBRATE_CONFIG ?= data/configs/evaluate-calibrate.json
# What the grid judges per variant.
MODELS = $(foreach v,$(VARIANTS),$(if $(filter $(v),$(TIME_MAP_VARIANTS)),$(RESULTS)/models/$(v)/timed.json,$(call trained,$(v))))

comma := ,
empty :=
space := $(empty) $(empty)

# Keep every file of the chain (models, shards): none is an intermediate to delete.
.SECONDARY:

reproduce: build
	$(MAKE) -j $(JOBS) $(RESULTS)/evaluate/summary.json
	$(MAKE) --no-print-directory reproduce-figures
# The figures and the table of a finished grid (also the last job of `make reproduce-slurm`).
reproduce-figures: $(RESULTS)/evaluate/summary.json
	$(PYTHON) scripts/plot_evaluation.py $(RESULTS)/evaluate
	$(PYTHON) scripts/plot_training.py $(RESULTS)/training.png $(foreach v,$(VARIANTS),$(foreach s,$(SEEDS),$(RESULTS)/models/$(v)/s$(s)))
	@cat $(RESULTS)/evaluate/table.md
reproduce-paper:
	$(MAKE) reproduce RESULTS=results/paper RECORD_CONFIG=data/configs/record-paper.json \
	  PREPARE_CONFIG=data/configs/prepare-paper.json TRAIN_CONFIG=data/configs/train-paper.json \
	  EVALUATE_CONFIG=data/configs/evaluate-paper.json SEEDS=1 TIME_MAP_VARIANTS=
$(RESULTS)/demos.h5: $(RECORD_CONFIG)
	@mkdir -p $(RESULTS)
	$(BIN)/tempo-record --config $(RECORD_CONFIG) --out $@ > $(RESULTS)/record.json
$(RESULTS)/dataset.h5: $(RESULTS)/demos.h5 $(PREPARE_CONFIG)
	$(BIN)/tempo-prepare --config $(PREPARE_CONFIG) --in $< --out $@ > $(RESULTS)/prepare.json
# A stopped training (SIGTERM, a killed job) continues where it stopped when make runs again, from a
# checkpoint newer than the dataset (one of an older dataset cannot continue: the training starts afresh).
# The target's stem is VARIANT/sSEED.
$(RESULTS)/models/%/model.h5: $(RESULTS)/dataset.h5 $(TRAIN_CONFIG)
	@mkdir -p $(@D)
	$(BIN)/tempo-train --config $(TRAIN_CONFIG) --variant $(patsubst %/,%,$(dir $*)) \
	  --seed $(patsubst s%,%,$(notdir $*)) --threads $(TRAIN_THREADS) --data $< --out $(@D) \
	  $$([ $(@D)/checkpoint_last.h5 -nt $< ] && echo --resume) > $(@D)/train.json.tmp && mv $(@D)/train.json.tmp $(@D)/train.json
# An ensemble manifest (schemas/model.md, "Ensembles"): the variant's trained seeds, relative to it. Its
# temporary file is the process's own: under a scheduler each grid shard's make may write it at once.
$(RESULTS)/models/%/ensemble.json: $(foreach s,$(SEEDS),$(RESULTS)/models/%/s$(s)/model.h5)
	@echo '{"tempo_kind": "ensemble", "members": [$(subst $(space),$(comma),$(foreach s,$(SEEDS),"s$(s)/model.h5"))]}' > $@.$$$$.tmp \
	  && mv $@.$$$$.tmp $@
# The calibration grid of a variant's model, then its time map (members relative to the map).
define time_map_rules
$(RESULTS)/models/$(1)/calibrate/trials.json: $(call trained,$(1)) $(CALIBRATE_CONFIG) $(wildcard data/configs/run*.json)
	rm -rf $$(@D)
	$(BIN)/tempo-evaluate --config $(CALIBRATE_CONFIG) --model $(call trained,$(1)) --out $$(@D) --jobs $(JOBS) --quiet
$(RESULTS)/models/$(1)/timed.json: $(RESULTS)/models/$(1)/calibrate/trials.json scripts/fit_time_map.py
	$(PYTHON) scripts/fit_time_map.py $$< --label $(1) --model $(call trained,$(1)) --out $$@
endef
$(foreach v,$(TIME_MAP_VARIANTS),$(eval $(call time_map_rules,$(v))))
# A shard whose stamp is older than the models holds another grid's trials: it starts afresh.
$(RESULTS)/evaluate/shard_%/complete: $(MODELS) $(EVALUATE_CONFIG) $(wildcard data/configs/run*.json)
	@if [ -f $@ ]; then rm -rf $(@D); fi
	$(BIN)/tempo-evaluate --config $(EVALUATE_CONFIG) --model $(MODELS) --baseline $(RESULTS)/demos.h5 \
	  --shard $(firstword $(subst _of_, ,$*))/$(JOBS) --jobs 1 --out $(@D) --quiet
	@touch $@
$(RESULTS)/evaluate/summary.json: $(SHARD_STAMPS)
	$(BIN)/tempo-evaluate merge --out $(@D) $(^D) > /dev/null

# The same chain as jobs for a scheduler (scripts/slurm.py, docs/cluster.md): `make reproduce-jobs` writes
# $(RESULTS)/jobs.json (each group's targets of this Makefile, made by `make TARGET` with these variables),
# `make reproduce-slurm` submits it (SLURM_ARGS: --account, --partition, --qos, --set).
json_list = $(subst $(space),$(comma),$(foreach x,$(1),"$(x)"))
REPRODUCE_VARS = RESULTS RECORD_CONFIG PREPARE_CONFIG TRAIN_CONFIG EVALUATE_CONFIG CALIBRATE_CONFIG SEEDS \
  VARIANTS TIME_MAP_VARIANTS JOBS TRAIN_THREADS BIN PYTHON
TRAINED = $(foreach v,$(VARIANTS),$(foreach s,$(SEEDS),$(RESULTS)/models/$(v)/s$(s)/model.h5))
define MAPS_GROUP

  {"name": "maps", "targets": [$(call json_list,$(foreach v,$(TIME_MAP_VARIANTS),$(RESULTS)/models/$(v)/timed.json))], "after": ["train"], "evaluate": "$(abspath $(CALIBRATE_CONFIG))"},
endef
define REPRODUCE_JOBS
{"tempo_kind": "jobs", "name": "reproduce-$(notdir $(RESULTS))", "makefile": "$(CURDIR)/Makefile",
 "cwd": "$(CURDIR)", "directory": "$(abspath $(RESULTS))", "bin": "$(abspath $(BIN))",
 "make_vars": {$(foreach v,$(filter-out PYTHON,$(REPRODUCE_VARS)),"$(v)": "$($(v))",) "PYTHON": "$(PYTHON)"},
 "groups": [
  {"name": "record", "targets": ["$(RESULTS)/demos.h5"]},
  {"name": "prepare", "targets": ["$(RESULTS)/dataset.h5"], "after": ["record"]},
  {"name": "train", "targets": [$(call json_list,$(TRAINED))], "after": ["prepare"],
   "trainings": [$(subst } {,}$(comma) {,$(foreach v,$(VARIANTS),$(foreach s,$(SEEDS),{"config": "$(abspath $(TRAIN_CONFIG))", "variant": "$(v)", "data": "$(abspath $(RESULTS))/dataset.h5", "threads": $(TRAIN_THREADS)})))]},$(if $(TIME_MAP_VARIANTS),$(MAPS_GROUP))
  {"name": "grid", "targets": [$(call json_list,$(SHARD_STAMPS))], "after": ["train"$(if $(TIME_MAP_VARIANTS),$(comma) "maps")], "evaluate": "$(abspath $(EVALUATE_CONFIG))",
   "grids_per_task": $(shell echo $$(( ($(words $(VARIANTS)) + $(JOBS)) / $(JOBS) )))}
 ],
 "finish": {"name": "merge", "after": ["grid"], "output": "$(abspath $(RESULTS))/evaluate/summary.json",
  "command": ["make", "--no-print-directory", "-C", "$(CURDIR)", $(foreach v,$(REPRODUCE_VARS),"$(v)=$($(v))",) "reproduce-figures"]}}
endef
reproduce-jobs:
	$(shell mkdir -p $(RESULTS))$(file >$(RESULTS)/jobs.json.tmp,$(REPRODUCE_JOBS))
	@$(PYTHON) -c "import json, sys; json.load(open(sys.argv[1]))" $(RESULTS)/jobs.json.tmp
	@mv $(RESULTS)/jobs.json.tmp $(RESULTS)/jobs.json
	@echo $(RESULTS)/jobs.json
reproduce-slurm: build reproduce-jobs
	$(PYTHON) scripts/slurm.py submit $(RESULTS)/jobs.json $(SLURM_ARGS)

# A study (scripts/study.py, docs/autonomy.md): the trainings of a study file (recipe x variant x seed), each
# judged offline and on the study's grid, as independent make jobs (-j JOBS, a stopped one resumes), then one
# table with Wilson intervals in $(STUDY_OUT)/table.md. The default is the quick study (under 45 minutes on
# 2 cores).
STUDY ?= data/studies/quick.json
STUDY_OUT ?= results/$(basename $(notdir $(STUDY)))
study: build
	$(PYTHON) scripts/study.py plan $(STUDY) --out $(STUDY_OUT) --bin $(BIN)
	$(MAKE) -f $(STUDY_OUT)/study.mk -j $(JOBS)
	$(PYTHON) scripts/study.py table $(STUDY) --out $(STUDY_OUT)
study-status:
	@$(PYTHON) scripts/study.py status $(STUDY) --out $(STUDY_OUT)
# The same study as Slurm job arrays (scripts/slurm.py, docs/cluster.md): SLURM_ARGS passes --account,
# --partition, --qos and --set; `scripts/slurm.py status $(STUDY_OUT)/jobs.json` says where it stands.
study-slurm: build
	$(PYTHON) scripts/study.py plan $(STUDY) --out $(STUDY_OUT) --bin $(BIN)
	$(PYTHON) scripts/slurm.py submit $(STUDY_OUT)/jobs.json $(SLURM_ARGS)

# Every benchmark in one table (scripts/bench_table.py): tempo's figure, the reference's measured in the same
# run, the ratio. Google Benchmark binaries (simulation, the plant against MuJoCo, the engine against
# libtorch) and timed tool runs (training iterations against torch::nn::LSTM and PyTorch, the evaluation
# grid against real time) on the 90 default demonstrations. About 4 minutes on 2 cores (plus recording and
# preparing the demonstrations the first time).
BENCH_JSON = $(foreach b,sim plant model,$(OUT)/bench/bench_$(b).json)
bench: build $(OUT)/bench/dataset.h5
	@mkdir -p $(OUT)/bench
	$(foreach b,sim plant model,$(BUILD)/bench/bench_$(b) --benchmark_out=$(OUT)/bench/bench_$(b).json --benchmark_out_format=json > /dev/null &&) true
	bash bench/bench_grid.sh $(BIN) $(PYTHON) $(OUT)/bench/dataset.h5 $(OUT)/bench/grid.json
	bash bench/bench_train.sh $(BIN) $(PYTHON) $(OUT)/bench/dataset.h5 3 $(OUT)/bench/train.json > $(OUT)/bench/train.md
	$(PYTHON) scripts/bench_table.py $(BENCH_JSON) $(OUT)/bench/grid.json $(OUT)/bench/train.json | tee $(OUT)/bench/table.md

# One training iteration of the paper's configuration in tempo-train (fused and torch::nn::LSTM) and in
# PyTorch from Python, same dataset (the 90 default demonstrations), same run (bench/bench_train.sh).
$(OUT)/bench/demos.h5: | build
	@mkdir -p $(OUT)/bench
	$(BIN)/tempo-record --quiet --out $@ > /dev/null
$(OUT)/bench/dataset.h5: $(OUT)/bench/demos.h5
	$(BIN)/tempo-prepare --config data/configs/prepare-paper.json --in $< --out $@ > /dev/null
bench-train: build $(OUT)/bench/dataset.h5
	bash bench/bench_train.sh $(BIN) $(PYTHON) $(OUT)/bench/dataset.h5

clean:
	rm -rf $(BUILD) $(BUILD)-asan build-fuzz $(OUT)
