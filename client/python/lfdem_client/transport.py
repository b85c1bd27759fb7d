"""HTTP to lfdemd with the standard library (urllib): JSON in and out, problems as ApiError.

Not thread-safe in the sense that one Transport holds no connection: each request opens its
own, so a Transport may be shared by threads.
"""

import json
import socket
import urllib.error
import urllib.parse
import urllib.request

from .errors import ApiError


def _reason_in_words(exc):
    """The reason a connection failed, in words a user can act on."""
    reason = getattr(exc, "reason", exc)
    if isinstance(reason, ConnectionRefusedError):
        return "connection refused (is lfdemd running there?)"
    if isinstance(reason, (socket.timeout, TimeoutError)):
        return "timed out"
    if isinstance(reason, socket.gaierror):
        return "no such host"
    if isinstance(reason, ConnectionResetError):
        return "connection reset by the server"
    return str(reason)


class Transport:
    """Requests to one daemon at ``base_url`` (``http://host:port``), with an optional token.

    ``timeout`` is the socket timeout of each request in seconds (an event stream's reads
    use ``stream_timeout``).
    """

    def __init__(self, base_url, token=None, timeout=30.0, stream_timeout=60.0):
        if "://" not in base_url:
            base_url = "http://" + base_url
        self.base_url = base_url.rstrip("/")
        self.token = token
        self.timeout = timeout
        self.stream_timeout = stream_timeout
        # A daemon on loopback is reached directly: an http_proxy meant for the internet
        # would otherwise swallow 127.0.0.1. Elsewhere the environment's proxies apply.
        host = urllib.parse.urlsplit(self.base_url).hostname or ""
        loopback = host in ("localhost", "::1") or host.startswith("127.")
        handlers = [urllib.request.ProxyHandler({})] if loopback else []
        self._opener = urllib.request.build_opener(*handlers)

    def url(self, path, query=None):
        u = self.base_url + path
        if query:
            items = {k: v for k, v in query.items() if v is not None}
            if items:
                u += "?" + urllib.parse.urlencode(items)
        return u

    def _request(self, method, path, query=None, body=None, headers=None, timeout=None):
        url = self.url(path, query)
        data = None
        hdrs = {"Accept": "application/json, application/problem+json, */*"}
        if self.token:
            hdrs["Authorization"] = "Bearer " + self.token
        if body is not None:
            data = json.dumps(body).encode("utf-8")
            hdrs["Content-Type"] = "application/json"
        if headers:
            hdrs.update(headers)
        req = urllib.request.Request(url, data=data, headers=hdrs, method=method)
        try:
            return self._opener.open(req, timeout=timeout or self.timeout), url
        except urllib.error.HTTPError as e:
            raw = e.read()
            try:
                doc = json.loads(raw.decode("utf-8"))
            except ValueError:
                doc = {"title": e.reason or "HTTP error",
                       "detail": raw.decode("utf-8", "replace").strip()[:500]}
            raise ApiError.from_problem(e.code, doc, url, method) from None
        except (urllib.error.URLError, OSError) as e:
            raise ApiError(None, "cannot reach lfdemd at " + self.base_url,
                           _reason_in_words(e), url=url, method=method) from None

    def raw(self, method, path, query=None, body=None, headers=None):
        """The reply's bytes and headers (a file download, a CSV table)."""
        resp, url = self._request(method, path, query, body, headers)
        with resp:
            try:
                return resp.read(), resp.headers
            except (OSError, socket.timeout) as e:
                raise ApiError(None, "the answer from lfdemd broke off", _reason_in_words(e),
                               url=url, method=method) from None

    def json(self, method, path, query=None, body=None, headers=None):
        """The reply's parsed JSON body."""
        data, _ = self.raw(method, path, query, body, headers)
        if not data:
            return None
        try:
            return json.loads(data.decode("utf-8"))
        except ValueError as e:
            raise ApiError(None, "lfdemd's answer is not JSON", str(e),
                           url=self.url(path, query), method=method) from None

    def events(self, path, query=None):
        """Server-sent events from ``path``: yields (event, data) with data parsed as JSON
        when it is JSON, until the stream ends."""
        resp, url = self._request("GET", path, query,
                                  headers={"Accept": "text/event-stream"},
                                  timeout=self.stream_timeout)
        with resp:
            event, data = None, []
            try:
                for raw_line in resp:
                    line = raw_line.decode("utf-8").rstrip("\r\n")
                    if not line:
                        if event is not None or data:
                            yield event or "message", _maybe_json("\n".join(data))
                        event, data = None, []
                    elif line.startswith(":"):
                        continue
                    else:
                        name, _, value = line.partition(":")
                        if value.startswith(" "):
                            value = value[1:]
                        if name == "event":
                            event = value
                        elif name == "data":
                            data.append(value)
            except (OSError, socket.timeout) as e:
                raise ApiError(None, "the event stream from lfdemd broke off",
                               _reason_in_words(e), url=url, method="GET") from None


def _maybe_json(text):
    try:
        return json.loads(text)
    except ValueError:
        return text
