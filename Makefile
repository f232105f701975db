# The two set-up commands of the README:
#   make demo   builds every artefact into .venv and runs the main job (the first time on a
#               machine, on a native build first: see $(VENV)/.zig)
#   make test   builds everything into .venv and runs the tests
# Needs only python3 (with venv) and a C++ compiler; the rest comes from PyPI.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= results

# Build requirements (pyproject.toml's [build-system], the one list) go into the venv once, so
# re-installs build incrementally in build/.
SOURCES := $(shell find fmus python cmake -type f -not -name '*.pyc' 2>/dev/null) CMakeLists.txt pyproject.toml

.PHONY: demo demo-run test sanitize install clean mutate mutate-python docs wheel

install: $(VENV)/.installed

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.build-requirements: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet $$($(BIN)/python cmake/build_requirements.py)
	touch $@

# The Zig toolchain of the venv's ziglang, copied once per version to $(ZIG_HOME) (hard links
# where it can): Zig's cache keys the C++ runtime it builds for each platform (minutes on two
# cores) by the toolchain's location, so a copy every clone shares builds those runtimes once per
# machine, not once per venv. $(VENV)/.zig names the zig to build with.
ZIG_HOME ?= $(or $(XDG_CACHE_HOME),$(HOME)/.cache)/wriggle
$(VENV)/.zig: $(VENV)/.build-requirements
	@v=$$($(BIN)/python -m ziglang version) && d="$(ZIG_HOME)/ziglang-$$v" && \
	src=$$($(BIN)/python -c "import os, ziglang; print(os.path.dirname(ziglang.__file__))") && \
	if [ ! -x "$$d/zig" ]; then \
	  { mkdir -p "$(ZIG_HOME)" && t=$$(mktemp -d "$(ZIG_HOME)/.copy.XXXXXX") && \
	    { cp -al "$$src" "$$t/zig" 2>/dev/null || cp -a "$$src" "$$t/zig"; } && \
	    { mv -T "$$t/zig" "$$d" 2>/dev/null || true; } && rm -rf "$$t"; } || \
	  echo "note: no copy of the Zig toolchain in $(ZIG_HOME): the venv's builds its C++ runtimes itself"; \
	fi; \
	if [ -x "$$d/zig" ]; then echo "$$d/zig"; else echo "$$src/zig"; fi > $@

# The installation: every FMU with portable binaries (linux64 for glibc 2.17 and win64, by the
# Zig toolchain), the Python modules, the exported-system binaries. Once it is built, the zig's
# folder says so (.runtimes-built): its C++ runtimes are in Zig's cache from then on.
$(VENV)/.installed: $(VENV)/.build-requirements $(VENV)/.zig $(SOURCES)
	$(BIN)/python -m pip install --quiet --no-build-isolation \
	  -C cmake.define.WRIGGLE_ZIG_EXECUTABLE="$$(cat $(VENV)/.zig)" .
	touch "$$(dirname "$$(cat $(VENV)/.zig)")/.runtimes-built" 2>/dev/null || true
	rm -f $(VENV)/.native
	touch $@

# A wheel of the installation (the FMUs with their portable binaries, the compiled loop, the
# exported-system binary), built incrementally in the installation's build folder and tagged by
# auditwheel as the manylinux platform its extension modules need: pip install dist/wriggle-*.whl
# on a machine without a compiler.
DIST ?= dist
wheel: $(VENV)/.build-requirements $(VENV)/.zig
	rm -rf $(DIST)/.unrepaired && mkdir -p $(DIST)
	$(BIN)/python -m pip install --quiet "auditwheel>=6" "patchelf>=0.17"
	$(BIN)/python -m pip wheel --quiet --no-build-isolation --no-deps \
	  -C cmake.define.WRIGGLE_ZIG_EXECUTABLE="$$(cat $(VENV)/.zig)" -w $(DIST)/.unrepaired .
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/auditwheel repair -w $(DIST) $(DIST)/.unrepaired/wriggle-*.whl
	rm -rf $(DIST)/.unrepaired

# The same package with this compiler's binaries only (build/native), for the demo's first run:
# the Zig toolchain builds its C++ runtime for each platform once, minutes on a fresh machine,
# which the demo need not wait for. The binaries step bit for bit as the portable ones.
$(VENV)/.native: $(VENV)/.build-requirements $(SOURCES)
	$(BIN)/python -m pip install --quiet --no-build-isolation -C cmake.define.WRIGGLE_ZIG=OFF \
	  -C build-dir=build/native .
	rm -f $(VENV)/.installed
	touch $@

$(VENV)/.test-requirements: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet $$($(BIN)/python cmake/build_requirements.py --extra test)
	touch $@

# The main job, then the installation, so that make demo leaves every artefact built: on the
# installation when it is current or its zig has built its C++ runtimes on this machine before
# (the portable build is then about a minute), else on the native build first.
demo: $(VENV)/.zig
	@if [ -f "$$(dirname "$$(cat $(VENV)/.zig)")/.runtimes-built" ] || { [ -f $(VENV)/.installed ] && \
	    [ -z "$$(find $(SOURCES) -newer $(VENV)/.installed -print -quit)" ]; }; then \
	  $(MAKE) --no-print-directory install demo-run; \
	else \
	  $(MAKE) --no-print-directory $(VENV)/.native demo-run && \
	  echo "the demo's results are in $(OUT)/; now building the installation's portable FMU binaries" && \
	  $(MAKE) --no-print-directory install; \
	fi

demo-run:
	$(BIN)/wriggle flight --animate --out $(OUT)/flight
	$(BIN)/wriggle kinematic --out $(OUT)/kinematic
	$(BIN)/wriggle wingbeat --out $(OUT)/wingbeat

# fmusim, the Modelica Association's reference FMU simulator, is the independent importer of
# the cross-tool tests; it is built from the sources vendored in ../shared (Debian's zlib,
# libxml2, minizip and SUNDIALS headers are installed by its script if missing). Where there is
# no ../shared, the tests that need it skip and say so.
FMUSIM_SCRIPT ?= ../shared/tools/fmusim/build.sh
FMUSIM := build/fmusim/fmusim

$(FMUSIM):
	@if [ -f $(FMUSIM_SCRIPT) ]; then bash $(FMUSIM_SCRIPT) $(FMUSIM) > /dev/null; \
	else echo "note: $(FMUSIM_SCRIPT) not found: the fmusim cross-checks will skip"; fi

# The Modelica Association's Reference FMUs (FMI 2.0 and 3.0, with their reference results), the
# engine's FMUs from elsewhere (tests/engine/test_reference_fmus.py); built with the venv's cmake.
REFERENCE_FMUS_SCRIPT ?= ../shared/tools/reference-fmus/build.sh
REFERENCE_FMUS := build/reference-fmus/results

$(REFERENCE_FMUS): | install
	@if [ -f $(REFERENCE_FMUS_SCRIPT) ]; then PATH="$(abspath $(BIN)):$$PATH" bash $(REFERENCE_FMUS_SCRIPT) \
	  build/reference-fmus > /dev/null; else echo "note: $(REFERENCE_FMUS_SCRIPT) not found: the Reference FMU tests will skip"; fi

test: install $(VENV)/.test-requirements $(FMUSIM) $(REFERENCE_FMUS)
	@export WRIGGLE_ZIG_EXECUTABLE="$$(cat $(VENV)/.zig)"; \
	if [ -x $(FMUSIM) ]; then $(BIN)/python -m pytest; else WRIGGLE_ALLOW_NO_FMUSIM=1 $(BIN)/python -m pytest; fi

# The models and the FMI glue under AddressSanitizer + UndefinedBehaviorSanitizer (a fuzz corpus
# of FMI call sequences per FMU and a full flight), then under valgrind (tests/sanitize/README.md).
FUZZ_SEQUENCES ?= 20000
sanitize: install
	cmake -S . -B build/asan -G Ninja -DWRIGGLE_SANITIZE=ON -DWRIGGLE_PYTHON=$(abspath $(BIN))/python > /dev/null
	cmake --build build/asan
	for f in build/asan/sanitize/fuzz_*; do $$f $(FUZZ_SEQUENCES) || exit 1; done
	build/asan/sanitize/sanitize_flight 4.5
	build/asan/sanitize/runner_check
	cmake -S . -B build/valgrind -G Ninja -DWRIGGLE_HARNESSES=ON -DWRIGGLE_PYTHON=$(abspath $(BIN))/python > /dev/null
	cmake --build build/valgrind
	for f in build/valgrind/sanitize/fuzz_*; do \
	  valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite $$f 300 || exit 1; done
	valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite build/valgrind/sanitize/sanitize_flight 0.5

# Mutation testing: a curated list of C++ and Python source mutants (tools/mutate.py), each
# applied alone, rebuilt and run against its tests (docs/generated/mutation/MUTATION.md); then mutmut over the
# orchestrator's master, analysis, sweep and SSP code (tools/mutate_python.py,
# docs/generated/mutation/MUTATION_PYTHON.md). mutmut is a development tool, installed here, not by the package.
mutate: install $(VENV)/.test-requirements
	$(BIN)/python tools/mutate.py
	$(MAKE) mutate-python

mutate-python: install
	$(BIN)/python -m pip install --quiet "mutmut==3.8.1"
	$(BIN)/python tools/mutate_python.py

# The FMU READMEs' variable tables, from the installed FMUs (docs/generated/README.md lists the
# other generated files and their commands).
docs: install
	$(BIN)/python tools/fmu_docs.py

clean:
	rm -rf build $(VENV) $(OUT)
