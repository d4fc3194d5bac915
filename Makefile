# Two entry points: `make test` (CI) and `make reproduce` (the paper's experiments). Both
# install exactly requirements/lock.txt into .venv; `make lock` refreshes the lock and runs
# the suite on it; `make test-latest` runs the suite on the newest releases pyproject.toml
# allows, in .venv-latest, to see the next break before a lock refresh meets it.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
LOCK := requirements/lock.txt
LOCKED := $(VENV)/.locked
STAMP := $(VENV)/.installed
# Where `make lock` finds torch's CPU wheel: this machine keeps it in /opt/wheels; elsewhere
# TORCH_WHEELS=https://download.pytorch.org/whl/cpu/torch/ (and, to install the lock,
# PIP_EXTRA_INDEX_URL=https://download.pytorch.org/whl/cpu).
TORCH_WHEELS ?= /opt/wheels
UV_VERSION := 0.13.15
TOOLS := .venv-tools
LATEST := .venv-latest

.PHONY: test reproduce ablations lint clean lock check-lock test-latest

# A stale lock stops here, in one line, before anything is installed.
check-lock:
	@$(PYTHON) requirements/lock.py check

# The venv is rebuilt from nothing whenever the lock changes, so it holds the lock and
# nothing else; --require-hashes refuses any file the lock does not name.
$(LOCKED): $(LOCK) | check-lock
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --no-deps --require-hashes -r $(LOCK)
	touch $(LOCKED)

$(STAMP): $(LOCKED) pyproject.toml
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	$(PY) -m pip check
	touch $(STAMP)

# The suite trains the smoke experiment once: as `bench check --profile smoke` against the
# committed reference (tests/conftest.py), whose runs the reproduce tests then reuse.
test: check-lock $(STAMP)
	$(PY) -m ruff check envs algos benchmark tests requirements
	$(PY) -m pytest -n 2 --dist loadgroup

# Pin the throughput benchmarks to one core where taskset exists (the goals are per core).
ONE_CORE := $(shell command -v taskset >/dev/null 2>&1 && echo taskset -c 0)

# The paper's experiments under the default reading at the `large` profile (300,000
# decisions a run), the paper-literal Fig. 11 beside them (resumable: re-running skips
# finished runs), the report (with the committed runs of both, which a run finished under
# runs/ replaces), then the expert match-ups and the performance figures.
reproduce: check-lock $(STAMP)
	$(VENV)/bin/bench reproduce fig10 fig11 fig12 --profile large --jobs 2 --no-report
	$(VENV)/bin/bench reproduce fig11 --profile large --reading paper --jobs 2 --no-report
	$(VENV)/bin/bench report --runs runs reports/large_runs reports/ablation_runs --out reports
	$(VENV)/bin/bench perf reproduce --runs runs --markdown reports/perf.md
	$(VENV)/bin/bench play --report reports/experts.md --rounds 100 --seed 0
	NUMBA_NUM_THREADS=1 $(ONE_CORE) $(VENV)/bin/bench perf env --seconds 5 --markdown reports/perf.md
	$(VENV)/bin/bench perf algos --markdown reports/perf.md

# Every variant of paper_configs/experiments/ablations.yaml, 3 seeds (5 for the default
# reading's rows, round 14's, round 12's `_stored`, rounds 16-20's, 22's, 24's and
# 30-36's and 38-40's, see rounds 14-40; 10 for round 37's four rows and round 41's), then
# the report (reports/ablations.md beside REPORT.md), the posture reports, the goal probe
# of the LSTM-DQN-HER rows and the head probe. Resumable: finished runs are kept.
FIVE_SEED_VARIANTS = combined_postures_easy_first_n8_energy \
	combined_postures_easy_first_n8_seq20_energy \
	combined_postures_easy_first_n8_seq20_energy_no_minimax \
	combined_postures_easy_first_n8_seq20_energy_no_minimax_no_relabel \
	combined_postures_easy_first_n8_seq20_energy_k1 \
	combined_postures_easy_first_n8_seq20_energy_stored \
	combined_postures_easy_first_n8_seq20_energy_no_minimax_buffer_goals \
	combined_postures_easy_first_n8_seq20_energy_paper_goals \
	combined_postures_easy_first_n8_seq20_energy_buffer_goals \
	combined_postures_easy_first_n8_seq20_energy_minimax \
	combined_postures_easy_first_n8_energy_minimax \
	combined_postures_easy_first_n8_seq20_energy_mse \
	combined_postures_easy_first_n8_energy_mse \
	combined_postures_easy_first_n8_seq20_energy_lr_decay \
	combined_postures_easy_first_n8_energy_lr_decay \
	combined_postures_easy_first_n8_seq20_energy_opponent_model \
	combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model \
	combined_postures_easy_first_n8_energy_600k \
	combined_postures_easy_first_n8_seq20_energy_600k \
	combined_postures_easy_first_n8_seq20_energy_factored \
	combined_postures_easy_first_n8_seq20_energy_minimax_factored \
	combined_postures_easy_first_n8_seq20_energy_buffer_goals_factored \
	combined_postures_easy_first_n8_seq20_energy_factored_rank0 \
	combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0 \
	combined_postures_easy_first_n8_seq20_energy_factored_rank0_opponent_model \
	combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0_opponent_model \
	combined_postures_easy_first_n8_seq20_energy_factored_rank0_uniform \
	combined_postures_easy_first_n8_seq20_energy_no_minimax_opponent_model \
	combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0_uniform \
	combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary \
	combined_postures_easy_first_n8_seq20_energy_uniform \
	combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary_tenth \
	combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model_tenth \
	combined_postures_easy_first_n8_seq20_energy_opponent_model_tenth
TEN_SEED_VARIANTS = combined_postures_easy_first_n8_seq20_energy_factored_rank0 \
	combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0 \
	combined_postures_easy_first_n8_seq20_energy_factored_rank0_uniform \
	combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0_uniform \
	combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model_tenth
ablations: check-lock $(STAMP)
	$(VENV)/bin/bench reproduce ablations --profile ablation --jobs 2 --no-report
	$(VENV)/bin/bench reproduce ablations --profile ablation --jobs 2 --no-report --seeds 3 4 \
		--variants $(FIVE_SEED_VARIANTS)
	$(VENV)/bin/bench reproduce ablations --profile ablation --jobs 2 --no-report \
		--seeds 5 6 7 8 9 --variants $(TEN_SEED_VARIANTS)
	$(VENV)/bin/bench report --runs runs --out reports --only ablations
	$(VENV)/bin/bench play --agents-report reports/agents/postures.md --agents reports/agents \
		--perturbed
	$(VENV)/bin/bench play --runs-report reports/ablations_postures.md --runs runs \
		--groups ablations.combined_postures_easy_first_n8
	$(VENV)/bin/bench play --runs-report reports/ablations_postures_rounds_7_8.md --runs runs \
		--groups ablations.combined_postures_easy_first_n8_lr_tenth \
		ablations.combined_postures_easy_first_n8_gs4 ablations.combined_postures_easy_first_n8_seq20
	$(VENV)/bin/bench play --runs-report reports/ablations_postures_round_9.md --runs runs \
		--groups ablations.combined_postures_easy_first_n8_seq20_long
	$(VENV)/bin/bench play --runs-report reports/ablations_postures_round_11.md --runs runs \
		--groups ablations.combined_postures_easy_first_n8_energy \
		ablations.combined_postures_easy_first_n8_seq20_energy --perturbed
	$(VENV)/bin/bench play --runs-report reports/ablations_postures_round_12.md --runs runs \
		--groups ablations.combined_postures_easy_first_n8_seq20_energy_tf6 \
		ablations.combined_postures_easy_first_n8_seq20_energy_stored \
		ablations.combined_postures_easy_first_n8_seq20_energy_no_minimax
	$(VENV)/bin/bench play --runs-report reports/ablations_postures_round_24.md --runs runs \
		--groups ablations.combined_postures_easy_first_n8_energy_600k \
		ablations.combined_postures_easy_first_n8_seq20_energy_600k
	$(VENV)/bin/bench play --runs-report reports/ablations_postures_round_25.md --runs runs \
		--groups ablations.combined_postures_easy_first_n8_energy_1200k \
		ablations.combined_postures_easy_first_n8_seq20_energy_1200k
	$(VENV)/bin/bench play --runs-report reports/ablations_postures_round_28.md --runs runs \
		--groups ablations.combined_postures_easy_first_n8_energy_600k_straight3 \
		ablations.combined_postures_easy_first_n8_seq20_energy_600k_straight3
	$(VENV)/bin/bench play --runs-report reports/ablations_postures_round_29.md --runs runs \
		--groups ablations.combined_postures_easy_first_n8_energy_600k_straight3 \
		ablations.combined_postures_easy_first_n8_seq20_energy_600k_straight3 \
		ablations.combined_postures_easy_first_n8_energy_1200k \
		ablations.combined_postures_easy_first_n8_seq20_energy_1200k --act-with target
	$(VENV)/bin/bench probe goals --runs runs --markdown reports/ablations_goal_probe.md \
		--groups ablations.combined_postures_easy_first_n8_seq20_energy \
		ablations.combined_postures_easy_first_n8_seq20_energy_k1 \
		ablations.combined_postures_easy_first_n8_seq20_energy_paper_goals \
		ablations.combined_postures_easy_first_n8_seq20_energy_buffer_goals \
		ablations.combined_postures_easy_first_n8_seq20_energy_no_minimax \
		ablations.combined_postures_easy_first_n8_seq20_energy_no_minimax_buffer_goals \
		ablations.combined_postures_easy_first_n8_seq20_energy_no_minimax_no_relabel
	for opponent in expert straight; do \
	$(VENV)/bin/bench probe head --runs runs --opponent $$opponent \
		--markdown reports/ablations_head_probe_$$opponent.md \
		--groups ablations.combined_postures_easy_first_n8_energy \
		ablations.combined_postures_easy_first_n8_energy_minimax \
		ablations.combined_postures_easy_first_n8_energy_mse \
		ablations.combined_postures_easy_first_n8_energy_lr_decay \
		ablations.combined_postures_easy_first_n8_energy_shaping_tenth \
		ablations.combined_postures_easy_first_n8_energy_tau_per_update \
		ablations.combined_postures_easy_first_n8_seq20_energy \
		ablations.combined_postures_easy_first_n8_seq20_energy_minimax \
		ablations.combined_postures_easy_first_n8_seq20_energy_minimax_opponent_model \
		ablations.combined_postures_easy_first_n8_seq20_energy_opponent_model \
		ablations.combined_postures_easy_first_n8_seq20_energy_mse \
		ablations.combined_postures_easy_first_n8_seq20_energy_lr_decay \
		ablations.combined_postures_easy_first_n8_seq20_energy_shaping_tenth \
		ablations.combined_postures_easy_first_n8_seq20_energy_tau_per_update \
		ablations.combined_postures_easy_first_n8_seq20_energy_buffer_goals \
		ablations.combined_postures_easy_first_n8_seq20_energy_no_minimax \
		ablations.combined_postures_easy_first_n8_seq20_energy_no_minimax_buffer_goals \
		ablations.combined_postures_easy_first_n8_seq20_energy_no_minimax_no_relabel || exit 1; done
	$(VENV)/bin/bench probe head --runs runs --opponent straight \
		--markdown reports/ablations_head_probe_round_30_straight.md \
		--groups ablations.combined_postures_easy_first_n8_seq20_energy_factored \
		ablations.combined_postures_easy_first_n8_seq20_energy_minimax_factored \
		ablations.combined_postures_easy_first_n8_seq20_energy_buffer_goals_factored
	$(VENV)/bin/bench probe head --runs runs --opponent straight \
		--markdown reports/ablations_head_probe_rounds_32_33_straight.md \
		--groups ablations.combined_postures_easy_first_n8_seq20_energy_factored_rank0 \
		ablations.combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0 \
		ablations.combined_postures_easy_first_n8_seq20_energy_factored_rank0_opponent_model \
		ablations.combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0_opponent_model
	$(VENV)/bin/bench probe head --runs runs --opponent straight \
		--markdown reports/ablations_head_probe_rounds_34_36_straight.md \
		--groups ablations.combined_postures_easy_first_n8_seq20_energy_factored_rank0_uniform \
		ablations.combined_postures_easy_first_n8_seq20_energy_no_minimax_opponent_model \
		ablations.combined_postures_easy_first_n8_seq20_energy_minimax_factored_rank0_uniform \
		ablations.combined_postures_easy_first_n8_seq20_energy_opponent_model_auxiliary \
		ablations.combined_postures_easy_first_n8_seq20_energy_uniform

# Resolve the newest versions pyproject.toml allows into the lock and run the suite on it;
# once it passes (bench check's metrics unchanged), record the new package set in the reference
# of this CPU's vendor (reports/reference/smoke[.<vendor>].json; refresh the other vendor's
# on such a machine with the same command).
lock:
	test -x $(TOOLS)/bin/uv || { $(PYTHON) -m venv $(TOOLS) && \
		$(TOOLS)/bin/python -m pip install --quiet uv==$(UV_VERSION); }
	$(PYTHON) requirements/lock.py compile --uv $(TOOLS)/bin/uv --find-links $(TORCH_WHEELS)
	$(MAKE) test
	$(VENV)/bin/bench check --profile smoke --update --reason "make lock: the package set of the refreshed requirements/lock.txt"

# The suite on the newest releases (torch excepted: the CPU build stays), in a venv of its
# own, rebuilt every time; a failure names itself and leaves .venv and the lock alone.
test-latest:
	rm -rf $(LATEST)
	$(PYTHON) -m venv $(LATEST)
	$(LATEST)/bin/python -m pip install --quiet --upgrade pip
	$(LATEST)/bin/python -m pip install --quiet torch==2.13.0
	$(LATEST)/bin/python -m pip install --quiet -e ".[dev]"
	@$(LATEST)/bin/python -m pip freeze --all --exclude-editable > $(LATEST)/freeze.txt
	@echo "make test-latest: newer than requirements/lock.txt:"
	@$(LATEST)/bin/python requirements/lock.py newer $(LATEST)/freeze.txt
	@{ $(LATEST)/bin/python -m ruff check envs algos benchmark tests requirements && \
	   $(LATEST)/bin/python -m pytest -n 2 --dist loadgroup; } \
	|| { echo "make test-latest: FAILED on the newest releases listed above; the lock keeps" \
	          "make test green; fix the code or bound the range in pyproject.toml (with a" \
	          "comment naming the break), then make lock" >&2; exit 1; }
	@echo "make test-latest: passed on the newest releases; make lock would adopt them"

lint: check-lock $(STAMP)
	$(PY) -m ruff check envs algos benchmark tests requirements

clean:
	rm -rf $(VENV) $(LATEST) $(TOOLS) .pytest_cache
