"""Job: one run on lfdemd, by id. Every call is one or two HTTP requests; nothing is cached
but the last job document seen (``doc``)."""

import time

from .errors import ApiError
from .progress import Progress
from .tables import to_table


class Job:
    """A handle on job ``id`` of a Client. Cheap to make; not thread-safe (``doc`` is
    replaced by each call that reads the job)."""

    def __init__(self, client, job_id, doc=None):
        self.client = client
        self.id = job_id
        self.doc = doc or {}

    def __repr__(self):
        return "Job(%r, state=%r)" % (self.id, self.doc.get("state"))

    def _op(self, operation_id, query=None, body=None, **params):
        return self.client._call(operation_id, query=query, body=body, id=self.id, **params)

    # --- the job document ---------------------------------------------------------------
    def refresh(self):
        """GET the job document (id, state, spec, progress, checkpoints, error, ...)."""
        self.doc = self._op("getJob")
        return self.doc

    @property
    def status(self):
        """The job's state now (``queued``, ``running``, ``paused``, ``completed``,
        ``failed``, ``cancelled``: the daemon's contract lists them)."""
        return self.refresh()["state"]

    @property
    def state(self):
        """The state in the last document seen (no request)."""
        return self.doc.get("state")

    def _set(self, doc):
        if isinstance(doc, dict) and doc.get("id") == self.id:
            self.doc = doc
        return self

    # --- lifecycle ------------------------------------------------------------------------
    def pause(self):
        """Checkpoint and stop; the job keeps its place (409 where the state forbids it)."""
        return self._set(self._op("pauseJob"))

    def resume(self):
        """Queue a paused job again."""
        return self._set(self._op("resumeJob"))

    def cancel(self):
        return self._set(self._op("cancelJob"))

    def extend(self, strain):
        """Continue a completed job to total strain ``strain``."""
        return self._set(self._op("extendJob", body={"strain": strain}))

    def events(self):
        """Server-sent events of the job: yields (event, data), ``progress`` with the job
        document, then ``end``; the stream closes where a follower stops."""
        path = self.client.contract.path("getJobEvents", id=self.id)
        return self.client.transport.events(path)

    def wait(self, progress=True, timeout=None, poll=1.0):
        """Follow the job until it reaches a state where nothing happens without a user's
        action (the contract's ``follower_stops``: completed, failed, cancelled, paused).
        Follows the event stream; polls every ``poll`` s if the daemon refuses a stream
        (503, too many watchers) or it breaks. Shows progress (tqdm when installed) if
        ``progress``. Returns self, its ``doc`` the final document. ``timeout`` (s): raises
        ApiError (status None) when it passes."""
        deadline = None if timeout is None else time.monotonic() + timeout
        bar = Progress(self.id, enabled=progress)
        contract = self.client.contract
        try:
            doc = self.refresh()
            self._show(bar, doc)
            if contract.follower_stops(doc.get("state")):
                return self
            try:
                for event, data in self.events():
                    if isinstance(data, dict) and data.get("id") == self.id:
                        self.doc = data
                        self._show(bar, data)
                    if event == "end" or contract.follower_stops(self.doc.get("state")):
                        break
                    self._check_deadline(deadline)
            except ApiError as e:
                if e.status not in (None, 503):
                    raise
            # The stream ended (or was refused): confirm, and poll while still moving.
            while True:
                doc = self.refresh()
                self._show(bar, doc)
                if contract.follower_stops(doc.get("state")):
                    return self
                self._check_deadline(deadline)
                time.sleep(poll)
        finally:
            bar.close()

    def _check_deadline(self, deadline):
        if deadline is not None and time.monotonic() > deadline:
            raise ApiError(None, "timed out waiting for job " + self.id,
                           "still %s" % self.doc.get("state"),
                           url=self.client.transport.base_url, method="wait")

    @staticmethod
    def _show(bar, doc):
        p = doc.get("progress") or {}
        state = doc.get("state", "")
        frac = 1.0 if state == "completed" else p.get("fraction") or 0.0
        note = state
        if p.get("strain") is not None and p.get("target_strain") is not None:
            note += " strain %.3g/%.3g" % (p["strain"], p["target_strain"])
        if p.get("eta_r") is not None:
            note += " eta_r %.4g" % p["eta_r"]
        bar.update(frac, note)

    # --- results --------------------------------------------------------------------------
    def timeseries(self, columns=None, from_strain=None, kind="auto"):
        """The time series (while running and after): a pandas DataFrame when pandas is
        installed, else a dict of numpy arrays, else a dict of lists (``kind`` chooses:
        "pandas", "numpy", "lists"). ``columns``: names (a list or "a,b"), all by default;
        the contract's ``columns`` lists them, and an unknown one is the daemon's 400."""
        if isinstance(columns, (list, tuple)):
            columns = ",".join(columns)
        doc = self._op("getJobTimeseries",
                       query={"columns": columns, "from_strain": from_strain, "format": "json"})
        return to_table(doc, kind)

    def result(self):
        """Steady-state means with blocking standard errors and drift flags (/result)."""
        return self._op("getJobResult")

    def msd(self):
        """Per-species mean-square displacement against strain, with steady slopes."""
        return self._op("getJobMsd")

    def download(self, name, dest):
        """Save the job's file ``name`` (``results.h5``, ``snapshots.h5`` or a checkpoint) to
        path ``dest``."""
        data, _ = self.client.transport.raw(
            "GET", self.client.contract.path("getJobFile", id=self.id, name=name))
        with open(dest, "wb") as f:
            f.write(data)
        return dest

    def open_results(self, dest):
        """Download results.h5 to path ``dest`` and open it read-only with h5py (the time
        series are its ``/timeseries/<column>`` datasets; store/README.md). Needs h5py
        (Debian: python3-h5py)."""
        try:
            import h5py
        except ImportError:
            raise ImportError("open_results needs h5py (Debian: python3-h5py); "
                              "download('results.h5', path) works without it") from None
        return h5py.File(self.download("results.h5", dest), "r")

    # --- snapshots (routes named by the contract; an older daemon lacks them) -------------
    def _need(self, operation_id):
        if not self.client.contract.has_route(operation_id):
            raise ApiError(None, "not served by this daemon",
                           "the daemon's contract has no route %s" % operation_id,
                           url=self.client.transport.base_url, method="GET")

    def snapshots(self):
        """The job's particle snapshots: the list of the listJobSnapshots route (each
        entry as the daemon gives it: its index and strain)."""
        self._need("listJobSnapshots")
        doc = self._op("listJobSnapshots")
        return doc.get("snapshots", []) if isinstance(doc, dict) else doc

    def snapshot(self, k, format="json"):
        """Snapshot ``k``: with format "json" the frame (box, particles, pairs) as a dict,
        with another format the bytes the daemon sends."""
        self._need("getJobSnapshot")
        path = self.client.contract.path("getJobSnapshot", id=self.id, k=k)
        if format == "json":
            return self.client.transport.json("GET", path, query={"format": "json"})
        data, _ = self.client.transport.raw("GET", path, query={"format": format})
        return data

    def structure(self):
        """Layering order parameters against strain (getJobStructure)."""
        self._need("getJobStructure")
        return self._op("getJobStructure")
