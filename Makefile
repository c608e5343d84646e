# The two commands of the README. Both install what they need into .venv.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: test reproduce install clean warm fuzz

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

install: $(STAMP)

# The suite compiles every optional part of the tracking engine in, one compilation per law
# (tests/conftest.py). warm compiles the seeking simulator and the tracking one for every
# registered law that way, in two chains side by side, before two test workers would both
# compile the same one (each took ~65 s, twice, for four laws on a Zen 1 VM).
warm test fuzz: export STANDOFF_COMPILE_ALL_PARTS = 1
warm: $(STAMP)
	laws="$$($(PY) -c 'from standoff.control.registry import HEADING_LAWS; print(*HEADING_LAWS)')"; \
	compile() { $(VENV)/bin/standoff run "$$1" --set duration=0.1 $${2:+--set control.heading_law=$$2} \
	            --no-plots --force --out "$(VENV)/warm/$$1-$$2" >/dev/null; }; \
	first=""; second=""; i=0; \
	for law in $$laws; do \
	  if [ $$((i % 2)) -eq 0 ]; then first="$$first $$law"; else second="$$second $$law"; fi; i=$$((i + 1)); \
	done; \
	( for law in $$first; do compile ch3.s1 "$$law" || exit 1; done ) & pid=$$!; \
	status=0; compile ch6.s1 "" || status=1; \
	for law in $$second; do compile ch3.s1 "$$law" || status=1; done; \
	wait $$pid && exit $$status

# The log ends with the 20 slowest tests: where the suite's time goes on a given machine.
test: warm
	OPENBLAS_NUM_THREADS=1 $(PY) -m pytest -n 2 --dist loadfile --durations=20

# Nightly: the generated hostile-input corpus (tests/hostile/test_corpus.py) at 10^4 cases per test.
fuzz: warm
	STANDOFF_FUZZ_EXAMPLES=10000 OPENBLAS_NUM_THREADS=1 $(PY) -m pytest -n 2 tests/hostile/test_corpus.py

reproduce: $(STAMP)
	$(VENV)/bin/standoff reproduce --out report --force

clean:
	rm -rf report out build *.egg-info
