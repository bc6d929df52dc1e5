"""The executions of a template session found from its annotated ones
(`wooedtw.data.other_executions`): on a generated session of three kinds of one movement
(correct, too fast, low amplitude), three of each, one of each annotated."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wooedtw.data.annotations import Annotations
from wooedtw.data.other_executions import other_executions

KINDS = ("correct", "too fast", "low amplitude")


def turn(angle_deg: np.ndarray, axis) -> np.ndarray:
    """(n, 4) quaternions turning about `axis` by the angles."""
    half = np.radians(angle_deg) / 2
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.concatenate([np.cos(half)[:, None], np.sin(half)[:, None] * axis], axis=1)


def execution(rng, n: int, amplitude: float) -> np.ndarray:
    """One execution, (n, 2, 4): out and back, two channels about their own axes, a
    little jitter of tempo and size."""
    phase = np.linspace(0, 1, n)
    bump = np.sin(np.pi * phase) ** 2 * amplitude * rng.uniform(0.93, 1.07)
    return np.stack([turn(bump, (1, 0, 0)), turn(0.6 * bump, (0, 1, 0.3))], axis=1)


def rest(rng, n: int) -> np.ndarray:
    return np.stack([turn(rng.normal(0, 0.5, n), (1, 0, 0)),
                     turn(rng.normal(0, 0.5, n), (0, 1, 0.3))], axis=1)


def session(rng, annotated=(1, 0, 2)):
    """Rest, three correct executions (60 degrees, about 100 frames), rest, three too
    fast (about 50), rest, three of low amplitude (25 degrees, about 100); which of each
    is annotated by `annotated`. Returns the frames, the anchors and every execution."""
    parts, spans, kinds = [rest(rng, 30)], [], []
    t = 30
    for kind, (length, amp) in zip(KINDS, ((100, 60), (50, 60), (100, 25)), strict=True):
        for _ in range(3):
            n = int(length * rng.uniform(0.9, 1.1))
            parts.append(execution(rng, n, amp))
            spans.append((t, t + n - 1))
            kinds.append(kind)
            t += n
        gap = int(rng.integers(40, 60))
        parts.append(rest(rng, gap))
        t += gap
    picked = [3 * k + annotated[k] for k in range(3)]
    notes = Annotations(np.array([spans[i][0] for i in picked]),
                        np.array([spans[i][1] for i in picked]), ("a",) * 3, KINDS)
    return np.concatenate(parts), notes, spans, kinds, picked


def _all_found(seed, annotated) -> bool:
    rng = np.random.default_rng(seed)
    frames, notes, spans, kinds, picked = session(rng, annotated)
    got = other_executions(frames, notes)
    want = [(s, k) for i, (s, k) in enumerate(zip(spans, kinds, strict=True))
            if i not in picked]
    return (len(got) == 6 and list(got.kind) == [k for _, k in want]
            and set(got.label) == {"a"}
            and all(abs(first - a) <= 8 and abs(last - b) <= 8 for (a, b), first, last
                    in zip((s for s, _ in want), got.first, got.last, strict=True)))


def test_the_other_two_of_each_kind_are_found_in_nearly_every_session():
    # every one in time order, named right, within 8 frames of the truth: 90 of these 100
    # (the others lose one to a short match in a rest; half the annotated length is allowed)
    draws = np.random.default_rng(11)
    cases = [(int(draws.integers(0, 2**32 - 1)), tuple(int(a) for a in draws.integers(0, 3, 3)))
             for _ in range(100)]
    found = sum(_all_found(seed, annotated) for seed, annotated in cases)
    assert found >= 85, f"{found} of {len(cases)} sessions with every execution found"


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), annotated=st.tuples(*[st.integers(0, 2)] * 3))
def test_what_is_found_is_within_the_rule(seed, annotated):
    rng = np.random.default_rng(seed)
    frames, notes, spans, kinds, picked = session(rng, annotated)
    got = other_executions(frames, notes)
    assert len(got) <= 6 and list(got.first) == sorted(got.first)
    marked = [(int(a), int(b)) for a, b in zip(notes.first, notes.last, strict=True)]
    for first, last in zip(got.first, got.last, strict=True):
        assert 0 <= first < last < len(frames)
        assert all(last < a or first > b for a, b in marked)  # none on an annotated one


def test_fewer_when_the_session_holds_fewer(rng):
    frames, notes, spans, kinds, picked = session(rng)
    assert len(other_executions(frames, notes, per_kind=1)) == 3
    assert len(other_executions(frames, notes, per_kind=0)) == 0


def test_bad_input_is_refused(rng):
    frames, notes, *_ = session(rng)
    with pytest.raises(ValueError, match="frames: expected shape"):
        other_executions(frames[:, :, :3], notes)
    with pytest.raises(ValueError, match="per_kind: a count"):
        other_executions(frames, notes, per_kind=-1)
    with pytest.raises(ValueError, match="type_cost"):
        other_executions(frames, notes, type_cost=-1)
    far = Annotations(np.array([10]), np.array([len(frames) + 5]), ("a",), ("correct",))
    with pytest.raises(ValueError, match="notes: execution 0"):
        other_executions(frames, far)
