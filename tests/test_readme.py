"""Every code block of the README runs as written: the Python blocks in order in one
namespace, the shell blocks' workflow commands as dry runs (the full runs take minutes;
the test line of Quick start is what CI runs, and the tiny run is tested in
test_workflow.py)."""

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
BLOCKS = re.findall(r"^```(\w*)\n(.*?)^```", README, flags=re.M | re.S)


def test_readme_is_a_front_door():
    assert len(README.splitlines()) <= 200
    assert [lang for lang, _ in BLOCKS].count("python") >= 2


def test_python_blocks_run_as_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__readme__"}
    for lang, code in BLOCKS:
        if lang == "python":
            exec(compile(code, "README.md", "exec"), namespace)
    out = capsys.readouterr().out
    # the monitor found s01's repetitions and printed them beside the truth
    events = [line for line in out.splitlines() if line.startswith("repetition")]
    truth = eval(out.split("truth", 1)[1])
    assert len(events) == len(truth) >= 3


def shell_commands():
    for lang, code in BLOCKS:
        if lang:
            continue
        for line in code.splitlines():
            line = line.split("#", 1)[0].strip()
            for part in line.split("&&"):
                words = shlex.split(part)
                if words and words[0].endswith("snakemake"):
                    yield words


@pytest.mark.parametrize("words", list(shell_commands()), ids=" ".join)
def test_workflow_commands_are_valid_dry_runs(words, tmp_path):
    args = [a for a in words[1:] if not a.startswith("--cores")]
    args = [a for a in args if not a.isdigit()]
    if "--report" in args or "publish" in args:
        pytest.skip("needs a finished run (the tiny run's report is built in CI)")
    cmd = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "Snakefile"),
           "--directory", str(tmp_path), "-n", "--cores", "1", *args]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert res.returncode == 0, res.stderr[-2000:]
