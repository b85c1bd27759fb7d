"""Client: the entry point. Every path and method comes from the daemon's contract."""

import os

from .contract import CONTRACT_PATH, Contract
from .errors import ApiError
from .job import Job
from .sweep import Sweep
from .transport import Transport

DEFAULT_URL = "http://127.0.0.1:8080"


def _read_token_file(path):
    try:
        with open(path, encoding="utf-8") as f:
            return f.readline().strip()
    except OSError as e:
        raise ApiError(None, "cannot read the token file", "%s: %s" % (path, e.strerror),
                       url=path, method="read") from None


class Client:
    """A connection to one lfdemd.

    ``url``: the daemon's base URL (``http://127.0.0.1:8080``); None reads ``LFDEM_SERVER``
    and falls back to that default. ``token``: the bearer token of a daemon started with
    ``--token-file``; ``token_file`` (or ``LFDEM_TOKEN_FILE``) reads it from the file's
    first line, as lfdemctl does. ``timeout``: seconds per request.

    The contract (GET /v1/contract) is read on first use and kept: it is fixed for the
    daemon's life. Thread-safe to share across threads (each request is its own connection).
    """

    def __init__(self, url=None, token=None, token_file=None, timeout=30.0):
        url = url or os.environ.get("LFDEM_SERVER") or DEFAULT_URL
        if token is None:
            token_file = token_file or os.environ.get("LFDEM_TOKEN_FILE")
            if token_file:
                token = _read_token_file(token_file)
        self.transport = Transport(url, token=token, timeout=timeout)
        self._contract = None

    @property
    def url(self):
        return self.transport.base_url

    def __repr__(self):
        return "Client(%r)" % self.url

    @property
    def contract(self):
        """The daemon's API contract (routes, job states, columns, spec keys)."""
        if self._contract is None:
            self._contract = Contract(self.transport.json("GET", CONTRACT_PATH))
        return self._contract

    def _call(self, operation_id, query=None, body=None, headers=None, **params):
        method, _ = self.contract.route(operation_id)
        path = self.contract.path(operation_id, **params)
        return self.transport.json(method, path, query=query, body=body, headers=headers)

    # --- service --------------------------------------------------------------------------
    def health(self):
        """GET /healthz: status, version, workers, running, disk."""
        return self._call("getHealth")

    def openapi(self):
        return self._call("getOpenApi")

    # --- jobs -----------------------------------------------------------------------------
    def submit(self, spec, name=None, priority=None, idempotency_key=None):
        """Submit a run spec (a dict, as README's spec table). Returns its Job. A spec the
        daemon refuses raises ApiError with status 400 and ``field`` the key to blame."""
        body = dict(spec)
        if name is not None:
            body["name"] = name
        if priority is not None:
            body["priority"] = priority
        headers = {"Idempotency-Key": idempotency_key} if idempotency_key else None
        doc = self._call("submitJob", body=body, headers=headers)
        return Job(self, doc["id"], doc)

    def job(self, job_id):
        """A Job by id (fetches its document, so an unknown id is ApiError 404)."""
        j = Job(self, job_id)
        j.refresh()
        return j

    def jobs(self, state=None, limit=None):
        """Every job, newest first (GET /v1/jobs a page at a time), as Job objects."""
        out, cursor = [], None
        while True:
            page = self._call("listJobs", query={"state": state, "limit": limit,
                                                 "cursor": cursor})
            out.extend(Job(self, d["id"], d) for d in page.get("jobs", []))
            cursor = page.get("next_cursor")
            if not cursor:
                return out

    def follow(self, job_id):
        """The job's server-sent events: (event, data) pairs until the stream ends."""
        return Job(self, job_id).events()

    # --- sweeps ---------------------------------------------------------------------------
    def submit_sweep(self, body, idempotency_key=None):
        """Create a sweep from ``{"name", "base": spec, "axes": {path: [values]},
        "replicas", "mode"}``. Returns its Sweep."""
        headers = {"Idempotency-Key": idempotency_key} if idempotency_key else None
        doc = self._call("createSweep", body=body, headers=headers)
        return Sweep(self, doc["id"], doc)

    def sweep(self, sweep_id):
        s = Sweep(self, sweep_id)
        s.refresh()
        return s

    def sweeps(self):
        """Summaries of every sweep, as Sweep objects (their ``doc`` has no points)."""
        return [Sweep(self, d["id"], d) for d in self._call("listSweeps").get("sweeps", [])]

    # --- studies --------------------------------------------------------------------------
    def submit_jamming_study(self, body):
        """Start a jamming study (POST /v1/studies/jamming) from ``{"base": spec,
        "phi_range": [lo, hi], "windows": {"frictionless": [lo, hi], "frictional": [lo, hi]},
        "target_error", "budget_core_hours"}``. Returns the study document."""
        return self._call("createJammingStudy", body=body)

    def study(self, study_id):
        """A study: state, stopped ("target" | "budget" | None), core_hours, decisions with
        their reasons, fits {frictionless, frictional}, and its sweep's id."""
        return self._call("getStudy", id=study_id)

    def studies(self):
        """Summaries of every study."""
        return self._call("listStudies").get("studies", [])

    # --- analysis -------------------------------------------------------------------------
    def jamming_fit(self, points=None, sweep=None, stress_min=None, stress_max=None):
        """Fit phi_J in eta_r = (1 - phi/phi_J)^-2 (POST /v1/analysis/jamming-fit), either
        to ``points`` ([[phi, eta_r], ...]) or to a sweep's completed stress-controlled
        points with stress_min <= sigma <= stress_max. Returns phi_j, std_error, rss,
        residuals, points, law (and ``sweep`` with the groups for the sweep form)."""
        if (points is None) == (sweep is None):
            raise ValueError("give exactly one of points or sweep")
        if points is not None:
            body = {"points": [list(p) for p in points]}
        else:
            body = {"sweep": sweep}
            if stress_min is not None:
                body["stress_min"] = stress_min
            if stress_max is not None:
                body["stress_max"] = stress_max
        return self._call("fitJamming", body=body)

    def relaxation_fit(self, job=None, column="eta_r", strain_min=None, strain_max=None,
                       points=None):
        """Fit y = A exp(-B strain) + C (POST /v1/analysis/relaxation-fit) to a job's column in a
        strain window, or to ``points`` ([[strain, value], ...]). Returns A, B, C, std_errors,
        rss, points."""
        if (points is None) == (job is None):
            raise ValueError("give exactly one of job or points")
        if points is not None:
            body = {"points": [list(p) for p in points]}
        else:
            body = {"job": job.id if isinstance(job, Job) else job, "column": column}
            if strain_min is not None:
                body["strain_min"] = strain_min
            if strain_max is not None:
                body["strain_max"] = strain_max
        return self._call("fitRelaxation", body=body)

    def wyart_cates(self, sweep=None, points=None):
        """Fit the Wyart-Cates phi_J0, phi_Jmu, sigma*, beta (POST /v1/analysis/wyart-cates) to
        a whole sweep or to ``points`` ([[phi, sigma, eta_r, eta_r_se], ...])."""
        if (points is None) == (sweep is None):
            raise ValueError("give exactly one of sweep or points")
        body = {"points": [list(p) for p in points]} if points is not None else {"sweep": sweep}
        return self._call("fitWyartCates", body=body)

    def msd(self, job_id):
        return Job(self, job_id).msd()
