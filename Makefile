# The two commands of the README's quick start. Each installs what is missing (Debian
# packages), configures and builds, then runs the demo or the tests.
BUILD ?= build/release
JOBS ?= $(shell nproc)
DEMO ?= data/scenarios/retinal_vein_cannulation.yaml

.PHONY: demo test build deps bench clean

deps:
	./scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	./scripts/run-demo.sh $(BUILD)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

bench: build
	./scripts/run-bench.sh $(BUILD)

clean:
	rm -rf build
