# Every target that runs Python first brings .venv up to date (scripts/setup.sh is quick
# when nothing changed).

VENV_PY := .venv/bin/python
LINT_PATHS := $(wildcard setup.py sensor_placement_ros test benchmarks scripts launch)

.PHONY: setup test test-ubuntu-libraries demo bench lint clean distclean

setup:
	bash scripts/setup.sh

test: setup
	$(VENV_PY) -m pytest test -q

# The core's tests with Ubuntu 24.04's numpy and shapely (a normal Jazzy install's).
test-ubuntu-libraries:
	bash scripts/ubuntu_libraries_check.sh

demo: setup
	$(VENV_PY) -m sensor_placement_ros.demo

bench: setup
	$(VENV_PY) benchmarks/run_all.py

lint: setup
	.venv/bin/ament_flake8 $(LINT_PATHS)
	.venv/bin/ament_pep257 $(LINT_PATHS)

clean:
	rm -rf build install log .pytest_cache .hypothesis *.egg-info benchmarks/results/tmp
	find . -path ./.venv -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf .venv
