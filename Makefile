# shaded: every target does its own set-up on a fresh machine.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# `make run` needs only the service's own dependencies; `make test` adds the test extra.
RUN_STAMP := $(VENV)/.installed-run
# The settings' default: reachable from this machine only. `make run HOST=0.0.0.0` serves the network.
HOST   ?= 127.0.0.1
PORT   ?= 8000
# Two worker processes, each rasterising on its own thread, measured (bench/load)
# at least as fast as one process with llvmpipe's threads on 2 cores.
WORKERS        ?= 2
LP_NUM_THREADS ?= 0

.PHONY: run test test-quick egl chromium gallery docs venv clean bench bench-peers bench-floor bench-load bench-leave-out bench-versus bench-curves bench-readback bench-request-path

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@ $(RUN_STAMP)

$(RUN_STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e .
	touch $@

venv: $(STAMP)

egl:
	@bash scripts/ensure-egl.sh

chromium:
	@bash scripts/ensure-chromium.sh

# Rootful podman, runc, the CNI bridge and mmdebstrap: what scripts/container.sh needs.
.PHONY: container-tools image
container-tools:
	@bash scripts/ensure-podman.sh

# The container image, localhost/shaded:latest (and :VERSION), built with podman; the base image
# and the layer cache stay in /var/tmp/shaded-podman between builds.
image: container-tools
	bash scripts/container.sh build

run: $(RUN_STAMP) egl
	LP_NUM_THREADS=$(LP_NUM_THREADS) $(BIN)/shaded serve --host $(HOST) --port $(PORT) --workers $(WORKERS)

test: $(STAMP) egl chromium container-tools
	$(BIN)/python -m pytest -q

# The suite without the slow families (build, install, attack, browser): docs/testing.md.
test-quick: $(STAMP) egl
	$(BIN)/python -m pytest -q -m "not slow"

gallery: $(STAMP) egl
	$(BIN)/python scripts/gallery.py

# The documentation site, into site/ (mkdocs.yml); tests/test_docs.py builds it the same way.
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

# Peer renderers for bench/peers, each in its own environment (pyrender needs numpy < 2).
PEERS := bench/.venvs
$(PEERS)/pyrender/.installed: bench/peers-requirements-pyrender.txt
	$(PYTHON) -m venv $(PEERS)/pyrender
	$(PEERS)/pyrender/bin/pip install --quiet --upgrade pip
	$(PEERS)/pyrender/bin/pip install --quiet --no-deps pyrender==0.1.45
	$(PEERS)/pyrender/bin/pip install --quiet -r bench/peers-requirements-pyrender.txt
	touch $@

$(PEERS)/pyvista/.installed: bench/peers-requirements-pyvista.txt
	$(PYTHON) -m venv $(PEERS)/pyvista
	$(PEERS)/pyvista/bin/pip install --quiet --upgrade pip
	$(PEERS)/pyvista/bin/pip install --quiet -r bench/peers-requirements-pyvista.txt
	touch $@

# The benchmarks run as modules of the bench package, from the repository root.
BENCH_SCENE ?= bench/scenes/bench-scene.json

bench-peers: $(STAMP) egl $(PEERS)/pyrender/.installed $(PEERS)/pyvista/.installed
	$(BIN)/python -m bench.peers.run $(BENCH_SCENE) $(BENCH_ARGS)

bench-floor: $(STAMP) egl
	$(BIN)/pip install --quiet -e '.[bench]'
	$(BIN)/python -m bench.floor.run $(BENCH_SCENE) $(BENCH_ARGS)

bench-load: $(STAMP) egl
	$(BIN)/python -m bench.load.run $(BENCH_SCENE) $(BENCH_ARGS)

bench-leave-out: $(STAMP) egl
	$(BIN)/python -m bench.leave_out.run $(BENCH_SCENE) $(BENCH_ARGS)

# The floor against shaded from other source trees: BENCH_ARGS="--trees /tmp/before,."
bench-versus: $(STAMP) egl
	$(BIN)/python -m bench.versus.run $(BENCH_SCENE) $(BENCH_ARGS)

# Cost per axis (objects, triangles, pixels, lights, shadow-casting lights), log-log plots with fitted exponents,
# to bench/results/curves/; BENCH_ARGS=--quick for three points per axis.
bench-curves: $(STAMP) egl
	$(BIN)/python -m bench.curves.run $(BENCH_ARGS)

bench-readback: $(STAMP) egl
	$(BIN)/python -m bench.readback.run $(BENCH_SCENE) $(BENCH_ARGS)

bench-request-path: $(STAMP) egl
	$(BIN)/python -m bench.request_path.run $(BENCH_SCENE) $(BENCH_ARGS)

bench: bench-floor bench-peers bench-load bench-leave-out

clean:
	rm -rf $(VENV) build *.egg-info
