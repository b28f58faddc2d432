# The two commands of the README, plus the benchmarks.
# A fresh machine needs only Python 3.11: .venv is made when missing.
PYTHON ?= $(shell command -v python3.11 2>/dev/null || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
OUT ?= out

.PHONY: demo test bench install clean clean-numba

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip

# the warm-up compiles and caches every numba kernel once (coaster_exudyn/warmup.py),
# so the first run after an install does not pay the compilation
$(VENV)/.installed: $(PY) pyproject.toml
	$(PY) -m pip install -e ".[test]"
	$(PY) -m coaster_exudyn.warmup
	touch $@

install: $(VENV)/.installed

demo: $(VENV)/.installed
	MPLBACKEND=Agg $(PY) -m coaster_exudyn run scripts/scenarios/demo.toml --out $(OUT)

test: $(VENV)/.installed
	MPLBACKEND=Agg $(PY) -m pytest -n auto --dist loadfile

bench: $(VENV)/.installed
	MPLBACKEND=Agg $(PY) scripts/bench.py --out $(OUT)/bench

clean:
	rm -rf $(OUT) .pytest_cache

# numba's on-disk cache is checked per source file: after editing a module
# whose kernels others inline (tracks/_compiled.py, contact/*.py), drop it
clean-numba:
	find coaster_exudyn -name '*.nbi' -delete -o -name '*.nbc' -delete
	rm -f $(VENV)/.installed    # so the next install (demo, test) warms the kernels up again
