# The two commands of the README. Each installs what is missing, configures, builds and runs.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)

.PHONY: deps test-deps configure build demo test bench fuzz format format-check clean

# `make demo` installs and builds only what the demo needs (the CLI, no tests); `make test`
# installs the test tools too and builds everything.
deps:
	@bash scripts/install-deps.sh

test-deps:
	@bash scripts/install-deps.sh --test

configure: test-deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DTCPCAL_BUILD_TESTS=ON -DTCPCAL_REQUIRE_TESTS=ON >/dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

demo: deps
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DTCPCAL_REQUIRE_TESTS=OFF >/dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target tcpcal_cli
	@bash scripts/demo.sh $(BUILD_DIR)/tcpcal

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure --no-tests=error -j $(JOBS)

bench: build
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target benchmarks
	@bash scripts/bench.sh $(BUILD_DIR)

# Every fuzz target of fuzz/ for 5 minutes each, in build-fuzz (CI runs them 20 s each;
# docs/fuzzing.md).
FUZZ_SECONDS ?= 300
fuzz: test-deps
	@JOBS=$(JOBS) bash scripts/fuzz.sh $(FUZZ_SECONDS)

format:
	@git ls-files '*.h' '*.cc' | xargs clang-format -i

format-check:
	@git ls-files '*.h' '*.cc' | xargs clang-format --dry-run -Werror

clean:
	@rm -rf $(BUILD_DIR)
