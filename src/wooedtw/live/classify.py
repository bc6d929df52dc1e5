"""Which action a detected repetition is: a classifier on its absolute poses.

The detector compares rotations relative to the person's rest pose, which removes how the
arms are held throughout an exercise (overhead in UI-PRMD's deep squat, not in its sit to
stand): the cue that tells such actions apart. The classifier sees the absolute rotations
of the whole repetition: per joint, the sign-aligned mean quaternion, the largest
rotation away from the first frame and the pose at the repetition's peak (the frame
furthest from the first). A scikit-learn logistic regression on standardised features,
fit on training subjects' repetitions; its coefficients travel in the templates file, so a
monitor needs no pickled model.

The peak pose is what tells UI-PRMD's deep squat from its sit to stand, which start alike:
subject-grouped 5-fold accuracy on the three actions' recordings (whole and first halves)
0.937 without it (C = 1), 0.972 with it (C = 0.1). It learns from whole repetitions and
their first halves and thirds (`PREFIXES`), because the monitor asks it from the moment a
repetition is detected: on the UI-PRMD sessions that halved the frames labelled with the
wrong action (0.096 -> 0.050 of all frames, docs/live.md). At detection itself the monitor
asks a second model (`early`), fit on first quarters and fifths (`EARLY_PREFIXES`): the
window it sees then is mostly the rest before the movement, unlike any window the main
model learnt from (UI-PRMD sessions: live label agreement 0.686 -> 0.706, every other
figure the same). Training the main model on them too cost accuracy at the end (0.982 ->
0.970).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: feature sets: 1 = mean quaternion and largest angle (K * 5), 2 = also the peak pose (K * 9)
FEATURES = 2
#: shares of each training repetition the classifier learns from: the monitor asks it as
#: soon as a repetition is detected (about a third in), half-way and at the end
PREFIXES = (1.0, 0.5, 0.35)
#: shares the model asked at detection (`ActionClassifier.early`) learns from
EARLY_PREFIXES = (0.25, 0.2)


def features(frames: np.ndarray, version: int = FEATURES) -> np.ndarray:
    """Features of one repetition (T, K, 4): mean quaternion per joint (sign-aligned to the
    first frame, normalised; w made non-negative), the largest angle (radians) from the
    first frame and, with `version` 2, the pose of the frame furthest from the first
    (the mean over joints of the angle; w non-negative): K * 5 or K * 9 values."""
    q = np.asarray(frames, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    dots = np.einsum("tkc,kc->tk", q, q[0])
    sign = np.where(dots < 0, -1.0, 1.0)
    mean = (q * sign[..., None]).mean(axis=0)
    mean /= np.linalg.norm(mean, axis=-1, keepdims=True)
    mean *= np.where(mean[:, :1] < 0, -1.0, 1.0)
    angle = 2 * np.arccos(np.clip(np.abs(dots), 0, 1))
    parts = [mean.ravel(), angle.max(axis=0)]
    if version >= 2:
        pose = q[int(np.argmax(angle.mean(axis=1)))]
        parts.append((pose * np.where(pose[:, :1] < 0, -1.0, 1.0)).ravel())
    return np.concatenate(parts)


@dataclass(frozen=True)
class ActionClassifier:
    """Multinomial logistic regression on standardised `features` (inference in numpy);
    `early`, if set, is the model for the first call at detection (`predict(early=True)`)."""

    classes: tuple[str, ...]
    mean: np.ndarray
    scale: np.ndarray
    coef: np.ndarray
    intercept: np.ndarray
    version: int = FEATURES
    early: ActionClassifier | None = None

    @classmethod
    def fit(cls, repetitions: dict[str, list[np.ndarray]], c: float = 0.1,
            seed: int = 1, prefixes: tuple[float, ...] = PREFIXES,
            early: tuple[float, ...] | None = EARLY_PREFIXES) -> ActionClassifier:
        """From each action's training repetitions (frames (T, K, 4) each), learning from
        their first `prefixes` shares; with `early`, also the model for detection, from
        those shares."""
        from sklearn.linear_model import LogisticRegression
        from sklearn.preprocessing import StandardScaler

        names = tuple(repetitions)
        if len(names) < 2:
            raise ValueError("classifier: needs repetitions of at least two actions")
        x = np.array([features(f[:max(2, int(len(f) * p))]) for a in names
                      for f in repetitions[a] for p in prefixes])
        y = np.array([i for i, a in enumerate(names) for _ in repetitions[a] for _ in prefixes])
        scaler = StandardScaler().fit(x)
        model = LogisticRegression(C=c, max_iter=2000, random_state=seed).fit(
            scaler.transform(x), y)
        coef, intercept = model.coef_, model.intercept_
        if len(names) == 2:  # binary: sklearn keeps one row; make it two
            coef = np.vstack([-coef[0] / 2, coef[0] / 2])
            intercept = np.array([-intercept[0] / 2, intercept[0] / 2])
        scale = np.where(scaler.scale_ > 0, scaler.scale_, 1.0)
        first = cls.fit(repetitions, c, seed, early, None) if early else None
        return cls(names, scaler.mean_, scale, coef, intercept, early=first)

    def probabilities(self, frames: np.ndarray) -> dict[str, float]:
        z = (features(frames, self.version) - self.mean) / self.scale
        logits = self.coef @ z + self.intercept
        p = np.exp(logits - logits.max())
        p /= p.sum()
        return dict(zip(self.classes, p.tolist(), strict=True))

    def predict(self, frames: np.ndarray, early: bool = False) -> str:
        """The most probable action; with `early`, by the model for detection if there
        is one."""
        if early and self.early is not None:
            return self.early.predict(frames)
        p = self.probabilities(frames)
        return max(p, key=p.get)

    def as_dict(self) -> dict:
        extra = {} if self.early is None else {"early": self.early.as_dict()}
        return {"classes": list(self.classes), "mean": self.mean.tolist(),
                "scale": self.scale.tolist(), "coef": self.coef.tolist(),
                "intercept": self.intercept.tolist(), "features": self.version, **extra}

    @classmethod
    def from_dict(cls, d: dict) -> ActionClassifier:
        version = int(d.get("features", 1))  # files before the peak pose: version 1
        if version not in (1, 2):
            raise ValueError(f"classifier features version {version}, this reads 1 and 2")
        early = cls.from_dict(d["early"]) if d.get("early") else None  # older files: none
        return cls(tuple(d["classes"]), np.asarray(d["mean"]), np.asarray(d["scale"]),
                   np.asarray(d["coef"]), np.asarray(d["intercept"]), version, early)
