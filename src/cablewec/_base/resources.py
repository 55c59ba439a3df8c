"""What this machine lets a run use: memory, checked before long work starts.

A grid of 10^9 poses written to a file needs about 250 GB; started anyway it is killed by the
kernel's out-of-memory killer, or crashes (a failed allocation in compiled code) under an
address-space limit. :func:`check_memory` refuses such a run before it starts, with the reason
and the limit.
"""

from __future__ import annotations

import os

from cablewec._base.errors import CablewecError

#: Poses per chunk of a map (progress, checkpoints, interruption and streaming act per chunk).
MAP_CHUNK = 16384
#: Share of the available memory a run may plan to use.
MEMORY_SHARE = 0.8


def _meminfo_available() -> int | None:
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def _address_space_left() -> int | None:
    """The soft address-space (or data) limit less what this process has mapped, if limited."""
    try:
        import resource
    except ImportError:  # pragma: no cover - Windows
        return None
    lim = None
    for which in (resource.RLIMIT_AS, getattr(resource, "RLIMIT_DATA", None)):
        if which is None:
            continue
        soft, _ = resource.getrlimit(which)
        if soft != resource.RLIM_INFINITY:
            lim = soft if lim is None else min(lim, soft)
    if lim is None:
        return None
    used = 0
    try:
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith("VmSize:"):
                    used = int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return max(0, lim - used)


def available_memory() -> int | None:
    """Bytes a run may still allocate (physical memory available, and any address-space
    limit), or None where the system does not say."""
    known = [v for v in (_meminfo_available(), _address_space_left()) if v is not None]
    return min(known) if known else None


def check_memory(needed: float, what: str, *, field: str | None = None,
                 hint: str = "") -> None:
    """Refuse a run that needs more than ``MEMORY_SHARE`` of :func:`available_memory`.

    Raises
    ------
    CablewecError
        ``what`` needs about N GB, more than the M GB this machine has available (+ ``hint``).
    """
    have = available_memory()
    if have is None or needed <= MEMORY_SHARE * have:
        return
    raise CablewecError(f"{what} needs about {needed / 2**30:.3g} GiB of memory, more than the "
                        f"{MEMORY_SHARE * have / 2**30:.3g} GiB this machine has available"
                        f"{'; ' + hint if hint else ''}", field=field)
