# The front door. `make run` and `make test` do all the set-up on a fresh Debian machine.
JOBS ?= $(shell nproc)
DEPS_STAMP := build/.deps-installed

.PHONY: deps build run test test-release test-asan bench fuzz clean format

deps: $(DEPS_STAMP)
$(DEPS_STAMP): scripts/install-deps.sh geo/wmm/package-lock.json web/package-lock.json
	scripts/install-deps.sh
	@mkdir -p build && touch $@

build: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS) --target traverse accuracy_bench speed_bench

## run: the server on ./traverse-data (http://127.0.0.1:8080). On first start it creates an admin
## token and prints it, and loads one simulated walk. Ctrl-C stops it cleanly.
run: build
	build/release/traverse serve --data traverse-data --demo

test: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS)
	ctest --preset release -j $(JOBS)
	cmake --preset asan >/dev/null
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)
	cmake --preset fuzz >/dev/null
	cmake --build --preset fuzz -j $(JOBS)
	$(FUZZ) --runs --work build/fuzz/smoke

## fuzz: every fuzz target for FUZZ_SECONDS (default 300) on its own, findings in build/fuzz/work
FUZZ_SECONDS ?= 300
FUZZ = /usr/bin/python3 tests/fuzz/fuzz.py --traverse build/release/traverse --fuzzers build/fuzz/tests/fuzz
fuzz: build
	cmake --preset fuzz >/dev/null
	cmake --build --preset fuzz -j $(JOBS)
	$(FUZZ) --seconds $(FUZZ_SECONDS) --work build/fuzz/work

## bench: the accuracy and speed benchmarks (read ../shared/data or TRAVERSE_DATA)
bench: build
	build/release/tests/bench/accuracy_bench $(TRAVERSE_DATA)
	build/release/tests/bench/speed_bench
	/usr/bin/python3 tests/bench/server_bench.py --bin build/release/traverse $(TRAVERSE_DATA)
	build/release/tests/bench/feature_query_bench
	/usr/bin/python3 tests/bench/wfs_bench.py --bin build/release/traverse
	TRAVERSE_BIN=build/release/traverse node tests/bench/web_bench.mjs
	/usr/bin/python3 tests/bench/attack_bench.py --bin build/release/traverse
	/usr/bin/python3 tests/bench/instances_bench.py --bin build/release/traverse
	/usr/bin/python3 tests/bench/postgis_http_bench.py --bin build/release/traverse

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf build out
