# The two commands of the README's quick start. Each installs what is missing (Debian
# packages), configures and builds, then runs the demo or the tests.
BUILD ?= build/release
JOBS ?= $(shell nproc)
DEMO ?= data/scenarios/retinal_vein_cannulation.yaml

.PHONY: demo test build deps bench clean test-sanitize fuzz ci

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

# The whole suite under ASan + UBSan, in build/sanitize.
test-sanitize: deps
	./scripts/ci-sanitize.sh

# Each libFuzzer target for FUZZ_SECONDS (clang-14; installed here if missing).
FUZZ_SECONDS ?= 60
fuzz:
	VFIX_WITH_FUZZ=1 ./scripts/install-deps.sh
	./scripts/ci-fuzz.sh $(FUZZ_SECONDS)

# What CI runs: .ci/run (make test, then test-sanitize and fuzz).
ci:
	./.ci/run

clean:
	rm -rf build
