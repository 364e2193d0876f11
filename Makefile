# A thin wrapper over CMake, as DuckDB's: `make` builds, `make test` tests, `make demo` runs
# the main job on the default scenario. Missing Debian packages are installed first.
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
GENERATOR := $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja")

.PHONY: all deps configure build test test-all demo asan regression-update fuzz bench-ns3 clean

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

# The main job on the default scenario (the paper's setting with the best non-learning
# policies, 5 episodes into results.db), then the study pipeline on scenarios/demo_study.ini:
# the spectrum task for the four algorithms, a short search training, the evaluations against
# the baselines and the report (docs/STUDY.md). A second `make demo` resumes: finished cells
# are not run again (delete demo/ to start over).
DEMO ?= demo
demo: build
	$(BUILD)/bin/cosearch run scenarios/paper.ini --spectrum sweep-predict --search greedy \
	  --episodes 5 --db results.db
	@mkdir -p $(DEMO)
	$(BUILD)/bin/cosearch study scenarios/demo_study.ini --db $(DEMO)/study.db --jobs $(JOBS)
	$(BUILD)/bin/cosearch report $(DEMO)/study.db --out $(DEMO)/report
	@echo ""
	@echo "demo results:"
	@echo "  results.db               the paper scenario, 5 episodes (cosearch query results.db run_summary)"
	@echo "  $(DEMO)/study.db            the demo study: every training curve and evaluation (cosearch query $(DEMO)/study.db study_evaluations)"
	@echo "  $(DEMO)/study.db.cells/     the checkpoints and each cell's log"
	@echo "  $(DEMO)/report/report.md    open this first: every figure and the study tables"
	@echo "  the paper's full study: cosearch study scenarios/paper_study.ini --db paper_study.db (docs/STUDY.md)"

# Rewrites scenarios/regression/expected/*.csv from the current build, on purpose; review
# the diff before committing it.
regression-update: build
	@for f in scenarios/regression/*.ini; do \
	  bash tests/regression.sh $(BUILD)/bin/cosearch $$f \
	    scenarios/regression/expected/$$(basename $$f .ini).csv --update; done

# The kernel benchmark against ns-3's Heap, PriorityQueue and Map schedulers. ns-3 (Debian's
# libns3-dev, ~12 MB download, ~60 MB installed) is optional, so it is installed here, the same
# way .ci/install-deps installs the rest, and not by `make deps` or CI.
bench-ns3: deps
	@if ! dpkg-query -W -f='$${Status}' libns3-dev 2>/dev/null | grep -q "install ok installed"; then \
	  echo "installing: libns3-dev" >&2; \
	  SUDO=""; if [ "$$(id -u)" -ne 0 ]; then SUDO=sudo; fi; \
	  $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	  $$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends libns3-dev; \
	fi
	cmake -S . -B $(BUILD) $(GENERATOR) -DCMAKE_BUILD_TYPE=Release -DCOSEARCH_NS3=ON $(CMAKE_FLAGS)
	cmake --build $(BUILD) -j $(JOBS) --target cosearch  # the CLI only: `make test` builds the rest
	$(BUILD)/bin/cosearch bench des --ns3

# AddressSanitizer + UBSan at -O1 without debug info: quick to build, still fast enough to
# run the whole suite, and the frame pointers give readable reports.
ASAN_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 -DCOSEARCH_SANITIZE=ON
asan:
	$(MAKE) BUILD=build-asan CMAKE_FLAGS="$(ASAN_FLAGS) $(CMAKE_FLAGS)" test

clean:
	rm -rf $(BUILD) build-asan
