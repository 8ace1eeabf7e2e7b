# shaded: every target does its own set-up on a fresh machine.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
HOST   ?= 0.0.0.0
PORT   ?= 8000

.PHONY: run test egl venv clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@

venv: $(STAMP)

egl:
	@bash scripts/ensure-egl.sh

run: $(STAMP) egl
	$(BIN)/shaded serve --host $(HOST) --port $(PORT)

test: $(STAMP) egl
	$(BIN)/python -m pytest -q

clean:
	rm -rf $(VENV) build *.egg-info
