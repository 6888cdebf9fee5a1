# Fresh machine: `make demo` renders the demo scene, `make test` runs the tests.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: setup demo test bench clean

setup: $(STAMP)

$(STAMP): requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	touch $(STAMP)

demo: $(STAMP)
	$(PY) -m core render scenes/three_spheres.json -o out/demo.png

test: $(STAMP)
	$(PY) -m pytest -q --timeout=600 tests

bench: $(STAMP)
	$(PY) bench/throughput.py

clean:
	rm -rf $(VENV) out
