"""Executes a notebook with Debian's jupyter nbconvert against a real lfdemd on loopback and
fails on any error. The daemon's URL reaches the notebook as LFDEM_SERVER.

    run_notebook.py NOTEBOOK WORK_DIR        (LFDEM_LFDEMD: the lfdemd binary)
"""

import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "client", "python", "tests"))
from lfdemd_process import Daemon  # noqa: E402


def main():
    notebook, work = sys.argv[1], sys.argv[2]
    daemon = Daemon(os.path.join(work, "lfdemd"), ["--workers", "2"]).start()
    out_dir = os.path.join(work, "executed")
    try:
        env = dict(os.environ, LFDEM_SERVER=daemon.url, PYDEVD_DISABLE_FILE_VALIDATION="1")
        env.pop("MPLBACKEND", None)  # the kernel's inline backend, so figures are outputs
        t0 = time.monotonic()
        rc = subprocess.call(["jupyter", "nbconvert", "--to", "notebook", "--execute",
                              "--ExecutePreprocessor.timeout=300",
                              "--output-dir", out_dir, notebook], env=env)
        seconds = time.monotonic() - t0
    finally:
        daemon.stop()
    if rc != 0:
        print("nbconvert failed (exit %d); lfdemd's log:\n%s" % (rc, daemon.log()))
        return 1
    with open(os.path.join(out_dir, os.path.basename(notebook)), encoding="utf-8") as f:
        nb = json.load(f)
    errors = [o for c in nb["cells"] for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    images = sum(1 for c in nb["cells"] for o in c.get("outputs", [])
                 if "image/png" in o.get("data", {}))
    print("notebook executed in %.1f s: %d cells, %d images, %d errors"
          % (seconds, len(nb["cells"]), images, len(errors)))
    if errors or images < 1:
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
