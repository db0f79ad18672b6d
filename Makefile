# Two commands on a fresh machine with Python 3.11+:  make demo  |  make test
PYTHON ?= python3
VENV   ?= .venv
EXTRAS ?= bench,sim,render,vision,dask,fast,camera,test
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DEMO_OUT ?= out/demo
BENCH_ARGS ?=
# make bench BENCH_ARGS="--quick --json out/bench.json"

.PHONY: demo test bench clean regress lock regress-update

# A fresh install gets the versions of requirements.lock (pip -c); pyproject.toml keeps ranges.
LOCK   := requirements.lock

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -c $(LOCK) pip setuptools wheel

$(STAMP): pyproject.toml $(LOCK) | $(BIN)/python
	$(BIN)/python -m pip install --quiet -c $(LOCK) -e '.[$(EXTRAS)]'
	touch $@

demo: $(STAMP)
	$(BIN)/simbench demo --out $(DEMO_OUT)

# The suite, then the algorithm and value tests again on another CPU's code paths
# (simbench.cpu_paths: OpenCV/IPP, NumPy, OpenBLAS, numba, Dr.Jit at SSE4.2 / 4 lanes), so a
# test that holds only on this CPU fails here before it fails on the next machine.
CPU_PATH ?= sse42
test: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q
	$(BIN)/python -m simbench.cpu_paths $(CPU_PATH) -- $(BIN)/python -m pytest -q -p no:cacheprovider tests/algorithms tests/test_cpu_paths.py

# The regression suite against the committed baseline, here and on the emulated paths.
regress: $(STAMP)
	$(BIN)/simbench regress --baseline experiments/baseline.json
	for p in $(REGRESS_PATHS); do $(BIN)/python -m simbench.cpu_paths $$p -- $(BIN)/simbench regress --baseline experiments/baseline.json || exit 1; done
REGRESS_PATHS ?= sse42

# Regenerate the lock from a fresh venv with the newest versions pyproject.toml allows (on
# purpose, in its own commit, with `make regress-update` after it and the note saying what moved).
lock:
	rm -rf .venv-lock && $(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install --quiet --upgrade pip setuptools wheel
	.venv-lock/bin/python -m pip install --quiet '.[all,test]'
	{ sed -n '1,/^# in its own commit/p' $(LOCK); .venv-lock/bin/pip freeze --all --exclude-editable | grep -v '^simbench'; } > $(LOCK).new
	mv $(LOCK).new $(LOCK) && rm -rf .venv-lock

regress-update: $(STAMP)
	$(BIN)/simbench regress --baseline experiments/baseline.json --update

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py $(BENCH_ARGS)

# Mutation testing of simbench/algorithms against tests/algorithms ([tool.mutmut] in
# pyproject.toml), from scratch; prints killed / survived per module and the score
# (killed / all mutants). Equivalent survivors: tests/algorithms/EQUIVALENT_MUTANTS.md.
# Look at one: $(BIN)/mutmut show NAME. About 7 min on 2 cores.
MUTMUT_ARGS ?= --max-children 2
.PHONY: mutate
mutate: $(STAMP)
	rm -rf mutants && mkdir -p out
	$(BIN)/mutmut run $(MUTMUT_ARGS) > out/mutmut-run.log 2>&1 || { tail -c 4000 out/mutmut-run.log; exit 1; }
	$(BIN)/mutmut results --all true | awk -F': ' ' \
	  { split($$1, p, "."); m = p[3]; s = $$2; n[m]++; c[m, s]++; N++; C[s]++ } \
	  END { printf "%-15s %6s %6s %8s %8s %6s %7s\n", "module", "total", "killed", "survived", "no-tests", "other", "score"; \
	        for (m in n) { k = c[m, "killed"]; sv = c[m, "survived"]; nt = c[m, "no tests"]; \
	          printf "%-15s %6d %6d %8d %8d %6d %6.1f%%\n", m, n[m], k, sv, nt, n[m] - k - sv - nt, 100 * k / n[m] | "sort"; } \
	        close("sort"); \
	        printf "%-15s %6d %6d %8d %8d %6d %6.1f%%\n", "ALL", N, C["killed"], C["survived"], C["no tests"], \
	          N - C["killed"] - C["survived"] - C["no tests"], N ? 100 * C["killed"] / N : 0 }'

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis
