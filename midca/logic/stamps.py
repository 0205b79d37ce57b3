"""What a file holds, or a folder lists, without reading it again while it has not changed.

An experiment's worker loads the same domain for every run, and each load asks what its
files hold (to know its answers and its kept module still apply) and which domains ship
with midca: reading and hashing every file again, and listing the folders, was a third of
setting up a run.  Here a file's digest is kept with its size, modification time and inode,
and a folder's listing with its modification time; either is taken again when those
change.  A stamp only vouches for what was read well after the file was last changed: a
file changed again within the clock's granularity of that could keep its stamp (the
"racy" case), so until its time is older than `SETTLED_NS` at the reading, it is read
every time.
"""
from __future__ import annotations

import hashlib
import os
import time
from pathlib import Path

SETTLED_NS = 2_000_000_000     # a file changed this long before it was read keeps its stamp

_DIGESTS: dict[str, tuple[tuple, str]] = {}
_LISTINGS: dict[str, tuple[tuple, tuple[str, ...]]] = {}


def _stamp(st: os.stat_result) -> tuple:
    return st.st_size, st.st_mtime_ns, st.st_ino, st.st_dev


def _settled(st: os.stat_result, read_at: int) -> bool:
    return st.st_mtime_ns < read_at - SETTLED_NS


def digest(path: str | os.PathLike) -> str:
    """The SHA-1 of a file's bytes ("gone" for a file that cannot be read)."""
    return _kept(_DIGESTS, os.fspath(path), lambda key: hashlib.sha1(Path(key).read_bytes()).hexdigest(),
                 "gone")


def subfolders(folder: str | os.PathLike) -> tuple[str, ...]:
    """The names of a folder's subfolders, sorted (none if it is no folder)."""
    return _kept(_LISTINGS, os.fspath(folder),
                 lambda key: tuple(sorted(e.name for e in os.scandir(key) if e.is_dir())), ())


def _kept(cache: dict, key: str, read, missing):
    """read(key), or what it gave before while key's stamp is the same and was settled
    then; `missing` for what cannot be stat'ed or read."""
    try:
        st = os.stat(key)
    except OSError:
        cache.pop(key, None)
        return missing
    kept = cache.get(key)
    if kept is not None and kept[0] == _stamp(st):
        return kept[1]
    read_at = time.time_ns()
    try:
        value = read(key)
    except OSError:
        return missing
    if _settled(st, read_at):
        cache[key] = (_stamp(st), value)
    else:
        cache.pop(key, None)
    return value
