#!/usr/bin/env bash
# Installs the dependencies, builds lfdem, starts the daemon on 127.0.0.1:8080 with a local
# SQLite job store and data directory (./lfdem-data), submits the demo run and follows it.
# The daemon keeps running afterwards; Ctrl-C stops it cleanly (it checkpoints running jobs).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target lfdem lfdemd lfdemctl

PORT="${LFDEM_PORT:-8080}"
SERVER="http://127.0.0.1:${PORT}"
# The port file is written by this lfdemd once it holds the data directory and listens: a
# /healthz answer could come from another daemon already on the port.
PORT_FILE="$(mktemp -u "${TMPDIR:-/tmp}/lfdemd-port.XXXXXX")"
./build/lfdemd --data-dir ./lfdem-data --listen "127.0.0.1:${PORT}" --port-file "$PORT_FILE" &
DAEMON=$!
trap 'kill -TERM "$DAEMON" 2>/dev/null; wait "$DAEMON" 2>/dev/null; rm -f "$PORT_FILE"' INT TERM
for _ in $(seq 1 300); do
  [ -s "$PORT_FILE" ] && break
  if ! kill -0 "$DAEMON" 2>/dev/null; then
    echo "quickstart: lfdemd did not start (its message is above): if port ${PORT} is taken," \
         "run LFDEM_PORT=8081 deploy/quickstart.sh; if another lfdemd has ./lfdem-data, stop it" >&2
    exit 1
  fi
  sleep 0.1
done
if [ ! -s "$PORT_FILE" ]; then
  echo "quickstart: lfdemd did not listen on 127.0.0.1:${PORT} within 30 s" >&2
  exit 1
fi
JOB=$(./build/lfdemctl --server "$SERVER" --json submit deploy/demo-spec.json | \
      sed -n 's/.*"id"[[:space:]]*:[[:space:]]*"\([^"]*\)".*/\1/p' | head -n 1)
echo "submitted demo job ${JOB}"
./build/lfdemctl --server "$SERVER" watch "$JOB"
./build/lfdemctl --server "$SERVER" result "$JOB"
echo "lfdemd is still serving ${SERVER} (data in ./lfdem-data); press Ctrl-C to stop it."
wait "$DAEMON"
