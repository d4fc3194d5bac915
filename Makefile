# Two entry points: `make test` (CI) and `make reproduce` (the paper's experiments).
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: test reproduce lint clean

$(STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m ruff check envs algos benchmark tests
	$(PY) -m pytest -n 2 --dist loadgroup

reproduce: $(STAMP)
	$(VENV)/bin/bench play --scenario fig9c --red expert --blue pursuit --rounds 100

lint: $(STAMP)
	$(PY) -m ruff check envs algos benchmark tests

clean:
	rm -rf $(VENV) .pytest_cache
