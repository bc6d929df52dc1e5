"""The record of what made a results folder, and the run's check against the lock."""

import json
import os
import shutil
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

from wooedtw.study import kernels, provenance

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements" / "lock.txt"


def test_record_names_commit_versions_cpu_and_kernels(tmp_path):
    path = provenance.write(tmp_path / provenance.RECORD, ROOT, LOCK, {"part": "squat"})
    doc = json.loads(path.read_text())
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    assert doc["git"]["commit"] == (head or "unknown")
    assert doc["git"]["dirty"] in (True, False) if head else doc["git"]["dirty"] == "unknown"
    assert doc["packages"]["numpy"] == metadata.version("numpy")
    assert set(doc["packages"]) == set(provenance.TABLE_PACKAGES)
    assert doc["python"]["version"] == ".".join(map(str, sys.version_info[:3]))
    assert doc["cpu"]["model"] and doc["platform"]["machine"]
    # the kernels: numpy's dispatch targets in use are among those it was built with
    assert set(doc["numpy"]["dispatch_in_use"]) <= set(doc["numpy"]["dispatch"])
    assert doc["numpy"]["pinned"] == kernels.numpy_pinned()
    assert doc["numpy"]["NPY_DISABLE_CPU_FEATURES"] == os.environ.get(kernels.ENV)
    assert set(doc["cpu"]) == {"model", "clock_mhz", "max_clock_mhz", "count"}
    if Path("/proc/cpuinfo").is_file() and "cpu MHz" in Path("/proc/cpuinfo").read_text():
        assert doc["cpu"]["clock_mhz"] > 0
    assert any(lib.get("user_api") == "blas" for lib in doc["blas"])
    assert doc["numba"]["target_cpu"] == (os.environ.get("NUMBA_CPU_NAME")
                                          or doc["numba"]["host_cpu"])
    assert doc["environment"]["OPENBLAS_CORETYPE"] == os.environ.get("OPENBLAS_CORETYPE")
    assert doc["part"] == "squat" and "differences" in doc["lock"]


def test_outside_git_the_commit_is_unknown(tmp_path):
    assert provenance.git_state(tmp_path) == {"commit": "unknown", "dirty": "unknown"}


def test_a_lock_that_differs_is_said_in_one_line(tmp_path):
    lock = tmp_path / "lock.txt"
    numpy = metadata.version("numpy")
    lock.write_text(f"# made by hand\nnumpy==0.0.1\ncma=={metadata.version('cma')}\n"
                    "scikit_learn==0.0.2\n")
    line = provenance.lock_warning(lock)
    assert line == (f"warning: numpy {numpy} installed, the lock says 0.0.1; scikit-learn "
                    f"{metadata.version('scikit-learn')} installed, the lock says 0.0.2 "
                    f"({lock}); tables may differ")
    assert provenance.lock_warning(LOCK.parent / "absent.txt") is None


def test_the_installed_versions_agree_with_the_lock():
    # the venv made by the README's Quick start has exactly the lock's versions
    assert provenance.lock_differences(LOCK) == []


def test_a_pin_that_is_not_exact_is_refused(tmp_path):
    lock = tmp_path / "lock.txt"
    lock.write_text("numpy>=2\n")
    with pytest.raises(ValueError, match=r"lock.txt: line 1 is not an exact pin"):
        provenance.read_lock(lock)


def test_the_workflow_warns_once_before_it_starts(tmp_path):
    # a copy of the workflow whose lock pins another numpy: the dry run says so, once
    for name in ("Snakefile", "workflow", "config", "profiles", "requirements"):
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copyfile)(src, tmp_path / name)
    lock = tmp_path / "requirements" / "lock.txt"
    lock.write_text(lock.read_text().replace(f"numpy=={metadata.version('numpy')}",
                                             "numpy==0.0.1"))
    env = {k: v for k, v in os.environ.items() if k != "WOOEDTW_LOCK_CHECKED"}
    res = subprocess.run([str(Path(sys.executable).parent / "snakemake"), "-n", "--cores",
                          "1", "--configfile", "config/tiny.yaml"], cwd=tmp_path, env=env,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-2000:]
    said = [line for line in res.stderr.splitlines() if line.startswith("warning: numpy")]
    assert said == [f"warning: numpy {metadata.version('numpy')} installed, the lock says "
                    f"0.0.1 ({lock}); tables may differ"]
    assert "provenance" in res.stdout


def test_a_pinned_run_says_so(monkeypatch):
    # the workflow's jobs run under pinned_environment(): the record names it
    monkeypatch.setenv(kernels.ENV, kernels.pinned_environment({}).get(kernels.ENV, ""))
    doc = provenance.record()
    assert doc["numpy"]["pinned"] is True
    assert doc["numpy"]["NPY_DISABLE_CPU_FEATURES"] == os.environ[kernels.ENV]
