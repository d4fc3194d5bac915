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
	$(VENV)/bin/bench check --profile smoke

# Pin the throughput benchmarks to one core where taskset exists (the goals are per core).
ONE_CORE := $(shell command -v taskset >/dev/null 2>&1 && echo taskset -c 0)

# The paper's experiments at the `quick` profile (about 26 minutes on 2 cores; resumable:
# re-running skips finished runs), then the expert match-ups and the performance figures.
reproduce: $(STAMP)
	$(VENV)/bin/bench reproduce fig10 fig11 fig12 --profile quick --jobs 2 --out reports
	$(VENV)/bin/bench perf reproduce --runs runs --markdown reports/perf.md
	$(VENV)/bin/bench play --report reports/experts.md --rounds 100 --seed 0
	NUMBA_NUM_THREADS=1 $(ONE_CORE) $(VENV)/bin/bench perf env --seconds 5 --markdown reports/perf.md
	$(VENV)/bin/bench perf algos --markdown reports/perf.md

lint: $(STAMP)
	$(PY) -m ruff check envs algos benchmark tests

clean:
	rm -rf $(VENV) .pytest_cache
