# The front door. `make run` and `make test` do all the set-up on a fresh Debian machine.
JOBS ?= $(shell nproc)
DEPS_STAMP := build/.deps-installed

.PHONY: deps build run test test-release test-asan bench clean format

deps: $(DEPS_STAMP)
$(DEPS_STAMP): scripts/install-deps.sh geo/wmm/package-lock.json
	scripts/install-deps.sh
	@mkdir -p build && touch $@

build: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS) --target traverse accuracy_bench speed_bench

## run: the main job. Until the server exists, reconstruct a simulated walk.
run: build
	@mkdir -p out
	build/release/traverse simulate loop -o out/loop.session.json --truth out/loop.truth.json
	build/release/traverse reconstruct out/loop.session.json -o out/loop.geojson
	@echo "Reconstructed walk: $(CURDIR)/out/loop.geojson (open it in QGIS or geojson.io)"

test: deps
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS)
	ctest --preset release -j $(JOBS)
	cmake --preset asan >/dev/null
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

## bench: the accuracy and speed benchmarks (read ../shared/data or TRAVERSE_DATA)
bench: build
	build/release/tests/bench/accuracy_bench $(TRAVERSE_DATA)
	build/release/tests/bench/speed_bench

format:
	git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

clean:
	rm -rf build out
