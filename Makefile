# Shortcuts for the scripts of the README's quick start (scripts/demo.sh, scripts/test.sh:
# each installs what is missing, configures and builds, then runs the demo or the tests;
# they need only bash, so they also work where make is not installed yet).
BUILD ?= build/release
JOBS ?= $(shell nproc)

.PHONY: demo test build deps bench clean test-sanitize fuzz ci

deps:
	./scripts/install-deps.sh

build:
	VFIX_BUILD_DIR=$(BUILD) VFIX_JOBS=$(JOBS) ./scripts/build.sh

demo:
	VFIX_BUILD_DIR=$(BUILD) ./scripts/demo.sh

test:
	VFIX_BUILD_DIR=$(BUILD) VFIX_JOBS=$(JOBS) ./scripts/test.sh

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
