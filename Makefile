# DiG-Fleet: two commands for a new user.
#   make demo   installs what is missing, builds, runs the main job
#   make test   installs what is missing, builds, runs every test
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
DEMO_OUT ?= demo-out

.PHONY: all deps build test demo asan fuzz bench format clean range-detector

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

# Until the end-to-end scenarios land, the main job is the generator: a small dataset (every
# class twice, 2..30 m) and a contact sheet of every class at 3, 10, 20 and 30 m.
demo: build
	$(BUILD)/app/digfleet synth --out $(DEMO_OUT)/dataset --clips 26 --seed 1 --threads $(JOBS) --force \
	  --preview $(DEMO_OUT)/preview.png
	@echo "demo: dataset in $(DEMO_OUT)/dataset (manifest.jsonl, clips/*.avi), preview $(DEMO_OUT)/preview.png"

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

bench: build
	$(BUILD)/bench/bench_synth

format:
	find core perception app bench tests -name '*.hpp' -o -name '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD) build-asan build-fuzz $(DEMO_OUT)
