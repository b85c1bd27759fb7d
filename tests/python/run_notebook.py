"""Executes a notebook with Debian's jupyter nbconvert against a real lfdemd on loopback and
fails on any error. The daemon's URL reaches the notebook as LFDEM_SERVER.

    run_notebook.py NOTEBOOK WORK_DIR        (LFDEM_LFDEMD: the lfdemd binary)
"""

import json
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "client", "python", "tests"))
from lfdemd_process import Daemon  # noqa: E402


MISSING_CLIENT = "lfdem_client is not installed for this kernel's Python"


def execute(notebook, out_dir, env):
    return subprocess.call(["jupyter", "nbconvert", "--to", "notebook", "--execute",
                            "--ExecutePreprocessor.timeout=300",
                            "--output-dir", out_dir, notebook], env=env)


def errors_of(path):
    with open(path, encoding="utf-8") as f:
        nb = json.load(f)
    return nb, [o for c in nb["cells"] for o in c.get("outputs", [])
                if o.get("output_type") == "error"]


def check_missing_client_message(notebook, work, env):
    """A copy of the notebook away from a checkout, on a Python without the client: its first
    cell fails saying how to install it (not a bare ModuleNotFoundError)."""
    if subprocess.call(["/usr/bin/python3", "-c", "import lfdem_client"],
                       stderr=subprocess.DEVNULL) == 0:
        print("lfdem_client is installed for /usr/bin/python3: the missing-client message is not checked")
        return True
    alone = os.path.join(work, "alone")
    os.makedirs(alone, exist_ok=True)
    copy = os.path.join(alone, os.path.basename(notebook))
    shutil.copyfile(notebook, copy)
    got = subprocess.run(["jupyter", "nbconvert", "--to", "notebook", "--execute", "--allow-errors",
                          "--output-dir", os.path.join(alone, "out"), copy], env=env,
                         capture_output=True, text=True)
    nb, errors = errors_of(os.path.join(alone, "out", os.path.basename(notebook)))
    text = " ".join(e.get("evalue", "") for e in errors)
    if MISSING_CLIENT not in text or "pip install client/python" not in text:
        print("the notebook without a client said %r (stderr %s)" % (text, got.stderr[-2000:]))
        return False
    print("without a client the notebook says: %s" % text)
    return True


def main():
    notebook, work = sys.argv[1], sys.argv[2]
    daemon = Daemon(os.path.join(work, "lfdemd"), ["--workers", "2"]).start()
    out_dir = os.path.join(work, "executed")
    try:
        env = dict(os.environ, LFDEM_SERVER=daemon.url, PYDEVD_DISABLE_FILE_VALIDATION="1")
        env.pop("MPLBACKEND", None)  # the kernel's inline backend, so figures are outputs
        t0 = time.monotonic()
        rc = execute(notebook, out_dir, env)
        seconds = time.monotonic() - t0
        message_ok = check_missing_client_message(notebook, work, env)
    finally:
        daemon.stop()
    if rc != 0:
        print("nbconvert failed (exit %d); lfdemd's log:\n%s" % (rc, daemon.log()))
        return 1
    nb, errors = errors_of(os.path.join(out_dir, os.path.basename(notebook)))
    images = sum(1 for c in nb["cells"] for o in c.get("outputs", [])
                 if "image/png" in o.get("data", {}))
    print("notebook executed in %.1f s: %d cells, %d images, %d errors"
          % (seconds, len(nb["cells"]), images, len(errors)))
    if errors or images < 1 or not message_ok:
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
