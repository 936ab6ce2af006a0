"""Exceptions of the landopt client.

Every error the daemon answers with is an ``application/problem+json`` document (RFC 9457):
``type``, ``title``, ``status``, ``detail`` and, for an invalid job, ``pointer``, a JSON pointer
(RFC 6901) to the offending field such as ``/inputs/grid/nodes``. The exceptions below carry
that document unchanged in :attr:`LandoptError.problem`, and map the HTTP status onto the same
classes as the ``landopt`` CLI's exit codes (clients/cli/cli.h).
"""


class LandoptError(Exception):
    """Base class: something went wrong talking to landoptd.

    Attributes:
        status: the HTTP status (0 when no response was received).
        problem: the daemon's problem+json document as a dict ({} when there was none).
        pointer: the JSON pointer of the offending field, or None.
    """

    def __init__(self, message, status=0, problem=None):
        super().__init__(message)
        self.status = status
        self.problem = problem or {}
        self.pointer = self.problem.get("pointer") if isinstance(self.problem, dict) else None


class Unreachable(LandoptError):
    """The daemon could not be reached (connection refused, DNS, timeout). CLI exit code 5."""


class AuthError(LandoptError):
    """The daemon refused the token (HTTP 401 or 403). CLI exit code 6."""


class InvalidJob(LandoptError):
    """The daemon rejected a request as invalid (HTTP 400, 413 or 422). CLI exit code 3.

    For a job document, :attr:`pointer` names the field, e.g. ``/inputs/grid/nodes``.
    """


class NotFound(LandoptError):
    """No such job, process or result (HTTP 404)."""


class Conflict(LandoptError):
    """The request conflicts with the job's state (HTTP 409), e.g. results of a running job."""


class JobFailed(LandoptError):
    """:meth:`Client.wait` saw the job end in ``failed``. :attr:`job` is its status document."""

    def __init__(self, message, job):
        super().__init__(message)
        self.job = job


class JobCancelled(LandoptError):
    """:meth:`Client.wait` saw the job end in ``dismissed``. :attr:`job` is its status document."""

    def __init__(self, message, job):
        super().__init__(message)
        self.job = job


class WaitTimeout(LandoptError):
    """:meth:`Client.wait` gave up at its timeout. :attr:`job` is the last status document."""

    def __init__(self, message, job):
        super().__init__(message)
        self.job = job


def error_for_status(status, problem, fallback_text=""):
    """Returns the exception (not raised) for an HTTP error status and its problem document."""
    p = problem if isinstance(problem, dict) else {}
    msg = "HTTP %d" % status
    if p.get("title"):
        msg += " " + str(p["title"])
    if p.get("pointer"):
        msg += " at " + str(p["pointer"])
    if p.get("detail"):
        msg += ": " + str(p["detail"])
    elif not p and fallback_text:
        msg += ": " + fallback_text[:300]
    if status in (401, 403):
        cls = AuthError
    elif status in (400, 413, 422):
        cls = InvalidJob
    elif status == 404:
        cls = NotFound
    elif status == 409:
        cls = Conflict
    else:
        cls = LandoptError
    return cls(msg, status, p)
