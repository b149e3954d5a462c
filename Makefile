# Surface Coordinates — every entry point a newcomer needs. Each target installs what it needs on
# first use, from pinned requirement files:
#   .venv      the primary environment, the newest Blender: bpy 5.3.1 (Python 3.13, NumPy 2),
#              pygeodesic for core (requirements.txt). Core tests, demo, bench, extension builds.
#   .venv-5.3  bpy 5.3.1 \
#   .venv-5.2  bpy 5.2.4  > the extension suite, one Blender line each (requirements-<line>.txt).
#   .venv-4.5  bpy 4.5.17 /  No pygeodesic in them: the wheel bundled in the zip must be what loads.

.PHONY: test lint test-core test-extension bench demo docs extension venv venvs pythons clean fuzz mutate

# --- interpreters: PATH first, then pyenv; a command that is only a pyenv shim for another
# version does not count (it fails to run), so each candidate is asked for its version (and must
# be able to make venvs).
PYENV_ROOT ?= $(shell pyenv root 2>/dev/null || echo $$HOME/.pyenv)
# $(call find_python,3.13): the first candidate that runs and reports that major.minor
find_python = $(shell for c in python$(1) "$(PYENV_ROOT)/versions/$(1).0/bin/python$(1)" \
	$(PYENV_ROOT)/versions/$(1).*/bin/python$(1); do \
	  v=$$("$$c" -c 'import sys, venv, ensurepip; print("%d.%d" % sys.version_info[:2], sys.executable)' 2>/dev/null); \
	  [ "$${v%% *}" = "$(1)" ] && { echo "$${v#* }"; break; }; done)
ifndef PYTHON313
PYTHON313 := $(call find_python,3.13)
endif
ifndef PYTHON311
PYTHON311 := $(call find_python,3.11)
endif

# which interpreter each environment is made from
pythons:
	@echo "python3.13: $(or $(PYTHON313),not found) (.venv, .venv-5.3, .venv-5.2)"
	@echo "python3.11: $(or $(PYTHON311),not found) (.venv-4.5)"

# the versions these machines carry under pyenv, suggested when one is missing
PYENV_SUGGEST_3.13 := 3.13.0
PYENV_SUGGEST_3.11 := 3.11.7
# $(call need_python,VERSION,PATH,WHAT): fail with what to install when PATH is empty
define need_python
	@if [ -z "$(2)" ]; then \
	  echo "error: Python $(1) not found; $(3) is a CPython $(1) build on PyPI and needs it."; \
	  echo "  Looked for python$(1) on PATH and for $(PYENV_ROOT)/versions/$(1).*/bin/python$(1)."; \
	  echo "  Install it with pyenv:            pyenv install $(PYENV_SUGGEST_$(1))"; \
	  echo "  or from your system's packages:   apt-get install python$(1) python$(1)-venv  (Debian/Ubuntu)"; \
	  echo "  or point make at one:             make PYTHON$(subst .,,$(1))=/path/to/python$(1) ..."; \
	  exit 1; fi
endef

# the extension suite's Blender lines (PyPI's bpy 4.5 is cp311, 5.2 and 5.3 are cp313)
EXT_LINES := 5.3 5.2 4.5

VENV  := .venv
PY    := $(VENV)/bin/python
STAMP := $(VENV)/.installed

venv: $(STAMP)
venvs: $(STAMP) $(foreach l,$(EXT_LINES),.venv-$(l)/.installed)

$(STAMP): requirements.txt
	$(call need_python,3.13,$(PYTHON313),bpy 5.3.1)
	rm -rf $(VENV)
	$(PYTHON313) -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements.txt
	@touch $@

# $(call ext_line,LINE,PYVERSION,BPY): .venv-LINE and test-extension-LINE
define ext_line
.PHONY: test-extension-$(1)
.venv-$(1)/.installed: requirements-$(1).txt
	$$(call need_python,$(2),$$(PYTHON$(subst .,,$(2))),bpy $(3))
	rm -rf .venv-$(1)
	$$(PYTHON$(subst .,,$(2))) -m venv .venv-$(1)
	.venv-$(1)/bin/python -m pip install --quiet -r requirements-$(1).txt
	@if .venv-$(1)/bin/python -c "import importlib.util as u, sys; sys.exit(u.find_spec('pygeodesic') is None)"; then \
	  echo "error: .venv-$(1) has pygeodesic installed; the extension suite must load the bundled wheel"; exit 1; fi
	@touch $$@

test-extension-$(1): .venv-$(1)/.installed
	@echo "== extension suite (tests/addon) under $$$$(.venv-$(1)/bin/python -c 'import bpy, sys, numpy; print(f"bpy {bpy.app.version_string}, Python {sys.version.split()[0]}, NumPy {numpy.__version__}")') =="
	.venv-$(1)/bin/python -m pytest -q tests/addon
endef
$(eval $(call ext_line,5.3,3.13,5.3.1))
$(eval $(call ext_line,5.2,3.13,5.2.4))
$(eval $(call ext_line,4.5,3.11,4.5.17))

# The whole suite on the newest Blender (core in .venv, the extension in .venv-5.3), then the
# extension suite on the two LTS lines.
test: lint test-core test-extension

# ruff (pinned in requirements-lint.txt, installed into .venv on first use): format check and the
# rules of pyproject.toml, over the whole tree
LINT_STAMP := $(VENV)/.lint-installed
$(LINT_STAMP): $(STAMP) requirements-lint.txt
	$(PY) -m pip install --quiet -r requirements-lint.txt
	@touch $@

lint: $(LINT_STAMP)
	$(VENV)/bin/ruff format --check --quiet .
	$(VENV)/bin/ruff check --quiet .

test-core: $(STAMP)
	$(PY) -m pytest -q tests/core

test-extension: $(foreach l,$(EXT_LINES),test-extension-$(l))

# plant the curated bugs of scripts/mutate.py (and scripts/mutants_addon.py) one at a time in a
# temporary copy and check that the tests catch every one: core mutants by tests/core, addon mutants
# by a few extension tests under .venv-5.3 (prints the table; non-zero if one survives)
mutate: $(STAMP) .venv-5.3/.installed
	$(PY) scripts/mutate.py --addon-python .venv-5.3/bin/python

# the bad-input sweeps: >= 500 cases through core, each in its own process with a time limit, then
# >= 300 operator calls through the installed extension in Blender 5.3 (placement, handles, remove,
# layout, corners from scripts); a table each, and exit 1 on any defect (fixed samples of them run
# in test-core and in the extension suite)
fuzz: $(STAMP) .venv-5.3/.installed
	$(PY) scripts/fuzz.py
	.venv-5.3/bin/python scripts/fuzz_operators.py

# every table; writes bench/RESULTS.md (date, commit, machine and load in its header)
bench: $(STAMP)
	$(PY) bench/run.py

# the generated reference pages docs/operators.md (registered operators' RNA) and docs/python-api.md
# (core.__all__); re-run after changing an operator, a property or a public core docstring
docs: $(STAMP)
	$(PY) scripts/make_docs.py

demo: $(STAMP)
	$(PY) scripts/demo.py

extension: $(STAMP)
	$(PY) scripts/build_extension.py

clean:
	rm -rf dist out build .pytest_cache
