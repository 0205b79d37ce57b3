"""What the host machine offers the simulation: a display for the window, quiet C output.

Kept apart from `sim.py` so that the command line can check for a display (and say why
there is none) without importing PyBullet, whose GUI would end the process instead.
"""
from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import sys


def check_display() -> None:
    """Raise GuiUnavailable unless an X display answers (PyBullet's GUI would exit the process)."""
    if not os.environ.get("DISPLAY"):
        raise GuiUnavailable("--gui needs a display, and DISPLAY is not set "
                             "(on a machine without one: xvfb-run -a midca ...)")
    lib = ctypes.util.find_library("X11")
    if lib is None:
        raise GuiUnavailable("--gui needs the X11 client library (Debian: apt install libx11-6)")
    x11 = ctypes.CDLL(lib)
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    display = x11.XOpenDisplay(None)
    if not display:
        raise GuiUnavailable(f"--gui: cannot open the display {os.environ['DISPLAY']!r}")
    x11.XCloseDisplay(display)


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
