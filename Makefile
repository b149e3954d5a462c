# Surface Coordinates — every entry point a newcomer needs. Each target installs what it needs
# into .venv on first use (Python 3.11, pinned bpy / numpy / pygeodesic / pytest).
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: test bench demo extension venv clean

venv: $(STAMP)

$(STAMP): requirements.txt
	@command -v $(PYTHON) >/dev/null || { echo "error: $(PYTHON) not found (bpy 5.0.1 needs Python 3.11)"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements.txt
	@touch $@

test: $(STAMP)
	$(PY) -m pytest -q tests

bench: $(STAMP)
	$(PY) bench/run.py

demo: $(STAMP)
	$(PY) scripts/demo.py

extension: $(STAMP)
	$(PY) scripts/build_extension.py

clean:
	rm -rf dist out .pytest_cache
