"""`wooedtw ingest` writes only into a new or empty folder or one of its own kind; a
folder holding other data is refused in one line, or replaced with --force, said in one
line."""

from pathlib import Path

import pytest

from wooedtw.cli import main as cli
from wooedtw.data.files import folder_holds


def _table(folder: Path) -> Path:
    """A quaternion table of two recordings, two segments each."""
    rows = ["recording,subject,frame,joint,w,x,y,z,segment"]
    for rec, subject in (("r1", "s1"), ("r2", "s2")):
        for frame in range(6):
            for joint in ("hip", "knee"):
                rows.append(f"{rec},{subject},{frame},{joint},1,0,0,0,"
                            f"{'down' if frame < 3 else 'up'}")
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "t.csv").write_text("\n".join(rows) + "\n")
    return folder / "t.csv"


def _ingest(tmp_path, out: Path, *extra: str) -> int:
    return cli(["ingest", "--format", "table", str(_table(tmp_path / "src")), str(out),
                "--frame-rate", "30", "--segments", "down", "up", *extra])


def test_a_new_folder_and_one_of_its_own_kind_are_written(tmp_path, capsys):
    out = tmp_path / "ds"
    assert _ingest(tmp_path, out) == 0
    assert folder_holds(out) == "a data set"
    capsys.readouterr()
    assert _ingest(tmp_path, out) == 0  # the same kind: replaced, as a rerun expects
    assert "replacing" not in capsys.readouterr().err


@pytest.mark.parametrize("make, held", [
    (lambda d: (d / "raw.txt").write_text("mine"), "other files (1, e.g. raw.txt)"),
    (lambda d: (d / "executions.csv").write_text("execution\n"), "executions and sessions"),
])
def test_a_folder_of_other_data_is_refused_in_one_line(tmp_path, capsys, make, held):
    out = tmp_path / "out"
    out.mkdir()
    make(out)
    before = sorted(p.name for p in out.iterdir())
    assert _ingest(tmp_path, out) == 2
    err = capsys.readouterr().err
    assert err == (f"error: {out}: holds {held}, not a data set; name a new or empty "
                   "folder, or replace what it holds with --force\n")
    assert sorted(p.name for p in out.iterdir()) == before


def test_force_says_what_it_replaces(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "raw.txt").write_text("mine")
    assert _ingest(tmp_path, out, "--force") == 0
    err = capsys.readouterr().err.splitlines()
    assert f"replacing {out}: other files (1, e.g. raw.txt), with a data set (--force)" in err
    assert not (out / "raw.txt").exists() and folder_holds(out) == "a data set"


def test_what_a_folder_holds_is_named_by_its_marker(tmp_path):
    from wooedtw.data.files import replaceable

    assert folder_holds(tmp_path / "none") == ""
    (tmp_path / "ex" / "dataset").mkdir(parents=True)
    (tmp_path / "ex" / "dataset" / "dataset.json").write_text("{}")
    assert folder_holds(tmp_path / "ex") == "an exercise's data set, templates and sessions"
    assert replaceable(tmp_path / "ex", "exercise") is False  # its own kind: rewritten
    said = []
    assert replaceable(tmp_path / "ex", "annotated", force=True, say=said.append) is True
    assert said == [f"replacing {tmp_path / 'ex'}: an exercise's data set, templates and "
                    "sessions, with executions and sessions (--force)"]
