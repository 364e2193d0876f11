# A thin wrapper over CMake, as DuckDB's: `make` builds, `make test` tests, `make demo` runs
# the main job on the default scenario. Missing Debian packages are installed first.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
GENERATOR := $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja")

.PHONY: all deps configure build test test-all demo asan bench clean

all: build

deps:
	@bash .ci/install-deps

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) $(GENERATOR) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: $(BUILD)/CMakeCache.txt

build: deps configure
	cmake --build $(BUILD) -j $(JOBS)

# The fast suite (everything not labelled slow).
test: build
	cd $(BUILD) && ctest -j $(JOBS) --output-on-failure -LE slow

test-all: build
	cd $(BUILD) && ctest -j $(JOBS) --output-on-failure

demo: build
	$(BUILD)/bin/cosearch bench des

asan:
	$(MAKE) BUILD=build-asan CMAKE_FLAGS="-DCMAKE_BUILD_TYPE=RelWithDebInfo -DCOSEARCH_SANITIZE=ON" test

clean:
	rm -rf $(BUILD) build-asan
