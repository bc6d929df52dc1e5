"""requirements/lock.txt: exact pins of everything the Quick start's install pulls in."""

import re
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from wooedtw.study import provenance

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements" / "lock.txt"
EXACT = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*==[0-9][A-Za-z0-9.+!-]*$")


def _closure(project="wooedtw", extras=("dev",)):
    """Canonical names of every distribution the project's requirements (with `extras`)
    need, followed through the installed distributions' own requirements."""
    seen, todo = set(), [(project, set(extras))]
    while todo:
        name, wanted = todo.pop()
        for text in metadata.requires(name) or []:
            req = Requirement(text)
            # a requirement applies without extras, or with one of the extras asked for
            if req.marker and not any(req.marker.evaluate({"extra": e})
                                      for e in ({""} | wanted)):
                continue
            key = (canonicalize_name(req.name), frozenset(req.extras))
            if key in seen:
                continue
            seen.add(key)
            todo.append((req.name, set(req.extras)))
    return {name for name, _ in seen} - {canonicalize_name(project)}


def test_every_pin_is_exact():
    lines = [line.strip() for line in LOCK.read_text().splitlines()]
    pins = [line for line in lines if line and not line.startswith("#")]
    assert pins, "the lock pins nothing"
    assert [p for p in pins if not EXACT.match(p)] == []


def test_the_lock_covers_every_distribution_the_install_pulls_in():
    locked = set(provenance.read_lock(LOCK))
    needed = _closure()
    assert {"numpy", "numba", "llvmlite", "cma", "pandas", "pytest"} <= needed
    assert needed - locked == set(), "not in the lock: remake it (bash requirements/relock)"
    # and nothing else: a pin nothing requires is a leftover of an older dependency list
    assert locked - needed == set()


def test_the_quick_start_installs_with_the_lock():
    readme = (ROOT / "README.md").read_text()
    block = readme.split("## Quick start", 1)[1].split("```")[1]
    installs = [line for line in block.splitlines() if "pip install" in line]
    assert len(installs) == 2
    assert all("pip install -c requirements/lock.txt -e '.[dev]'" in line for line in installs)
