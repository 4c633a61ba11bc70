# Quick start: `make run` and `make test` do all set-up on a fresh Debian 12 machine.
BUILD ?= build
JOBS  ?= $(shell nproc)
CMAKE_FLAGS ?=
PACKAGES := cmake make g++ pkg-config libeigen3-dev libnlopt-cxx-dev libbox2d-dev libtbb-dev \
            nlohmann-json3-dev libgtest-dev libgmock-dev libcli11-dev libcairo2-dev libbenchmark-dev \
            openmpi-bin libopenmpi-dev
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
RUN_OUT ?= results/run

.PHONY: all deps configure build run test bench clean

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

# The main job on built-in defaults: a short MCTS stress test of the MLDM planner on the cave
# (400 iterations, a few minutes), its cases written to $(RUN_OUT) and the most likely one drawn.
RUN_ITERATIONS ?= 400
run: build
	@mkdir -p $(RUN_OUT)
	$(BUILD)/app/mldm-ast stress --scenario cave --planner mldm --solver mcts --iterations $(RUN_ITERATIONS) --seed 1 --out $(RUN_OUT)
	@best=$$(ls $(RUN_OUT)/case-001-*.json 2>/dev/null | head -1); \
	if [ -n "$$best" ]; then \
	  $(BUILD)/app/mldm-ast render "$$best" --out $(RUN_OUT)/case-001.png && \
	  echo "cases: $(RUN_OUT)/case-*.json (replay one: $(BUILD)/app/mldm-ast replay $$best)   picture of the most likely: $(RUN_OUT)/case-001.png"; \
	else echo "no failure found in $(RUN_ITERATIONS) iterations; summary: $(RUN_OUT)/summary.json"; fi

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/bench/mldm-bench --benchmark_min_time=0.5

clean:
	rm -rf $(BUILD)
