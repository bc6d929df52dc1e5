"""Published tables and figures (``snakemake publish``): which configuration made them,
and the refusal to overwrite them with another configuration's.

Every published part (an action's tables, a study over actions) carries a stamp,
``published.json``: the fingerprint of the configuration sections that made it and the
config files named on the command line. Publishing refuses to replace a part whose stamp
has another fingerprint (or a part without a stamp), unless told to with
``--config publish_overwrite=True``; so a tiny smoke run cannot overwrite the committed
paper-scale tables by accident. Machine-local settings (data paths, the publish folder
itself) are not part of the fingerprint.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path

from ..data.files import atomic_write_text, folder_in_place, read_json

STAMP = "published.json"
#: the sections every action's study depends on
ACTION_SECTIONS = ("folds", "reference", "cma", "scoring", "latency", "figures", "ablation",
                   "extensions")
#: the studies over actions: (enabled flag's section, name key) per kind
STUDIES = ("sessions", "assessment", "continuous", "recordings")
#: settings of where things are, not of what is computed
LOCAL_KEYS = ("path",)


def _digest(doc) -> str:
    text = json.dumps(doc, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def action_fingerprint(config: Mapping, action: str) -> str:
    """The fingerprint of what makes one action's published tables."""
    source = next(a for a in config["actions"] if a["name"] == action)
    doc = {"action": {k: v for k, v in source.items() if k not in LOCAL_KEYS},
           **{k: config.get(k) for k in ACTION_SECTIONS}}
    return _digest(doc)


def fingerprints(config: Mapping) -> dict[str, str]:
    """Part name -> fingerprint, for every part a run of `config` publishes: its actions
    and its enabled studies over actions (each with its section and its actions')."""
    actions = [a["name"] for a in config["actions"]]
    out = {a: action_fingerprint(config, a) for a in actions}
    for section in STUDIES:
        cfg = config.get(section) or {}
        if cfg.get("enabled"):
            used = cfg.get("actions") or actions
            out[cfg["name"]] = _digest({section: cfg,
                                        "actions": {a: out[a] for a in used if a in out}})
    return out


def check(publish_dir, parts: Mapping[str, str], overwrite: bool = False,
          configfiles: Sequence[str] = ()) -> None:
    """ValueError (one line) if publishing would replace a part under `publish_dir` that
    another configuration made (its stamp differs, or it has none), unless `overwrite`."""
    if overwrite:
        return
    root = Path(publish_dir)
    other = {}
    for name, fp in parts.items():
        folder = root / name
        if not folder.exists():
            continue
        stamp = folder / STAMP
        if not stamp.is_file():
            other[name] = "no record of its configuration"
            continue
        doc = read_json(stamp, "publish stamp")
        if doc.get("fingerprint") != fp:
            made = ", ".join(doc.get("configfiles") or []) or "the default config"
            other[name] = f"made by {made}"
    if other:
        this = ", ".join(configfiles) or "the default config"
        parts_said = "; ".join(f"{k} ({v})" for k, v in sorted(other.items()))
        raise ValueError(f"{root}: {parts_said}: this run ({this}) would replace them; "
                         "publish elsewhere with --config publish_dir=<folder>, or replace "
                         "them with --config publish_overwrite=True")


def stamp(folder, fingerprint: str, configfiles: Sequence[str] = ()) -> Path:
    """Write the stamp of a published part."""
    doc = {"fingerprint": fingerprint, "configfiles": [str(c) for c in configfiles]}
    return atomic_write_text(Path(folder) / STAMP, json.dumps(doc, indent=1) + "\n")


def publish_files(files: Mapping[str, str], folder, fingerprint: str,
                  configfiles: Sequence[str] = (),
                  folders: Mapping[str, str] | None = None,
                  patterns: Mapping[str, str] | None = None) -> Path:
    """Copy `files` (name in the part -> source), whole `folders` (name -> source
    folder) and the files matching `patterns` (glob -> source folder, e.g. every table
    of a study) into the part `folder`, stamped, replacing it as a whole (atomically: an
    interrupted publish leaves the old part)."""
    folder = Path(folder)
    files = dict(files)
    for pattern, src in (patterns or {}).items():
        files.update({p.name: str(p) for p in sorted(Path(src).glob(pattern))})
    with folder_in_place(folder) as tmp:
        for name, src in files.items():
            (tmp / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, tmp / name)
        for name, src in (folders or {}).items():
            shutil.copytree(src, tmp / name)
        stamp(tmp, fingerprint, configfiles)
    return folder
