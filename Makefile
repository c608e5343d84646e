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
# (tests/conftest.py). warm compiles the two simulators that way, side by side, before two test
# workers would both compile the same one; chapter 4's law (ch4.s1) follows the chapter-6
# simulator, whose compile is about half of ch3.s1's, so it costs warm no time.
warm test fuzz: export STANDOFF_COMPILE_ALL_PARTS = 1
warm: $(STAMP)
	$(VENV)/bin/standoff run ch3.s1 --set duration=0.1 --no-plots --force --out $(VENV)/warm/ch3 >/dev/null & \
	pid=$$!; \
	$(VENV)/bin/standoff run ch6.s1 --set duration=0.1 --no-plots --force --out $(VENV)/warm/ch6 >/dev/null && \
	$(VENV)/bin/standoff run ch4.s1 --set duration=0.1 --no-plots --force --out $(VENV)/warm/ch4 >/dev/null; \
	status=$$?; wait $$pid && exit $$status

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
