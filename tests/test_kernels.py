"""The workflow's numpy pin: every dispatched kernel off, the user's own choices kept."""

import os
import subprocess
import sys

from wooedtw.study import kernels


def test_pin_disables_every_dispatched_feature_and_keeps_the_users():
    env = kernels.pinned_environment({kernels.ENV: "AVX512_SPR,X86_V4"})
    words = env.get(kernels.ENV, "").split()
    assert words[:2] == ["AVX512_SPR", "X86_V4"]
    assert set(kernels.dispatched()) <= set(words)
    assert len(words) == len(set(words))


def test_a_process_started_with_the_pin_runs_on_numpy_baseline():
    env = kernels.pinned_environment({})
    code = ("from wooedtw.study import kernels; import numpy as np; "
            "from numpy._core._multiarray_umath import __cpu_features__ as f; "
            "print(kernels.numpy_pinned(), any(f[k] for k in kernels.dispatched()))")
    out = subprocess.run([sys.executable, "-c", code], env={**os.environ, **env},
                         capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "False"], out.stderr
