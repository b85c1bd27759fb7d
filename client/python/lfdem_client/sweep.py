"""Sweep: a grid of runs on lfdemd (one job per point), by id."""

import time

from .errors import ApiError
from .progress import Progress
from .tables import to_table


class Sweep:
    """A handle on sweep ``id`` of a Client; ``doc`` is the last sweep document seen.
    Not thread-safe."""

    def __init__(self, client, sweep_id, doc=None):
        self.client = client
        self.id = sweep_id
        self.doc = doc or {}

    def __repr__(self):
        return "Sweep(%r, state=%r, points=%r)" % (self.id, self.doc.get("state"),
                                                   self.doc.get("point_count"))

    def _op(self, operation_id, query=None, body=None):
        return self.client._call(operation_id, query=query, body=body, id=self.id)

    def refresh(self):
        """GET the sweep document (axes, points with their jobs and states, progress)."""
        self.doc = self._op("getSweep")
        return self.doc

    @property
    def status(self):
        return self.refresh().get("state")

    @property
    def points(self):
        return self.doc.get("points", [])

    def jobs(self):
        """A Job for each point, in point order."""
        from .job import Job
        return [Job(self.client, p["job_id"]) for p in self.refresh().get("points", [])
                if p.get("job_id")]

    def done(self, doc=None):
        """True when every point's job is where a follower stops (contract
        ``follower_stops``): nothing more happens without a user's action."""
        doc = doc or self.doc
        pts = doc.get("points", [])
        stops = self.client.contract.follower_stops
        return bool(pts) and all(stops(p.get("state")) for p in pts)

    def wait(self, progress=True, timeout=None, poll=1.0):
        """Poll until done() (every point stopped); progress from the sweep's strain done
        over planned. Returns self. ``timeout`` (s): ApiError (status None) when it passes."""
        deadline = None if timeout is None else time.monotonic() + timeout
        bar = Progress(self.id, enabled=progress)
        try:
            while True:
                doc = self.refresh()
                counts = doc.get("counts") or {}
                note = " ".join("%s %d" % (k, v) for k, v in sorted(counts.items()) if v)
                finished = self.done(doc)
                frac = 1.0 if finished else (doc.get("progress") or {}).get("fraction") or 0.0
                bar.update(frac, note)
                if finished:
                    return self
                if deadline is not None and time.monotonic() > deadline:
                    raise ApiError(None, "timed out waiting for sweep " + self.id,
                                   note or "no point yet", url=self.client.transport.base_url,
                                   method="wait")
                time.sleep(poll)
        finally:
            bar.close()

    def table(self, kind="auto"):
        """One row per point: the axes, replica, job_id, state, strain, stopped, error, then
        ``q_mean``, ``q_std_error``, ``q_drift`` for each /result quantity. A DataFrame when
        pandas is installed (``kind`` as Job.timeseries)."""
        return to_table(self._op("getSweepTable", query={"format": "json"}), kind)

    def add_points(self, axes=None, points=None):
        """Add axis values (``axes={"control.stress": [100]}``) or explicit points
        (``points=[{"control.stress": 3, ...}]``). Returns the indices of the new points."""
        if (axes is None) == (points is None):
            raise ValueError("give exactly one of axes or points")
        body = {"axes": axes} if axes is not None else {"points": points}
        doc = self._op("addSweepPoints", body=body)
        self.doc = {k: v for k, v in doc.items() if k != "added"}
        return doc.get("added", [])

    # Actions on every job of the sweep whose state allows it: the daemon's reply
    # {"action", "changed", "unchanged", "sweep"}.
    def _act(self, operation_id):
        doc = self._op(operation_id)
        if isinstance(doc, dict) and isinstance(doc.get("sweep"), dict):
            self.doc = doc["sweep"]
        return doc

    def retry(self):
        """Requeue every failed job (its error cleared)."""
        return self._act("retrySweep")

    def cancel(self):
        return self._act("cancelSweep")

    def pause(self):
        return self._act("pauseSweep")

    def resume(self):
        return self._act("resumeSweep")

    def jamming_fit(self, stress_min, stress_max):
        """phi_J of eta_r = (1 - phi/phi_J)^-2 over the completed points with
        stress_min <= control.stress <= stress_max (POST /v1/analysis/jamming-fit)."""
        return self.client.jamming_fit(sweep=self.id, stress_min=stress_min,
                                       stress_max=stress_max)
