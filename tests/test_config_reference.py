"""docs/config-reference.md is made from the schema and current; every key the workflow
reads from its config is in the schema with a description and a default."""

import re
from pathlib import Path

import yaml

from wooedtw.study import config_reference

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((ROOT / config_reference.SCHEMA).read_text())
PAGE = ROOT / "docs" / "config-reference.md"
#: keys whose presence is the setting (no default): a signal's parts, a feature
OPTIONAL = ("actions.<a>.signal.", "actions.<a>.features.")


def test_the_committed_page_is_current():
    made = config_reference.render(SCHEMA)
    assert PAGE.read_text() == made, (
        f"docs/config-reference.md is not what the schema gives: from the clone's root "
        f"run `{config_reference.COMMAND}` and commit it")


def test_every_schema_key_is_on_the_page_with_description_and_default():
    page = PAGE.read_text()
    keys = dict(config_reference.keys(SCHEMA))
    assert len(keys) > 200
    for key, node in keys.items():
        assert f"| `{key}` |" in page, key
        assert " ".join(str(node.get("description", "")).split()), f"{key}: no description"
        required = key in ("actions.<a>.name", "actions.<a>.source")
        assert "default" in node or required or key.startswith(OPTIONAL), f"{key}: no default"


def _read_keys() -> set[str]:
    """Every key path the Snakefile and the rules read from `config` (``config["a"]["b"]``,
    ``config["a"].get("b")``, through a name bound to a part of it, and an action's keys
    through ``ACTION_CONFIG[...]`` / ``src``), as ``a.b`` (an action's as
    ``actions.<a>.key``)."""
    text = "\n".join(p.read_text() for p in [ROOT / "Snakefile",
                                            *sorted((ROOT / "workflow" / "rules").glob("*.smk"))])
    step = r"""(?:\[\s*["'](\w+)["']\s*\]|\.get\(\s*["'](\w+)["'])"""
    roots = {"config": ""}
    # names bound to a part of the config: cfg = config["sessions"], src = dict(ACTION_...)
    for name, base in re.findall(r"^\s*(\w+)\s*=\s*(?:dict\()?\s*(config(?:\[[^\]]+\])+)",
                                 text, flags=re.M):
        roots[name] = ".".join(re.findall(r"""["'](\w+)["']""", base)) + "."
    roots["ACTION_CONFIG"] = "actions.<a>."
    for name in re.findall(r"^\s*(\w+)\s*=\s*dict\(ACTION_CONFIG\[", text, flags=re.M):
        roots[name] = "actions.<a>."
    found = set()
    for root, prefix in roots.items():
        for m in re.finditer(rf"\b{root}((?:{step})+)", text):
            chain = [a or b for a, b in re.findall(step, m.group(1))]
            if root == "ACTION_CONFIG":  # ACTION_CONFIG[wildcards.action]["source"]
                chain = chain[1:] if chain and chain[0] == "action" else chain
            if chain:
                found.add(prefix + ".".join(chain))
    return found


def test_every_key_the_workflow_reads_is_in_the_schema_with_description_and_default():
    keys = dict(config_reference.keys(SCHEMA))
    read = _read_keys()
    # the reader sees the rules' real reads (a sample that must be among them)
    assert {"sessions.recursion", "continuous.onset_grid", "assessment.animate",
            "actions.<a>.source", "folds.n", "latency.fold"} <= read, sorted(read)
    missing = sorted(k for k in read if k not in keys)
    assert not missing, f"read by the workflow, not in the schema: {missing}"
    for k in read:
        assert keys[k].get("description"), f"{k}: no description"
        assert "default" in keys[k] or k in ("actions.<a>.name", "actions.<a>.source"), k
