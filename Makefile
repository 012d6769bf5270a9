# lieshape — `make demo` and `make test` are the quick start; both create .venv when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
NODE_STAMP := node_modules/.installed
# the Blender extension's tests: bpy 5.0.1 from PyPI (the last build for CPython 3.11; it pins numpy < 2) in its own
# environment; about 0.6 GB to download (bpy's wheel: 374 MB), 1.8 GB installed
# python3.11, else python3 (checked to be 3.11 before the venv is made)
PYTHON_BLENDER ?= $(shell command -v python3.11 2>/dev/null || echo python3)
BLENDER_VENV := .venv-blender
BLENDER_STAMP := $(BLENDER_VENV)/.installed

.PHONY: demo test test-blender blender-extension bench lint clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

$(BLENDER_STAMP): pyproject.toml
	@$(PYTHON_BLENDER) -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null || { echo "make: bpy 5.0.1 needs CPython 3.11: install python3.11 or set PYTHON_BLENDER=/path/to/python3.11"; exit 2; }
	test -x $(BLENDER_VENV)/bin/python || $(PYTHON_BLENDER) -m venv $(BLENDER_VENV)
	$(BLENDER_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(BLENDER_VENV)/bin/python -m pip install --quiet -e '.[blender]'
	touch $(BLENDER_STAMP)

# the Khronos glTF validator (tests/gltf_validate.mjs), pinned in package-lock.json
$(NODE_STAMP): package.json package-lock.json
	npm ci --no-audit --no-fund
	touch $(NODE_STAMP)

# Debian packages (chromium for the browser tests, EGL for off-screen pictures): installed when missing, as root
# or through sudo; otherwise one line says what to install (tools/system-packages.txt lists them)
demo: $(STAMP) $(NODE_STAMP)
	@bash tools/system-packages.sh demo
	$(BIN)/python examples/demo_tour.py demo-output

test: $(STAMP) $(NODE_STAMP)
	@bash tools/system-packages.sh test
	$(BIN)/python -m pytest -n auto --dist loadgroup  # one worker a core; tests marked xdist_group share one
	$(MAKE) test-blender

# the extension's operators and Blender's glTF / USD import of our files, headless (blender/pytest.ini)
test-blender: $(BLENDER_STAMP)
	cd blender && ../$(BLENDER_VENV)/bin/python -m pytest

# dist/blender/lieshape-VERSION-linux-x64.zip: lieshape and its runtime wheels bundled (blender/build_extension.py;
# PLATFORMS="linux-x64 windows-x64 macos-arm64" for more), then installed into a fresh Blender user folder and run
PLATFORMS ?= linux-x64
space := $(subst ,, )
blender-extension: $(BLENDER_STAMP)
	$(BLENDER_VENV)/bin/python blender/build_extension.py dist/blender --platforms $(PLATFORMS)
	BLENDER_USER_RESOURCES=$$(mktemp -d) $(BLENDER_VENV)/bin/python blender/check_extension.py dist/blender/lieshape-*-$(subst $(space),_,$(strip $(PLATFORMS))).zip

bench: $(STAMP)
	$(BIN)/lieshape bench affine

lint: $(STAMP)
	$(BIN)/ruff check src tests blender
	$(BIN)/ruff format --check src tests blender
	$(BIN)/mypy

clean:
	rm -rf $(VENV) $(BLENDER_VENV) demo-output dist/blender .pytest_cache .hypothesis
