# The README's two commands: `make run` and `make test`. Each sets up .venv when needed.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
EXAMPLE ?= spiral


.PHONY: run test bench lint qt-libs aot clean

# The ahead-of-time kernels (python -m meshcore.aot) spare each command numba's start-up;
# without a C compiler they are not built, one line says so, and numba's JIT serves.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	$(PY) -m meshcore.aot || true
	$(PY) -m meshcore.warmup
	touch $(STAMP)

# Rebuild the ahead-of-time kernels when a kernel's source changed since they were built (the
# module's own digest decides, as at run time).
aot: $(STAMP)
	@$(PY) -m meshcore.aot --if-stale || true

# Qt needs a few system libraries; say which are missing, and install them when root.
# QT_PLATFORMS: the platform plugins to check (offscreen for the tests, xcb for the app).
QT_PLATFORMS ?= offscreen
qt-libs: $(STAMP)
	@missing=$$($(PY) -m meshcore.qtcheck $(QT_PLATFORMS) 2>/dev/null); \
	if [ -n "$$missing" ]; then \
	  echo "Qt needs these Debian packages: $$missing"; \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "installing them (running as root)"; \
	    DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	  else \
	    echo "install them with: sudo apt-get install $$missing"; exit 1; \
	  fi; \
	fi

run: $(STAMP)
	$(MAKE) --no-print-directory qt-libs QT_PLATFORMS="offscreen xcb"
	$(VENV)/bin/leppmesh gui --example $(EXAMPLE)

test: qt-libs aot
	QT_QPA_PLATFORM=offscreen $(PY) -m pytest -q
	QT_QPA_PLATFORM=offscreen NUMBA_DISABLE_JIT=1 $(PY) -m pytest -q -m nojit

bench: aot
	$(PY) benchmarks/run.py

lint: $(STAMP)
	$(VENV)/bin/ruff check .

clean:
	rm -rf $(VENV) .pytest_cache meshcore/_aot.*
