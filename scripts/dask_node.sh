#!/usr/bin/env bash
# A node of a Dask cluster for `sss sweep --scheduler` (README "Sweeps on several machines"), run
# from this repository, set up (scripts/setup.sh) at the same path on every machine: the project's
# own Python (.venv, the pinned dask and distributed) with scripts/ on its path, because the
# scheduler and the workers unpickle the sweep's tasks, which import scripts/flow.
#   bash scripts/dask_node.sh scheduler [dask scheduler options, e.g. --port 8786]
#   bash scripts/dask_node.sh worker tcp://HOST:8786 [dask worker options, e.g. --nworkers 2]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
role="${1:-}"
case "$role" in
  scheduler|worker) shift ;;
  *) echo "usage: dask_node.sh scheduler|worker [ADDRESS] [options]" >&2; exit 2 ;;
esac
[ -x "$root/.venv/bin/dask" ] || { echo "dask_node.sh: $root/.venv/bin/dask is missing: run scripts/setup.sh first" >&2; exit 2; }
if [ "$role" = worker ]; then
  # One thread a worker process: a task is one render or one design, which uses its own threads.
  set -- "$@" --nthreads 1
fi
PYTHONPATH="$root/scripts${PYTHONPATH:+:$PYTHONPATH}" exec "$root/.venv/bin/dask" "$role" "$@"
