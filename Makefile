# The front door. `make demo` and `make test` work on a fresh Debian 12 machine: they
# install what is missing (make deps) and build first.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
PYTHON := /usr/bin/python3
VISMAP := $(BUILD)/vismap
export VISMAP_DATA ?= $(abspath ../shared/datasets)

.PHONY: all deps configure build test demo bench format lint sanitize tsan fuzz reproduce baselines clean

all: build

deps:
	@bash scripts/install_deps.sh

$(BUILD)/CMakeCache.txt:
	@bash scripts/install_deps.sh --check || bash scripts/install_deps.sh
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The demo needs only the executable: build that target, not the tests and benchmarks.
demo: configure
	cmake --build $(BUILD) -j $(JOBS) --target vismap
	@bash scripts/demo.sh $(VISMAP)

bench: build
	cmake --build $(BUILD) --target bench

# AddressSanitizer + UndefinedBehaviorSanitizer build of everything, tests run under it.
sanitize:
	@bash scripts/install_deps.sh --check || bash scripts/install_deps.sh
	cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVISMAP_SANITIZE=ON -DVISMAP_BUILD_BENCHMARKS=OFF
	cmake --build build-sanitize -j $(JOBS)
	cd build-sanitize && ASAN_OPTIONS=detect_leaks=0 ctest --output-on-failure -j $(JOBS)

# ThreadSanitizer build; the tests that run threads of ours run under it (a report fails them).
TSAN_TESTS = Thread|RunPipelined|FeaturesFeed|KeyframeInputs|DeferredLocalBa|FrontendFast.RightCorners|FullBa
tsan:
	@bash scripts/install_deps.sh --check || bash scripts/install_deps.sh
	cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVISMAP_TSAN=ON -DVISMAP_BUILD_BENCHMARKS=OFF
	cmake --build build-tsan -j $(JOBS)
	cd build-tsan && TSAN_OPTIONS="suppressions=$(CURDIR)/tests/tsan.supp" ctest --output-on-failure -j $(JOBS) -R '$(TSAN_TESTS)'

# libFuzzer harnesses of tests/fuzz (clang: the optional `fuzz` package group of
# scripts/install_deps.sh), each run for FUZZ_SECONDS (docs/fuzzing.md).
FUZZ_SECONDS ?= 60
FUZZ_CXX ?= clang++-14
fuzz:
	@bash scripts/install_deps.sh --check --with-fuzz || bash scripts/install_deps.sh --with-fuzz
	cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=$(FUZZ_CXX) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DVISMAP_FUZZ=ON \
	  -DVISMAP_BUILD_BENCHMARKS=OFF $(CMAKE_FLAGS)
	cmake --build build-fuzz -j $(JOBS) --target fuzzers
	FUZZ_SECONDS=$(FUZZ_SECONDS) bash scripts/fuzz.sh build-fuzz

format:
	find pipeline evaluation datasets tests -name '*.cc' -o -name '*.h' | xargs clang-format -i

lint: configure
	find pipeline evaluation datasets -name '*.cc' ! -name '*_test.cc' | xargs clang-tidy -p $(BUILD) --quiet

# The thesis study (results/thesis_study.json) and its report in runs/reproduce/report/
# (docs/studies.md). VISMAP_RAWSEEDS=DIR adds the real Bicocca; REPRODUCE_MAX_FRAMES=N a quick check.
reproduce: build
	@bash scripts/reproduce.sh $(VISMAP)

# Rewrites the CI study's figures (results/baselines/ci_study.json) on purpose, from runs of this
# build made from scratch; the diff shows in review (docs/studies.md, "Accuracy regression in CI").
BASELINES_RUNS := $(BUILD)/ci_baselines
baselines: build
	rm -rf $(BASELINES_RUNS)
	$(VISMAP) study run results/ci_study.json --runs $(BASELINES_RUNS) --jobs $(JOBS)
	$(VISMAP) -q study report results/ci_study.json --runs $(BASELINES_RUNS) --out $(BASELINES_RUNS)/report
	$(PYTHON) scripts/check_baselines.py $(BASELINES_RUNS)/report/metrics.csv results/baselines/ci_study.json --write

clean:
	rm -rf $(BUILD) build-sanitize build-tsan build-fuzz
