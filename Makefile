# Entry points of the workspace. Every target but clean sets up first (idempotent,
# a few seconds when nothing changed). VENV selects the virtual environment.
SHELL := /bin/bash
VENV ?= .venv
export VENV

.PHONY: help setup demo test bench clean

help:
	@echo "make demo    set up, then run the paper's two turns for both cars (recordings, Rerun files, report in out/demo)"
	@echo "make test    set up, then run the whole test suite (PYTEST_ARGS='-k ...' to filter)"
	@echo "make setup   venv at \$$VENV (default .venv), pinned packages, colcon build of ros_ws"
	@echo "make bench   set up, then benchmark the physics core and the ROS loop (BENCH_ARGS='...')"
	@echo "make clean   remove ros_ws/build, ros_ws/install, ros_ws/log (keeps the venv)"

setup:
	@scripts/setup.sh

demo:
	@scripts/demo.sh

test:
	@scripts/run_tests.sh $(PYTEST_ARGS)

bench:
	@scripts/bench.sh $(BENCH_ARGS)

clean:
	rm -rf ros_ws/build ros_ws/install ros_ws/log
