"""The results folder, in one place: where every stage writes and every later stage reads.

::

    results/<action>/dataset/                 the recordings (`wooedtw.data.recording`)
    results/<action>/incorrect/               their incorrect executions (assessment)
    results/<action>/templates/, sessions/    executions chosen as templates, and the
                                              continuous sessions with truth (real sessions)
    results/<action>/folds.csv                recording, subject, fold
    results/<action>/fold-<k>/reference.json  the fold's reference (and its k-medoids)
    results/<action>/fold-<k>/weights-variance.json
    results/<action>/fold-<k>/weights-cma.json            CMA-ES for path-length weighting
    results/<action>/fold-<k>/weights-cma-<recursion>.json          for another recursion
    results/<action>/fold-<k>/weights-cma-<features>-<recursion>.json   another representation
    results/<action>/fold-<k>/cma-history.csv (cma-<...>-history.csv)
    results/<action>/fold-<k>/scores.csv
    results/<action>/summary.csv, scores.csv, paired_tests.csv, latency.csv, figures/
    results/<study>/                          a study over several actions (live, assessment)

The workflow's rules build their inputs and outputs from `Results` (``workflow/rules/
common.smk``), the studies over several actions read what those rules declared as
`ActionFiles`, and the CLI finds the same files under a results folder. A weights file
says which recursion its weights were optimised for (`FoldWeights.recursion`), so that
recursion travels with them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..data.files import read_csv, read_json
from ..data.recording import Dataset
from .folds import check_folds

#: the recursion the paper's CMA-ES weights are optimised for, whose file has no suffix
PAPER_RECURSION = "plw"
#: the recursions an online follower (`wooedtw.OnlineAligner`) can run, and its switch
FOLLOWER_RECURSIONS = {"plain": False, "plw": True}


@dataclass(frozen=True)
class Results:
    """Paths of the results folder `root` (see the module docstring). Arguments may be
    Snakemake wildcards (``"{action}"``, ``"{fold}"``): the paths are then patterns."""

    root: Path = Path("results")

    def __post_init__(self):
        object.__setattr__(self, "root", Path(self.root))

    def action(self, action: str) -> Path:
        return self.root / action

    def dataset(self, action: str) -> Path:
        return self.root / action / "dataset"

    def incorrect(self, action: str) -> Path:
        return self.root / action / "incorrect"

    def templates(self, action: str) -> Path:
        """Executions chosen as templates (e.g. a template session's), a data set."""
        return self.root / action / "templates"

    def sessions(self, action: str) -> Path:
        """The action's continuous sessions with truth, one folder per subject."""
        return self.root / action / "sessions"

    def folds(self, action: str) -> Path:
        return self.root / action / "folds.csv"

    def fold(self, action: str, fold) -> Path:
        return self.root / action / f"fold-{fold}"

    def reference(self, action: str, fold) -> Path:
        return self.fold(action, fold) / "reference.json"

    @staticmethod
    def _variant(recursion: str, features: str) -> str:
        parts = [] if features == "pose" else [features]
        if parts or recursion != PAPER_RECURSION:
            parts.append(recursion)
        return "".join(f"-{p}" for p in parts)

    def weights(self, action: str, fold, method: str = "cma",
                recursion: str = PAPER_RECURSION, features: str = "pose") -> Path:
        """A fold's joint weights: ``method`` "variance", or "cma" optimised for
        `recursion` on the `features` representation."""
        if method == "variance":
            return self.fold(action, fold) / "weights-variance.json"
        return self.fold(action, fold) / f"weights-cma{self._variant(recursion, features)}.json"

    def history(self, action: str, fold, recursion: str = PAPER_RECURSION,
                features: str = "pose") -> Path:
        return self.fold(action, fold) / f"cma{self._variant(recursion, features)}-history.csv"

    def fold_scores(self, action: str, fold) -> Path:
        return self.fold(action, fold) / "scores.csv"

    def summary(self, action: str) -> Path:
        return self.root / action / "summary.csv"

    def scores(self, action: str) -> Path:
        return self.root / action / "scores.csv"

    def paired_tests(self, action: str) -> Path:
        return self.root / action / "paired_tests.csv"

    def latency(self, action: str) -> Path:
        return self.root / action / "latency.csv"

    def figures(self, action: str) -> Path:
        return self.root / action / "figures"

    def figure(self, action: str, name: str, ext: str = "png") -> Path:
        return self.figures(action) / f"{name}.{ext}"

    def study(self, name: str) -> Path:
        """The folder of a study over several actions (live sessions, assessment)."""
        return self.root / name

    def action_files(self, action: str, folds: Sequence[int] | None = None,
                     variants: Sequence[str] = (PAPER_RECURSION,),
                     incorrect: bool = False, continuous: bool = False) -> ActionFiles:
        """What a study over actions reads of `action`'s finished study: its data set,
        folds, each fold's reference, its CMA-ES weights of each variant ("plw", "plain",
        "turning-plain": a recursion, or a representation and a recursion) and its
        incorrect executions. `folds` default: those of its folds table."""
        if folds is None:
            folds = sorted(read_folds(self.folds(action)).fold.unique())
        ks = [int(k) for k in folds]
        weights = {}
        for v in variants:
            features, _, recursion = v.rpartition("-")
            weights[v] = {k: self.weights(action, k, recursion=recursion,
                                          features=features or "pose") for k in ks}
        return ActionFiles(action, self.dataset(action), self.folds(action),
                           {k: self.reference(action, k) for k in ks}, weights,
                           self.incorrect(action) if incorrect else None,
                           self.templates(action) if continuous else None,
                           self.sessions(action) if continuous else None)


@dataclass(frozen=True)
class ActionFiles:
    """The files of one action's finished study that a study over actions reads:
    `weights` maps a variant ("plw", "plain", "turning-plain") to each fold's file;
    `templates` and `sessions` are an action's chosen template executions and its real
    continuous sessions, where it has them."""

    action: str
    dataset: Path
    folds: Path
    references: Mapping[int, Path]
    weights: Mapping[str, Mapping[int, Path]]
    incorrect: Path | None = None
    templates: Path | None = None
    sessions: Path | None = None

    def named(self) -> dict[str, str]:
        """The files as named Snakemake inputs (``<action>_dataset``,
        ``<action>_weights_<variant>_<fold>``, ...), which `from_named` reads back."""
        a = self.action
        out = {f"{a}_dataset": str(self.dataset), f"{a}_folds": str(self.folds)}
        for k, p in self.references.items():
            out[f"{a}_reference_{k}"] = str(p)
        for v, per_fold in self.weights.items():
            for k, p in per_fold.items():
                out[f"{a}_weights_{v}_{k}"] = str(p)
        for key in ("incorrect", "templates", "sessions"):
            if getattr(self, key) is not None:
                out[f"{a}_{key}"] = str(getattr(self, key))
        return out

    @classmethod
    def from_named(cls, inputs: Mapping, action: str) -> ActionFiles:
        """`named` read back, e.g. from a rule's ``snakemake.input``."""
        files = {k: v for k, v in dict(inputs).items() if k.startswith(f"{action}_")}
        if f"{action}_dataset" not in files:
            raise ValueError(f"inputs: nothing of action {action!r}")
        refs, weights = {}, {}
        for key, v in files.items():
            rest = key[len(action) + 1:]
            if rest.startswith("reference_"):
                refs[int(rest[len("reference_"):])] = Path(v)
            elif rest.startswith("weights_"):
                variant, _, k = rest[len("weights_"):].rpartition("_")
                weights.setdefault(variant, {})[int(k)] = Path(v)
        def optional(key):
            return Path(files[f"{action}_{key}"]) if f"{action}_{key}" in files else None

        return cls(action, Path(files[f"{action}_dataset"]), Path(files[f"{action}_folds"]),
                   refs, weights, optional("incorrect"), optional("templates"),
                   optional("sessions"))

    def fold_numbers(self) -> list[int]:
        return sorted(self.references)

    def reference_id(self, fold: int, ds: Dataset | None = None) -> str:
        """Fold `fold`'s reference recording (checked to be in `ds` if given)."""
        return read_reference(self.references[fold], ds)

    def fold_weights(self, fold: int, variant: str = PAPER_RECURSION,
                     ds: Dataset | None = None) -> FoldWeights:
        """Fold `fold`'s weights of `variant`, with the recursion they were optimised for
        (their joints checked to be `ds`'s if given)."""
        try:
            path = self.weights[variant][fold]
        except KeyError:
            raise ValueError(f"{self.action}: no {variant} weights of fold {fold} among the "
                             "inputs") from None
        return read_weights(path, ds)


@dataclass(frozen=True)
class FoldWeights:
    """Joint weights as a weights file holds them, with the recursion they were optimised
    for ("plw" for the paper's CMA-ES, "plain", ...; "" for variance weights)."""

    values: np.ndarray
    joint_names: tuple[str, ...]
    recursion: str = ""
    features: str = "pose"
    path: str = ""

    @property
    def path_weighting(self) -> bool:
        """The switch of `wooedtw.OnlineAligner` for this recursion; ValueError for a
        recursion no follower runs."""
        if self.recursion not in FOLLOWER_RECURSIONS:
            raise ValueError(f"{self.path}: weights optimised for recursion "
                             f"{self.recursion!r}, an online follower runs "
                             f"{sorted(FOLLOWER_RECURSIONS)}")
        return FOLLOWER_RECURSIONS[self.recursion]


def read_reference(path, ds: Dataset | None = None) -> str:
    """The recording id of a reference file (`wooedtw reference`); with `ds`, it must be
    one of the data set's recordings."""
    doc = read_json(path, "reference")
    rid = doc.get("reference")
    if not isinstance(rid, str) or not rid:
        raise ValueError(f"{path}: no reference recording id")
    if ds is not None and rid not in {r.id for r in ds}:
        raise ValueError(f"{path}: reference {rid!r} is not a recording of the data set "
                         f"({len(ds)} recordings, e.g. {ds.recordings[0].id!r})")
    return rid


def read_weights(path, ds: Dataset | None = None) -> FoldWeights:
    """A weights file (`wooedtw weights`); with `ds`, its joints must be the data set's."""
    doc = read_json(path, "weights")
    try:
        values = np.asarray(doc["weights"], dtype=np.float64)
        names = tuple(doc["joint_names"])
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"{path}: no weights and joint_names") from None
    if values.shape != (len(names),) or not np.isfinite(values).all() or (values < 0).any():
        raise ValueError(f"{path}: weights must be {len(names)} finite values >= 0")
    if ds is not None and names != tuple(ds.joint_names):
        raise ValueError(f"{path}: joint names differ from the data set's")
    recursion = doc.get("recursion", PAPER_RECURSION if doc.get("method") == "cma" else "")
    return FoldWeights(values, names, str(recursion), str(doc.get("features", "pose")),
                       str(path))


def read_folds(path, ds: Dataset | None = None) -> pd.DataFrame:
    """A folds table (recording, subject, fold); with `ds`, checked against it."""
    table = read_csv(path, "folds table", dtype={"recording": str, "subject": str})
    missing = {"recording", "subject", "fold"} - set(table.columns)
    if missing:
        raise ValueError(f"{path}: not a folds table (no column {sorted(missing)[0]!r})")
    if not pd.api.types.is_integer_dtype(table.fold):
        raise ValueError(f"{path}: column 'fold' must hold whole numbers")
    if ds is not None:
        check_folds(table, ds, str(path))
    return table
