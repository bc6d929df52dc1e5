"""wooedtw: Weight-Optimized Open-End Dynamic Time Warping for human motion.

Align an input movement (joint rotations as unit quaternions) with a reference movement,
offline or one frame at a time, and measure how well segments line up.

Main entry points
-----------------
local_cost
    Weighted quaternion distance matrix M(i, j) = sum_d w_d (1 - |q_i,d . r_j,d|).
align
    Offline DTW, Open-End DTW, with path-length weighting and/or a diagonal penalty.
OnlineAligner
    The same alignment one input frame at a time, O(m K) per frame.
Band
    A window for open-end alignment from the elapsed frames and a typical tempo.
MultiReferenceAligner
    Several references side by side online, the estimate from the best fitting one.
alignment_quality
    Share of path pairs whose segment labels agree (1 - the paper's error).
BatchEvaluator
    Summed alignment error of many pairs for a batch of weight vectors (CMA-ES).
Monitor
    Find, follow and tell apart repetitions of several actions in a live stream
    (`wooedtw.live`).
"""

# The public names are loaded on first use (PEP 562): ``import wooedtw`` itself imports
# no numba, so a command line can answer Ctrl-C from its first instant with one line.
_NAMES = {
    "Alignment": "dtw.alignment", "Band": "dtw.alignment", "align": "dtw.alignment",
    "local_cost": "dtw.alignment", "BatchEvaluator": "dtw.batch",
    "prefix_length": "dtw.batch", "alignment_quality": "dtw.labels",
    "transfer_labels": "dtw.labels", "warp": "dtw.labels", "warp_indices": "dtw.labels",
    "OnlineAligner": "dtw.online", "MultiReferenceAligner": "dtw.references",
    "Monitor": "live",
}

__all__ = [
    "Alignment",
    "Band",
    "BatchEvaluator",
    "Monitor",
    "MultiReferenceAligner",
    "OnlineAligner",
    "align",
    "alignment_quality",
    "local_cost",
    "prefix_length",
    "transfer_labels",
    "warp",
    "warp_indices",
]
__version__ = "0.5.0"

# The modules that lived at the top before the layers became subpackages: reachable as
# attributes still (``from wooedtw import synth``, ``wooedtw.scoring.METHODS``), loaded
# on first use; new code imports them from their layer.
_MOVED = {
    "synth": "data.synth", "recording": "data.recording",
    "rotations": "data.rotations", "skeleton": "data.skeleton",
    "segmenting": "data.segmenting", "features": "data.features",
    "scoring": "study.scoring", "folds": "study.folds", "weights": "fitting.weights",
    "references": "dtw.references", "labels": "dtw.labels", "alignment": "dtw.alignment",
    "online": "dtw.online", "batch": "dtw.batch",
}


def __getattr__(name):
    import importlib

    if name in _NAMES:
        value = getattr(importlib.import_module(f".{_NAMES[name]}", __name__), name)
        globals()[name] = value  # once loaded, an attribute like any other
        return value
    if name in _MOVED:
        return importlib.import_module(f".{_MOVED[name]}", __name__)
    raise AttributeError(f"module 'wooedtw' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_NAMES) | set(_MOVED))
