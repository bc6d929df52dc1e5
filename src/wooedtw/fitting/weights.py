"""Joint weights: the variance baseline and the CMA-ES optimisation of WOOE-DTW, and per
action the weights of one's own executions by either rule (`own_weights_of`)."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..data.recording import Recording
from ..data.rotations import from_wxyz
from ..dtw.batch import BatchEvaluator
from ..live.own import chosen
from ..settings import Settings
from . import fixed_order


def variance_weights(recordings: Sequence[Recording]) -> np.ndarray:
    """The variance baseline (as the paper describes it for related work).

    For each recording: the variance over time of roll, pitch and yaw of every joint
    (scipy's extrinsic ``xyz`` Euler angles, unwrapped over time), divided by the largest of
    these variances in that recording; averaged over the recordings; a joint's weight is
    the largest of its three.
    """
    if not recordings:
        raise ValueError("recordings: need at least one recording for variance weights")
    shares = []
    for r in recordings:
        t, k, _ = r.rotations.shape
        eul = from_wxyz(r.rotations.reshape(-1, 4)).as_euler("xyz").reshape(t, k, 3)
        var = np.unwrap(eul, axis=0).var(axis=0)
        top = var.max()
        shares.append(var / top if top > 0 else var)
    return np.mean(shares, axis=0).max(axis=1)


@dataclass(frozen=True)
class CMAConfig(Settings):
    """The paper's CMA-ES settings (every field is a config key)."""

    section: ClassVar[str] = "cma"

    iterations: int = 300  #: generations
    popsize: int = 12  #: offspring per generation
    parents: int = 6  #: parents (CMA_mu)
    sigma0: float = 0.02  #: initial step size
    x0: float = 1.0  #: initial weight of every joint
    seed: int = 1  #: pycma seed (0 would mean "from the clock": refused)
    #: searches per fold in a study, seeded seed, seed + 1, ... (one search runs one seed)
    seeds: int = 1
    fractions: tuple[float, ...] = tuple(np.round(np.arange(1, 21) / 20, 2))  #: prefixes
    dtype: str = "float32"  #: precision of the batch evaluator

    def check(self) -> None:
        if self.seed <= 0:
            raise ValueError(f"seed: must be a positive integer (0 means 'from the clock'), "
                             f"got {self.seed}")
        if not 1 <= self.seeds <= 100:
            raise ValueError(f"seeds: must be in [1, 100], got {self.seeds}")
        if not 1 <= self.iterations <= 100_000:
            raise ValueError(f"iterations: must be in [1, 100000], got {self.iterations}")
        if not 2 <= self.popsize <= 1000:
            raise ValueError(f"popsize: must be in [2, 1000], got {self.popsize}")
        if not 1 <= self.parents <= self.popsize:
            raise ValueError(f"parents: must be in [1, popsize {self.popsize}], got "
                             f"{self.parents}")
        if not self.sigma0 > 0:
            raise ValueError(f"sigma0: must be positive, got {self.sigma0}")
        if not self.fractions or any(not 0 < f <= 1 for f in self.fractions):
            raise ValueError(f"fractions: shares in (0, 1], got {list(self.fractions)}")
        if self.dtype not in ("float32", "float64"):
            raise ValueError(f"dtype: float32 or float64, got {self.dtype!r}")



@dataclass
class CMAResult:
    weights: np.ndarray  #: best weight vector evaluated
    fitness: float  #: its summed alignment error
    initial_fitness: float  #: summed error of uniform weights (x0)
    history: list[dict] = field(default_factory=list)  #: per iteration: best, median, sigma


def optimise_weights(pairs: Sequence, cfg: CMAConfig | None = None, *,
                     path_weighting: bool = False, diagonal_weight: float = 1.0,
                     end: str | None = None,
                     progress: Callable[[str], None] | None = None) -> CMAResult:
    """Optimise joint weights with CMA-ES to minimise the summed alignment error.

    Parameters
    ----------
    pairs : sequence of (query, reference, query_segments, reference_segments)
        The training recordings against the fold's reference.
    cfg : CMAConfig
        pycma settings; the fitness is the summed ``1 - quality`` over pairs and
        `cfg.fractions`, open-end with the given recursion (the paper: path weighting;
        `end` as in `BatchEvaluator`).

    Notes
    -----
    Weights stay non-negative through pycma's bounds ``[0, inf)`` (its default
    ``BoundTransform`` maps every candidate into the domain before it is evaluated). The
    returned weights are the best candidate evaluated in any generation. pycma's own
    termination criteria are switched off so that exactly `cfg.iterations` generations run
    (the fitness is piecewise constant, so "flat fitness" would otherwise stop it early).
    pycma's products and eigendecomposition run in `fixed_order` (summed in index order,
    cyclic Jacobi), so the search does not depend on the CPU's BLAS kernels.
    """
    cfg = cfg or CMAConfig()
    cfg.validated()
    ev = BatchEvaluator(pairs, cfg.fractions, path_weighting=path_weighting,
                        diagonal_weight=diagonal_weight, end=end, dtype=np.dtype(cfg.dtype))
    k = ev.n_joints
    x0 = np.full(k, float(cfg.x0))
    initial = float(ev.error(x0[None, :])[0])
    opts = {
        "popsize": cfg.popsize, "CMA_mu": cfg.parents, "maxiter": cfg.iterations,
        "seed": cfg.seed, "bounds": [0, None], "verbose": -9, "verb_log": 0,
        "verb_disp": 0, "tolfun": 0, "tolfunhist": 0, "tolx": 0, "tolfunrel": 0,
        "tolflatfitness": 10**9, "tolstagnation": 10**9, "tolconditioncov": np.inf,
        "CMA_eigenmethod": fixed_order.eigh,
    }
    with fixed_order.fixed_order_cma() as cma:
        return _search(cma.CMAEvolutionStrategy(x0, cfg.sigma0, opts), ev, cfg, x0, initial,
                       progress)


def _search(es, ev, cfg, x0, initial, progress) -> CMAResult:
    best_w, best_f = x0.copy(), initial
    history = []
    say = progress or (lambda msg: print(msg, file=sys.stderr, flush=True))
    for it in range(1, cfg.iterations + 1):
        xs = es.ask()
        w = np.clip(np.asarray(xs), 0.0, None)  # already in bounds; clip rounding only
        f = ev.error(w)
        es.tell(xs, f.tolist())
        j = int(np.argmin(f))
        if f[j] < best_f:
            best_f, best_w = float(f[j]), w[j].copy()
        history.append({"iteration": it, "best": float(f.min()), "median": float(np.median(f)),
                        "best_so_far": best_f, "sigma": float(es.sigma)})
        if it == 1 or it % 10 == 0 or it == cfg.iterations:
            say(f"cma: iteration {it}/{cfg.iterations} best so far {best_f:.3f} "
                f"(uniform {initial:.3f}, sigma {es.sigma:.4f})")
    return CMAResult(weights=best_w, fitness=best_f, initial_fitness=initial, history=history)


def own_weights_of(datasets, use, rule: str, iterations: int = 300, progress=None):
    """Per action the joint weights of rule ``cma`` (CMA-ES on the action's other
    executions against its first template, plain OE-DTW, the study's settings) or
    ``variance`` (`variance_weights` of its executions); any other rule is the live
    layer's (`wooedtw.live.own`)."""
    if rule == "variance":
        return {a: variance_weights(list(ds)) for a, ds in datasets.items()}
    if rule != "cma":
        return rule
    out = {}
    for a, ds in datasets.items():
        ref = chosen(ds, use)[0]
        pairs = [(r.rotations, ref.rotations, r.segments, ref.segments) for r in ds
                 if r.id != ref.id]
        if not pairs:
            raise ValueError(f"--weights cma: {a} has one execution only (nothing to "
                             "optimise on)")
        res = optimise_weights(pairs, CMAConfig(iterations=iterations), progress=progress)
        out[a] = res.weights
    return out
