# shaded: every target does its own set-up on a fresh machine.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
HOST   ?= 0.0.0.0
PORT   ?= 8000

.PHONY: run test egl chromium gallery venv clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

venv: $(STAMP)

egl:
	@bash scripts/ensure-egl.sh

chromium:
	@bash scripts/ensure-chromium.sh

run: $(STAMP) egl
	$(BIN)/shaded serve --host $(HOST) --port $(PORT)

test: $(STAMP) egl chromium
	$(BIN)/python -m pytest -q

gallery: $(STAMP) egl
	$(BIN)/python scripts/gallery.py

clean:
	rm -rf $(VENV) build *.egg-info
