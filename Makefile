# Quick start: `make run` and `make test` do all set-up on a fresh Debian 12 machine.
BUILD ?= build
JOBS  ?= $(shell nproc)
CMAKE_FLAGS ?=
PACKAGES := cmake make g++ pkg-config libeigen3-dev libnlopt-cxx-dev libbox2d-dev libtbb-dev \
            nlohmann-json3-dev libgtest-dev libgmock-dev libcli11-dev libcairo2-dev libbenchmark-dev \
            openmpi-bin libopenmpi-dev libyaml-cpp-dev libpng-dev chromium clang libclang-rt-dev doxygen
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
RUN_OUT ?= results/run

.PHONY: all deps configure build run test sanitize fuzz determinism bench docs clean

all: build

# Installs only what is missing; `apt-get update` first, as Debian requires.
deps:
	@missing=""; for p in $(PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  $(SUDO) apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $$missing; \
	fi

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The main job on built-in defaults: a short failure-search campaign of the MLDM planner on the
# cave (docs/SEARCH.md): 1200 MCTS iterations in 24 trees of 50 from master seed 1, on every
# core (214243 simulator steps: about 2.3 minutes on two quiet cores, longer on a busy machine),
# with the stuck window shortened from 60 s to 40 s (nominal episodes reach 29 s) so that so
# short a search finds failures: it finds three stuck clusters. Its report, cases and pictures
# go to $(RUN_OUT), which is cleared of an earlier campaign first.
RUN_ITERATIONS ?= 1200
RUN_TREE_ITERATIONS ?= 50
RUN_SETS ?= --set stress.stuck_window_s=40
run: build
	@mkdir -p $(RUN_OUT)
	@rm -rf $(RUN_OUT)/cases $(RUN_OUT)/cases-rank-* $(RUN_OUT)/pictures $(RUN_OUT)/checkpoint*.json $(RUN_OUT)/report.md $(RUN_OUT)/report.json $(RUN_OUT)/report.html
	$(BUILD)/app/mldm-ast search --scenario cave --planner mldm --iterations $(RUN_ITERATIONS) \
	  --tree-iterations $(RUN_TREE_ITERATIONS) --seed 1 $(RUN_SETS) --out $(RUN_OUT)
	@echo "report: $(RUN_OUT)/report.md, and $(RUN_OUT)/report.html to watch each cluster in a browser (cases in $(RUN_OUT)/cases, pictures in $(RUN_OUT)/pictures;" \
	  "replay a case with $(BUILD)/app/mldm-ast replay CASE)"

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The whole test suite again under AddressSanitizer and UBSan (docs/RELIABILITY.md), in a build
# of its own; `.ci/run` runs it after `make test`.
ASAN_BUILD ?= build-asan
sanitize: deps
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMLDM_SANITIZE=ON -DMLDM_BUILD_BENCH=OFF $(CMAKE_FLAGS)
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ctest --output-on-failure -j $(JOBS)

# The libFuzzer targets of every reader, built with clang in a build of their own, each run for
# FUZZ_SECONDS on a copy of its seed corpus (test/fuzz/run.sh; docs/RELIABILITY.md).
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 30
fuzz: deps
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMLDM_FUZZ=ON \
	  -DMLDM_BUILD_TESTS=OFF -DMLDM_BUILD_BENCH=OFF -DMLDM_MPI=OFF
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzzers
	test/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

# Determinism across optimization (docs/RELIABILITY.md): mldm-ast built at -O0 (a Debug build
# of its own) replays every case of the regression suite, all recorded by the Release build,
# bit for bit. Not in .ci/run (its time budget); the flags that make it hold are pinned by the
# build.determinism_flags test, which is.
O0_BUILD ?= build-O0
determinism: deps
	cmake -S . -B $(O0_BUILD) -DCMAKE_BUILD_TYPE=Debug -DMLDM_BUILD_BENCH=OFF $(CMAKE_FLAGS)
	cmake --build $(O0_BUILD) -j $(JOBS) --target mldm-ast
	for c in results/regression/*.json; do $(O0_BUILD)/app/mldm-ast regress check $$c || exit 1; done

# The API reference (docs/USAGE.md, "The API reference"): Doxygen over every installed header
# into $(BUILD)/docs/api/index.html (docs/Doxyfile), failing on any malformed comment; then the
# check that everything public in the user's headers (ast/, sim/config.h, input.h, rng.h) is
# documented (docs/Doxyfile.strict). Each run fails if Doxygen warns at all. A few seconds.
docs: deps
	@mkdir -p $(BUILD)/docs
	MLDM_DOCS_OUT=$(BUILD)/docs doxygen docs/Doxyfile
	MLDM_DOCS_OUT=$(BUILD)/docs doxygen docs/Doxyfile.strict
	@echo "API reference: $(BUILD)/docs/api/index.html"

bench: build
	$(BUILD)/bench/mldm-bench --benchmark_min_time=0.5

clean:
	rm -rf $(BUILD)
