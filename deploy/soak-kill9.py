#!/usr/bin/env python3
"""The kill -9 soak: kill lfdemd at random points N times while two jobs run with frequent
checkpoints, then check

  * each job's time series against an uninterrupted run of the same spec (relative 1e-10),
    with strictly increasing strain (no gap, no duplicate);
  * every recorded checkpoint: its file exists with the recorded size and FNV-1a 64 checksum;
  * PRAGMA integrity_check of jobs.db.

    deploy/soak-kill9.py --lfdemd build/lfdemd --kills 10 [--seed 1] [--strain 0.6]

Runs on loopback on a port the kernel picks (never 8090) with data in a fresh temporary
directory (never /work/study-data), removed afterwards unless --keep. Prints the figures and
exits 0 when every check passes, 1 otherwise, 2 on bad usage. Standard library only.
"""
import argparse
import json
import os
import random
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

FORBIDDEN_PORT = 8090
FORBIDDEN_DATA = "/work/study-data"


def spec(seed, strain):
    return {
        "name": "soak-%d" % seed,
        "configuration": {"generate": {"particles": 40, "phi": 0.5, "size_ratio": 1.4,
                                       "large_fraction": 0.5, "seed": seed}},
        "control": {"stress": 1.0},
        "strain": strain,
        "output": {"every_strain": 0.01, "checkpoint_every_strain": 0.02},
        "analysis": {"discard_strain": 0.05},
    }


class Daemon:
    def __init__(self, binary, data_dir, log_path):
        if os.path.realpath(data_dir).startswith(FORBIDDEN_DATA):
            raise SystemExit("refusing to use " + FORBIDDEN_DATA)
        self.binary, self.data_dir, self.log_path = binary, data_dir, log_path
        self.proc, self.port = None, None

    def start(self):
        port_file = os.path.join(self.data_dir + ".port")
        if os.path.exists(port_file):
            os.remove(port_file)
        log = open(self.log_path, "a")
        self.proc = subprocess.Popen(
            [self.binary, "--data-dir", self.data_dir, "--listen", "127.0.0.1:0",
             "--port-file", port_file, "--workers", "2", "--progress-interval", "0.05"],
            stdout=log, stderr=subprocess.STDOUT)
        deadline = time.time() + 30
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("lfdemd exited with %s; see %s" % (self.proc.returncode,
                                                                      self.log_path))
            if os.path.exists(port_file):
                text = open(port_file).read().strip()
                if text:
                    self.port = int(text)
                    if self.port == FORBIDDEN_PORT:
                        self.kill()
                        raise SystemExit("lfdemd got port %d, which belongs to the study"
                                         % FORBIDDEN_PORT)
                    try:
                        self.get("/healthz")
                        return
                    except (urllib.error.URLError, ConnectionError):
                        pass
            time.sleep(0.02)
        raise RuntimeError("lfdemd did not become healthy; see " + self.log_path)

    def kill(self):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGKILL)
            self.proc.wait()

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                self.kill()

    def request(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request("http://127.0.0.1:%d%s" % (self.port, path), data=data,
                                     method=method)
        if data is not None:
            req.add_header("Content-Type", "application/json")
        with urllib.request.urlopen(req, timeout=30) as r:
            return json.loads(r.read().decode())

    def get(self, path):
        return self.request("GET", path)


def wait_completed(d, ids, timeout):
    deadline = time.time() + timeout
    while time.time() < deadline:
        jobs = [d.get("/v1/jobs/" + i) for i in ids]
        bad = [j for j in jobs if j["state"] in ("failed", "cancelled")]
        if bad:
            raise RuntimeError("job ended %s: %s" % (bad[0]["state"], bad[0].get("error")))
        if all(j["state"] == "completed" for j in jobs):
            return jobs
        time.sleep(0.1)
    raise RuntimeError("jobs did not complete in %d s" % timeout)


def series(d, job_id):
    doc = d.get("/v1/jobs/%s/timeseries" % job_id)
    return doc["columns"], doc["rows"]


def fnv1a64(data):
    h = 0xcbf29ce484222325
    for b in data:
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return "fnv1a64:%016x" % h


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lfdemd", required=True)
    ap.add_argument("--kills", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--strain", type=float, default=0.6)
    ap.add_argument("--keep", action="store_true", help="keep the temporary directory")
    a = ap.parse_args()
    if a.kills < 0 or not os.access(a.lfdemd, os.X_OK):
        ap.error("--kills must be >= 0 and --lfdemd an executable")
    rng = random.Random(a.seed)
    root = tempfile.mkdtemp(prefix="lfdem-soak-")
    failures = []
    try:
        specs = [spec(11, a.strain), spec(12, a.strain)]
        soak = Daemon(a.lfdemd, os.path.join(root, "soak"), os.path.join(root, "soak.log"))
        soak.start()
        ids = [soak.request("POST", "/v1/jobs", s)["id"] for s in specs]
        kills = kills_running = 0
        t0 = time.time()
        while kills < a.kills:
            time.sleep(rng.uniform(0.05, 0.8))
            running = any(soak.get("/v1/jobs/" + i)["state"] == "running" for i in ids)
            soak.kill()
            kills += 1
            kills_running += int(running)
            soak.start()
        jobs = wait_completed(soak, ids, 900)
        soak_seconds = time.time() - t0
        got = [series(soak, i) for i in ids]
        soak.stop()

        clean = Daemon(a.lfdemd, os.path.join(root, "clean"), os.path.join(root, "clean.log"))
        clean.start()
        clean_ids = [clean.request("POST", "/v1/jobs", s)["id"] for s in specs]
        wait_completed(clean, clean_ids, 900)
        want = [series(clean, i) for i in clean_ids]
        clean.stop()

        values = differing = 0
        for (gc, gr), (wc, wr), job in zip(got, want, jobs):
            if gc != wc or len(gr) != len(wr):
                failures.append("%s: %d rows, uninterrupted %d" % (job["id"], len(gr), len(wr)))
                continue
            for k in range(1, len(gr)):
                if not gr[k][0] > gr[k - 1][0]:
                    failures.append("%s: strain not increasing at row %d" % (job["id"], k))
            for g, w in zip(gr, wr):
                for x, y in zip(g, w):
                    values += 1
                    if x is None or y is None:
                        differing += int(x != y)
                    elif abs(x - y) > 1e-10 * max(1.0, abs(y)):
                        differing += 1
        if differing:
            failures.append("%d of %d values differ from the uninterrupted run" % (differing, values))

        db = sqlite3.connect(os.path.join(root, "soak", "jobs.db"))
        integrity = db.execute("PRAGMA integrity_check").fetchone()[0]
        if integrity != "ok":
            failures.append("PRAGMA integrity_check: " + integrity)
        checked = 0
        for job_id, name, size, checksum in db.execute(
                "SELECT job_id, file, bytes, checksum FROM checkpoints"):
            path = os.path.join(root, "soak", "jobs", job_id, name)
            if not os.path.exists(path):
                failures.append("recorded checkpoint %s missing" % path)
                continue
            data = open(path, "rb").read()
            if len(data) != size or fnv1a64(data) != checksum:
                failures.append("checkpoint %s: %d bytes %s, recorded %d %s"
                                % (path, len(data), fnv1a64(data), size, checksum))
            checked += 1
        db.close()
        resumes = sum(j.get("attempts", 0) for j in jobs)
        print("soak: %d kills (%d while a job was running), %d claims of the 2 jobs, %.1f s"
              % (kills, kills_running, resumes, soak_seconds))
        print("soak: %d values compared, %d differ; %d checkpoints verified; integrity_check %s"
              % (values, differing, checked, integrity))
    except Exception as e:  # report, clean up, fail
        failures.append("%s: %s" % (type(e).__name__, e))
    finally:
        for name in ("soak", "clean"):
            d = locals().get(name)
            if isinstance(d, Daemon):
                d.kill()
        if a.keep or failures:
            print("soak: files kept in " + root)
        else:
            shutil.rmtree(root, ignore_errors=True)
    for f in failures:
        print("soak FAILED: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
