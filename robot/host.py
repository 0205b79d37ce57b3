"""What the host machine offers the simulation: a display for the window, quiet C output,
and word of the parent process's end (a node started by the agent ends with it).

Kept apart from `sim.py` so that the command line can check for a display (and say why
there is none) without importing PyBullet, whose GUI would end the process instead.
"""
from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import sys
import time


_display_kept = None      # the probe's connection, held for the life of the process


def check_display() -> None:
    """Raise GuiUnavailable unless an X display answers (PyBullet's GUI would exit the process).

    The probe's connection is kept open: an X server resets when its last client leaves
    (xvfb-run's does), and PyBullet connecting during that reset is refused."""
    global _display_kept
    if not os.environ.get("DISPLAY"):
        raise GuiUnavailable("--gui needs a display, and DISPLAY is not set "
                             "(on a machine without one: xvfb-run -a midca ...)")
    if _display_kept is not None:
        return
    lib = ctypes.util.find_library("X11")
    if lib is None:
        raise GuiUnavailable("--gui needs the X11 client library (Debian: apt install libx11-6)")
    x11 = ctypes.CDLL(lib)
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    display = x11.XOpenDisplay(None)
    if not display:
        raise GuiUnavailable(f"--gui: cannot open the display {os.environ['DISPLAY']!r}")
    _display_kept = display


class GuiUnavailable(RuntimeError):
    """No window can be opened here; the message says why."""


@contextlib.contextmanager
def quiet():
    """Silence what C code prints on standard output and error (PyBullet's banner, URDF warnings).

    Python's own exceptions are not affected: they are raised, and reported, afterwards.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    try:
        with open(os.devnull, "w") as null:
            for fd in saved:
                os.dup2(null.fileno(), fd)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)     # C's buffers, still bound for /dev/null
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)


PR_SET_PDEATHSIG = 1            # linux/prctl.h


def ask_signal_at_parent_death(signum: int) -> bool:
    """Linux: have the kernel send `signum` to this process when the thread that started it
    ends (PR_SET_PDEATHSIG; it lasts through exec); whether it could.  False elsewhere."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_PDEATHSIG, ctypes.c_ulong(signum), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def watch_parent(fd: int | None, gone, grace: float = 10.0, every: float = 1.0):
    """Call `gone()` once the process that started this one has ended, however it ended
    (SIGKILL too), and end this process at once if it has not ended `grace` seconds later.

    Two signs, watched by a daemon thread: `fd`, when given, the read end of a pipe whose
    write end only the parent holds (its end of file: the parent is gone, since the kernel
    closes a dead process's descriptors); and this process's parent pid changing (a
    process whose parent ends is handed to another).  With SIGTERM asked for at the
    parent's death as well (ask_signal_at_parent_death), the first of the three wins.
    The thread, started here, is returned."""
    import select
    import threading
    parent = os.getppid()

    def watch():
        while True:
            if fd is not None:
                try:
                    readable, _, _ = select.select([fd], [], [], every)
                except (OSError, ValueError):          # the descriptor is no pipe of ours
                    readable = [fd]
                if readable:
                    break                              # end of file (or a byte): gone
            else:
                time.sleep(every)
            if os.getppid() != parent:
                break
        gone()
        time.sleep(grace)
        print("robot: did not stop within "
              f"{grace:g} s of its parent's end; exiting now", file=sys.stderr, flush=True)
        os._exit(1)

    thread = threading.Thread(target=watch, name="parent-watch", daemon=True)
    thread.start()
    return thread
