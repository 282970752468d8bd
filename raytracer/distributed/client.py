"""Connecting to a scheduler."""
from __future__ import annotations

import re
from contextlib import contextmanager

from raytracer.errors import RtError

_ADDRESS = re.compile(r"^([a-z]+://)?(\[[0-9a-fA-F:]+\]|[^:/\s]+):\d+$")


def check_address(address) -> None:
    """Refuse a malformed address before anything is imported or rendered."""
    if not _ADDRESS.match(str(address)):
        raise RtError(f"--scheduler: an address like tcp://host:8786 expected, got '{address}'")


@contextmanager
def connected(scheduler):
    """A distributed.Client for an address ('tcp://host:8786', closed afterwards) or the
    Client given (left open)."""
    from distributed import Client  # deferred: Dask is optional, and 0.7 s to import
    if isinstance(scheduler, Client):
        yield scheduler
        return
    check_address(scheduler)
    try:
        client = Client(str(scheduler), timeout="10s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as e:
        raise RtError(f"--scheduler: cannot reach a Dask scheduler at '{scheduler}' ({e})") from None
    try:
        yield client
    finally:
        client.close()


def worker_count(client) -> int:
    return max(1, len(client.scheduler_info(n_workers=-1).get("workers", {})))
