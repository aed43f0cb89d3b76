"""Ctrl-C (SIGINT) and SIGTERM for the command line, so that an interrupt at any moment gives one line, a true
exit code and either the complete output or none of it.

Signals belong to the process, so this module holds the process's signal state: :func:`installed` (around a
CLI command) routes SIGINT to ``KeyboardInterrupt`` and SIGTERM to :class:`Terminated`. Python cannot raise an
exception inside a finalizer or a weakref callback (it prints "Exception ignored" and carries on); such a signal
is kept, silently, and raised by the next :func:`held` instead, so that the interrupted work still never lands.
Once :func:`commit` is called (the output is in place) later signals are ignored: what is left is printing and
exiting.
Outside :func:`installed` (aeroarm used as a library), :func:`held` only ignores the signals inside its block."""

from __future__ import annotations

import signal
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType


class Terminated(BaseException):
    """SIGTERM (``kill``, ``timeout``, a batch scheduler), raised where the program is so that cleanup runs; like
    ``KeyboardInterrupt`` not an ``Exception``, so that no ``except Exception`` takes it for an error."""


SIGNALS = (signal.SIGINT, signal.SIGTERM)
_state: dict[str, object] = {"installed": False, "kept": None, "committed": False}


def _exception(signum: int) -> BaseException:
    return KeyboardInterrupt() if signum == signal.SIGINT else Terminated()


def _on_signal(signum: int, frame: FrameType | None) -> None:
    if _state["committed"]:
        return
    _state["kept"] = signum  # cleared only by installed(): once interrupted, the work may not complete
    raise _exception(signum)


def _unraisable(hook_args: "sys.UnraisableHookArgs") -> None:
    if isinstance(hook_args.exc_value, (KeyboardInterrupt, Terminated)):
        return  # kept by _on_signal, raised by the next held()
    sys.__unraisablehook__(hook_args)


@contextmanager
def installed(restore: bool = True) -> Iterator[None]:
    """SIGINT and SIGTERM routed to exceptions for this process (main thread) inside the block, with no signal
    kept yet. With ``restore``, the caller's handlers and unraisable hook are back on leaving it (a program that
    calls the CLI in-process keeps its own: a test suite stays stoppable by ``timeout``); without, a committed
    output keeps the signals ignored until the process exits."""
    previous = {sig: signal.getsignal(sig) for sig in SIGNALS}
    previous_hook = sys.unraisablehook
    _state.update(installed=True, kept=None, committed=False)
    for sig in SIGNALS:
        signal.signal(sig, _on_signal)
    sys.unraisablehook = _unraisable
    try:
        yield
    finally:
        if restore:
            for sig, handler in previous.items():
                signal.signal(sig, signal.SIG_DFL if handler is None else handler)
            sys.unraisablehook = previous_hook
            _state.update(installed=False, kept=None, committed=False)


def received() -> int | None:
    """The signal (SIGINT or SIGTERM) that interrupted the work since :func:`installed` began, if any: library code may turn
    the exception it raised into another one (matplotlib's C++ code does), so the CLI asks here."""
    return None if _state["kept"] is None else int(_state["kept"])


@contextmanager
def held() -> Iterator[None]:
    """SIGINT and SIGTERM ignored inside the block, so that the work in it completes (main thread; elsewhere a
    no-op). A signal that arrived before and could not be raised is raised on entry, before the block runs."""
    try:
        previous = {sig: signal.signal(sig, signal.SIG_IGN) for sig in SIGNALS}
    except ValueError:  # not the main thread: signals are not ours to handle
        yield
        return
    try:
        if received() is not None and not _state["committed"]:
            raise _exception(received())
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def commit() -> None:
    """The output is in place: from now on SIGINT and SIGTERM are ignored inside :func:`installed` (and, when it
    does not restore, through interpreter shutdown, which resets Python-level handlers to the default);
    otherwise nothing changes."""
    _state["committed"] = True
    if _state["installed"]:
        try:
            for sig in SIGNALS:
                signal.signal(sig, signal.SIG_IGN)
        except ValueError:  # not the main thread: the handler ignores them instead
            pass


def check() -> None:
    """Raise a signal that arrived while a finalizer ran (Python cannot raise it there; it is kept), so that long
    work stops at its next step rather than at its end."""
    with held():
        pass


@contextmanager
def deferred() -> Iterator[None]:
    """SIGINT and SIGTERM that arrive inside the block are raised again right after it, to the handlers of
    before (a step that must not be cut in half, such as writing a row); in another thread than the main one
    (where signals cannot be handled) nothing changes."""
    caught: list[int] = []
    try:
        previous = {sig: signal.signal(sig, lambda signum, _: caught.append(signum)) for sig in SIGNALS}
    except ValueError:
        yield
        return
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        for sig in dict.fromkeys(caught):
            signal.raise_signal(sig)
