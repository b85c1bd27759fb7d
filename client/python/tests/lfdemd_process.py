"""A real lfdemd on loopback for the tests and the notebook check: started on port 0 in its
own data directory, its port read from --port-file, stopped with SIGTERM (then SIGKILL).

The binary is $LFDEM_LFDEMD, else build/lfdemd of the checkout this file is in.
"""

import os
import signal
import subprocess
import time
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
CHECKOUT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))


def lfdemd_binary():
    path = os.environ.get("LFDEM_LFDEMD") or os.path.join(CHECKOUT, "build", "lfdemd")
    return path if os.access(path, os.X_OK) else None


class Daemon:
    """One lfdemd process. ``url`` once started; ``log()`` its output so far."""

    def __init__(self, workdir, args=(), token=None):
        self.workdir = workdir
        self.args = list(args)
        self.token = token
        self.proc = None
        self.port = None
        os.makedirs(workdir, exist_ok=True)
        self.port_file = os.path.join(workdir, "port")
        self.log_file = os.path.join(workdir, "lfdemd.log")

    @property
    def url(self):
        return "http://127.0.0.1:%d" % self.port

    def start(self, binary=None, wait=20.0):
        binary = binary or lfdemd_binary()
        if binary is None:
            raise RuntimeError("no lfdemd binary: set LFDEM_LFDEMD or build build/lfdemd")
        argv = [binary, "--data-dir", os.path.join(self.workdir, "data"),
                "--listen", "127.0.0.1:0", "--port-file", self.port_file] + self.args
        if self.token is not None:
            token_file = os.path.join(self.workdir, "token")
            with open(token_file, "w") as f:
                f.write(self.token + "\n")
            argv += ["--token-file", token_file]
        env = dict(os.environ, OMP_THREAD_LIMIT="1", OPENBLAS_NUM_THREADS="1")
        with open(self.log_file, "wb") as log:
            self.proc = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env)
        deadline = time.monotonic() + wait
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("lfdemd exited with %s:\n%s" % (self.proc.returncode,
                                                                    self.log()))
            try:
                with open(self.port_file) as f:
                    text = f.read().strip()
                if text:
                    self.port = int(text)
                    # /healthz is open even with a token.
                    with urllib.request.build_opener(urllib.request.ProxyHandler({})).open(
                            self.url + "/healthz", timeout=2) as r:
                        if r.status == 200:
                            return self
            except (OSError, ValueError):
                pass
            time.sleep(0.1)
        self.stop()
        raise RuntimeError("lfdemd did not answer within %.0f s:\n%s" % (wait, self.log()))

    def log(self):
        try:
            with open(self.log_file, encoding="utf-8", errors="replace") as f:
                return f.read()
        except OSError:
            return ""

    def stop(self):
        if self.proc is None or self.proc.poll() is not None:
            return
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
