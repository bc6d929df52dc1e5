"""`wooedtw bench`: speed of the online aligner and the batch evaluator, side by side with
the peer pipeline a user would write (NumPy cost matrix + dtw-python open-end DTW).

Every figure is a median over repeated runs in the same process, after compilation, so that
the ratios compare like with like on the same machine at the same moment.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
from numba import njit

from .dtw.alignment import local_cost
from .dtw.batch import BatchEvaluator, prefix_length
from .dtw.labels import alignment_quality
from .dtw.online import OnlineAligner
from .study.timing import measure


def smooth_motion(rng: np.random.Generator, n: int, k: int, speed: float = 1.0) -> np.ndarray:
    """A smooth random movement (n, k, 4): each joint turns about a fixed axis with a sine
    angle. Timing data only; the realistic squat generator is `wooedtw.data.synth`."""
    axes = rng.normal(size=(k, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    t = np.linspace(0, np.pi * speed, n)[:, None]
    angle = rng.uniform(0.2, 1.5, size=k) * np.sin(t + rng.uniform(0, np.pi, size=k))
    q = np.empty((n, k, 4))
    q[..., 0] = np.cos(angle / 2)
    q[..., 1:] = np.sin(angle / 2)[..., None] * axes
    return q


@njit(cache=True)
def _multiply_chain(n):
    x = 1.0
    for _ in range(n):
        x = x * 1.0000001  # each multiply waits for the last: latency, not throughput
    return x


def machine_clock(n: int = 20_000_000) -> float:
    """Estimated core clock in Hz: the time of a dependent float64 multiply, which takes
    3 cycles on current x86-64 cores (AMD Zen, Intel since Skylake). Printed with the
    benchmark so that figures from different machines can be compared."""
    _multiply_chain(10)
    t = _median_time(lambda: _multiply_chain(n), 3)
    return 3 * n / t


def _segments(n: int, parts: int = 5) -> np.ndarray:
    return np.minimum(np.arange(n) * parts // n, parts - 1)


def _median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _per_push(reset, push, frames, repeats: int) -> float:
    """Median time of one `push` over `repeats` passes through `frames`, each after
    `reset` (a few pushes first compile outside the measured loop)."""
    for f in frames[:5]:
        push(f)
    times = []
    for _ in range(repeats):
        reset()
        for f in frames:
            t0 = time.perf_counter()
            push(f)
            times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _peer():
    try:
        import dtw
    except ImportError:  # the peer is a dev dependency
        return None
    pattern = dtw.StepPattern(dtw.symmetric1.mx, hint="N")

    def open_end(cost):
        res = dtw.dtw(cost, step_pattern=pattern, open_end=True)
        return np.column_stack([res.index1, res.index2])

    return open_end


def bench_online(m=600, k=19, n=600, repeats=5, seed=1):
    """Per-frame update and backtrace times of `OnlineAligner` (path-length weighting)."""
    rng = np.random.default_rng(seed)
    ref = smooth_motion(rng, m, k)
    query = smooth_motion(rng, n, k, 1.1)

    def per_frame(al):
        for f in query[:5]:
            al.push(f)
        al.path()  # compile the backtrace too, outside the measured loop
        return _per_push(lambda: al.reset(capacity=n), al.push, query, repeats)

    fast = per_frame(OnlineAligner(ref, path_weighting=True, dtype=np.float32))
    al = OnlineAligner(ref, path_weighting=True)
    push = [per_frame(al)]
    rows = [("online update per frame (median)", push[0]),
            ("online update per frame, dtype=float32 (median)", fast)]
    # backtraces right after the push that reached the fraction, as a live user would call
    # them (D, L and step codes are then no longer in the core's caches)
    lat = measure(ref, [query], repeats=4 * repeats, reference_lengths=())
    back = lat[lat["measure"] == "backtrace"].set_index("fraction")["median_us"]
    for frac in (0.2, 0.6, 1.0):
        rows.append((f"backtrace at {frac:.0%} of the input", back[frac] * 1e-6))
    rows.append(("update + backtrace at 100%", rows[0][1] + rows[-1][1]))
    prefix = f"{n}-frame input against the {m}-frame reference"
    peer = _peer()
    if peer is not None:
        cost = local_cost(query, ref)
        t_peer = _median_time(lambda: peer(cost), 15)
        t_peer_full = _median_time(lambda: peer(local_cost(query, ref)), 15)
        rows.append((f"dtw-python open-end, {prefix} (cost given)", t_peer))
        rows.append(("dtw-python open-end incl. NumPy cost matrix", t_peer_full))
        rows.append(("ratio dtw-python (cost given) / update", t_peer / rows[0][1]))
    return rows


def bench_extensions(m=600, k=19, n=600, repeats=5, seed=5):
    """Per-frame cost online of the paper's future work (the extension methods): plain
    OE-DTW (`oe-cma`'s recursion) and WOOE-DTW with and without the band, with the
    turning pseudo-joints (computed per frame, `features.TurningStream`, then 2 K joints),
    with the PCA pose (projected per frame, 8 components) and with 3 and 5 references
    side by side (`references.MultiReferenceAligner`)."""
    from .data.features import PosePCA, TurningStream
    from .data.recording import Recording
    from .dtw.alignment import Band
    from .dtw.references import MultiReferenceAligner

    rng = np.random.default_rng(seed)
    refs = [smooth_motion(rng, m, k) for _ in range(5)]
    query = smooth_motion(rng, n, k, 1.1)
    band = Band(n, 1.5, 0.05)

    def per_frame(reset, push):
        return _per_push(reset, push, query, repeats)

    def aligner(ref, **kw):
        al = OnlineAligner(ref, **kw)
        return per_frame(lambda: al.reset(capacity=n), al.push)

    rows = [("plain OE-DTW update per frame (oe-cma)", aligner(refs[0],
                                                              path_weighting=False)),
            ("plain OE-DTW with the band (oe-cma-band)",
             aligner(refs[0], path_weighting=False, band=band)),
            ("WOOE-DTW with the band (wooe-band)",
             aligner(refs[0], path_weighting=True, band=band))]
    stream = TurningStream(10, 4.0)
    for plw, name in ((False, "plain OE-DTW on 2 K joints (oe-cma-turning)"),
                      (True, "WOOE-DTW on 2 K joints (wooe-turning)")):
        wide = OnlineAligner(np.concatenate([refs[0], refs[0]], axis=1), path_weighting=plw)
        rows.append((f"turning per frame + {name}",
                     per_frame(lambda w=wide: (stream.reset(), w.reset(capacity=n)),
                               lambda f, w=wide: w.push(stream.push(f)))))
    pca = PosePCA.fit([Recording("r", refs[0], np.zeros(m, int), "s", 100.0)], 8)
    small = OnlineAligner(pca.transform(refs[0]), path_weighting=False)
    rows.append(("PCA projection per frame + plain OE-DTW on 8 components (oe-pca)",
                 per_frame(lambda: small.reset(capacity=n),
                           lambda f: small.push(pca.project_frame(f)))))
    for kk, plw in ((3, False), (5, False), (3, True)):
        multi = MultiReferenceAligner(refs[:kk], path_weighting=plw)
        name = f"WOOE-DTW (wooe-k{kk})" if plw else f"plain OE-DTW (oe-cma-k{kk})"
        rows.append((f"{kk} references side by side, {name}", per_frame(multi.reset,
                                                                          multi.push)))
    return rows


def bench_batch(pairs=8, n=500, k=19, batch=12, fractions=20, repeats=3, seed=2):
    """Batch evaluator (one CMA-ES generation) against the peer pipeline."""
    rng = np.random.default_rng(seed)
    ref = smooth_motion(rng, n, k)
    data = []
    for _ in range(pairs):
        q = smooth_motion(rng, n, k, rng.uniform(0.8, 1.2))
        data.append((q, ref, _segments(n), _segments(n)))
    fr = np.arange(1, fractions + 1) / fractions
    weights = rng.uniform(0.9, 1.1, size=(batch, k))
    ev = BatchEvaluator(data, fr, path_weighting=True)  # the paper's CMA-ES fitness
    ev.error(weights)  # compile
    t = _median_time(lambda: ev.error(weights), repeats)
    per_pair_weight = t / (pairs * batch)
    rows = [
        ("batch evaluator per cell and weight vector", t / (ev.n_cells * batch)),
        ("batch evaluator per (pair, weight vector), all fractions", per_pair_weight),
    ]
    peer = _peer()
    if peer is not None:
        q, r, qs, rs = data[0]
        w = weights[0]

        def pipeline():
            # what a user would write: NumPy cost matrix, one open-end DTW per fraction
            dots = np.abs(np.einsum("ikc,jkc->ijk", q, r))
            cost = ((1.0 - dots) * w).sum(axis=2)
            for f in fr:
                rows_f = prefix_length(n, f)
                alignment_quality(peer(cost[:rows_f]), qs, rs)

        t_peer = _median_time(pipeline, repeats)
        rows.append(("peer pipeline per (pair, weight vector)", t_peer))
        rows.append(("ratio peer / batch evaluator", t_peer / per_pair_weight))
    return rows


def bench_monitor(m=250, k=19, reps=6, repeats=3, seed=3):
    """`live.Monitor` per frame on a stream of repetitions and idle, with 1 and with 3
    templates (the second one also mirrored), as in the UI-PRMD sessions."""
    from .live import Monitor, Template

    rng = np.random.default_rng(seed)
    names = tuple(f"Left j{i}" if i % 3 == 1 else f"Right j{i - 1}" if i % 3 == 2 else
                  f"j{i}" for i in range(k))
    templates = []
    for a in range(3):
        ref = smooth_motion(rng, m, k)
        ref[: m // 5] = ref[0]  # at rest before the movement, as recordings are
        ref[-m // 5:] = ref[-1]
        templates.append(Template(f"action{a}", ref, _segments(m), tuple("abcde"), names,
                                  np.ones(k), 100.0, mirror=a == 1))
    rest = np.repeat(templates[0].reference[:1], 150, axis=0)
    stream = np.concatenate([rest] + [np.concatenate([templates[i % 3].reference, rest])
                                      for i in range(reps)])

    # the same templates with own costs: each repetition is judged at its end
    # (`wooedtw.live.open_set`; the costs' values do not change the work)
    judging = [replace(t, own_costs=(0.1, 0.12)) for t in templates]
    return [(f"monitor per frame, 1 template of {m} frames (mean over a stream)",
             _monitor_per_frame(Monitor(templates[:1]), stream, repeats)),
            (f"monitor per frame, 3 templates of {m} frames, one mirrored",
             _monitor_per_frame(Monitor(templates), stream, repeats)),
            (f"monitor per frame, 3 templates of {m} frames, one mirrored, judging each "
             "repetition (open set)", _monitor_per_frame(Monitor(judging), stream, repeats))]


def _monitor_per_frame(mon, stream, repeats: int) -> float:
    """Median seconds per frame of a monitor over a stream (compiled outside the loop)."""
    for f in stream[:200]:
        mon.push(f)
    times = []
    for _ in range(repeats):
        mon.reset()
        t0 = time.perf_counter()
        for f in stream:
            mon.push(f)
        times.append((time.perf_counter() - t0) / len(stream))
    return float(np.median(times))


def _imu_templates(rng, templates: int, m: int, units: int):
    """`templates` IMU templates (8 exercises x 3 execution types, as the physiotherapy
    study loads them) of about `m` frames: `units` inertial units' acc, gyr and mag triads
    as lifted vector channels, compared as they come (no rest)."""
    from .data.channels import Channel, lift
    from .live import Template

    c = 3 * units
    chans = tuple(Channel(f"u{u} {k}", "rate" if k == "gyr" else "vector", s)
                  for u in range(units) for k, s in (("acc", 19.62), ("gyr", 5.0),
                                                     ("mag", 1.5)))
    scales = np.array([ch.scale for ch in chans])

    def execution(n, amp):
        t = np.linspace(0, np.pi, n)
        base = rng.normal(0, 0.2, (1, c, 3)) * scales[None, :, None]
        bump = np.sin(t)[:, None, None] * rng.normal(0, amp, (1, c, 3)) * scales[None, :, None]
        return lift(base + bump, scales)

    tm = []
    for i in range(templates):
        ref = execution(int(m * rng.uniform(0.5, 1.4)), 0.3)
        tm.append(Template(f"e{i // 3}", ref, _segments(len(ref)), tuple("abcde"),
                           tuple(ch.name for ch in chans), np.ones(c), 25.0,
                           rest_relative=False, channels=chans,
                           execution=("correct", "too fast", "low amplitude")[i % 3]))
    return tm


def bench_imu_monitor(templates=24, m=150, units=5, repeats=3, seed=5):
    """`live.Monitor` per frame with every template of the physiotherapy study loaded: 24
    templates (8 exercises x 3 execution types) of about `m` frames, each frame 5 inertial
    units' acc, gyr and mag triads as lifted vector channels, compared as they come (no
    rest), on a stream of back-to-back executions."""
    from .live import Monitor

    tm = _imu_templates(np.random.default_rng(seed), templates, m, units)
    stream = np.concatenate([tm[i % templates].reference for i in range(12)])
    judging = [replace(t, own_costs=(0.1, 0.12)) for t in tm]
    name = (f"monitor per frame, {templates} templates of about {m} frames, {units} IMUs "
            f"x acc/gyr/mag ({3 * units} vector channels)")
    return [(name, _monitor_per_frame(Monitor(tm), stream, repeats)),
            (f"{name}, judging each repetition (open set)",
             _monitor_per_frame(Monitor(judging), stream, repeats))]


def bench_many_streams(streams=(1, 10, 100), templates=(6, 24), m=150, units=5, frames=100,
                       seed=8):
    """One process following many people at once (a clinic's IMU streams): `streams`
    monitors with the same `templates` IMU templates (`Monitor.spawn`: the templates'
    arrays shared), each fed its own stream frame by frame in turn; frames per second on
    one core, and how many 25 Hz streams that is; the most streams also with monitors
    built separately (each its own copy of the templates)."""
    from .live import Monitor

    rng = np.random.default_rng(seed)
    rows = []
    for n_tm in templates:
        tm = _imu_templates(rng, n_tm, m, units)
        base = np.concatenate([tm[i % n_tm].reference for i in range(8)])
        warm = Monitor(tm)  # every kernel compiled (detection and following) before timing
        for f in base:
            warm.push(f)
        for n, shared in [(n, True) for n in streams] + [(max(streams), False)]:
            mons = [warm.spawn() if shared else Monitor(tm) for _ in range(n)]
            offsets = rng.integers(0, len(base) - frames, n)
            for mon, o in zip(mons, offsets, strict=True):  # compiled, warm
                for f in base[o:o + 5]:
                    mon.push(f)
            t0 = time.perf_counter()
            for t in range(frames):
                for mon, o in zip(mons, offsets, strict=True):
                    mon.push(base[o + t])
            per_frame = (time.perf_counter() - t0) / (frames * n)
            how = "monitors" if shared else "monitors built separately"
            rows.append((f"many streams: {n} {how} x {n_tm} IMU templates, frames per "
                         "second on one core", 1.0 / per_frame))
    return rows


def bench_counter(m=75, actions=9, per_action=(1, 3), reps=20, repeats=3, seed=6):
    """`live.counter.RepetitionCounter` per frame on camera pose: 13 landmark positions
    (2-D vector channels), templates of `m` frames (2.5 s at 30 fps), one and three per
    action of nine actions loaded at once, on a stream of repetitions back to back."""
    from .data.channels import lift
    from .data.landmarks import LandmarkOptions
    from .live.counter import RepetitionCounter, cycle_template

    rng = np.random.default_rng(seed)
    chans = LandmarkOptions().channels()
    k = len(chans)

    def repetition(n):
        t = np.linspace(0, 2 * np.pi, n)[:, None, None]
        base = rng.uniform(-0.5, 0.5, (1, k, 3))
        amp = rng.normal(0, 0.15, (1, k, 3))
        x = base + amp * np.sin(t)
        x[..., 2] = 0.0
        return lift(x, 1.0)

    rows = []
    for n in per_action:
        tm = [cycle_template(repetition(int(m * rng.uniform(0.8, 1.25))), f"a{i // n}",
                             chans, 30.0) for i in range(actions * n)]
        stream = np.concatenate([tm[0].reference for _ in range(reps)])
        rows.append((f"counter per frame, {actions * n} landmark templates ({actions} "
                     f"actions x {n}) of about {m} frames, {k} channels",
                     _monitor_per_frame(RepetitionCounter(tm), stream, repeats)))
    return rows


def bench_fastdtw(n=600, radii=(1, 10), repeats=3, seed=4):
    """FastDTW (Salvador and Chan 2007; the `fastdtw` package, a dev dependency) against
    the exact offline kernel on one realistic pair, and its cost error. Not a method of
    the study: FastDTW is approximate and generally slower than the exact algorithm
    (Wu and Keogh 2020), which these rows show for this cost."""
    try:
        from fastdtw import fastdtw
    except ImportError:
        return []
    from .data.synth import SquatConfig, generate
    from .dtw.alignment import align

    # two synthetic squats of different people (pauses, sway, noise), cut to n frames
    ds = generate(SquatConfig(n_subjects=2, n_recordings=2, seed=seed, tempo=(1.2, 1.35)))
    query, ref = (r.rotations for r in ds.recordings)
    n, k = min(n, len(query), len(ref)), query.shape[1]
    query, ref = query[:n], ref[:n]
    w = np.ones(k)
    exact = align(query, ref, w, open_end=False, path_weighting=False).cost

    def local(a, b):  # the study's weighted quaternion cost of two flattened frames
        return float(w @ (1.0 - np.abs((a.reshape(k, 4) * b.reshape(k, 4)).sum(axis=1))))

    x, y = query.reshape(n, -1), ref.reshape(n, -1)
    rows = [(f"exact offline DTW, {n} x {n} x {k} (align)", _median_time(
        lambda: align(query, ref, w, open_end=False, path_weighting=False), repeats))]
    for r in radii:
        t = _median_time(lambda r=r: fastdtw(x, y, radius=r, dist=local), 1)
        cost = fastdtw(x, y, radius=r, dist=local)[0]
        rows.append((f"fastdtw radius {r} (its Python loop, the study's cost)", t))
        rows.append((f"ratio fastdtw radius {r} / exact", t / rows[0][1]))
        rows.append((f"fastdtw radius {r}: cost error against exact, percent",
                     100.0 * (cost - exact) / exact))
    return rows


def _fmt(name: str, value: float) -> str:
    if name.endswith("percent"):
        return f"{name:<66} {value:>10.3f} %"
    if name.startswith("ratio"):
        return f"{name:<66} {value:>10.0f} x"
    if "frames per second" in name:
        return f"{name:<66} {value:>10.0f} /s ({value / 25:.0f} streams at 25 Hz)"
    if name.startswith("machine"):
        return f"{name:<66} {value * 1e-9:>10.2f} GHz"
    if value < 1e-6:
        return f"{name:<66} {value * 1e9:>10.2f} ns"
    if value < 1e-3:
        return f"{name:<66} {value * 1e6:>10.2f} us"
    return f"{name:<66} {value * 1e3:>10.2f} ms"


def run(quick: bool = False) -> list[tuple[str, float]]:
    """Run both benchmarks and return (name, seconds or ratio) rows."""
    rows = [("machine clock (dependent float64 multiply = 3 cycles)", machine_clock())]
    if quick:
        rows += bench_online(m=200, n=200, repeats=2) + bench_batch(pairs=2, n=150, repeats=1)
        rows += bench_monitor(m=100, reps=3, repeats=1)
        rows += bench_imu_monitor(templates=6, m=60, repeats=1)
        rows += bench_counter(reps=3, per_action=(1,), repeats=1)
        rows += bench_many_streams(streams=(2,), templates=(3,), m=40, frames=10)
        rows += bench_extensions(m=200, n=200, repeats=1)
    else:
        rows += bench_online() + bench_extensions() + bench_batch() + bench_monitor()
        rows += bench_imu_monitor()
        rows += bench_counter()
        rows += bench_many_streams()
        rows += bench_fastdtw()
    return rows


def main(quick: bool = False) -> int:
    print("wooedtw bench: reference 600 frames x 19 joints, path-length weighting"
          if not quick else "wooedtw bench --quick: small sizes, for a smoke test")
    for name, value in run(quick):
        print(_fmt(name, value), flush=True)
    return 0
