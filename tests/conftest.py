import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import settings

from wooedtw.bench import smooth_motion  # noqa: F401  (re-exported for the tests)

# generated inputs: the same examples on every run (CI reproduces a failure exactly);
# HYPOTHESIS_PROFILE=explore draws new ones
settings.register_profile("ci", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def random_rotations(rng, n, k):
    """Uniform random unit quaternions, (n, k, 4)."""
    q = rng.normal(size=(n, k, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


#: UI-PRMD recordings, read in place (never copied into the repository).
UIPRMD = Path(os.environ.get("WOOEDTW_UIPRMD",
                           Path(__file__).resolve().parents[2] / "shared" / "data" / "ui-prmd"))
needs_uiprmd = pytest.mark.skipif(not (UIPRMD / "vicon").is_dir(),
                                  reason=f"UI-PRMD data not found at {UIPRMD}")
