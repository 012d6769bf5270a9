# lieshape — `make demo` and `make test` are the quick start; both create .venv when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
NODE_STAMP := node_modules/.installed

.PHONY: demo test bench lint clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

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

bench: $(STAMP)
	$(BIN)/lieshape bench affine

lint: $(STAMP)
	$(BIN)/ruff check src tests
	$(BIN)/ruff format --check src tests
	$(BIN)/mypy

clean:
	rm -rf $(VENV) demo-output .pytest_cache .hypothesis
