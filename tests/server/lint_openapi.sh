#!/bin/sh
# Lints lfdemd's OpenAPI document with redocly's recommended rules: no error and no warning.
# usage: lint_openapi.sh OPENAPI_DUMP WORK_DIR
# @redocly/cli is installed with npm into WORK_DIR/redocly (the build tree, never the
# repository) the first time. Without npm the test is skipped (exit 77), unless CI is set.
set -eu
dump=$1
work=$2
version=2.77.0  # needs Node.js >= 20.19 (Debian 12's own nodejs is 18: use NodeSource's)
cli="$work/redocly/node_modules/.bin/redocly"
if [ ! -x "$cli" ]; then
  if ! command -v npm >/dev/null 2>&1; then
    echo "npm not found: cannot install @redocly/cli" >&2
    [ -n "${CI:-}" ] && exit 1
    exit 77
  fi
  major=$(node -p 'process.versions.node.split(".")[0]' 2>/dev/null || echo 0)
  if [ "$major" -lt 20 ]; then
    echo "@redocly/cli $version needs Node.js >= 20.19, found $(node --version 2>/dev/null)" >&2
    [ -n "${CI:-}" ] && exit 1
    exit 77
  fi
  mkdir -p "$work/redocly"
  npm install --prefix "$work/redocly" --no-audit --no-fund --loglevel=error \
    "@redocly/cli@$version" >&2
fi
"$dump" > "$work/openapi.json"
out=$("$cli" lint --extends recommended --format stylish "$work/openapi.json" 2>&1) || {
  echo "$out"
  exit 1
}
echo "$out"
# Warnings do not fail redocly's exit status; they fail this test.
if echo "$out" | grep -Eq "[0-9]+ warnings?[ .]"; then
  echo "redocly reported warnings" >&2
  exit 1
fi
