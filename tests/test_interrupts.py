"""Ctrl-C and SIGTERM handling in its own process (signal handlers belong to the process, not to the test)."""

from __future__ import annotations

import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent("""
    import signal
    from aeroarm import interrupts

    installed = interrupts.installed(restore=False)
    installed.__enter__()

    class Finalized:
        def __del__(self):  # Python cannot raise the KeyboardInterrupt here: it would print "Exception ignored"
            signal.raise_signal(signal.SIGINT)

    Finalized()
    print("went on")
    try:
        with interrupts.held():
            print("held block ran")
    except KeyboardInterrupt:
        print("raised on entering held")
    interrupts.commit()
    signal.raise_signal(signal.SIGINT)
    signal.raise_signal(signal.SIGTERM)
    print("ignored after commit")
""")


def test_a_signal_lost_in_a_finalizer_is_raised_before_the_output_is_committed() -> None:
    result = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # no "Exception ignored ... KeyboardInterrupt"
    assert result.stdout.split("\n")[:-1] == ["went on", "raised on entering held", "ignored after commit"]


def test_without_install_held_only_ignores_signals_inside_its_block() -> None:
    script = textwrap.dedent("""
        import signal
        from aeroarm import interrupts

        signal.signal(signal.SIGINT, signal.default_int_handler)  # the caller's own (a started-in-background
        # process inherits SIGINT ignored, and Python then keeps it ignored)
        with interrupts.held():
            signal.raise_signal(signal.SIGINT)
            print("held block ran")
        interrupts.commit()  # a library caller keeps its own handlers
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            print("default handler back")
    """)
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split("\n")[:-1] == ["held block ran", "default handler back"]
