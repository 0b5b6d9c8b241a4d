# roadside: every target builds .venv from pyproject.toml when it is missing or stale.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

# tools/venv.sh: uv where it can be had (on PATH, or installed from PyPI into .venv), else pip;
# neither byte-compiles the installed packages: Python writes each module's .pyc the first time a
# process imports it. A PYTHONDONTWRITEBYTECODE in the caller's environment would make every
# process compile its imports from source again, so make does not pass it on.
unexport PYTHONDONTWRITEBYTECODE

.PHONY: run test test-fast test-seconds bench lint venv clean

$(STAMP): pyproject.toml
	@bash tools/venv.sh $(PYTHON) $(VENV)
	@touch $(STAMP)

venv: $(STAMP)

# with the numba kernels not yet in the machine's kernel cache (plumbing/kernel_cache.py: keyed
# by the content of their sources, shared by every checkout) `roadside run` compiles the occupant's
# kernels in 2 processes beside its impact, announced (about 55 s in all); otherwise it loads them
run: $(STAMP)
	$(BIN)/roadside run

# tests/conftest.py compiles the numba kernels once (2 processes) before the 2 workers start;
# --dist loadfile: each test file runs on one worker, so its module fixtures run once; the files
# go to the workers longest first (tests/file_seconds.json)
test: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadfile

# the quick loop while editing: every test not marked slow (@pytest.mark.slow: about 2 s or more)
test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadfile -m "not slow"

# the whole suite as `make test`, then each file's seconds written to tests/file_seconds.json
test-seconds: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadfile --write-file-seconds

bench: $(STAMP)
	$(BIN)/python -m benchmarks

lint: $(STAMP)
	$(BIN)/ruff check .

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
