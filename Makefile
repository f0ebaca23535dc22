# The README's two commands: `make run` and `make test`. Each sets up .venv when needed.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
EXAMPLE ?= spiral


.PHONY: run test bench lint qt-libs solver-libs aot clean

# The ahead-of-time kernels (python -m meshcore._compile.aot) spare each command numba's
# start-up; without a C compiler they are not built, one line says so, and numba's JIT serves.
# The editable install needs only setuptools to build (setup.py compiles the kernels into
# wheels, not into editable installs: meshcore._compile.aot and .warmup do it here, in place),
# so pip's isolated build environment, which would fetch numba for nothing, is skipped.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet 'setuptools>=68' wheel
	$(PY) -m pip install --quiet --no-build-isolation -e '.[test]'
	$(PY) -m meshcore._compile.aot || true
	$(PY) -m meshcore._compile.warmup
	$(PY) -m app.warmup
	touch $(STAMP)

# Rebuild the ahead-of-time kernels when a kernel's source changed since they were built (the
# module's own digest decides, as at run time).
aot: $(STAMP)
	@$(PY) -m meshcore._compile.aot --if-stale || true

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

# DEVSIM (a test dependency) loads a BLAS/LAPACK at run time from the libraries named in
# DEVSIM_MATH_LIBS; Debian's libopenblas0 provides both, liblapack3 (and its libblas3) is the
# reference pair. Say when neither is there, and install them when root.
DEVSIM_MATH_LIBS ?= libopenblas.so.0:liblapack.so.3:libblas.so.3
export DEVSIM_MATH_LIBS
solver-libs:
	@if ! /sbin/ldconfig -p | grep -q -e 'libopenblas\.so\.0 ' -e 'liblapack\.so\.3 '; then \
	  echo "DEVSIM needs a BLAS/LAPACK: the Debian packages libopenblas0 liblapack3"; \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "installing them (running as root)"; \
	    DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libopenblas0 liblapack3 >/dev/null; \
	  else \
	    echo "install them with: sudo apt-get install libopenblas0 liblapack3"; exit 1; \
	  fi; \
	fi

run: $(STAMP)
	$(MAKE) --no-print-directory qt-libs QT_PLATFORMS="offscreen xcb"
	$(VENV)/bin/leppmesh gui --example $(EXAMPLE)

# Each run also leaves its report in test-reports/ (JUnit XML, with every failure's traceback,
# captured output and hypothesis seed), so that a failure in CI is kept, not just its exit code.
# The suite includes the slow tests (tests/core/test_install.py: a fresh `pip install .`).
REPORTS := test-reports
test: qt-libs solver-libs aot
	@mkdir -p $(REPORTS)
	QT_QPA_PLATFORM=offscreen $(PY) -m pytest -q -o junit_logging=all --junitxml=$(REPORTS)/suite.xml
	QT_QPA_PLATFORM=offscreen NUMBA_DISABLE_JIT=1 $(PY) -m pytest -q -m nojit -o junit_logging=all --junitxml=$(REPORTS)/nojit.xml

bench: aot
	$(PY) benchmarks/run.py

lint: $(STAMP)
	$(VENV)/bin/ruff check .

clean:
	rm -rf $(VENV) .pytest_cache $(REPORTS) meshcore/_aot.*
