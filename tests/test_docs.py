"""Every shell block of docs/*.md runs as written (`tests/docs_blocks.py` says how
blocks are marked): each page's blocks in order, as a reader would copy them, from the
root of a clone in a folder of another name, with the shared data at ../shared/data;
what a page quotes a command printing is checked, and so are the figures a walk promises.
Full studies of many minutes run as dry runs, and a block that cannot run says why."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from docs_blocks import DOCS, FENCE, MARK, MODES, ROOT, SHELL, Block, blocks, commands, console, dry

SHARED = ROOT.parent / "shared"
#: what a clone holds that the pages use (results, .snakemake stay the test's own)
CLONE = ("Snakefile", "workflow", "config", "profiles", "tests", "reports", "docs",
         "pyproject.toml", "README.md", "src")
PAGES = sorted(p.name for p in DOCS.glob("*.md"))


def test_every_block_names_its_language_and_every_mark_its_reason():
    for page in PAGES:
        text = (DOCS / page).read_text()
        for b in blocks(DOCS / page):
            assert b.lang, f"{b.where}: a fence without a language (bash, console, text, ...)"
            assert b.mode in MODES, f"{b.where}: docs-test mode {b.mode!r} is not one of {MODES}"
            if b.mode != "run":
                assert b.lang in SHELL, f"{b.where}: a docs-test mark on a {b.lang} block"
                assert len(b.reason) >= 8, f"{b.where}: docs-test: {b.mode} without a reason"
            if b.mode == "dry-run":
                for c in commands(b.text):
                    assert re.match(r"\s*\S*snakemake\s", c), (
                        f"{b.where}: a dry-run block runs snakemake only, not {c!r}")
        # a mark stands right before a fence, nowhere else
        marks = len(MARK.findall(text))
        assert marks == sum(b.mode != "run" for b in blocks(DOCS / page)), page


def test_no_page_leans_on_the_clones_folder_name_or_a_test_helper():
    for page in PAGES:
        for b in blocks(DOCS / page):
            if b.lang in SHELL:
                assert "../wooedtw" not in b.text, b.where
                assert "tests/own_imu" not in b.text, b.where
                assert "/tmp/" not in b.text, f"{b.where}: a fixed /tmp path"


# ---- the pages say what the project is, and list what it holds ------------------------

#: words of a page that tell the project's history instead of what it does
HISTORY = re.compile(
    r"\bissue\s+\d+|\bnow\b|\bno\s+longer\b|\(was\b|\bused\s+to\s+be\b"
    r"|\b(fourth|fifth|sixth|seventh|eighth|ninth|this|last|that|previous|earlier)"
    r"\s+(session|stop)\b|\b(update|status)\s+\(\d{4}", re.I)
#: pages another branch rewrites; their history lines go with that rewrite
ELSEWHERE = {"bad-input.md"}


def _prose(page: str) -> str:
    """A page without its fenced blocks (what a program prints may say anything)."""
    return FENCE.sub(lambda m: "\n" * m.group(0).count("\n"), (DOCS / page).read_text())


@pytest.mark.parametrize("page", [p for p in PAGES if p not in ELSEWHERE])
def test_a_page_says_what_the_project_does_not_its_history(page):
    text = _prose(page)
    hits = [f"docs/{page}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)!r}"
            for m in HISTORY.finditer(text)]
    assert not hits, "history belongs in CHANGELOG.md:\n" + "\n".join(hits)


def test_the_index_lists_every_page():
    index = (DOCS / "README.md").read_text()
    listed = set(re.findall(r"\]\(([\w-]+\.md)\)", index))
    assert set(PAGES) - {"README.md"} <= listed, sorted(set(PAGES) - listed - {"README.md"})
    assert listed <= set(PAGES), sorted(listed - set(PAGES))


def _module_table() -> dict[str, set[str]]:
    """architecture.md's table: folder (``dtw/``; ``layer 0`` for the package's own
    files) -> the module files its row names."""
    text = (DOCS / "architecture.md").read_text()
    rows = re.findall(r"^\| (`[\w/]+/`|layer 0) \| (.*) \|$", text, flags=re.M)
    return {folder.strip("`") if folder != "layer 0" else "":
            set(re.findall(r"`(\w+\.py)`", cells)) for folder, cells in rows}


def test_the_architecture_table_lists_every_module():
    table = _module_table()
    src = ROOT / "src" / "wooedtw"
    tree: dict[str, set[str]] = {}
    for f in src.rglob("*.py"):
        if f.name in ("__init__.py", "__main__.py") or "__pycache__" in f.parts:
            continue
        folder = f.parent.relative_to(src).as_posix()
        tree.setdefault(f"{folder}/" if folder != "." else "", set()).add(f.name)
    missing = {d: sorted(names - table.get(d, set())) for d, names in tree.items()}
    missing = {d or "layer 0": m for d, m in missing.items() if m}
    stale = {d or "layer 0": sorted(names - tree.get(d, set()) - {"__init__.py"})
             for d, names in table.items()}
    stale = {d: s for d, s in stale.items() if s}
    assert not missing, f"docs/architecture.md's table misses modules: {missing}"
    assert not stale, f"docs/architecture.md's table names modules that are gone: {stale}"


@pytest.fixture
def clone(tmp_path):
    """A clone's root in a folder named otherwise, the shared data beside it."""
    root = tmp_path / "a-clone-of-any-name"
    root.mkdir()
    for name in CLONE:
        (root / name).symlink_to(ROOT / name)
    (root / ".venv").symlink_to(Path(sys.prefix))
    if SHARED.is_dir():
        (tmp_path / "shared").symlink_to(SHARED)
    return root


def _env() -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env.pop("PYTHONPATH", None)
    return env


def _needs_shared(b: Block) -> bool:
    if "../shared/data" in b.text:
        return True
    configs = re.findall(r"config/[\w-]+\.yaml", b.text)
    return b.mode != "dry-run" and any(
        "../shared/data" in (ROOT / c).read_text() for c in configs if (ROOT / c).is_file())


def _normal(text: str) -> str:
    return " ".join(text.split())


def _run(cmd: str, root: Path, timeout: int = 900) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", "-euo", "pipefail", "-c", cmd], cwd=root, env=_env(),
                          capture_output=True, text=True, timeout=timeout)


def run_page(page: str, root: Path, slow: bool = True) -> list[tuple[Block, str]]:
    """Run the page's shell blocks in order in `root`; (block, its output) of each run.
    Without `slow`, only those before the page's first slow block."""
    done = []
    for b in blocks(DOCS / page):
        if b.lang not in SHELL or b.mode == "skip":
            continue
        if b.mode == "slow" and not slow:
            break
        if _needs_shared(b) and not (SHARED / "data").is_dir():
            pytest.skip(f"{b.where} needs the shared data at {SHARED / 'data'}")
        if b.lang == "console":
            out = []
            for cmd, said in console(b.text):
                res = _run(cmd, root)
                got = res.stdout + res.stderr
                fails = said.lstrip().startswith("error:")
                assert (res.returncode != 0) == fails, (
                    f"{b.where}: `{cmd}` exit {res.returncode}\n{got[-3000:]}")
                for part in re.split(r"^.*\.\.\..*$", said, flags=re.M):  # '...': any
                    assert _normal(part) in _normal(got), (
                        f"{b.where}: `{cmd}` does not print what the page says:\n"
                        f"{part}\n--- it printed:\n{got[-3000:]}")
                out.append(got)
            done.append((b, "\n".join(out)))
            continue
        text = "\n".join(dry(c) for c in commands(b.text)) if b.mode == "dry-run" else b.text
        res = _run(text, root)
        assert res.returncode == 0, (
            f"{b.where} ({b.mode}) failed, exit {res.returncode}:\n{res.stdout[-2000:]}\n"
            f"{res.stderr[-3000:]}")
        done.append((b, res.stdout + res.stderr))
    return done


# ---- what the walks promise, checked on what they made -------------------------------

def _own_imu_monitor(root: Path):
    monitor = [json.loads(x) for x in (root / "my-imu" / "p1_s2-monitor.jsonl")
               .read_text().splitlines()]
    events = [x for x in monitor if x.get("event") == "repetition"]
    labels = pd.read_csv(root / "my-imu" / "labels" / "p1_s2.csv")
    assert abs(len(events) - len(labels)) <= 2  # the session starts mid-exercise
    assert {e["action"] for e in events} == set(labels.label)


def _own_recordings(root: Path, done):
    _own_imu_monitor(root)
    results = root / "results"
    summary = pd.read_csv(results / "my-imu" / "summary.csv")
    own = summary[summary.protocol == "own templates"]
    assert len(own) == 2  # each subject's first session, tested on its second
    assert (own.found_pct >= 90).all() and (own.false_alarms_per_session <= 1).all()
    assert (results / "my-imu" / "figures" / "timeline.png").is_file()
    # the CMU sessions: every repetition of each exercise found, at most one false
    # alarm per session, with templates from either session
    reps = pd.read_csv(root / "cmu-reps.csv", keep_default_na=False)
    assert reps.groupby("label").size().to_dict() == {"JumpJack": 6, "KneeRaise": 14,
                                                      "Squat": 4}
    actions = pd.read_csv(results / "cmu-mocap" / "actions.csv")
    own = actions[actions.protocol == "own templates"]
    assert set(own.templates_from.astype(str)) == {"13_29", "13_30"}
    assert (own.found_pct >= 90).all(), own
    summary = pd.read_csv(results / "cmu-mocap" / "summary.csv")
    own = summary[summary.protocol == "own templates"]
    assert (own.false_alarms_per_session <= 1).all(), own


def _live(root: Path, done):
    lines = [json.loads(x) for x in (root / "s02-monitor.jsonl").read_text().splitlines()]
    truth = pd.read_csv(root / "s02" / "repetitions.csv")
    events = [x for x in lines if x.get("event") == "repetition"]
    # the page: 21 events for the session's 20 repetitions and one false alarm
    assert (len(truth), len(events)) == (20, 21)


def _camera_pose(root: Path, done):
    counts = {x["recording"]: x for x in map(json.loads, (root / "counts.jsonl")
                                             .read_text().splitlines())
              if x.get("event") == "counts"}
    assert len(counts) == 102
    assert counts["train1615"]["action"] == "jump_jack"
    assert counts["train1615"]["count"] == 10


#: per page, what its walk promises (checked once all of its blocks ran)
CHECKS = {"own-recordings.md": _own_recordings, "live.md": _live,
          "camera-pose.md": _camera_pose}
#: per page, what the blocks before its first slow block promise
FAST_CHECKS = {"own-recordings.md": lambda root, done: _own_imu_monitor(root)}


def _shell(page: str) -> list[Block]:
    return [b for b in blocks(DOCS / page) if b.lang in SHELL and b.mode != "skip"]


#: pages whose blocks run in the fast suite up to their first slow block
FAST = [p for p in PAGES if _shell(p) and _shell(p)[0].mode != "slow"]
#: pages with a slow block: all of their blocks run in the slow tests
SLOW = [p for p in PAGES if any(b.mode == "slow" for b in _shell(p))]


@pytest.mark.parametrize("page", FAST)
def test_the_shell_blocks_of_a_page_run_as_written(page, clone):
    """The fast suite: every page, as far as its first slow block."""
    done = run_page(page, clone, slow=False)
    check = FAST_CHECKS.get(page) if page in SLOW else CHECKS.get(page)
    if check:
        check(clone, done)


@pytest.mark.slow
@pytest.mark.parametrize("page", SLOW)
def test_the_shell_blocks_of_a_long_page_run_as_written(page, clone):
    """Long pages end to end, with what their walks promise checked."""
    done = run_page(page, clone)
    if page in CHECKS:
        CHECKS[page](clone, done)
