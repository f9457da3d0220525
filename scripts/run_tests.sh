#!/usr/bin/env bash
# The whole test suite inside the workspace environment (after an idempotent set-up).
# Extra arguments go to pytest, one run of what they select:
#     scripts/run_tests.sh -k serialization -x
#     scripts/run_tests.sh tests/ros
# pytest's exit code is this script's: 1 = a test failed, 5 = no test collected.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
. "$ROOT/scripts/env.sh"
cd "$ROOT"
# --timeout: a hung test (e.g. a DDS discovery that never completes) fails instead of
# blocking the run.
# With arguments, one pytest run of what they select (test paths given replace the
# default "tests").
if [ $# -gt 0 ]; then
    paths=(tests)
    for arg in "$@"; do
        if [[ $arg != -* && -e ${arg%%::*} ]]; then paths=(); break; fi
    done
    exec python -m pytest "${paths[@]}" -v -ra --timeout=300 "$@"
fi
# Without, the whole suite in two parts: the ROS-free tests (CPU-bound, sharing nothing)
# on up to two worker processes (pytest-xdist), then the ROS and worker-process tests one
# at a time (they start node processes and time their runs against the machine's CPU;
# two at once made a watchdog test see its command stream pause). Both parts always run;
# the exit code is the first part's failure, else the second's.
workers=$(python -c 'import os; print(min(2, len(os.sched_getaffinity(0))))')
xdist=()
if [ "$workers" -gt 1 ]; then
    xdist=(-n "$workers")
    # on a cold cache each worker would compile the core (1.5-3 min of CPU): once, here (if
    # that fails, the tests say why)
    python -m vehicle_sim.tools.warm || echo "warm-up failed (exit code $?): running the tests anyway"
fi
echo "== ROS-free tests (pytest -m 'not ros and not processes' ${xdist[*]})"
rc1=0
python -m pytest tests -m "not ros and not processes" "${xdist[@]}" -v -ra --timeout=300 --durations=15 || rc1=$?
echo "== ROS and worker-process tests (pytest -m 'ros or processes')"
rc2=0
python -m pytest tests -m "ros or processes" -v -ra --timeout=300 --durations=25 || rc2=$?
echo "== ROS-free part: exit code $rc1; ROS part: exit code $rc2"
[ "$rc1" -ne 0 ] && exit "$rc1"
exit "$rc2"
