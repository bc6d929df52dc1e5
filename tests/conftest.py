import numpy as np
import pytest


def random_rotations(rng, n, k):
    """Uniform random unit quaternions, (n, k, 4)."""
    q = rng.normal(size=(n, k, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def smooth_motion(rng, n, k, speed=1.0):
    """A smooth random movement: joint rotations about fixed axes with sine angles."""
    axes = rng.normal(size=(k, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    t = np.linspace(0, np.pi * speed, n)[:, None]
    amp = rng.uniform(0.2, 1.5, size=k)
    phase = rng.uniform(0, np.pi, size=k)
    angle = amp * np.sin(t + phase)
    q = np.empty((n, k, 4))
    q[..., 0] = np.cos(angle / 2)
    q[..., 1:] = np.sin(angle / 2)[..., None] * axes
    return q


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
