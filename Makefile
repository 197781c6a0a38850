# DiG-Fleet: two commands for a new user.
#   make demo   installs what is missing, builds, runs the main job
#   make test   installs what is missing, builds, runs every test
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
DEMO_OUT ?= demo-out

.PHONY: all deps build test demo asan fuzz bench format clean dignet-more-clips range-detector cnn-detector cnn-detector-core cnn-detector-hard cnn-detector-scenes cnn-detector-short cnn-mirror-eval detector-eval detector-targets dignet dignet-eval dignet-eval-stream dignet-stream-views dignet-camera-motion dignet-jitter-frames dignet-jitter-stage2 dignet-weight-average dignet-pose-supervision dignet-pose-network pose-route dignet-ultrafast experiments experiments-near experiments-near-stage1

all: build

deps:
	@if [ "$$(id -u)" -eq 0 ]; then scripts/install-deps.sh; \
	else command -v sudo >/dev/null && sudo scripts/install-deps.sh || scripts/install-deps.sh; fi

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
	$(MAKE) fuzz

# libFuzzer (clang) on the grammar parser, compiler and matcher, for a bounded time.
FUZZ_SECONDS ?= 30
fuzz: deps
	CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDIGFLEET_FUZZ=ON -DDIGFLEET_BUILD_BENCH=OFF
	cmake --build build-fuzz -j $(JOBS) --target fuzz_interpreter
	mkdir -p build-fuzz/corpus && cp interpreter/grammars/*.gram build-fuzz/corpus/
	build-fuzz/tests/interpreter/fuzz_interpreter -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 build-fuzz/corpus

# The main job: an assistive scenario end to end with the shipped DiG-Net model (a patient 20 m
# down a hospital corridor calls the robot and sends it back): the robot camera renders the
# patient, DiG-Net recognizes the gestures from the pixels, the grammar makes commands, the fleet
# plans and drives. Then a contact sheet of the generator (every class at 3, 10, 20 and 30 m).
DEMO_SCENARIO ?= scenarios/library/hospital_call_and_return.yaml
demo: build
	mkdir -p $(DEMO_OUT)
	$(BUILD)/app/digfleet run $(DEMO_SCENARIO) --json $(DEMO_OUT)/scenario.json --replay $(DEMO_OUT)/scenario.mp4
	$(BUILD)/app/digfleet synth --out $(DEMO_OUT)/dataset --clips 13 --seed 1 --threads $(JOBS) --force \
	  --quiet --preview $(DEMO_OUT)/preview.png
	@echo "demo: $(DEMO_OUT)/scenario.json (tokens, commands, outcome), $(DEMO_OUT)/scenario.mp4 (top-down replay), $(DEMO_OUT)/preview.png"

# Retrains the shipped DiG-Net in four stages (a curriculum; from scratch on every distance at
# once it stayed at chance, see docs/results.md). Every stage's frames are selected with a time
# weight of 16 (model.selection_time_weight in each configuration, DIGNET_TIME_WEIGHT for the
# caches): stretches of consecutive frames over the whole window. Stage 1: 2600 training and 200
# validation clips at 2-6 m in clean conditions, 16 epochs from scratch, keeping the most accurate
# epoch (models/dignet-near-train.json) to models/dignet-near.pt. Stage 2: 5000 training and 500
# validation clips (2-30 m, every condition) at the generator's boxes steadied over each window,
# 22 epochs from stage 1, keeping the most accurate epoch (models/dignet-train.json) to
# data/dignet-all.pt. Stage 3: the same 5000 training and 500 validation clips cropped at the cnn
# detector's steadied boxes (models/cnn-detector-scenes.pt, the pipeline's default), as the
# pipeline sees them, 6 epochs from stage 2 (models/dignet-detector-train.json) to
# data/dignet-stage3.pt. Stage 4, training views: the first 2000 training clips cropped at the
# detector's boxes, each as the whole clip and as three 63-frame sub-windows (frames 0, 10 and 21
# on), 8000 tensors, 3 epochs from stage 3 (models/dignet-views-train.json), to models/dignet.pt
# and its card models/dignet.json. 48.7 minutes of training on two cores (2026-12-21), and 80 to
# 115 minutes of data generation and caching.
# Stage 1's clips: 2-6 m with every condition in them (DIGNET_NEAR_TRAIN=near-cond-train
# DIGNET_NEAR_VAL=near-cond-val; docs/results.md, "Stage 2 from three starts, and a wider network"),
# and the same range in clean conditions, as shipped.
NEAR_COND_CLIPS := --min-distance 2 --max-distance 6 --threads $(JOBS) --force --quiet
NEAR_CLIPS := $(NEAR_COND_CLIPS) --lighting indoor-controlled --clutter none --degradation none \
  --sensor none
# The same curriculum for an experiment: `make dignet DIGNET_TAG=-x DIGNET_CONFIGS=DIR` (DIR holds
# its own four configurations) writes its caches and models under data/ with the tag in their
# names and leaves the shipped models alone; DIGNET_TIME_WEIGHT must match the configurations'
# model.selection_time_weight, and DIGNET_DETECTOR picks the detector whose boxes stages 3 and 4
# learn. DIGNET_CANDIDATE_TRACKS is how those boxes' tracks start (preprocess --candidate-tracks):
# 1, the best detection, as for the shipped stages 3 and 4; the pipeline itself starts 3 since
# 2026-12-21, and `make dignet DIGNET_TAG=-x DIGNET_CANDIDATE_TRACKS=3` trains at its boxes (run on
# 2026-12-21: 55.0 % on the test split against the shipped 55.5 %, 30.5 against 28.0 % at 30-50 m,
# so the shipped model was kept; docs/results.md). DIGNET_NEAR_TRAIN names stage 1's training
# clips: `make dignet DIGNET_TAG=-x2 DIGNET_CONFIGS=experiments/curriculum-x2
# DIGNET_NEAR_TRAIN=near-train-x2` is the curriculum on twice the near clips with DADA's ray step
# starting at 0.125 (docs/results.md, "The new stage 1 through the curriculum"). DIGNET_NEAR_VAL
# names stage 1's validation clips: `make dignet DIGNET_TAG=-wide DIGNET_CONFIGS=experiments/curriculum-wide
# DIGNET_NEAR_TRAIN=near-cond-train DIGNET_NEAR_VAL=near-cond-val` is the wider network of
# 2026-12-22 (better on every test split, worse in the scenarios' streams; not shipped).
DIGNET_TAG ?=
DIGNET_CONFIGS ?= models
DIGNET_TIME_WEIGHT ?= 16
DIGNET_DETECTOR ?= models/cnn-detector-scenes.pt
DIGNET_CANDIDATE_TRACKS ?= 1
DIGNET_NEAR_TRAIN ?= near-train
DIGNET_NEAR_VAL ?= near-val
DIGNET_OUT := $(if $(DIGNET_TAG),data/dignet$(DIGNET_TAG),models/dignet)
DIGNET_DATA := $(if $(DIGNET_TAG),data/dignet$(DIGNET_TAG),data/dignet)
CACHE_OPTIONS := --time-weight $(DIGNET_TIME_WEIGHT) --threads $(JOBS) --quiet
CNN_BOXES := --boxes cnn --cnn-model $(DIGNET_DETECTOR) --candidate-tracks $(DIGNET_CANDIDATE_TRACKS) \
  $(CACHE_OPTIONS)
# The curriculum's datasets (each clip a function of the seed and its index, so they are made once).
data/near-train/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/near-train --clips 2600 --seed 61 --split train $(NEAR_CLIPS)
data/near-val/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/near-val --clips 200 --seed 62 --split val $(NEAR_CLIPS)
data/near-cond-train/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/near-cond-train --clips 2600 --seed 65 --split train $(NEAR_COND_CLIPS)
data/near-cond-val/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/near-cond-val --clips 200 --seed 66 --split val $(NEAR_COND_CLIPS)
data/train/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/train --clips 5000 --seed 1001 --split train --threads $(JOBS) --force --quiet
data/val/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/val --clips 500 --seed 1002 --split val --threads $(JOBS) --force --quiet
dignet: build data/$(DIGNET_NEAR_TRAIN)/manifest.jsonl data/$(DIGNET_NEAR_VAL)/manifest.jsonl data/train/manifest.jsonl \
  data/val/manifest.jsonl
	$(BUILD)/app/digfleet preprocess --data data/$(DIGNET_NEAR_TRAIN) --out data/$(DIGNET_NEAR_TRAIN)/cache$(DIGNET_TAG) \
	  $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet preprocess --data data/$(DIGNET_NEAR_VAL) --out data/$(DIGNET_NEAR_VAL)/cache$(DIGNET_TAG) \
	  $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet train --data data/$(DIGNET_NEAR_TRAIN)/cache$(DIGNET_TAG) --val data/$(DIGNET_NEAR_VAL)/cache$(DIGNET_TAG) \
	  --out $(DIGNET_OUT)-near.pt --config $(DIGNET_CONFIGS)/dignet-near-train.json
	$(BUILD)/app/digfleet preprocess --data data/train --out data/train/cache-steady$(DIGNET_TAG) $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-steady$(DIGNET_TAG) $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet train --data data/train/cache-steady$(DIGNET_TAG) --val data/val/cache-steady$(DIGNET_TAG) \
	  --init $(DIGNET_OUT)-near.pt --out $(DIGNET_DATA)-all.pt --config $(DIGNET_CONFIGS)/dignet-train.json
	$(BUILD)/app/digfleet preprocess --data data/train --out data/train/cache-cnn$(DIGNET_TAG) $(CNN_BOXES)
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-cnn$(DIGNET_TAG) $(CNN_BOXES)
	$(BUILD)/app/digfleet train --data data/train/cache-cnn$(DIGNET_TAG) --val data/val/cache-cnn$(DIGNET_TAG) \
	  --init $(DIGNET_DATA)-all.pt --out $(DIGNET_DATA)-stage3.pt --config $(DIGNET_CONFIGS)/dignet-detector-train.json
	$(BUILD)/app/digfleet preprocess --data data/train --out data/train/cache-cnn-2000$(DIGNET_TAG) --max-clips 2000 \
	  $(CNN_BOXES)
	for start in 0 10 21; do $(BUILD)/app/digfleet preprocess --data data/train \
	  --out data/train/cache-cnn-2000-v$$start$(DIGNET_TAG) --max-clips 2000 --window-start $$start --window-frames 63 \
	  $(CNN_BOXES) || exit 1; done
	$(BUILD)/app/digfleet train --data data/train/cache-cnn-2000$(DIGNET_TAG) $(foreach v,0 10 21,data/train/cache-cnn-2000-v$(v)$(DIGNET_TAG)) \
	  --val data/val/cache-cnn$(DIGNET_TAG) --init $(DIGNET_DATA)-stage3.pt --out $(DIGNET_OUT).pt \
	  --config $(DIGNET_CONFIGS)/dignet-views-train.json

# An experiment, not shipped (docs/results.md, "Half as many clips again for stage 2"): after
# `make dignet` and `make dignet-eval`, stage 2 on their 5,000 training clips and 2,500 more
# (seed 1005), 20 epochs of models/dignet-train.json from the shipped stage 1, then stages 3 and 4
# as shipped, to data/dignet-more-clips.pt (about 64 minutes of training), and both test splits
# through the pipeline: 55.9 % on the test clips against the shipped 55.2 %, 3.7 minutes over the
# hour.
data/train-b/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/train-b --clips 2500 --seed 1005 --split train --threads $(JOBS) --force --quiet
dignet-more-clips: build data/train-b/manifest.jsonl
	$(BUILD)/app/digfleet preprocess --data data/train-b --out data/train-b/cache-steady $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet train --data data/train/cache-steady data/train-b/cache-steady --val data/val/cache-steady \
	  --init models/dignet-near.pt --out data/dignet-more-clips-all.pt --config models/dignet-train.json --epochs 20
	$(BUILD)/app/digfleet train --data data/train/cache-cnn --val data/val/cache-cnn --init data/dignet-more-clips-all.pt \
	  --out data/dignet-more-clips-stage3.pt --config models/dignet-detector-train.json
	$(BUILD)/app/digfleet train --data data/train/cache-cnn-2000 $(foreach v,0 10 21,data/train/cache-cnn-2000-v$(v)) \
	  --val data/val/cache-cnn --init data/dignet-more-clips-stage3.pt --out data/dignet-more-clips.pt \
	  --config models/dignet-views-train.json
	for split in test test-far; do $(BUILD)/app/digfleet eval --data data/$$split --model data/dignet-more-clips.pt \
	  --json data/dignet-more-clips-$$split.json || exit 1; done

# The shipped model's test metrics through the full pipeline (cnn detector, video files):
# 458 clips at 2-30 m and 200 at 30-50 m, performer- and scene-disjoint from training.
# An experiment (docs/results.md, "A cheaper flow"): the shipped model fine-tuned for 3 epochs on
# flow from DIS's ultrafast preset (the first 1,000 training clips at the cnn detector's boxes, as
# the whole clip and three 63-frame sub-windows), to data/dignet-ultrafast.pt, then evaluated on
# the test split and the third test split (data/test-c: 458 clips, seed 1006).
ULTRAFAST_BOXES := $(CNN_BOXES) --flow-preset ultrafast
data/train-1000/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/train-1000 --clips 1000 --seed 1001 --split train --threads $(JOBS) --force --quiet
dignet-ultrafast: build data/train-1000/manifest.jsonl data/val/manifest.jsonl data/test/manifest.jsonl \
  data/test-c/manifest.jsonl
	$(BUILD)/app/digfleet preprocess --data data/train-1000 --out data/train-1000/cache-cnn-uf $(ULTRAFAST_BOXES)
	for start in 0 10 21; do $(BUILD)/app/digfleet preprocess --data data/train-1000 \
	  --out data/train-1000/cache-cnn-uf-v$$start --window-start $$start --window-frames 63 $(ULTRAFAST_BOXES) || exit 1; done
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-cnn-uf $(ULTRAFAST_BOXES)
	$(BUILD)/app/digfleet train --data data/train-1000/cache-cnn-uf $(foreach v,0 10 21,data/train-1000/cache-cnn-uf-v$(v)) \
	  --val data/val/cache-cnn-uf --init models/dignet.pt --out data/dignet-ultrafast.pt \
	  --config models/dignet-ultrafast-tune.json
	for split in test test-c; do $(BUILD)/app/digfleet eval --data data/$$split --model data/dignet-ultrafast.pt \
	  --json data/dignet-ultrafast-$$split.json || exit 1; done

dignet-eval: build
	$(BUILD)/app/digfleet synth --out data/test --clips 458 --seed 1003 --split test --threads $(JOBS) --force --quiet
	$(BUILD)/app/digfleet synth --out data/test-far --clips 200 --seed 1004 --split test --min-distance 30 \
	  --max-distance 50 --threads $(JOBS) --force --quiet
	$(BUILD)/app/digfleet eval --data data/test --json models/eval-test.json --plots docs/plots --card models/dignet.json
	$(BUILD)/app/digfleet eval --data data/test-far --json models/eval-test-far.json --card models/dignet.json
	$(BUILD)/app/digfleet eval --data data/test --json models/eval-test-truth.json --truth-boxes --gss-window 0

# The stream test: 200 generated commands of 4 gestures each at 2-30 m (seed 1008, the test
# split's performers and scenes) streamed through the recognizer and the token segmenter as a
# robot's camera feeds them, windows across gestures and the pauses between them, scored as the
# scenarios score their tokens (docs/results.md, "The stream test"). STREAM_MODEL picks the model.
STREAM_MODEL ?= models/dignet.pt
STREAM_JSON ?= data/eval-stream.json
data/test-seq/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/test-seq --clips 200 --seed 1008 --split test --sequence 4 \
	  --threads $(JOBS) --force --quiet
dignet-eval-stream: build data/test-seq/manifest.jsonl
	$(BUILD)/app/digfleet eval-stream --data data/test-seq --model $(STREAM_MODEL) --json $(STREAM_JSON) \
	  --threads $(JOBS)

# Stream views, an experiment (docs/results.md, "Windows cut from commands"): windows of 84 frames
# cut at random points of generated commands of 4 gestures (`synth --cut-frames`), labelled as the
# stream should read them (the gesture with at least half of its active frames in view, else
# null). The shipped model fine-tuned with stage 4's recipe (models/dignet-views-train.json) on
# stage 4's views of the first 1,000 training clips and 2,000 cut training windows (seed 1010),
# to data/dignet-stream-views.pt, then tested on the test split, 458 cut test windows (seed 1009)
# and the stream test.
CUT_CLIPS := --sequence 4 --cut-frames 84 --threads $(JOBS) --force --quiet
data/test-cut/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/test-cut --clips 458 --seed 1009 --split test $(CUT_CLIPS)
data/train-cut/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/train-cut --clips 2000 --seed 1010 --split train $(CUT_CLIPS)
dignet-stream-views: build data/train-1000/manifest.jsonl data/train-cut/manifest.jsonl data/val/manifest.jsonl \
  data/test/manifest.jsonl data/test-cut/manifest.jsonl data/test-seq/manifest.jsonl
	$(BUILD)/app/digfleet preprocess --data data/train-1000 --out data/train-1000/cache-cnn $(CNN_BOXES)
	for start in 0 10 21; do $(BUILD)/app/digfleet preprocess --data data/train-1000 \
	  --out data/train-1000/cache-cnn-v$$start --window-start $$start --window-frames 63 $(CNN_BOXES) || exit 1; done
	$(BUILD)/app/digfleet preprocess --data data/train-cut --out data/train-cut/cache-cnn $(CNN_BOXES)
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-cnn $(CNN_BOXES)
	$(BUILD)/app/digfleet train --data data/train-1000/cache-cnn $(foreach v,0 10 21,data/train-1000/cache-cnn-v$(v)) \
	  data/train-cut/cache-cnn --val data/val/cache-cnn --init models/dignet.pt --out data/dignet-stream-views.pt \
	  --config models/dignet-views-train.json
	for split in test test-cut; do $(BUILD)/app/digfleet eval --data data/$$split --model data/dignet-stream-views.pt \
	  --json data/dignet-stream-views-$$split.json || exit 1; done
	$(BUILD)/app/digfleet eval-stream --data data/test-seq --model data/dignet-stream-views.pt \
	  --json data/dignet-stream-views-stream.json --threads $(JOBS)

# Camera motion taken out of the crops, an experiment (docs/results.md, "A shaking camera, taken
# out of the crops"): the shipped model fine-tuned with stage 4's recipe on stage 4's views of the
# first 1,000 training clips made with --compensate-camera-motion
# (models/dignet-camera-motion-train.json), to data/dignet-camera-motion.pt, then the test
# split and the stream test. Its control is the same recipe on the same views without it, the
# control of "Windows cut from commands" (digfleet train --data data/train-1000/cache-cnn and its
# three -v caches --val data/val/cache-cnn --init models/dignet.pt --config
# models/dignet-views-train.json: 57.2 % on the test split).
CAMERA_MOTION_BOXES := $(CNN_BOXES) --compensate-camera-motion
dignet-camera-motion: build data/train-1000/manifest.jsonl data/val/manifest.jsonl data/test/manifest.jsonl \
  data/test-seq/manifest.jsonl
	$(BUILD)/app/digfleet preprocess --data data/train-1000 --out data/train-1000/cache-cnn-cm $(CAMERA_MOTION_BOXES)
	for start in 0 10 21; do $(BUILD)/app/digfleet preprocess --data data/train-1000 \
	  --out data/train-1000/cache-cnn-cm-v$$start --window-start $$start --window-frames 63 \
	  $(CAMERA_MOTION_BOXES) || exit 1; done
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-cnn-cm $(CAMERA_MOTION_BOXES)
	$(BUILD)/app/digfleet train --data data/train-1000/cache-cnn-cm \
	  $(foreach v,0 10 21,data/train-1000/cache-cnn-cm-v$(v)) --val data/val/cache-cnn-cm --init models/dignet.pt \
	  --out data/dignet-camera-motion.pt --config models/dignet-camera-motion-train.json
	$(BUILD)/app/digfleet eval --data data/test --model data/dignet-camera-motion.pt \
	  --json data/dignet-camera-motion-test.json
	$(BUILD)/app/digfleet eval-stream --data data/test-seq --model data/dignet-camera-motion.pt \
	  --json data/dignet-camera-motion-stream.json --threads $(JOBS)

# Frames drawn at random in training, an experiment (docs/results.md, "A clip's views"): the first
# 1,000 training clips and their three views cached with 24 representative frames (compensated, as
# dignet-camera-motion's), from which train draws the model's 8 each time it sees a clip
# (augment.jitter_frames). From the shipped model: 12 epochs on the whole clips
# (experiments/jitter-frames/whole-clips.json) with its control on the 8-frame cache, and stage 4's
# recipe on the four views (models/dignet-camera-motion-train.json, to data/dignet-jitter-views.pt,
# against dignet-camera-motion's 58.9 %), then the test split.
JITTER_BOXES := $(CAMERA_MOTION_BOXES) --frames 24
dignet-jitter-frames: build data/train-1000/manifest.jsonl data/val/manifest.jsonl data/test/manifest.jsonl
	$(BUILD)/app/digfleet preprocess --data data/train-1000 --out data/train-1000/cache-cnn-cm $(CAMERA_MOTION_BOXES)
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-cnn-cm $(CAMERA_MOTION_BOXES)
	$(BUILD)/app/digfleet preprocess --data data/train-1000 --out data/train-1000/cache-cnn-cm-f24 $(JITTER_BOXES)
	for start in 0 10 21; do $(BUILD)/app/digfleet preprocess --data data/train-1000 \
	  --out data/train-1000/cache-cnn-cm-f24-v$$start --window-start $$start --window-frames 63 \
	  $(JITTER_BOXES) || exit 1; done
	$(BUILD)/app/digfleet train --data data/train-1000/cache-cnn-cm-f24 --val data/val/cache-cnn-cm \
	  --init models/dignet.pt --out data/dignet-jitter-whole.pt --config experiments/jitter-frames/whole-clips.json
	$(BUILD)/app/digfleet train --data data/train-1000/cache-cnn-cm --val data/val/cache-cnn-cm \
	  --init models/dignet.pt --out data/dignet-jitter-control.pt --config experiments/jitter-frames/whole-clips.json
	$(BUILD)/app/digfleet train --data data/train-1000/cache-cnn-cm-f24 \
	  $(foreach v,0 10 21,data/train-1000/cache-cnn-cm-f24-v$(v)) --val data/val/cache-cnn-cm --init models/dignet.pt \
	  --out data/dignet-jitter-views.pt --config models/dignet-camera-motion-train.json
	$(BUILD)/app/digfleet eval --data data/test --model data/dignet-jitter-views.pt \
	  --json data/dignet-jitter-views-test.json

# Frames drawn at random in stage 2, an experiment (docs/results.md, "Stage 2 with frames drawn at
# random, and averaged weights"): stage 2 of `make dignet` from the shipped stage 1
# (models/dignet-near.pt) on its 5,000 clips cached with 24 representative frames, from which train
# draws the model's 8 each time it sees a clip (augment.jitter_frames; the validation cache keeps
# 8), to data/dignet-jitter2-all.pt: 57.0 % on validation against the shipped stage 2's 58.2 %.
dignet-jitter-stage2: build data/train/manifest.jsonl data/val/manifest.jsonl
	$(BUILD)/app/digfleet preprocess --data data/train --out data/train/cache-steady-f24 --frames 24 $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-steady $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet train --data data/train/cache-steady-f24 --val data/val/cache-steady \
	  --init models/dignet-near.pt --out data/dignet-jitter2-all.pt --config models/dignet-train.json

# Averaged weights, an experiment (the same section): stages 2 to 4 of `make dignet` from the
# shipped stage 1, each validating and keeping an exponential moving average of its weights
# (weight_average_decay 0.999 in stage 2, 0.998 in the shorter stages 3 and 4;
# experiments/weight-average/), to data/dignet-avg.pt, and the test split through the pipeline.
dignet-weight-average: build data/train/manifest.jsonl data/val/manifest.jsonl data/test/manifest.jsonl
	$(BUILD)/app/digfleet preprocess --data data/train --out data/train/cache-steady $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-steady $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet train --data data/train/cache-steady --val data/val/cache-steady \
	  --init models/dignet-near.pt --out data/dignet-avg-all.pt --config experiments/weight-average/stage2.json
	$(BUILD)/app/digfleet preprocess --data data/train --out data/train/cache-cnn $(CNN_BOXES)
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-cnn $(CNN_BOXES)
	$(BUILD)/app/digfleet train --data data/train/cache-cnn --val data/val/cache-cnn --init data/dignet-avg-all.pt \
	  --out data/dignet-avg-stage3.pt --config experiments/weight-average/detector-train.json
	$(BUILD)/app/digfleet preprocess --data data/train --out data/train/cache-cnn-2000 --max-clips 2000 $(CNN_BOXES)
	for start in 0 10 21; do $(BUILD)/app/digfleet preprocess --data data/train \
	  --out data/train/cache-cnn-2000-v$$start --max-clips 2000 --window-start $$start --window-frames 63 \
	  $(CNN_BOXES) || exit 1; done
	$(BUILD)/app/digfleet train --data data/train/cache-cnn-2000 $(foreach v,0 10 21,data/train/cache-cnn-2000-v$(v)) \
	  --val data/val/cache-cnn --init data/dignet-avg-stage3.pt --out data/dignet-avg.pt \
	  --config experiments/weight-average/views-train.json
	$(BUILD)/app/digfleet eval --data data/test --model data/dignet-avg.pt --json data/dignet-avg-test.json

# Pose supervision, an experiment (docs/results.md, "Pose supervision"): the training and
# validation clips' ground-truth poses (synth --poses-only: the datasets of `make dignet`, written
# before the generator wrote poses), caches with them in the crops (preprocess --poses), stage 2
# of `make dignet` from the shipped stage 1 with the pose head beside RSTDAL
# (experiments/pose-supervision/stage2-pose-$(POSE_WEIGHT).json), then stages 3 and 4 with the
# shipped configurations, and the test split, paired with the shipped model (`compare`). About 75
# minutes with the data (2026-12-25: 60.3 % against the shipped 61.1 %, docs/results.md).
POSE_WEIGHT ?= 4
dignet-pose-supervision: build data/train/manifest.jsonl data/val/manifest.jsonl data/test/manifest.jsonl
	$(BUILD)/app/digfleet synth --out data/train --clips 5000 --seed 1001 --split train --poses-only
	$(BUILD)/app/digfleet synth --out data/val --clips 500 --seed 1002 --split val --poses-only
	$(BUILD)/app/digfleet preprocess --data data/train --out data/train/cache-steady-poses --poses $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-steady-poses --poses $(CACHE_OPTIONS)
	$(BUILD)/app/digfleet train --data data/train/cache-steady-poses --val data/val/cache-steady-poses \
	  --init models/dignet-near.pt --out data/dignet-pose$(POSE_WEIGHT)-all.pt \
	  --config experiments/pose-supervision/stage2-pose-$(POSE_WEIGHT).json
	$(BUILD)/app/digfleet preprocess --data data/train --out data/train/cache-cnn $(CNN_BOXES)
	$(BUILD)/app/digfleet preprocess --data data/val --out data/val/cache-cnn $(CNN_BOXES)
	$(BUILD)/app/digfleet train --data data/train/cache-cnn --val data/val/cache-cnn \
	  --init data/dignet-pose$(POSE_WEIGHT)-all.pt --out data/dignet-pose$(POSE_WEIGHT)-stage3.pt \
	  --config models/dignet-detector-train.json
	$(BUILD)/app/digfleet preprocess --data data/train --out data/train/cache-cnn-2000 --max-clips 2000 $(CNN_BOXES)
	for start in 0 10 21; do $(BUILD)/app/digfleet preprocess --data data/train \
	  --out data/train/cache-cnn-2000-v$$start --max-clips 2000 --window-start $$start --window-frames 63 \
	  $(CNN_BOXES) || exit 1; done
	$(BUILD)/app/digfleet train --data data/train/cache-cnn-2000 $(foreach v,0 10 21,data/train/cache-cnn-2000-v$(v)) \
	  --val data/val/cache-cnn --init data/dignet-pose$(POSE_WEIGHT)-stage3.pt --out data/dignet-pose$(POSE_WEIGHT).pt \
	  --config models/dignet-views-train.json
	$(BUILD)/app/digfleet eval --data data/test --model data/dignet-pose$(POSE_WEIGHT).pt \
	  --json data/dignet-pose$(POSE_WEIGHT)-test.json --predictions data/dignet-pose$(POSE_WEIGHT)-test-predictions.jsonl
	$(BUILD)/app/digfleet eval --data data/test --model models/dignet.pt --json data/dignet-shipped-test.json \
	  --predictions data/dignet-shipped-test-predictions.jsonl
	$(BUILD)/app/digfleet compare data/dignet-shipped-test-predictions.jsonl \
	  data/dignet-pose$(POSE_WEIGHT)-test-predictions.jsonl --data data/test --json data/dignet-pose$(POSE_WEIGHT)-compare.json

# The two-stage route, an experiment (docs/results.md, "A pose network, then the oracle's temporal
# network"): a U-Net pose network trained on the 8-frame caches' frames, the oracle's temporal
# network on the keypoints it reads (and on the truth's, the reference), then the same network read
# on caches of 24 frames a clip, with the shipped DiG-Net on the same clips and the two averaged.
# About 80 minutes on 2 cores with the data (2026-12-25: 59.3 % on the test split with 8 frames,
# 68.7 % with 24, both routes averaged 70.0 %).
POSE_NETWORK_WIDTH ?= 48
POSE_NETWORK_EPOCHS ?= 20
POSE_NETWORK := data/pose-network-w$(POSE_NETWORK_WIDTH).pt
dignet-pose-network: build data/train/manifest.jsonl data/val/manifest.jsonl data/test/manifest.jsonl
	$(BUILD)/app/digfleet synth --out data/train --clips 5000 --seed 1001 --split train --poses-only
	$(BUILD)/app/digfleet synth --out data/val --clips 500 --seed 1002 --split val --poses-only
	$(BUILD)/app/digfleet synth --out data/test --clips 458 --seed 1003 --split test --poses-only
	for split in train val test; do \
	  $(BUILD)/app/digfleet preprocess --data data/$$split --out data/$$split/cache-steady-poses \
	    --poses $(CACHE_OPTIONS) && \
	  $(BUILD)/app/digfleet preprocess --data data/$$split --out data/$$split/cache-steady-poses-24 \
	    --frames 24 --poses $(CACHE_OPTIONS) || exit 1; done
	$(BUILD)/bench/bench_pose_network --train data/train/cache-steady-poses --val data/val/cache-steady-poses \
	  --test data/test/cache-steady-poses --width $(POSE_NETWORK_WIDTH) --epochs $(POSE_NETWORK_EPOCHS) \
	  --frames-per-clip 4 --threads $(JOBS) --save $(POSE_NETWORK) --json $(POSE_NETWORK:.pt=.json)
	$(BUILD)/bench/bench_pose_network --train data/train/cache-steady-poses-24 \
	  --val data/val/cache-steady-poses-24 --test data/test/cache-steady-poses-24 \
	  --width $(POSE_NETWORK_WIDTH) --load $(POSE_NETWORK) --threads $(JOBS) --model models/dignet.pt \
	  --json $(POSE_NETWORK:.pt=-24-frames.json)

# The pose route as a recognizer (models/pose-route.pt, architecture "pose-route"): both stages
# through `digfleet train` on the 24-frame caches with poses (made here when missing), then
# `digfleet eval` through the whole pipeline, the detector's boxes included, on the test split.
# POSE_ROUTE_STAGE1=FILE reads stage 1 (the pose network) from FILE instead of training it: the
# shipped model read data/pose-network-w48.pt, written by `make dignet-pose-network`.
POSE_ROUTE ?= models/pose-route.pt
POSE_ROUTE_STAGE1 ?=
pose-route: build data/train/manifest.jsonl data/val/manifest.jsonl data/test/manifest.jsonl
	for split in train val; do \
	  [ -f data/$$split/cache-steady-poses-24/index.jsonl ] || \
	  $(BUILD)/app/digfleet preprocess --data data/$$split --out data/$$split/cache-steady-poses-24 \
	    --frames 24 --poses $(CACHE_OPTIONS) || exit 1; done
	$(BUILD)/app/digfleet train --config models/pose-route-train.json \
	  --data data/train/cache-steady-poses-24 --val data/val/cache-steady-poses-24 --out $(POSE_ROUTE) \
	  $(if $(POSE_ROUTE_STAGE1),--pose-network $(POSE_ROUTE_STAGE1))
	$(BUILD)/app/digfleet eval --model $(POSE_ROUTE) --data data/test --json $(POSE_ROUTE:.pt=-eval-test.json) \
	  --card $(POSE_ROUTE:.pt=.json) --predictions data/pose-route-test-predictions.jsonl
	$(BUILD)/app/digfleet eval --model $(POSE_ROUTE) --data data/test --truth-boxes --gss-window 0 \
	  --json $(POSE_ROUTE:.pt=-eval-test-truth.json)
	$(BUILD)/app/digfleet eval --data data/test --and-model $(POSE_ROUTE) \
	  --json models/dignet-and-pose-route-eval-test.json

# The paper's experiments (issue 10) at this machine's budget, on the datasets of `make dignet`
# and `make dignet-eval`; resumable: run it again after an interruption.
experiments: build
	$(BUILD)/app/digfleet experiments --out data/experiments --config experiments/cpu-budget.json

# The same tables at the near range, where every model learns within the budget: clean clips at
# 2-6 m (the curriculum's stage 1 data, and 458 test clips of their own, seed 63), the shipped
# stage 1's input (deep stem, motion RGB, spread frames), 6 epochs a run, the ablation table
# repeated with training seeds 2 and 3 (repeat_seeds); then 16-frame windows on all 2,600
# training clips (experiments/near-range-frames.json); then DiG-Net with and without DADA at DADA's
# smaller start, model.dada_ray_step 0.125, over the same three seeds
# (experiments/near-range-ray-step.json); resumable. 40 runs, about 95 minutes with the data.
data/near-test/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/near-test --clips 458 --seed 63 --split test $(NEAR_CLIPS)
experiments-near: build data/near-train/manifest.jsonl data/near-val/manifest.jsonl data/near-test/manifest.jsonl
	$(BUILD)/app/digfleet experiments --out data/experiments-near --config experiments/near-range.json
	$(BUILD)/app/digfleet experiments --out data/experiments-near-frames $(NEAR_CACHE) --config experiments/near-range-frames.json
	$(BUILD)/app/digfleet experiments --out data/experiments-near-ray-step $(NEAR_CACHE) --config experiments/near-range-ray-step.json

# Stage 1 at the near range (issue 4), on the caches of experiments-near (--cache): DADA's starting
# ray step swept further (0.25 and 0.0625, three seeds each, 6 epochs as above); the shipped stage
# 1's own recipe (models/dignet-near-train.json: 16 epochs, the most accurate kept) with the step
# at 1 and at 0.125; 2,600 clips for 12 epochs; and twice the clips (5,200 of seed 61, so the first
# 2,600 are near-train's) for 6 epochs, and through the shipped recipe at step 0.125 for 8 epochs
# (as many steps as 16 on 2,600) and for 16; the stage-1 recipe's runs repeat with training seed
# 2. Resumable; 17 runs, about 107 minutes here, and 54 for the 5,200 clips.
NEAR_CACHE := --cache data/experiments-near
data/near-train-x2/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/near-train-x2 --clips 5200 --seed 61 --split train $(NEAR_CLIPS)
experiments-near-stage1: build data/near-train/manifest.jsonl data/near-val/manifest.jsonl \
  data/near-test/manifest.jsonl data/near-train-x2/manifest.jsonl
	$(BUILD)/app/digfleet experiments --out data/experiments-near-ray-step-0.25 $(NEAR_CACHE) --config experiments/near-range-ray-step-0.25.json
	$(BUILD)/app/digfleet experiments --out data/experiments-near-ray-step-0.0625 $(NEAR_CACHE) --config experiments/near-range-ray-step-0.0625.json
	$(BUILD)/app/digfleet experiments --out data/experiments-near-stage1 $(NEAR_CACHE) --config experiments/near-range-stage1.json
	$(BUILD)/app/digfleet experiments --out data/experiments-near-stage1-ray-step $(NEAR_CACHE) --config experiments/near-range-stage1-ray-step.json
	$(BUILD)/app/digfleet experiments --out data/experiments-near-epochs $(NEAR_CACHE) --config experiments/near-range-epochs.json
	$(BUILD)/app/digfleet experiments --out data/experiments-near-clips $(NEAR_CACHE) --config experiments/near-range-clips.json
	$(BUILD)/app/digfleet experiments --out data/experiments-near-stage1-ray-step-x2-8ep $(NEAR_CACHE) --config experiments/near-range-stage1-ray-step-x2-8ep.json
	$(BUILD)/app/digfleet experiments --out data/experiments-near-stage1-ray-step-x2-16ep $(NEAR_CACHE) --config experiments/near-range-stage1-ray-step-x2-16ep.json

# The same tests under AddressSanitizer and UndefinedBehaviorSanitizer.
asan: deps
	cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDIGFLEET_SANITIZE=ON -DDIGFLEET_BUILD_BENCH=OFF
	cmake --build build-asan -j $(JOBS)
	cd build-asan && ctest --output-on-failure -j $(JOBS)

# Retrains the shipped hyper-range person detector (models/range-detector.yml; about 7 minutes).
range-detector: build
	$(BUILD)/app/digfleet synth --out data/det-train --clips 260 --seed 101 --split train --max-distance 50 \
	  --threads $(JOBS) --force --quiet
	$(BUILD)/app/digfleet synth --out data/det-train2 --clips 300 --seed 303 --split train --max-distance 50 \
	  --threads $(JOBS) --force --quiet
	$(BUILD)/app/digfleet train-detector --data data/det-train --data data/det-train2 --frames-per-clip 8 \
	  --out models/range-detector.yml

# The detection datasets, each made once when missing (2-50 m, every condition).
DET_CLIPS := --max-distance 50 --threads $(JOBS) --force --quiet
data/det-train/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/det-train --clips 260 --seed 101 --split train $(DET_CLIPS)
data/det-train2/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/det-train2 --clips 300 --seed 303 --split train $(DET_CLIPS)
data/det-train3/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/det-train3 --clips 300 --seed 606 --split train $(DET_CLIPS)
data/det-train4/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/det-train4 --clips 260 --seed 707 --split train $(DET_CLIPS)
data/det-train5/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/det-train5 --clips 560 --seed 808 --split train $(DET_CLIPS)
data/det-train6/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/det-train6 --clips 560 --seed 909 --split train $(DET_CLIPS)
data/det-test/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/det-test --clips 91 --seed 202 --split test $(DET_CLIPS)
data/det-val/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/det-val --clips 91 --seed 505 --split val $(DET_CLIPS)

# Retrains the shipped CNN person detector on the range detector's generated clips, in two stages
# (models/cnn-detector.pt; about 57 minutes on two cores), then measures both detectors.
cnn-detector: build data/det-train/manifest.jsonl data/det-train2/manifest.jsonl
	$(BUILD)/app/digfleet train-detector --backend cnn --data data/det-train --data data/det-train2 --steps 3000 \
	  --threads $(JOBS) --out models/cnn-detector-stage1.pt
	$(BUILD)/app/digfleet train-detector --backend cnn --init models/cnn-detector-stage1.pt --data data/det-train \
	  --data data/det-train2 --steps 2000 --learning-rate 1e-3 --threads 1 --out models/cnn-detector.pt
	rm -f models/cnn-detector-stage1.pt
	$(MAKE) detector-eval

# Person-box recall by distance for both hyper-range detectors on 91 test clips (2-50 m), and for
# the cnn detector on a second split of 91 (seed 505); then the cnn detector's tracked box, the one
# the pipeline crops (--track), on both splits.
detector-eval: build data/det-test/manifest.jsonl data/det-val/manifest.jsonl
	$(BUILD)/app/digfleet detect-eval --data data/det-test --detector cnn --cnn-model models/cnn-detector.pt --json models/cnn-detector-eval.json
	$(BUILD)/app/digfleet detect-eval --data data/det-test --detector range --json models/range-detector-eval.json
	$(BUILD)/app/digfleet detect-eval --data data/det-val --detector cnn --cnn-model models/cnn-detector.pt --json models/cnn-detector-eval-val.json
	$(BUILD)/app/digfleet detect-eval --data data/det-test --detector cnn --cnn-model models/cnn-detector.pt --track --json models/cnn-detector-eval-tracked.json
	$(BUILD)/app/digfleet detect-eval --data data/det-val --detector cnn --cnn-model models/cnn-detector.pt --track --json models/cnn-detector-eval-tracked-val.json

# Issue 3's recall targets, checked: the default detector and search on the 91 detection test
# clips (seed 202), then scripts/check_recall.py, which fails when recall at IoU 0.5 is under 98 %
# at 2-15 m or 95 % at 15-30 m. About 8 minutes on two cores; not part of `make test`.
detector-targets: build data/det-test/manifest.jsonl
	$(BUILD)/app/digfleet detect-eval --data data/det-test --json data/detector-targets.json
	python3 scripts/check_recall.py data/detector-targets.json 2:15:0.98 15:30:0.95

# An experiment, not shipped (docs/results.md, "The box over the peak's core"): a third stage of
# the cnn detector from the shipped model, learning each box at every cell of its heat-map peak's
# core (heat 0.5 and up) rather than at the centre cell alone, to data/cnn-detector-core.pt (about
# 14 minutes), measured on both detection splits when whole frames are also searched at scale 2.
cnn-detector-core: build data/det-train/manifest.jsonl data/det-train2/manifest.jsonl data/det-test/manifest.jsonl data/det-val/manifest.jsonl
	$(BUILD)/app/digfleet train-detector --backend cnn --init models/cnn-detector.pt --data data/det-train \
	  --data data/det-train2 --frames-per-clip 16 --steps 2000 --learning-rate 5e-4 --regression-min-heat 0.5 \
	  --threads $(JOBS) --out data/cnn-detector-core.pt
	for split in test val; do $(BUILD)/app/digfleet detect-eval --data data/det-$$split --detector cnn \
	  --cnn-model data/cnn-detector-core.pt --cnn-scales 2 1 0.5 0.25 --json data/cnn-detector-core-$$split.json || exit 1; done

# An experiment, not shipped (docs/results.md, "The detector's own confusers as hard negatives"):
# a third stage of the cnn detector from the shipped model in which 30 % of the training crops
# are cut around the shipped model's own confident detections that cover no person (mined over
# the 4,480 training frames first), beside the same stage without them (the control), each
# 2,000 steps at 5e-4 (about 21 and 24 minutes on one thread); then the tracked box's recall on
# both detection splits.
cnn-detector-hard: build data/det-train/manifest.jsonl data/det-train2/manifest.jsonl data/det-test/manifest.jsonl data/det-val/manifest.jsonl
	$(BUILD)/app/digfleet train-detector --backend cnn --init models/cnn-detector.pt --data data/det-train \
	  --data data/det-train2 --steps 2000 --learning-rate 5e-4 --threads 1 --out data/cnn-detector-control.pt
	$(BUILD)/app/digfleet train-detector --backend cnn --init models/cnn-detector.pt --data data/det-train \
	  --data data/det-train2 --steps 2000 --learning-rate 5e-4 --hard-negatives 0.3 --threads 1 \
	  --out data/cnn-detector-hard.pt
	for model in control hard; do for split in test val; do $(BUILD)/app/digfleet detect-eval --data data/det-$$split \
	  --detector cnn --cnn-model data/cnn-detector-$$model.pt --track --json data/cnn-detector-$$model-tracked-$$split.json \
	  || exit 1; done; done

# The cnn detector on four times the scenes (models/cnn-detector-scenes.pt, card
# models/cnn-detector-scenes.json; docs/results.md, "Four times the detector's training scenes"):
# a third stage from the shipped model on its 560 clips and 1,680 more (seeds 606, 707, 808 and
# 909), 4 frames a clip (8,960 frames), 2,000 steps at 5e-4 on one thread (about 24 minutes), then
# its recall on both detection splits, by any detection and by the tracked box. The pipeline's
# default since 2026-12-20, when DiG-Net's stages 3 and 4 were re-run at its boxes.
DET_SCENES := data/det-train data/det-train2 data/det-train3 data/det-train4 data/det-train5 data/det-train6
cnn-detector-scenes: build $(addsuffix /manifest.jsonl,$(DET_SCENES)) data/det-test/manifest.jsonl data/det-val/manifest.jsonl
	$(BUILD)/app/digfleet train-detector --backend cnn --init models/cnn-detector.pt $(addprefix --data ,$(DET_SCENES)) \
	  --frames-per-clip 4 --steps 2000 --learning-rate 5e-4 --threads 1 --seed 1 --out models/cnn-detector-scenes.pt
	for split in test val; do $(BUILD)/app/digfleet detect-eval --data data/det-$$split --detector cnn \
	  --cnn-model models/cnn-detector-scenes.pt --json models/cnn-detector-scenes-eval-$$split.json || exit 1; \
	  $(BUILD)/app/digfleet detect-eval --data data/det-$$split --detector cnn --cnn-model models/cnn-detector-scenes.pt \
	  --track --json models/cnn-detector-scenes-eval-tracked-$$split.json || exit 1; done

# An experiment, not shipped (docs/results.md, "Twice the scenes again, in short clips"): 4,480
# more training scenes as 21-frame clips (seed 1212; 3 times faster to render than 84-frame
# ones) and the scenes detector's stage on them, 2 frames a clip (8,960 frames), 2,000 steps at
# 5e-4 on one thread: from models/cnn-detector.pt (a third stage, run a) and from
# models/cnn-detector-scenes.pt (a fourth, run b), side by side (about 31 minutes); then both are
# measured on both detection splits, by any detection and by the tracked box, into data/.
data/det-short/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/det-short --clips 4480 --seed 1212 --split train --frames 21 $(DET_CLIPS)
cnn-detector-short: build data/det-short/manifest.jsonl data/det-test/manifest.jsonl data/det-val/manifest.jsonl
	$(BUILD)/app/digfleet train-detector --backend cnn --init models/cnn-detector.pt --data data/det-short \
	  --frames-per-clip 2 --steps 2000 --learning-rate 5e-4 --threads 1 --seed 1 --out data/cnn-detector-short-a.pt & first=$$!; \
	$(BUILD)/app/digfleet train-detector --backend cnn --init models/cnn-detector-scenes.pt --data data/det-short \
	  --frames-per-clip 2 --steps 2000 --learning-rate 5e-4 --threads 1 --seed 1 --out data/cnn-detector-short-b.pt; second=$$?; \
	wait $$first && [ $$second -eq 0 ]
	for split in test val; do for run in data/cnn-detector-short-a data/cnn-detector-short-b; do \
	  $(BUILD)/app/digfleet detect-eval --data data/det-$$split --detector cnn --cnn-model $$run.pt \
	  --json $$run-eval-$$split.json || exit 1; $(BUILD)/app/digfleet detect-eval --data data/det-$$split \
	  --detector cnn --cnn-model $$run.pt --track --json $$run-eval-tracked-$$split.json || exit 1; done; done

# An option measured, not the default (docs/results.md, "The detector and its mirror image,
# averaged"): the default detector with and without --cnn-mirror, on both detection splits (any
# detection and tracked) and through the shipped DiG-Net on five video splits (test, validation,
# a third test split, two 30-50 m splits; five views, no GSS), into data/mirror/. About 2 hours
# on two cores, most of it the mirrored runs.
MIRROR_TEST_CLIPS := --split test --threads $(JOBS) --force --quiet
data/test/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/test --clips 458 --seed 1003 $(MIRROR_TEST_CLIPS)
data/test-c/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/test-c --clips 458 --seed 1006 $(MIRROR_TEST_CLIPS)
data/test-far/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/test-far --clips 200 --seed 1004 --min-distance 30 --max-distance 50 $(MIRROR_TEST_CLIPS)
data/test-far-b/manifest.jsonl: | build
	$(BUILD)/app/digfleet synth --out data/test-far-b --clips 200 --seed 1007 --min-distance 30 --max-distance 50 $(MIRROR_TEST_CLIPS)
MIRROR_SPLITS := test val test-c test-far test-far-b
cnn-mirror-eval: build data/det-test/manifest.jsonl data/det-val/manifest.jsonl $(foreach split,$(MIRROR_SPLITS),data/$(split)/manifest.jsonl)
	mkdir -p data/mirror
	for mirror in "" --cnn-mirror; do tag=$${mirror:+mirror}; tag=$${tag:-plain}; \
	  for split in test val; do $(BUILD)/app/digfleet detect-eval --data data/det-$$split --detector cnn \
	  $$mirror --json data/mirror/any-$$tag-$$split.json || exit 1; $(BUILD)/app/digfleet detect-eval \
	  --data data/det-$$split --detector cnn $$mirror --track --json data/mirror/tracked-$$tag-$$split.json \
	  || exit 1; done; \
	  for split in $(MIRROR_SPLITS); do $(BUILD)/app/digfleet eval --data data/$$split $$mirror \
	  --gss-window 0 --json data/mirror/eval-$$tag-$$split.json || exit 1; done; done

bench: build
	$(BUILD)/bench/bench_synth
	$(BUILD)/bench/bench_recognizer

format:
	find core perception interpreter planner sim2d fleet scenarios app bench tests -name '*.hpp' -o -name '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD) build-asan build-fuzz $(DEMO_OUT)
