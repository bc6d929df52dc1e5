"""The assessor: correct or incorrect, how sure, and what went wrong, for one repetition.

Fit on training subjects only: a scikit-learn pipeline (median imputer, standard scaler,
L2 logistic regression with balanced class weights; C chosen by subject-grouped
cross-validation on the training subjects) on `features.FeatureMaker` features of their
correct and incorrect repetitions. The pipeline is linear, so it is stored as its fitted
numbers (JSON, beside the templates) and applied from them: the same probabilities as the
fitted scikit-learn object, without pickles tied to one library version.

Feedback: each (joint, segment) deviation is compared with the spread of the training
subjects' *correct* repetitions (a z-score per axis); the few pairs that stand out most
(|z| >= `z_min`) become lines such as "Left tibia, going down: 24 deg less flexion than the
reference" (the number is the repetition's own mean departure from the reference in that
segment; "less" or "more" against the way the reference moves there).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..data.mirroring import motion_words
from ..data.recording import Dataset
from .repetition_features import FeatureMaker, align_repetition, default_axis_names
from .template import Template

C_GRID = (0.01, 0.1, 1.0)
#: the reference moves along an axis in a segment when its mean excursion is this large
MOVES_DEG = 5.0


def _side(template: Template, joint: str, mirrored: bool) -> str:
    """A joint's name on the side the person used (midline joints keep theirs)."""
    if not mirrored:
        return joint
    names = template.joint_names
    return names[template.mirror_rule().order()[names.index(joint)]]


@dataclass(frozen=True)
class Deviation:
    """One (joint, segment) where a repetition departs from correct executions."""

    joint: str
    segment: str
    axis: str  #: the rotation component, by the assessor's `axis_names`
    degrees: float  #: the repetition's mean departure from the reference (signed)
    z: float  #: against training subjects' correct repetitions
    text: str
    motion: str = ""  #: what that component is for this joint (`motion_words`)

    def as_dict(self) -> dict:
        return {"joint": self.joint, "segment": self.segment, "axis": self.axis,
                "motion": self.motion or self.axis, "degrees": round(self.degrees, 1),
                "z": round(self.z, 2), "text": self.text}


@dataclass(frozen=True)
class Verdict:
    """An assessor's answer for one repetition."""

    correct: bool
    probability: float  #: that the repetition is incorrect
    feedback: tuple[Deviation, ...] = ()
    mirrored: bool = False

    def as_dict(self) -> dict:
        return {"correct": self.correct, "p_incorrect": round(self.probability, 4),
                "feedback": [d.as_dict() for d in self.feedback],
                "mirrored": self.mirrored}


@dataclass(frozen=True)
class LinearModel:
    """A fitted imputer + scaler + logistic regression as plain numbers."""

    fill: np.ndarray
    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: float
    C: float = 1.0

    @classmethod
    def fit(cls, x: np.ndarray, incorrect: np.ndarray, groups: Sequence, seed: int = 1,
            grid: Sequence[float] = C_GRID) -> LinearModel:
        """Fit on rows `x` (NaN = missing) labelled `incorrect`; C by grouped CV."""
        from sklearn.impute import SimpleImputer
        from sklearn.linear_model import LogisticRegression
        from sklearn.model_selection import GroupKFold, cross_val_score
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler

        y = np.asarray(incorrect, dtype=int)
        if len(set(y)) < 2:
            raise ValueError("assessor: training data need correct and incorrect "
                             "repetitions")

        def pipeline(c):
            return make_pipeline(
                SimpleImputer(strategy="median", keep_empty_features=True), StandardScaler(),
                LogisticRegression(C=c, class_weight="balanced", max_iter=5000,
                                   random_state=seed))

        groups = np.asarray(groups)
        n_groups = len(set(groups))
        best_c = grid[len(grid) // 2]
        if n_groups >= 3 and len(grid) > 1:
            cv = GroupKFold(n_splits=min(3, n_groups))
            scores = [cross_val_score(pipeline(c), x, y, groups=groups, cv=cv,
                                      scoring="roc_auc").mean() for c in grid]
            best_c = grid[int(np.argmax(scores))]
        pipe = pipeline(best_c).fit(x, y)
        imp, sc, lr = pipe.steps[0][1], pipe.steps[1][1], pipe.steps[2][1]
        scale = np.where(sc.scale_ > 0, sc.scale_, 1.0)
        return cls(imp.statistics_.astype(float), sc.mean_.astype(float), scale,
                   lr.coef_[0].astype(float), float(lr.intercept_[0]), float(best_c))

    def probability(self, x: np.ndarray) -> np.ndarray:
        """P(incorrect) for rows (N, F) or one row (F,)."""
        x = np.asarray(x, dtype=np.float64)
        z = (np.where(np.isnan(x), self.fill, x) - self.mean) / self.scale
        return 1.0 / (1.0 + np.exp(-(z @ self.coef + self.intercept)))

    def as_dict(self) -> dict:
        return {"fill": self.fill.tolist(), "mean": self.mean.tolist(),
                "scale": self.scale.tolist(), "coef": self.coef.tolist(),
                "intercept": self.intercept, "C": self.C}

    @classmethod
    def from_dict(cls, d: dict) -> LinearModel:
        return cls(*(np.asarray(d[k], dtype=np.float64) for k in ("fill", "mean", "scale",
                                                                  "coef")),
                   float(d["intercept"]), float(d.get("C", 1.0)))


@dataclass(frozen=True)
class Assessor:
    """Judges repetitions of one action against its template (see the module docstring).

    Attributes
    ----------
    template : Template
    model : LinearModel
    normal_mean, normal_sd : ndarray, shape (S, K, 3)
        Deviation features of training subjects' correct repetitions.
    axis_names : tuple of str
        Words for a joint's x, y, z rotation components.
    cutoff : float
        P(incorrect) at or above which a repetition is judged incorrect.
    uniform : bool
        Align with uniform joint weights instead of the template's.
    """

    template: Template
    model: LinearModel
    normal_mean: np.ndarray
    normal_sd: np.ndarray
    axis_names: tuple[str, ...]
    cutoff: float = 0.5
    uniform: bool = False
    z_min: float = 2.0
    _maker: FeatureMaker = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if self._maker is None:
            object.__setattr__(self, "_maker", FeatureMaker(self.template))

    @classmethod
    def fit(cls, template: Template, features: np.ndarray, incorrect: np.ndarray,
            groups: Sequence, *, axis_names: Sequence[str] | None = None,
            uniform: bool = False, seed: int = 1, grid: Sequence[float] = C_GRID
            ) -> Assessor:
        """Fit on feature rows of training repetitions (`FeatureMaker(template)`)."""
        maker = FeatureMaker(template)
        x = np.asarray(features, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] != len(maker.names):
            raise ValueError(f"features: expected (N, {len(maker.names)}), got {x.shape}")
        model = LinearModel.fit(x, incorrect, groups, seed, grid)
        ok = x[~np.asarray(incorrect, dtype=bool)]
        s_n, k = len(template.segment_names), len(template.joint_names)
        dev = ok[:, : s_n * k * 3].reshape(-1, s_n, k, 3)
        with warnings.catch_warnings():  # a feature NaN in every correct repetition
            warnings.simplefilter("ignore", RuntimeWarning)
            mean, sd = np.nanmean(dev, axis=0), np.nanstd(dev, axis=0)
        sd = np.where(np.isfinite(sd), np.maximum(sd, 1.0), np.inf)  # 1 degree at least
        return cls(template, model, np.nan_to_num(mean), sd,
                   tuple(axis_names or default_axis_names(template.joint_names)),
                   uniform=uniform, _maker=maker)

    @property
    def feature_names(self) -> list[str]:
        return self._maker.names

    def features(self, frames, missing=None, prefixes: Sequence[float] = (1.0,)):
        """(alignment, {prefix: feature vector}) of one repetition."""
        al = align_repetition(self.template, frames, missing, prefixes, self.uniform)
        return al, {p: self._maker.features(al, p) for p in prefixes}

    def assess(self, frames, missing=None, n_feedback: int = 3) -> Verdict:
        """Verdict, probability and feedback for one repetition (T, K, 4)."""
        al, feats = self.features(frames, missing)
        return self.verdict(feats[1.0], al.mirrored, n_feedback)

    def verdict(self, x: np.ndarray, mirrored: bool = False, n_feedback: int = 3) -> Verdict:
        """The verdict; its feedback lines say what to correct when the repetition is
        judged incorrect, and are worded as notes ("note: ...") when it is judged
        correct."""
        p = float(self.model.probability(x))
        ok = p < self.cutoff
        lines = self.feedback(x, mirrored, n_feedback)
        if ok:
            lines = [replace(d, text=f"note: {d.text}") for d in lines]
        return Verdict(ok, p, tuple(lines), mirrored)

    @property
    def motions(self) -> tuple[tuple[str, ...], ...]:
        """Per joint, the words of its x, y, z components (`motion_words`)."""
        return motion_words(self.template.mirror_rule(), self.axis_names)

    def feedback(self, x: np.ndarray, mirrored: bool = False, n: int = 3) -> list[Deviation]:
        """The `n` (joint, segment) pairs whose deviation stands out most from correct
        executions (|z| >= z_min), as `Deviation`s with a line of text each."""
        t = self.template
        s_n, k = len(t.segment_names), len(t.joint_names)
        dev = np.asarray(x[: s_n * k * 3], dtype=np.float64).reshape(s_n, k, 3)
        z = (dev - self.normal_mean) / self.normal_sd
        z = np.where(np.isfinite(z), z, 0.0)
        axis = np.argmax(np.abs(z), axis=2)  # (S, K): the axis that stands out most
        zz = np.take_along_axis(z, axis[..., None], 2)[..., 0]
        order = np.argsort(-np.abs(zz), axis=None)
        profile = self._maker.reference_profile()
        out = []
        for flat in order[:n]:
            s, j = np.unravel_index(flat, zz.shape)
            if abs(zz[s, j]) < self.z_min:
                break
            c = int(axis[s, j])
            d = float(dev[s, j, c])
            joint = _side(t, t.joint_names[j], mirrored)
            moves = float(profile[s, j, c])
            word = self.motions[j][c]
            if abs(moves) >= MOVES_DEG:
                how = "more" if np.sign(d) == np.sign(moves) else "less"
                text = f"{joint}, {t.segment_names[s]}: {abs(d):.0f} deg {how} {word} than " \
                       f"the reference"
            else:
                text = (f"{joint}, {t.segment_names[s]}: {abs(d):.0f} deg of {word} "
                        f"({'+' if d > 0 else '-'}) where the reference holds still")
            out.append(Deviation(joint, t.segment_names[s], self.axis_names[c], d,
                                 float(zz[s, j]), text, word))
        return out

    def as_dict(self) -> dict:
        return {"action": self.template.action, "model": self.model.as_dict(),
                "path_weighting": self.template.path_weighting,
                "weights": np.asarray(self.template.weights).tolist(),
                "mirror": self.template.mirror,
                "feature_names": self.feature_names,
                "normal_mean": self.normal_mean.tolist(),
                "normal_sd": np.where(np.isfinite(self.normal_sd), self.normal_sd,
                                      -1.0).tolist(),
                "axis_names": list(self.axis_names), "cutoff": self.cutoff,
                "uniform": self.uniform, "z_min": self.z_min}

    @classmethod
    def from_dict(cls, d: dict, template: Template, where: str = "assessor") -> Assessor:
        try:  # the assessor's own recursion, weights and sides, on the template's reference
            weights = template.weights if d.get("weights") is None else np.asarray(
                d["weights"], dtype=np.float64)  # files before version 2: the template's
            if weights.shape != template.weights.shape or not np.isfinite(weights).all() \
                    or (weights < 0).any():
                raise ValueError(f"weights must be {template.weights.shape[0]} finite "
                                 "values >= 0")
            template = replace(template, path_weighting=bool(d["path_weighting"]),
                               mirror=bool(d["mirror"]), weights=weights)
            maker = FeatureMaker(template)
            if list(d["feature_names"]) != maker.names:
                raise ValueError("its features do not fit the template")
            sd = np.asarray(d["normal_sd"], dtype=np.float64)
            a = cls(template, LinearModel.from_dict(d["model"]),
                    np.asarray(d["normal_mean"], dtype=np.float64),
                    np.where(sd < 0, np.inf, sd), tuple(d["axis_names"]),
                    float(d["cutoff"] if "cutoff" in d else d["threshold"]),  # version 1
                    bool(d["uniform"]), float(d["z_min"]),
                    _maker=maker)
        except (KeyError, TypeError) as exc:
            raise ValueError(f"{where}: assessor of {d.get('action')!r} is missing or has a "
                             f"bad {exc}") from None
        except ValueError as exc:
            raise ValueError(f"{where}: assessor of {d.get('action')!r}: {exc}") from None
        if a.model.coef.shape != (len(maker.names),):
            raise ValueError(f"{where}: assessor of {d.get('action')!r}: model has "
                             f"{a.model.coef.shape[0]} weights for {len(maker.names)} "
                             "features")
        return a


@dataclass
class _Rep:
    id: str
    subject: str
    correct: bool
    frames: np.ndarray
    missing: np.ndarray | None
    frame_rate: float


def _repetitions(correct: Dataset, incorrect: Dataset) -> list[_Rep]:
    return [_Rep(r.id, r.subject, ok, r.rotations, r.missing, r.frame_rate)
            for ds, ok in ((correct, True), (incorrect, False)) for r in ds]


def fit_assessor(template: Template, correct: Dataset, incorrect: Dataset,
                 subjects: Sequence[str], *, axis_names: Sequence[str] | None = None,
                 seed: int = 1, grid: Sequence[float] = C_GRID) -> Assessor:
    """An assessor of `template`'s action fit on the correct and incorrect repetitions of
    `subjects` (never the template's reference itself): the way an app makes one from
    its own recordings (C by subject-grouped cross-validation over `grid`)."""
    keep = set(subjects)
    reps = [r for r in _repetitions(correct, incorrect)
            if r.subject in keep and r.id != template.reference_id]
    maker = FeatureMaker(template)
    x = np.array([maker.features(align_repetition(template, r.frames, r.missing))
                  for r in reps])
    return Assessor.fit(template, x, [not r.correct for r in reps], [r.subject for r in reps],
                        axis_names=axis_names, seed=seed, grid=grid)
