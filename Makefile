# Fresh machine: `make demo` renders the demo scene with the engine in Blender (bpy),
# `make test` runs every test. Everything is installed into .venv* by the first target.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
# Blender 5.x runs Python 3.13: the add-on suite runs there too when pyenv has 3.13.
PY313 := $(shell PYENV_VERSION=3.13.0 python3 -c 'import sys; print(sys.executable if sys.version_info[:2] == (3, 13) else "")' 2>/dev/null)
VENV313 := .venv313
STAMP313 := $(VENV313)/.installed
# Debian's Blender binary (3.4) runs with numpy and embreex from here on its PYTHONPATH.
BLENDER_DEPS := out/blender-deps
INSTALL_BLENDER_DEPS = [ -d $(BLENDER_DEPS)/numba ] || /usr/bin/python3 -m pip install --quiet \
  --target $(BLENDER_DEPS) numpy==1.26.4 embreex==4.4.0.post1 numba==0.68.1 llvmlite==0.50.0
TIMEOUT := timeout --kill-after=30

.PHONY: setup demo demo-core test test-core test-bench test-addon test-addon-313 test-blender test-ui test-distributed dist bench study study-headline clean

setup: $(STAMP)

$(STAMP): requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	touch $(STAMP)

$(STAMP313): requirements-313.txt
	PYENV_VERSION=3.13.0 python3 -m venv $(VENV313)
	$(VENV313)/bin/python -m pip install --quiet -r requirements-313.txt
	touch $(STAMP313)

demo: $(STAMP)
	$(TIMEOUT) 600 $(PY) scenes/demo.py out/demo.png

demo-core: $(STAMP)
	$(PY) -m core render scenes/three_spheres.json -o out/demo-core.png

test: test-core test-bench test-addon test-addon-313 test-blender test-ui test-distributed

# Twice: on the compiled back end (the default) and on the NumPy reference.
test-core: $(STAMP)
	$(TIMEOUT) 1200 $(PY) -m pytest -q --timeout=600 tests/core
	WHITTED_BACKEND=numpy $(TIMEOUT) 1200 $(PY) -m pytest -q --timeout=600 tests/core

# Frames and tiles on a 2-worker Dask LocalCluster on 127.0.0.1 against serial renders,
# the OpenJD template, bundles from Blender (about two minutes; docs/distributed.md).
test-distributed: $(STAMP)
	BLENDER_DEPS=$(abspath $(BLENDER_DEPS)) $(TIMEOUT) 600 $(PY) -m pytest -q --timeout=300 tests/distributed

# The benchmarks' own logic, and the accuracy study in its --quick form (about a minute).
test-bench: $(STAMP)
	$(TIMEOUT) 600 $(PY) -m pytest -q --timeout=300 tests/bench
	$(TIMEOUT) 600 $(PY) bench/accuracy/study.py --quick

test-addon: $(STAMP) dist
	$(TIMEOUT) 1800 $(PY) -m pytest -q --timeout=600 tests/addon

test-addon-313:
	@if [ -n "$(PY313)" ]; then $(MAKE) --no-print-directory $(STAMP313) && \
	  $(TIMEOUT) 1800 $(VENV313)/bin/python -m pytest -q --timeout=600 tests/addon; \
	else echo "Python 3.13 not found through pyenv: the bpy 5.x suite is not run"; fi

# The real binary: Debian's `blender` package, as CI installs it (apt-get install blender).
test-blender: $(STAMP)
	@if command -v blender >/dev/null; then \
	  $(INSTALL_BLENDER_DEPS); \
	  BLENDER_DEPS=$(abspath $(BLENDER_DEPS)) $(TIMEOUT) 900 $(PY) -m pytest -q --timeout=600 tests/blender; \
	else echo "no blender binary on PATH: the real-binary test is not run (CI installs it)"; fi

# Rendered shading in a real window: the Debian binary under xvfb-run on Mesa's software
# OpenGL (CI installs xvfb, libgl1-mesa-dri and xdotool, which presses F12 and Esc for the
# cancel test); needs the same BLENDER_DEPS (about 2 min).
test-ui: $(STAMP)
	@if command -v blender >/dev/null && command -v xvfb-run >/dev/null; then \
	  $(INSTALL_BLENDER_DEPS); \
	  BLENDER_DEPS=$(abspath $(BLENDER_DEPS)) $(TIMEOUT) 900 $(PY) -m pytest -q --timeout=600 tests/ui; \
	else echo "no blender binary or xvfb-run on PATH: the window test is not run (CI installs them)"; fi

dist: $(STAMP)
	$(TIMEOUT) 900 $(PY) tools/build_extension.py

bench: $(STAMP)
	$(PY) bench/performance/throughput.py

study: $(STAMP)
	$(PY) bench/accuracy/study.py

# Only the study's headline: Whitted against Cycles on the demo at 640x360 (under 20 minutes).
study-headline: $(STAMP)
	$(PY) bench/accuracy/study.py --headline

clean:
	rm -rf $(VENV) $(VENV313) out dist wheels
