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


#: tests of more than about ten seconds each (the workflow run end to end, whole real data
#: sets, the README's workflow commands as dry runs): marked ``slow``, run by `.ci/run`
#: after the README's test command, which leaves them out (README, "Quick start")
SLOW_FILES = ("test_workflow.py", "test_monitor_events.py")
SLOW_TESTS = (
    "test_cmu_sessions_reach_the_issues_figures_with_the_defaults",
    "test_uiprmd_incorrect_executions_are_labelled_and_refusals_reported",
    "test_real_deep_squat_study_matches_its_baseline",
    "test_assessment_protocol_on_synthetic_faults",
    "test_pelvis_preset_keeps_the_labels_of_m01_m03_m05",
    "test_workflow_refuses_noise_before_the_study",
    "test_synth_default_scale_and_determinism",
    "test_uiprmd_vicon_axes_are_what_the_estimate_gives",
    "test_uiprmd_zero_filled_triples_are_missing_not_angles",
    "test_noise_is_refused_on_real_recordings",
    "test_workflow_commands_are_valid_dry_runs",
    "test_workflow_checks_the_signal_before_any_job",
    "test_repcount_study_keeps_its_figures",
)


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.path.name in SLOW_FILES or item.originalname in SLOW_TESTS:
            item.add_marker(pytest.mark.slow)
