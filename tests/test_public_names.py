"""Every public function and class of the package is called or exported on purpose: used
by another module of the package or by the workflow, named in an ``__all__``, or in
`ON_PURPOSE` with the reason it is kept. A public name nothing uses is dead code."""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "wooedtw"

#: public names kept with no caller in the package or the workflow, and why
ON_PURPOSE = {
    "data.channels.unlift": "lift undone: what a vector channel's frames hold (tests)",
    "data.channels.vector_cost": "the local cost of one vector channel, stated (tests)",
    "data.landmarks.landmark_frames": "landmark positions as the aligner's frames (tests)",
    "data.landmarks.mirror_image": "a landmark recording as its mirror image (tests)",
    "data.synth.generate_raw": "the synthetic squats before their gaps are filled (tests)",
    "study.physio_sessions.miss_reasons": "every miss by reason: tests/continuous_misses.py, "
                                          "docs/continuous.md",
    "study.physio_sessions.with_factors": "templates with factors by type: "
                                          "tests/continuous_misses.py, tests/physio_events.py",
}


def _module(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _public_definitions() -> dict[str, str]:
    """``module.name`` -> name, for every top-level public function and class."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef | ast.ClassDef) and not node.name.startswith("_"):
                out[f"{_module(path)}.{node.name}"] = node.name
    return out


def _used_names() -> set[str]:
    """Names the package's code and the workflow refer to (a name, an attribute, an
    import, an ``__all__`` entry), and every word of the rules and the Snakefile."""
    used = set()
    scripts = [*PACKAGE.rglob("*.py"), *(ROOT / "workflow").rglob("*.py")]
    for path in scripts:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Name):
                used.add(node.id)
            elif isinstance(node, ast.Attribute):
                used.add(node.attr)
            elif isinstance(node, ast.alias):
                used.add(node.name.rpartition(".")[2])
            elif isinstance(node, ast.Assign) and any(
                    isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
                used |= {e.value for e in node.value.elts if isinstance(e, ast.Constant)}
    for path in [ROOT / "Snakefile", *(ROOT / "workflow" / "rules").glob("*.smk")]:
        used |= set(re.findall(r"\w+", path.read_text()))
    return used


def test_every_public_name_is_used_or_kept_on_purpose():
    used = _used_names()
    unused = sorted(q for q, name in _public_definitions().items()
                    if name not in used and q not in ON_PURPOSE)
    assert unused == [], "public, but nothing calls or exports them: remove them, or add "\
                         "them to ON_PURPOSE with the reason"


def test_the_list_of_names_kept_on_purpose_is_current():
    """Each entry of `ON_PURPOSE` names a definition that still exists and is still
    unused elsewhere (once something calls it, the entry goes)."""
    defs, used = _public_definitions(), _used_names()
    stale = sorted(q for q in ON_PURPOSE if q not in defs or defs[q] in used)
    assert stale == []
