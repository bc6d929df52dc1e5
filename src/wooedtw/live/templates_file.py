"""The templates file: everything an app loads to run a monitor, in one JSON document.

`TemplateSet` holds the templates (each with its reference, weights, recursion and onset
factor), the `ActionClassifier` that tells their actions apart, the `Assessor` that
judges each action's repetitions, and the `MonitorConfig` the onset factors were chosen
under (with the grid they were chosen from), so the monitor an app builds from the file
(`TemplateSet.monitor`) is the one that was measured. ``wooedtw templates`` writes it,
``wooedtw monitor`` reads it.

Format ``wooedtw-templates``, version 2; version 1 files (before the monitor settings and
the assessors' own weights were kept) load too.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..data.files import atomic_write_text, read_json
from .assessor import Assessor
from .classify import ActionClassifier
from .monitor import Monitor, MonitorConfig
from .template import Template

FORMAT = "wooedtw-templates"
VERSION = 2
READS = (1, 2)


@dataclass(frozen=True)
class TemplateSet:
    """Templates with what a monitor needs around them (see the module docstring).

    Attributes
    ----------
    templates : tuple of Template
        Same joints and frame rate.
    classifier : ActionClassifier, optional
    assessors : mapping of action -> Assessor
    monitor : MonitorConfig
        The settings the templates' onset factors were chosen under, and the monitor's.
    onset_grid : tuple of float, optional
        The onset factors they were chosen from (None: not chosen, the defaults apply).
    made_from : dict
        Where they came from (e.g. ``{"results": ..., "fold": 0, "recursion": "plw"}``).
    """

    templates: tuple[Template, ...]
    classifier: ActionClassifier | None = None
    assessors: Mapping[str, Assessor] = field(default_factory=dict)
    monitor_config: MonitorConfig = field(default_factory=MonitorConfig)
    onset_grid: tuple[float, ...] | None = None
    made_from: Mapping = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "templates", tuple(self.templates))
        object.__setattr__(self, "assessors", dict(self.assessors))
        if not self.templates:
            raise ValueError("templates: none")
        joints = self.templates[0].joint_names
        for t in self.templates:
            if t.joint_names != joints:
                raise ValueError(f"templates: {t.action!r} has other joints than "
                                 f"{self.templates[0].action!r}")
        unknown = set(self.assessors) - {t.action for t in self.templates}
        if unknown:
            raise ValueError(f"assessors: no template for {sorted(unknown)}")

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.templates[0].joint_names

    def monitor(self, settings: Mapping | None = None, where: str = "settings") -> Monitor:
        """The monitor of these templates, classifier and assessors, with the saved
        settings (any of them overridden by `settings`, e.g. ``{"detector": "weighted"}``;
        errors name them under `where`)."""
        extra = dict(settings or {})
        MonitorConfig.from_dict(extra, where)  # a bad override is named as given
        cfg = MonitorConfig.from_dict({**self.monitor_config.as_dict(), **extra}, where)
        return Monitor(self.templates, cfg, self.classifier, self.assessors)

    def as_dict(self) -> dict:
        doc = {"format": FORMAT, "version": VERSION, "joint_names": list(self.joint_names),
               "quaternion": "w, x, y, z per joint, joints in joint_names order",
               "templates": [t.as_dict() for t in self.templates],
               "monitor": self.monitor_config.as_dict(),
               "onset_grid": None if self.onset_grid is None else list(self.onset_grid),
               "made_from": dict(self.made_from)}
        if self.classifier is not None:
            doc["classifier"] = self.classifier.as_dict()
        if self.assessors:
            doc["assessors"] = [a.as_dict() for a in self.assessors.values()]
        return doc

    def save(self, path) -> Path:
        """Write the file atomically."""
        atomic_write_text(path, json.dumps(self.as_dict()) + "\n")
        return Path(path)

    @classmethod
    def load(cls, path) -> TemplateSet:
        """Read a templates file; ValueError names the file and the problem."""
        path = Path(path)
        doc = read_json(path, "templates")
        if doc.get("format") != FORMAT:
            raise ValueError(f"{path}: not a wooedtw templates file (format "
                             f"{doc.get('format')!r})")
        if doc.get("version") not in READS:
            raise ValueError(f"{path}: templates format version {doc.get('version')!r}, this "
                             f"reads versions {', '.join(map(str, READS))}")
        joints = doc.get("joint_names")
        if not isinstance(joints, list) or not joints or not all(
                isinstance(j, str) for j in joints) or not isinstance(doc.get("templates"),
                                                                      list) \
                or not doc["templates"]:
            raise ValueError(f"{path}: no joint names or no templates")
        joints = tuple(joints)
        templates = [Template.from_dict(d, joints, str(path)) for d in doc["templates"]]
        try:
            clf = (ActionClassifier.from_dict(doc["classifier"]) if doc.get("classifier")
                   else None)
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{path}: bad classifier ({exc})") from None
        if clf is not None and set(clf.classes) - {t.action for t in templates}:
            raise ValueError(f"{path}: the classifier knows actions {list(clf.classes)}, the "
                             f"templates {[t.action for t in templates]}")
        by_action = {t.action: t for t in templates}
        assessors = {}
        for d in doc.get("assessors") or []:
            action = d.get("action") if isinstance(d, dict) else None
            if action not in by_action:
                raise ValueError(f"{path}: assessor of {action!r} has no template")
            assessors[action] = Assessor.from_dict(d, by_action[action], str(path))
        settings = doc.get("monitor") or {}
        if not isinstance(settings, dict):
            raise ValueError(f"{path}: monitor: expected the monitor's settings")
        try:
            cfg = MonitorConfig.from_dict(settings, "monitor")
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from None
        grid = doc.get("onset_grid")
        if grid is not None and (not isinstance(grid, list) or not all(
                isinstance(g, int | float) and not isinstance(g, bool) for g in grid)):
            raise ValueError(f"{path}: onset_grid: expected a list of numbers")
        try:
            grid = None if grid is None else tuple(float(g) for g in grid)
        except OverflowError:
            raise ValueError(f"{path}: onset_grid: a number beyond a float") from None
        if grid is not None and not all(0 < g < 10 for g in grid):
            raise ValueError(f"{path}: onset_grid: factors must be in (0, 10)")
        made = doc.get("made_from") or {}
        return cls(tuple(templates), clf, assessors, cfg, grid,
                   made if isinstance(made, dict) else {})


def save_templates(templates: Sequence[Template], path, classifier=None,
                   assessors: Sequence = (), monitor_config: MonitorConfig | None = None,
                   onset_grid: Sequence[float] | None = None,
                   made_from: Mapping | None = None) -> Path:
    """Write templates (and optionally the `ActionClassifier` that tells their actions
    apart, the `Assessor` of each action and the monitor settings) to one templates file
    (`TemplateSet`), atomically."""
    return TemplateSet(tuple(templates), classifier, {a.template.action: a for a in assessors},
                       monitor_config or MonitorConfig(),
                       None if onset_grid is None else tuple(onset_grid),
                       dict(made_from or {})).save(path)


def load_templates(path) -> tuple[list[Template], ActionClassifier | None]:
    """The templates and classifier (or None) of a templates file (`TemplateSet.load` has
    the rest); ValueError names the file and the problem."""
    ts = TemplateSet.load(path)
    return list(ts.templates), ts.classifier


def load_assessors(path, templates: Sequence[Template] | None = None) -> dict:
    """The assessors of a templates file, by action (empty if it has none)."""
    return dict(TemplateSet.load(path).assessors)
