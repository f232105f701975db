# The two set-up commands of the README:
#   make demo   builds everything into .venv and runs the main job
#   make test   builds everything into .venv and runs the tests
# Needs only python3 (with venv) and a C++ compiler; the rest comes from PyPI.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= results

# Build requirements go into the venv once, so re-installs build incrementally in build/.
BUILD_REQS := scikit-build-core pybind11 cmeel-eigen fmpy cmake ninja
SOURCES := $(shell find fmus python cmake -type f -not -name '*.pyc' 2>/dev/null) CMakeLists.txt pyproject.toml

.PHONY: demo test install clean

install: $(VENV)/.installed

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed: $(BIN)/python $(SOURCES)
	$(BIN)/python -m pip install --quiet $(BUILD_REQS)
	$(BIN)/python -m pip install --quiet --no-build-isolation ".[test]"
	touch $@

demo: install
	$(BIN)/wriggle flight --out $(OUT)/flight
	$(BIN)/wriggle kinematic --out $(OUT)/kinematic
	$(BIN)/wriggle wingbeat --out $(OUT)/wingbeat

test: install
	$(BIN)/python -m pytest

clean:
	rm -rf build $(VENV) $(OUT)
