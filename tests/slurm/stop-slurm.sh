#!/usr/bin/env bash
# Stops what tests/slurm/start-slurm.sh DIR started (by the pid files in DIR) and leaves the
# logs in DIR/log. Safe to call twice.
set -uo pipefail
DIR="${1:?usage: stop-slurm.sh DIR}"
for pidfile in "$DIR/slurmd.pid" "$DIR/slurmctld.pid" "$DIR/munge/munged.pid"; do
  [ -f "$pidfile" ] || continue
  pid="$(cat "$pidfile")"
  if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
    kill "$pid"
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -9 "$pid"
  fi
  rm -f "$pidfile"
done
exit 0
