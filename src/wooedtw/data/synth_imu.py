"""Synthetic inertial recordings as a user brings them, for docs/own-recordings.md's walk.

``wooedtw synth-imu FOLDER`` (`write_recordings`) writes
``FOLDER/recordings/<subject>_<session>.csv`` and ``FOLDER/labels/<same>.csv``: per session
a CSV of two 6-axis units (wrist, upper arm; no magnetometer) in raw integer counts of a
serial log (+-2 g at 16384 per g, +-250 deg/s at 131 per deg/s), about 24 Hz with jittery
time stamps, sessions that start mid-exercise; per session a label file of start_s, end_s
and label. Three arm exercises of the same arm (curl, lateral raise, press), five
executions each back to back, idle between; subjects p1 and p2, sessions s1 and s2.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .files import atomic_write_csv, folder_in_place

RATE = 24.0
ACC_COUNTS = 16384 / 9.80665  # per m/s^2
GYR_COUNTS = 131 * 180 / np.pi  # per rad/s
#: per exercise: per unit (wrist, arm) the axis it turns about and its peak angle (deg)
EXERCISES = {"curl": (("y", 130.0), ("y", 10.0)),
             "lateral raise": (("x", 80.0), ("x", 80.0)),
             "press": (("z", 60.0), ("y", 120.0))}
AXIS = {"x": 0, "y": 1, "z": 2}


def _rotate(g: np.ndarray, axis: str, angle: np.ndarray) -> np.ndarray:
    """Gravity (3,) seen by a unit turned by `angle` (T,) radians about `axis`."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.repeat(g[None], len(angle), axis=0).astype(float)
    i, j = [k for k in range(3) if k != AXIS[axis]]
    out[:, i] = c * g[i] - s * g[j]
    out[:, j] = s * g[i] + c * g[j]
    return out


def session(rng, tempo: float, amplitude: float, order: list[str]):
    """One session's samples (T, 2, 6) in SI units, sample times and labels."""
    labels = []
    angle = {u: np.zeros(0) for u in range(2)}
    now = 0.0

    def add(seconds, profile):  # profile(s in [0, 1)) -> per unit angle (deg)
        nonlocal now
        n = max(1, int(round(seconds * RATE)))
        s = np.arange(n) / n
        for u in range(2):
            angle[u] = np.concatenate([angle[u], profile(s, u)])
        now += n / RATE
        return n

    def bump(name, scale):
        def profile(s, u):
            return EXERCISES[name][u][1] * scale * np.sin(np.pi * s) ** 2
        return profile

    def idle(s, u):
        return 3.0 * np.sin(2 * np.pi * s * rng.uniform(0.2, 0.5) + u)

    # starts mid-exercise: the second half of an unlabelled execution
    first = order[0]
    d = rng.uniform(2.2, 3.0) * tempo
    add(d / 2, lambda s, u: EXERCISES[first][u][1] * amplitude * np.sin(
        np.pi * (0.5 + s / 2)) ** 2)
    for name in order:
        add(rng.uniform(3.0, 5.0), idle)
        for _ in range(5):
            d = rng.uniform(2.2, 3.0) * tempo
            start = now
            add(d, bump(name, amplitude * rng.uniform(0.88, 1.1)))
            labels.append((round(start, 3), round(now, 3), name))
            if rng.random() < 0.5:
                add(rng.uniform(0.05, 0.3), idle)
    add(3.0, idle)
    n = len(angle[0])
    # which axis each unit turns about, frame by frame (the exercise of each stretch)
    turn_axis = [np.full(n, "y", dtype=object) for _ in range(2)]
    for a, b, name in labels:
        i, j = int(round(a * RATE)), int(round(b * RATE))
        for u in range(2):
            turn_axis[u][i:j] = EXERCISES[name][u][0]
    head = int(round(d / 2 * RATE))
    for u in range(2):
        turn_axis[u][:head] = EXERCISES[first][u][0]
    samples = np.zeros((n, 2, 6))
    g = np.array([0.0, 0.0, 9.80665])
    for u in range(2):
        ang = np.radians(angle[u])
        rate = np.gradient(ang) * RATE
        for ax in ("x", "y", "z"):
            here = turn_axis[u] == ax
            if here.any():
                samples[here, u, 0:3] = _rotate(g, ax, ang[here])
                samples[here, u, 3 + AXIS[ax]] = rate[here]
        samples[:, u, 0:3] += rng.normal(0, 0.15, (n, 3))
        samples[:, u, 3:6] += rng.normal(0, 0.03, (n, 3))
    # time stamps of a serial log: about 24 Hz, each step off by up to 35 %
    steps = (1 / RATE) * (1 + rng.uniform(-0.35, 0.35, n))
    times = np.concatenate([[0.0], np.cumsum(steps[:-1])])
    # labels in the log's clock: the stamp of each labelled frame
    labels = [(float(times[min(int(round(a * RATE)), n - 1)]),
               float(times[min(int(round(b * RATE)), n - 1)]), name) for a, b, name in labels]
    return samples, times, labels


def write_recordings(folder, subjects=("p1", "p2"), sessions=("s1", "s2"), seed=7) -> Path:
    """Write ``folder/recordings/<subject>_<session>.csv`` and ``folder/labels/<same>.csv``.

    Parameters
    ----------
    folder : path
        Where the two folders go (made if missing; each replaced as a whole).
    subjects, sessions : sequence of str
        Subject and session names; a file per pair.
    seed : int
        Seeds every random choice.

    Returns
    -------
    Path
        `folder`.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    tables = {}
    for subject in subjects:
        tempo, amplitude = rng.uniform(0.85, 1.15), rng.uniform(0.85, 1.1)
        for name in sessions:
            order = list(rng.permutation(list(EXERCISES)))
            x, times, labels = session(rng, tempo, amplitude, order)
            cols = {"time": np.round(times, 4)}
            for u, unit in enumerate(("wrist", "arm")):
                for k, axis in enumerate("xyz"):
                    cols[f"{unit}_acc_{axis}"] = np.round(x[:, u, k] * ACC_COUNTS).astype(int)
                for k, axis in enumerate("xyz"):
                    cols[f"{unit}_gyr_{axis}"] = np.round(x[:, u, 3 + k] * GYR_COUNTS).astype(
                        int)
            stem = f"{subject}_{name}"
            tables[stem] = (pd.DataFrame(cols),
                            pd.DataFrame(labels, columns=["start_s", "end_s", "label"]))
    for part, k in (("recordings", 0), ("labels", 1)):
        with folder_in_place(folder / part) as tmp:
            for stem, frames in tables.items():
                atomic_write_csv(tmp / f"{stem}.csv", frames[k])
    return folder

