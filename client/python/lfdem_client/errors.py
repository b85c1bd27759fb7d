"""The one exception the client raises: ApiError.

lfdemd answers every refusal with an RFC 9457 problem document (``type``, ``title``,
``status``, ``detail`` and, when one field is to blame, ``field``; server/src/parse/problem.cpp).
ApiError carries those members as attributes. A daemon that cannot be reached raises it
too, with ``status`` None and the URL tried in the message, so a script needs one
``except`` clause for everything that can go wrong on the wire.
"""


class ApiError(Exception):
    """A refusal from lfdemd, or no answer from it.

    Attributes:
        status: the HTTP status (int), or None when the daemon could not be reached or its
            answer could not be read.
        title: the problem's short title ("Invalid field", "Not found", ...).
        field: the request field to blame (a dotted spec path such as ``control.stress``,
            ``points[3][1]``, ``Origin``), or None.
        detail: the problem's sentence saying what was wrong and why.
        type: the problem's type URI (``/problems/invalid-field``), or None.
        url: the URL of the request.
        method: the HTTP method of the request.
    """

    def __init__(self, status, title, detail, field=None, type=None, url=None, method=None):
        self.status = status
        self.title = title
        self.detail = detail
        self.field = field
        self.type = type
        self.url = url
        self.method = method
        super().__init__(self._message())

    def _message(self):
        where = "%s %s" % (self.method or "", self.url or "")
        where = where.strip()
        if self.status is None:
            return "%s: %s (%s)" % (self.title, self.detail, where)
        head = "%d %s" % (self.status, self.title)
        if self.field:
            head += " [field %s]" % self.field
        return "%s: %s (%s)" % (head, self.detail, where)

    @classmethod
    def from_problem(cls, status, doc, url, method):
        """An ApiError from a reply's parsed JSON body (a problem document, or anything)."""
        if not isinstance(doc, dict):
            doc = {}
        return cls(status=doc.get("status", status) if isinstance(doc.get("status"), int)
                   else status,
                   title=str(doc.get("title") or "HTTP error"),
                   detail=str(doc.get("detail") or ""),
                   field=doc.get("field"),
                   type=doc.get("type"),
                   url=url, method=method)
