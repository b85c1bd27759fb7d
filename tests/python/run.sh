#!/usr/bin/env bash
# The Python client's checks, as ctest runs them (tests/python/CMakeLists.txt):
#   run.sh pytest   SOURCE_DIR WORK_DIR LFDEMD   pip-installs client/python into a venv (offline,
#                                                Debian's setuptools) and runs its pytest suite
#                                                from the installed copy against real lfdemds
#   run.sh notebook SOURCE_DIR WORK_DIR LFDEMD   executes examples/flow_curve.ipynb with
#                                                jupyter nbconvert against a real lfdemd
#   run.sh readme-install SOURCE_DIR WORK_DIR    runs README.md's offline install lines as
#                                                written, with the caller's PATH
# A missing Debian package is a skip (exit 77, with the package named) unless CI is set, where
# it is a failure. Debian's /usr/bin/python3 throughout, not a pyenv one earlier on PATH.
set -euo pipefail
mode=$1 src=$2 work=$3 lfdemd=${4:-}
PY=/usr/bin/python3
user_path=$PATH  # as given, for the README's own commands (readme-install)
export PATH=/usr/bin:$PATH OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1 LFDEM_LFDEMD=$lfdemd

need() {  # need MODULE DEBIAN_PACKAGE
  if ! "$PY" -c "import $1" 2>/dev/null; then
    if [ -n "${CI:-}" ]; then
      echo "CI is set but Python module $1 is missing: apt-get install $2 (deploy/install-deps.sh)"
      exit 1
    fi
    echo "SKIPPED: Python module $1 is missing (apt-get install $2; deploy/install-deps.sh lists it)"
    exit 77
  fi
}

rm -rf "$work" && mkdir -p "$work"
case "$mode" in
  pytest)
    need pytest python3-pytest
    need venv python3-venv
    need setuptools python3-setuptools
    need wheel python3-wheel  # setuptools 66 builds wheels with it (bdist_wheel)
    # Build from a copy: setuptools writes build/ and *.egg-info beside the sources.
    cp -r "$src/client/python" "$work/src"
    rm -rf "$work/src/tests"
    "$PY" -m venv --system-site-packages "$work/venv"
    "$work/venv/bin/python" -m pip install --quiet --no-index --no-build-isolation "$work/src"
    cd "$work"  # not the source tree: the tests must import the installed package
    export LFDEM_EXPECT_INSTALLED="$work/venv"
    set +e
    "$work/venv/bin/python" -m pytest -p no:cacheprovider -v -rsx "$src/client/python/tests"
    rc=$?
    set -e
    [ "$rc" -eq 5 ] && { echo "pytest collected no test"; exit 1; }
    exit "$rc"
    ;;
  readme-install)
    # The README's offline install, its lines run as written (~/lfdem-env → a directory of the
    # work dir), with the PATH the test was given: a pyenv or conda python3 earlier on it is
    # what a new user has, and what the README must survive.
    need venv python3-venv
    mkdir -p "$work/checkout/client" && cp -r "$src/client/python" "$work/checkout/client/python"
    rm -rf "$work/checkout/client/python/tests"
    awk '/^## Python: `lfdem_client`/ {on=1; next} on && /^## / {exit}
         on && /^    / && (/ -m venv / || /pip install --no-index/) {sub(/^    /, ""); print}' \
        "$src/README.md" > "$work/commands.sh"
    [ "$(wc -l < "$work/commands.sh")" -eq 2 ] || {
      echo "README's Python section: expected a venv line and a pip install line, got:"
      cat "$work/commands.sh"; exit 1; }
    sed -i "s|~/lfdem-env|$work/lfdem-env|g" "$work/commands.sh"
    echo "README's commands:"; cat "$work/commands.sh"
    cd "$work/checkout"
    PATH=$user_path bash -eu "$work/commands.sh"
    "$work/lfdem-env/bin/python" -c 'import lfdem_client, numpy, pandas, h5py; print("installed", lfdem_client.__file__)'
    ;;
  notebook)
    need nbconvert jupyter-nbconvert
    need ipykernel python3-ipykernel
    need matplotlib python3-matplotlib
    need pandas python3-pandas
    # No PYTHONPATH: as a new user runs it, the notebook finds the client by itself (the
    # checkout's client/python beside examples/), or says how to install it.
    unset PYTHONPATH
    exec "$PY" "$src/tests/python/run_notebook.py" "$src/examples/flow_curve.ipynb" "$work"
    ;;
  *) echo "unknown mode $mode"; exit 2 ;;
esac
