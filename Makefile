# Two commands do all the setup: `make train` (main job) and `make test` (the suite).
# Both create or reuse .venv and install the pinned versions: torch's CPU build from requirements-torch.txt
# (on its own, so that only torch is looked up on PyTorch's CPU index), then requirements-lock.txt.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: train test test-blas lint format type check-codestyle tensorboard venv clean

$(STAMP): requirements-torch.txt requirements-lock.txt setup.cfg pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet --no-deps -r requirements-torch.txt
	$(PY) -m pip install --quiet -r requirements-lock.txt
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

venv: $(STAMP)

train: $(STAMP)
	$(PY) -m sb3_rkhs.train

test: $(STAMP)
	$(PY) -m pytest -q tests

# The reproducibility tests again under another BLAS kernel set and one BLAS thread: a learning run's
# floats change in the last bits with the CPU's BLAS kernels, so a test that compares them with
# constants recorded elsewhere fails here too, not only on a user's machine with another CPU.
test-blas: $(STAMP)
	OPENBLAS_CORETYPE=Sandybridge OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 $(PY) -m pytest -q -m reproducibility tests

# ruff (lint and format, line length 120) and mypy, configured in pyproject.toml
lint: $(STAMP)
	$(VENV)/bin/ruff check .

format: $(STAMP)
	$(VENV)/bin/ruff check --fix .
	$(VENV)/bin/ruff format .

check-codestyle: $(STAMP)
	$(VENV)/bin/ruff format --check .

type: $(STAMP)
	$(VENV)/bin/mypy

tensorboard: $(STAMP)
	$(VENV)/bin/tensorboard --logdir runs

clean:
	rm -rf $(VENV) runs *.egg-info
