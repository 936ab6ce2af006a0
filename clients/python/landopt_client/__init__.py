"""landopt_client: a standard-library Python client of landoptd, the landopt job service.

landopt predicts the neuromuscular control patterns that minimise ACL forces when a skier lands
a jump (Heinrich, van den Bogert, Csapo & Nachbauer 2020). landoptd runs the optimisations as
jobs; this package submits them, follows their progress and fetches the results::

    from landopt_client import Client
    c = Client("http://127.0.0.1:8080", token=None)
    job = c.submit_reference()                   # baseline + ACL-minimised (the paper's study)
    c.wait(job["jobID"], progress=lambda s: print(s["status"], s.get("progress")))
    result = c.results(job["jobID"])             # dict; numpy arrays when numpy is installed
    for name, run in runs_of(result):
        print(name, run["summary"]["peak_acl_bw"])

Needs only Python 3.8+ (Debian's python3); numpy and matplotlib are used when present.
"""

from .client import DEFAULT_URL, FINAL_STATES, Client, Event, runs_of
from .errors import (
    AuthError,
    Conflict,
    InvalidJob,
    JobCancelled,
    JobFailed,
    LandoptError,
    NotFound,
    Unreachable,
    WaitTimeout,
)

__version__ = "0.1.0"
__all__ = [
    "Client",
    "Event",
    "runs_of",
    "DEFAULT_URL",
    "FINAL_STATES",
    "LandoptError",
    "Unreachable",
    "AuthError",
    "InvalidJob",
    "NotFound",
    "Conflict",
    "JobFailed",
    "JobCancelled",
    "WaitTimeout",
]
