"""The fork server of the local sweep workers, started early (light: imports no Drake).

A local sweep's workers are forked from Python's ``forkserver``, which imports
:data:`PRELOAD` once (about 0.5 s here) before it forks the first worker
(:func:`diagrams.ablation.local_executor`). :func:`start_fork_server` starts that server
now, in the background, so that its imports run while the caller does its own (a script
that then imports the simulation itself spends the same 0.5 s side by side, on the other
core): ``scripts/ablate.py`` and ``scripts/bench_ablation.py`` call it first thing. Without
it the first pool starts the server and waits for its imports.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import signal
import threading

#: What a local pool's fork server imports once, before it forks the workers: the
#: parent's main module (as Python's forkserver does by default), the sweep runner and
#: the simulation with its Drake bindings (about 0.5 s a process otherwise). Python 3.11's
#: fork server never imports ``__main__`` (CPython gh-126631, fixed in 3.13.8): each
#: worker imports the main module itself, with the parent's sys.path and argv, as a
#: spawned worker does.
PRELOAD = ["__main__", "diagrams.ablation", "diagrams.simulation"]


def start_fork_server() -> bool:
    """Start this process's fork server now (its imports run in the background); False
    where the platform has none (Windows: the workers are spawned).

    The server starts inside :func:`signals_held`, as the pools' processes do, and so
    inherits SIGINT blocked: a Ctrl-C to the process group during its imports stops this
    process (one line, exit 130) but not the server, which is ignoring SIGINT by the time
    the blocked signal could land; it exits when this process does.
    """
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return False
    from multiprocessing import forkserver, resource_tracker

    multiprocessing.get_context("forkserver").set_forkserver_preload(PRELOAD)
    # The resource tracker first: starting it unblocks SIGINT (multiprocessing blocks and
    # then unblocks it around the tracker's start), which would let the server start
    # without it blocked.
    resource_tracker.ensure_running()
    with signals_held():
        forkserver.ensure_running()
    return True


@contextlib.contextmanager
def signals_held():
    """Ctrl-C and SIGTERM held back inside, where a pool starts its processes, and taken on
    the way out: this process is never interrupted with a worker half started. (The first
    start of a fork server waits for its imports, 0.5 s or more: a Ctrl-C ignored there was
    lost, and a SIGTERM there left a worker forked after this process had exited.) SIGINT
    is blocked too, so the processes started here (spawned workers, or the fork server and
    so its forks) inherit it blocked: a Ctrl-C to the process group does not reach them
    before they ignore it (see :func:`diagrams.ablation._init_worker`)."""
    caught: list[int] = []
    handlers = {}
    if threading.current_thread() is threading.main_thread():
        handlers = {s: h for s in (signal.SIGINT, signal.SIGTERM)
                    if (h := signal.getsignal(s)) is not None}
        for s in handlers:
            signal.signal(s, lambda signum, frame: caught.append(signum))
    blocks = hasattr(signal, "pthread_sigmask")  # not on Windows
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}) if blocks else None
    try:
        yield
    finally:
        try:
            for s, handler in handlers.items():
                signal.signal(s, handler)
        finally:
            if blocks:
                signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a pending Ctrl-C lands here
        for s in dict.fromkeys(caught):
            signal.raise_signal(s)
