"""The file helpers (ringbuckle.files), the run status enum and the one progress bar."""

import io as _io
import json
import os

import pytest

from ringbuckle import files, io
from ringbuckle.progress import ProgressBar


def test_atomic_path_renames_on_success_and_removes_on_error(tmp_path):
    out = tmp_path / "movie.mp4"
    with files.atomic_path(out) as tmp:
        assert tmp.endswith(".tmp.mp4") and os.path.dirname(tmp) == str(tmp_path)   # ffmpeg picks by suffix
        with open(tmp, "w") as fh:
            fh.write("frames")
        assert not out.exists()                     # nothing under the final name before the end
    assert out.read_text() == "frames"
    assert oct(out.stat().st_mode & 0o777) == oct(0o666 & ~_umask())
    with pytest.raises(RuntimeError):
        with files.atomic_path(out) as tmp:
            with open(tmp, "w") as fh:
                fh.write("half")
            raise RuntimeError("killed")
    assert out.read_text() == "frames" and sorted(p.name for p in tmp_path.iterdir()) == ["movie.mp4"]
    # a temporary left behind (SIGKILL) is one output_lock removes
    with files.atomic_path(out) as tmp:
        assert list(files._temporaries(out)) == [type(out)(tmp)]


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_atomic_path_in_a_missing_directory_is_one_line(tmp_path):
    with pytest.raises(files.OutputError, match="cannot write .*movie.gif"):
        with files.atomic_path(tmp_path / "no" / "movie.gif"):
            pass


def test_table_text_skips_the_stamp(tmp_path):
    p = tmp_path / "verification.csv"
    p.write_text("# ringbuckle 1.0 abc: rule verify_solver\n# second\ncheck,measured\na,1\n")
    assert files.table_text(p) == "check,measured\na,1\n"
    assert io.table_text is files.table_text      # re-exported: io.X keeps working


def test_run_status_is_its_own_string():
    # the enum is a str: run files, JSON and tables hold the bytes they held before it existed
    assert io.RunStatus.CONTACT == "contact" and f"{io.RunStatus.FAILED}" == "failed"
    assert json.dumps({"status": io.RunStatus.INTERRUPTED}) == '{"status": "interrupted"}'
    assert {"completed": 0}[io.RunStatus.COMPLETED] == 0
    assert set(io.STATUSES) == {"completed", "contact", "failed", "interrupted"}


class _Log(_io.StringIO):
    def isatty(self):
        return False


class _Terminal(_io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_writes_whole_lines_to_a_log():
    log = _Log()
    bar = ProgressBar(4, stream=log)
    bar.interval = 0.0                          # every update is due
    for k in range(1, 5):
        bar.update(k, f"t={k / 10:g}")
    bar.close()
    lines = log.getvalue().split("\n")
    assert lines[-1] == "" and len(lines) == 5 and "\r" not in log.getvalue()   # one line per update
    assert lines[1].startswith("[" + "#" * 15 + " " * 15 + "]  50.0%  t=0.2  ")
    assert lines[3].startswith("[" + "#" * 30 + "] 100.0%  t=0.4  ")


def test_progress_bar_on_a_terminal_redraws_and_honours_delay_and_terminal_only():
    term = _Terminal()
    bar = ProgressBar(2, stream=term)
    bar.update(1, "1/2 frames")                 # the first update is always due
    bar.update(2, "2/2 frames")                 # the last is drawn whatever the interval
    bar.close()
    assert term.getvalue().count("\r") == 2 and term.getvalue().endswith("\n")
    quiet = _Log()
    ProgressBar(2, stream=quiet, terminal_only=True).update(2)        # an animation's bar, not a log line
    late = ProgressBar(2, stream=quiet, delay=3600.0)
    late.update(2)                              # a short run shows nothing
    ProgressBar(2, stream=quiet, enabled=False).update(2)
    assert quiet.getvalue() == ""
