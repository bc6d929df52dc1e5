"""What made a results folder: the record ``provenance.json`` beside its tables, and the
check of the installed versions against the lock (``requirements/lock.txt``).

The record names the project's commit (and whether the work tree had changes), the
versions of the packages whose arithmetic enters a table, Python, the platform, the CPU
(model and clock), and the kernels chosen on it: numpy's SIMD targets and whether they
were pinned to its baseline (`kernels`, with the NPY_DISABLE_CPU_FEATURES it ran under),
the BLAS library and its kernel, numba's target CPU, with the environment variables that
steer them. It is read, never steered:
nothing here sets a variable or picks a kernel. It is not a table: `wooedtw verify` and
byte-for-byte comparisons of results skip it by its name (`RECORD`).

Third-party packages are imported inside the functions that describe them, so importing
this module (the Snakefile does, to check the lock before a run) costs nothing.
"""

from __future__ import annotations

import json
import os
import platform
import re
import subprocess
import sys
from collections.abc import Iterable, Mapping
from importlib import metadata
from pathlib import Path

from ..data.files import atomic_write_text
from . import kernels

#: the record's file name in every results folder (not a table: never compared)
RECORD = "provenance.json"
#: distributions whose versions can change a table's digits (recorded, and checked
#: against the lock before a run)
TABLE_PACKAGES = ("numpy", "numba", "llvmlite", "cma", "pandas", "scipy", "scikit-learn",
                  "seaborn", "matplotlib", "snakemake", "wooedtw")
#: environment variables that choose kernels or threads (recorded as they are, or null)
KERNEL_VARIABLES = ("NPY_DISABLE_CPU_FEATURES", "NPY_ENABLE_CPU_FEATURES",
                    "OPENBLAS_CORETYPE", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                    "MKL_NUM_THREADS", "NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES",
                    "NUMBA_NUM_THREADS", "NUMBA_OPT")
#: set once the lock was checked in a process, so processes started by it stay quiet
_CHECKED = "WOOEDTW_LOCK_CHECKED"


def canonical(name: str) -> str:
    """A distribution's name as pip compares names (PEP 503: lower case, runs of ``-_.``
    as one ``-``)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def read_lock(path) -> dict[str, str]:
    """The exact pins of a lock file (``name==version`` per line, ``#`` comments), by
    canonical name.

    Raises
    ------
    ValueError
        One line naming the file and the first line that is not an exact pin.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the lock ({exc.strerror})") from None
    pins = {}
    for number, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        name, sep, version = line.partition("==")
        if not sep or not name.strip() or not version.strip() or any(
                c in version for c in "<>=!~,;* "):
            raise ValueError(f"{path}: line {number} is not an exact pin (name==version): "
                             f"{line!r}")
        pins[canonical(name.strip())] = version.strip()
    return pins


def installed_versions(names: Iterable[str] = TABLE_PACKAGES) -> dict[str, str | None]:
    """The installed version of each distribution (None where it is not installed)."""
    out = {}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def lock_differences(lock, names: Iterable[str] = TABLE_PACKAGES
                     ) -> list[tuple[str, str | None, str]]:
    """``(name, installed, locked)`` for every distribution of `names` that the lock pins
    at another version than the one installed (installed None: not installed). Names the
    lock does not pin (the project itself) are not compared."""
    pins = read_lock(lock)
    found = installed_versions(names)
    return [(name, found[name], pins[canonical(name)]) for name in names
            if canonical(name) in pins and found[name] != pins[canonical(name)]]


def lock_warning(lock, names: Iterable[str] = TABLE_PACKAGES) -> str | None:
    """The one line a run prints when installed versions differ from the lock, or None
    when they agree (or there is no lock file to compare with)."""
    if not Path(lock).is_file():
        return None
    said = [f"{name} {got} installed, the lock says {want}" if got
            else f"{name} not installed, the lock says {want}"
            for name, got, want in lock_differences(lock, names)]
    if not said:
        return None
    return f"warning: {'; '.join(said)} ({lock}); tables may differ"


def warn_once(lock, stream=None) -> str | None:
    """Print `lock_warning` to `stream` (stderr) once: not again in this process, nor in
    the processes it starts (a workflow's jobs parse the Snakefile again). Returns the
    line printed, or None."""
    if os.environ.get(_CHECKED):
        return None
    os.environ[_CHECKED] = "1"
    line = lock_warning(lock)
    if line:
        print(line, file=stream or sys.stderr, flush=True)
    return line


def git_state(repo) -> dict[str, object]:
    """The commit checked out in `repo` and whether tracked files differ from it;
    ``"unknown"`` for both outside a git work tree (or without git)."""
    def git(*args):
        return subprocess.run(["git", "-C", str(repo), *args], capture_output=True,
                              text=True, check=True, timeout=30).stdout.strip()
    try:
        commit = git("rev-parse", "HEAD")
        dirty = bool(git("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.SubprocessError):
        return {"commit": "unknown", "dirty": "unknown"}
    return {"commit": commit, "dirty": dirty}


def _cpuinfo() -> dict[str, str]:
    """The first processor's entries of ``/proc/cpuinfo`` (empty off Linux)."""
    out: dict[str, str] = {}
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return out
    for line in text.splitlines():
        key, _, value = line.partition(":")
        if not key.strip() and out:  # the blank line after the first processor
            break
        out.setdefault(key.strip(), value.strip())
    return out


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo`` on Linux, else what `platform` says)."""
    info = _cpuinfo()
    for key in ("model name", "Model", "Hardware", "cpu model"):
        if info.get(key):
            return info[key]
    return platform.processor() or platform.machine() or "unknown"


def cpu_clock() -> dict[str, float | None]:
    """The CPU's clock in MHz: as the kernel saw it when the record was made
    (``/proc/cpuinfo``), and its highest (cpufreq; virtual machines often have none);
    None where unknown. Timings scale with it; tables do not."""
    def mhz(text):
        try:
            return round(float(text), 1)
        except (TypeError, ValueError):
            return None
    try:
        top = Path("/sys/devices/system/cpu/cpu0/cpufreq/cpuinfo_max_freq").read_text()
        highest = mhz(float(top) / 1000)  # the file says kHz
    except (OSError, ValueError):
        highest = None
    return {"clock_mhz": mhz(_cpuinfo().get("cpu MHz")), "max_clock_mhz": highest}


def numpy_kernels() -> dict[str, object]:
    """numpy's SIMD choice: the baseline it was built for, its dispatch targets and those
    of them this CPU runs (``__cpu_features__``, after NPY_DISABLE_CPU_FEATURES)."""
    try:
        try:
            from numpy._core import _multiarray_umath as umath
        except ImportError:  # numpy < 2
            from numpy.core import _multiarray_umath as umath
    except ImportError:
        return {"available": False}
    features = getattr(umath, "__cpu_features__", {})
    dispatch = list(getattr(umath, "__cpu_dispatch__", []))
    return {"baseline": list(getattr(umath, "__cpu_baseline__", [])),
            "dispatch": dispatch,
            "dispatch_in_use": [f for f in dispatch if features.get(f)],
            # the workflow pins its jobs to the baseline (study.kernels): was this one?
            "pinned": kernels.numpy_pinned(),
            kernels.ENV: os.environ.get(kernels.ENV)}


def blas() -> list[dict[str, object]]:
    """The BLAS/OpenMP libraries loaded with numpy, as threadpoolctl reports them (API,
    version, kernel architecture, threads); without threadpoolctl, numpy's build info."""
    import numpy  # noqa: F401  (loads its BLAS, for threadpoolctl to find)
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        try:
            info = numpy.show_config(mode="dicts")["Build Dependencies"]["blas"]
        except Exception:  # the build info's layout differs across numpy versions
            return []
        return [{k: info.get(k) for k in ("name", "version", "detection method")}]
    keys = ("user_api", "internal_api", "prefix", "version", "architecture",
            "threading_layer", "num_threads")
    # the library's file, with its folder: whose copy it is (numpy.libs, scipy.libs, ...);
    # sorted, as threadpoolctl lists them in the order they were loaded
    libs = [{**{k: lib.get(k) for k in keys if k in lib},
             "file": "/".join(Path(lib.get("filepath", "")).parts[-2:])}
            for lib in threadpool_info()]
    return sorted(libs, key=lambda lib: (str(lib.get("user_api")), lib["file"]))


def numba_target() -> dict[str, object]:
    """The CPU numba compiles for (NUMBA_CPU_NAME, else the host's as LLVM names it)."""
    try:
        from llvmlite import binding
        from numba.core import config
    except ImportError:
        return {"available": False}
    host = binding.get_host_cpu_name()
    return {"target_cpu": config.CPU_NAME or host, "host_cpu": host,
            "cpu_features": config.CPU_FEATURES}


def record(repo=None, lock=None) -> dict[str, object]:
    """What made a results folder (see the module's description): a JSON-ready dict.

    Parameters
    ----------
    repo : path, optional
        The project's work tree (the workflow's base folder); None: the commit is unknown.
    lock : path, optional
        The lock file; its differences from the installed versions are recorded too.
    """
    doc = {
        "git": git_state(repo) if repo is not None else {"commit": "unknown",
                                                         "dirty": "unknown"},
        "packages": installed_versions(),
        "python": {"version": platform.python_version(),
                   "implementation": platform.python_implementation()},
        "platform": {"system": platform.system(), "release": platform.release(),
                     "machine": platform.machine(), "platform": platform.platform()},
        "cpu": {"model": cpu_model(), **cpu_clock(), "count": os.cpu_count()},
        "numpy": numpy_kernels(),
        "blas": blas(),
        "numba": numba_target(),
        "environment": {k: os.environ.get(k) for k in KERNEL_VARIABLES},
    }
    if lock is not None and Path(lock).is_file():
        doc["lock"] = {"file": Path(lock).name,
                       "differences": {n: {"installed": got, "locked": want}
                                       for n, got, want in lock_differences(lock)}}
    return doc


def write(path, repo=None, lock=None, extra: Mapping | None = None) -> Path:
    """Write `record` (with `extra` keys added) to `path` as JSON, atomically."""
    doc = {**record(repo, lock), **(extra or {})}
    return atomic_write_text(path, json.dumps(doc, indent=1, default=str) + "\n")
