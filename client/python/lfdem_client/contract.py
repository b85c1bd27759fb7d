"""The API contract lfdemd serves at GET /v1/contract, read instead of copied.

The daemon owns the routes (with their operation ids), the job states (which ones a
follower stops at), the time-series columns and the spec keys; this client keeps no list of
its own. The one path written here is the contract's own, /v1/contract.
"""

import urllib.parse

CONTRACT_PATH = "/v1/contract"


class Contract:
    """The parsed contract document. Immutable once made."""

    def __init__(self, doc):
        self.doc = doc
        self._routes = {r["operation_id"]: r for r in doc.get("routes", [])}
        self._states = {s["name"]: s for s in doc.get("job_states", [])}

    # --- routes -------------------------------------------------------------------------
    def has_route(self, operation_id):
        return operation_id in self._routes

    def route(self, operation_id):
        """(method, path template) of an operation id; ApiError-free KeyError with a clear
        message when the daemon does not serve it."""
        r = self._routes.get(operation_id)
        if r is None:
            raise KeyError("the daemon's contract has no route %s" % operation_id)
        return r["method"], r["path"]

    def path(self, operation_id, **params):
        """The operation's path with its {name} parameters filled in and encoded."""
        _, template = self.route(operation_id)
        out, i = [], 0
        while i < len(template):
            if template[i] != "{":
                out.append(template[i])
                i += 1
                continue
            close = template.index("}", i)
            name = template[i + 1:close]
            if name not in params:
                raise KeyError("route %s needs parameter %s" % (operation_id, name))
            out.append(urllib.parse.quote(str(params[name]), safe=""))
            i = close + 1
        return "".join(out)

    @property
    def operation_ids(self):
        return list(self._routes)

    # --- job states -----------------------------------------------------------------------
    @property
    def job_states(self):
        return list(self._states)

    def follower_stops(self, state):
        """True where nothing happens to a job without a user's action (completed, failed,
        cancelled, paused today): a waiting client stops there."""
        s = self._states.get(state)
        return bool(s and s.get("follower_stops"))

    def ended_badly(self, state):
        """True for the states a follower stops at with an error (failed, cancelled)."""
        s = self._states.get(state)
        return bool(s and s.get("follow") == "stop_error")

    def closed(self, state):
        s = self._states.get(state)
        return bool(s and s.get("closed"))

    def actions_from(self, state):
        """The user actions the lifecycle allows from ``state`` (``pause``, ``cancel``...)."""
        s = self._states.get(state) or {}
        return [t["action"] for t in s.get("transitions", []) if t.get("actor") == "user"]

    # --- columns and spec keys ------------------------------------------------------------
    @property
    def columns(self):
        """Time-series column names, in the daemon's order."""
        return [c["name"] for c in self.doc.get("columns", [])]

    @property
    def units(self):
        return {c["name"]: c.get("unit", "") for c in self.doc.get("columns", [])}

    @property
    def spec_keys(self):
        return list(self.doc.get("spec_keys", []))
