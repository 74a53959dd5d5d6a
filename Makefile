PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.install.stamp

.PHONY: venv install run test bench clean chromium lock

venv install: $(STAMP)

# Stamp lives inside the venv so deleting .venv also forces a reinstall.
$(STAMP): pyproject.toml requirements.lock
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/pip install -c requirements.lock -e '.[dev]'
	touch $@

# Pin what the environment holds now (after changing pyproject.toml's dependencies).
lock: $(STAMP)
	{ sed -n '1,3p' requirements.lock; $(BIN)/pip freeze --exclude-editable; } > requirements.lock.new
	mv requirements.lock.new requirements.lock

run: $(STAMP)
	$(BIN)/python -m app

test: $(STAMP) chromium
	$(BIN)/python -m pytest

# The browser tests drive Debian's Chromium through Playwright (never a browser download).
chromium:
	@[ -n "$$IJL_CHROMIUM" ] || command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    apt-get update -qq && apt-get install -y -qq chromium; \
	  else \
	    echo "The browser tests need Chromium: install Debian's package (sudo apt-get install -y chromium)," \
	         "or point IJL_CHROMIUM at a Chromium binary."; exit 1; \
	  fi; }

bench: $(STAMP)
	$(BIN)/python -m sim.tools.bench --physics --beetle --presets --out docs/benchmarks.md

clean:
	rm -rf $(VENV)
