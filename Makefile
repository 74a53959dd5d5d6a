PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.install.stamp

.PHONY: venv install run test bench clean

venv install: $(STAMP)

# Stamp lives inside the venv so deleting .venv also forces a reinstall.
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -e '.[dev]'
	touch $@

run: $(STAMP)
	$(BIN)/python -m app

test: $(STAMP)
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python -m sim.bench --physics --beetle --presets --out docs/benchmarks.md

clean:
	rm -rf $(VENV)
