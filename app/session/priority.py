"""Scheduling priority of the engine process: real-time where the OS allows it.

The 1 kHz loop shares two cores with the UI and a browser that renders in
software. Asked for in this order, the first that the OS grants is kept:

1. `SCHED_FIFO` at priority `FIFO_PRIORITY` (root, or an rtprio limit in
   /etc/security/limits.conf): the loop pre-empts every normal process;
2. `nice NICE` (root or CAP_SYS_NICE, or a raised nice limit): ahead of normal
   processes, but still time-shared;
3. nothing: the loop runs at the user's normal priority.

Only the calling thread changes (Linux applies the policy per thread), so call
it from the thread that ticks. Threads it starts afterwards inherit it.
"""

from __future__ import annotations

import contextlib
import os

FIFO_PRIORITY = 10     # of 1..99: below the kernel's threaded interrupt handlers (50), so the
                       # serial and network interrupts the loop waits on still run first
NICE = -10


def raise_priority() -> str:
    """Real-time, else nice, else nothing, for the calling thread; returns what is in force."""
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(FIFO_PRIORITY))
    except (OSError, AttributeError):   # PermissionError without rtprio; no such call on macOS
        with contextlib.suppress(OSError):
            os.nice(NICE)
    return scheduling_policy()


def scheduling_policy(pid: int = 0) -> str:
    """What the kernel runs `pid` (0: the calling thread) at: "SCHED_FIFO 10", "nice -10",
    or "normal"."""
    try:
        policy = os.sched_getscheduler(pid)
        realtime = {os.SCHED_FIFO: "SCHED_FIFO", os.SCHED_RR: "SCHED_RR"}
    except AttributeError:   # macOS: only nice exists
        policy, realtime = None, {}
    if policy in realtime:
        return f"{realtime[policy]} {os.sched_getparam(pid).sched_priority}"
    nice = os.getpriority(os.PRIO_PROCESS, pid)
    return f"nice {nice}" if nice else "normal"
