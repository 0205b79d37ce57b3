"""midca/logic/stamps.py: a file's digest and a folder's subfolders, kept while unchanged."""
from __future__ import annotations

import hashlib
import os
import shutil
import time

from midca.cycle.meta.monitor import EXPECTATIONS, Expectations
from midca.logic import stamps


def _age(path, seconds: float) -> None:
    """Set a file's times `seconds` in the past (as if it were changed long ago)."""
    then = time.time_ns() - int(seconds * 1e9)
    os.utime(path, ns=(then, then))


def test_a_settled_file_keeps_its_digest_until_its_stamp_changes(tmp_path):
    f = tmp_path / "a.pl"
    f.write_text("p(1).\n")
    _age(f, 60)
    first = stamps.digest(f)
    assert first == hashlib.sha1(b"p(1).\n").hexdigest()
    st = f.stat()
    f.write_text("p(2).\n")                          # same size; its times put back
    os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert stamps.digest(f) == first                 # the stamp vouches: not read again
    f.write_text("p(3).\n")                          # an edit as an editor makes it
    assert stamps.digest(f) == hashlib.sha1(b"p(3).\n").hexdigest()


def test_a_file_changed_just_now_is_read_every_time(tmp_path):
    f = tmp_path / "a.pl"
    f.write_text("p(1).\n")
    stamps.digest(f)
    st = f.stat()
    f.write_text("p(2).\n")                          # within the clock's granularity, say
    os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert stamps.digest(f) == hashlib.sha1(b"p(2).\n").hexdigest()


def test_a_file_gone_is_gone_and_comes_back(tmp_path):
    f = tmp_path / "a.pl"
    f.write_text("p.\n")
    _age(f, 60)
    stamps.digest(f)
    f.unlink()
    assert stamps.digest(f) == "gone"
    f.write_text("q.\n")
    assert stamps.digest(f) == hashlib.sha1(b"q.\n").hexdigest()


def test_subfolders_follow_the_folder(tmp_path):
    (tmp_path / "b").mkdir()
    (tmp_path / "a").mkdir()
    (tmp_path / "file.pl").write_text("")
    assert stamps.subfolders(tmp_path) == ("a", "b")
    (tmp_path / "c").mkdir()
    assert stamps.subfolders(tmp_path) == ("a", "b", "c")
    shutil.rmtree(tmp_path / "a")
    assert stamps.subfolders(tmp_path) == ("b", "c")
    assert stamps.subfolders(tmp_path / "none") == ()


def test_the_agents_of_a_process_share_the_expectations_of_one_file(tmp_path):
    assert Expectations.shared() is Expectations.shared()
    copy = tmp_path / "expect.lp"
    copy.write_text(EXPECTATIONS.read_text())
    mine = Expectations.shared(copy)
    assert mine is not Expectations.shared() and mine.phases == Expectations.shared().phases
    copy.write_text(EXPECTATIONS.read_text() + "\n% edited\n")
    assert Expectations.shared(copy) is not mine     # the file as it is now
    assert Expectations.shared().anomalies(["phase(plan)", "goal_selected"]) == \
        Expectations(EXPECTATIONS).anomalies(["phase(plan)", "goal_selected"])
