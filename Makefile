# Two commands do all the set-up on a fresh machine: `make demo` and `make test`.
# Each creates .venv (python3 -m venv) when missing, installs the pinned set and the
# package into it, then runs.

VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.vsa_ros-installed
SOURCES := $(shell find vsa_ros config launch msg_docs resource -type f -not -name '*.pyc') \
           setup.py setup.cfg package.xml

# Keep DDS discovery on this machine for every node these targets start.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST

# The suite over both cores (pytest-xdist: three workers; the files wait on sim and wall
# clocks: 1.46 of the 2 cores were busy with two workers, 1.77 with three, and pytest took
# 394 s with two and 335 s with three in the same hour), one ROS domain per worker
# (test/conftest.py), whole files handed out longest first in the order test/conftest.py
# collects them (xdist's own order, by test count, handed the long system files out last).
PYTEST_ARGS := -n 3 --dist loadfile --no-loadscope-reorder

.PHONY: demo test test-loaded bench lint clean

# The pinned set goes in with uv (itself pinned, from PyPI): 17 s from an empty cache where
# pip took 49 s from a full one (it downloads, unpacks and compiles in parallel).
UV := $(VENV)/bin/uv
UV_INSTALL := $(UV) pip install --quiet --python $(PY) --compile-bytecode

$(VENV)/.deps-installed: requirements.txt constraints.txt
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check uv -c constraints.txt
	$(UV_INSTALL) -r requirements.txt -c constraints.txt
	touch $@

# control_msgs and tf2_msgs (no wheels on PyPI): built from interfaces/ with the pinned rosidl
# tool chain and Debian's cmake/g++, packed as wheels, installed into the venv. Rebuilt when
# a pin or an interface file changes (a few minutes; see README).
INTERFACES := $(VENV)/.interfaces-installed
$(INTERFACES): $(VENV)/.deps-installed interfaces/requirements.txt $(shell find interfaces -type f)
	$(UV_INSTALL) -r interfaces/requirements.txt -c constraints.txt
	$(PY) interfaces/build_wheels.py $(VENV)/interfaces
	$(UV_INSTALL) --no-deps --reinstall $(VENV)/interfaces/*.whl
	touch $@

$(STAMP): $(INTERFACES) $(SOURCES)
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation .
	touch $@

demo: $(STAMP)
	$(VENV)/bin/vsa-demo

test: $(STAMP)
	$(PY) -m pytest $(PYTEST_ARGS)

# The suite three times in a row with two CPU hogs running (issue: green on a busy machine).
test-loaded: $(STAMP)
	$(PY) benchmarks/suite_under_load.py --runs 3 -- $(PYTEST_ARGS)

bench: $(STAMP)
	for b in benchmarks/bench_*.py; do $(PY) $$b || exit 1; done

lint: $(STAMP)
	$(VENV)/bin/ruff check vsa_ros test benchmarks

clean:
	rm -rf $(VENV) build *.egg-info
