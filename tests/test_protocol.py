import json

import numpy as np
import pandas as pd
import pytest

import wooedtw
from wooedtw.cli import main as cli
from wooedtw.data import synth
from wooedtw.data.recording import Recording
from wooedtw.fitting import weights
from wooedtw.study import scoring
from wooedtw.study.folds import make_folds
from wooedtw.study.timing import measure


@pytest.fixture(scope="module")
def small():
    return synth.generate(synth.SquatConfig(n_subjects=6, n_recordings=12))


def test_variance_weights_follow_the_definition(rng):
    # joint 0 turns a lot about x, joint 1 a little, joint 2 not at all
    t = np.linspace(0, 2 * np.pi, 200)
    from scipy.spatial.transform import Rotation

    from wooedtw.data.rotations import to_wxyz

    q = np.stack([to_wxyz(Rotation.from_euler("x", (a * np.sin(t))[:, None]))
                  for a in (1.0, 0.5, 0.0)], axis=1)
    rec = Recording("r", q, np.zeros(200, int), "s", 100.0)
    w = weights.variance_weights([rec])
    np.testing.assert_allclose(w, [1.0, 0.25, 0.0], atol=1e-9)  # variance ratio 0.5**2


def test_cma_improves_and_is_reproducible(small):
    ref = small.recordings[0]
    pairs = [(r.rotations, ref.rotations, r.segments, ref.segments) for r in small][1:6]
    cfg = weights.CMAConfig(iterations=6, fractions=(0.3, 0.6, 1.0), seed=3)
    a = weights.optimise_weights(pairs, cfg, progress=lambda m: None)
    b = weights.optimise_weights(pairs, cfg, progress=lambda m: None)
    np.testing.assert_array_equal(a.weights, b.weights)
    assert a.fitness <= a.initial_fitness
    assert len(a.history) == 6 and (a.weights >= 0).all()
    # the reported fitness is what the evaluator gives for the reported weights
    ev = wooedtw.BatchEvaluator(pairs, cfg.fractions)
    assert ev.error(a.weights[None, :])[0] == pytest.approx(a.fitness)
    with pytest.raises(ValueError, match="cma.seed: must be a positive integer"):
        weights.CMAConfig.from_dict({"seed": 0})
    with pytest.raises(ValueError, match="cma.popsize_x: unknown setting"):
        weights.CMAConfig.from_dict({"popsize_x": 3})


def test_reference_is_the_medoid(small):
    ids = [r.id for r in small][:5]
    rid, total = scoring.choose_reference(small, ids)
    sums = {a: sum(wooedtw.align(small[a].rotations, small[b].rotations, open_end=False).cost
                   for b in ids if b != a) for a in ids}
    assert rid == min(sums, key=sums.get) and total == pytest.approx(sums[rid])
    assert scoring.choose_reference(small, ids, ids[2])[0] == ids[2]
    with pytest.raises(ValueError, match="is not a training recording"):
        scoring.choose_reference(small, ids, "nope")


def test_length_normalised_medoid_divides_each_pair_by_its_path(small):
    ids = [r.id for r in small][:6]
    rid, total = scoring.choose_reference(small, ids, "medoid-normalised")

    def mean_cost(a, b):
        al = wooedtw.align(small[a].rotations, small[b].rotations, open_end=False)
        return al.cost / len(al.path)

    sums = {a: sum(mean_cost(a, b) for b in ids if b != a) for a in ids}
    assert rid == min(sums, key=sums.get) and total == pytest.approx(sums[rid])


def test_scores_match_align_and_cover_the_protocol(small):
    folds = make_folds(small, 3, seed=2)
    train = scoring.training_ids(folds, 0)
    ref = train[0]
    k = len(small.joint_names)
    w = {"variance": np.linspace(0.1, 1, k), "cma": np.linspace(1, 2, k)}
    table = scoring.score_fold(small, folds, 0, ref, w, fractions=(0.2, 0.5, 1.0))
    tests = scoring.test_ids(folds, 0)
    assert set(table["method"]) == set(scoring.METHODS)
    assert len(table) == len(tests) * (1 + 5 * 3)  # dtw on the complete input only
    assert set(table["recording"]) == set(tests) and not set(tests) & set(train)
    row = table[(table.method == "wooe") & (table.fraction == 0.5)].iloc[0]
    q = small[row.recording]
    n = wooedtw.prefix_length(q.n_frames, 0.5)
    a = wooedtw.align(q.rotations[:n], small[ref].rotations, w["cma"], path_weighting=True)
    assert row.quality == pytest.approx(
        wooedtw.alignment_quality(a.path, q.segments, small[ref].segments))
    assert row.end == a.end
    assert "end_error" in table.columns
    agg = scoring.aggregate(pd.concat([table, table.assign(fold=1)]))
    assert set(agg.columns) >= {"method", "fraction", "mean", "std", "n"}
    assert (agg["n"] == 2).all() and (agg["std"] == 0).all()


def test_latency_table(small):
    ref = small.recordings[0].rotations
    table = measure(ref, [small.recordings[1].rotations], repeats=1,
                    reference_lengths=(50, 100))
    assert set(table["measure"]) == {"update", "backtrace"}
    assert (table["median_us"] > 0).all()
    assert list(table[table.fraction == 1.0].reference_length)[-2:] == [50, 100]


def test_study_commands_end_to_end(tmp_path, capsys):
    d = tmp_path
    assert cli(["synth", str(d / "ds"), "--set", "n_subjects=6", "--set",
                "n_recordings=9"]) == 0
    assert cli(["folds", str(d / "ds"), str(d / "folds.csv"), "--folds", "3"]) == 0
    base = [str(d / "ds"), str(d / "folds.csv"), "--fold", "1"]
    assert cli(["reference", *base, str(d / "ref.json")]) == 0
    assert cli(["weights", *base, str(d / "var.json"), "--method", "variance"]) == 0
    assert cli(["weights", *base, str(d / "cma.json"), "--method", "cma", "--reference",
                str(d / "ref.json"), "--history", str(d / "hist.csv"), "--set",
                "iterations=3"]) == 0
    doc = json.loads((d / "cma.json").read_text())
    assert len(doc["weights"]) == 19 and doc["settings"]["iterations"] == 3
    assert len(pd.read_csv(d / "hist.csv")) == 3
    assert cli(["score", *base, str(d / "score.csv"), "--reference", str(d / "ref.json"),
                "--variance", str(d / "var.json"), "--cma", str(d / "cma.json"),
                "--fractions", "0.5", "1.0"]) == 0
    assert cli(["aggregate", str(d / "score.csv"), str(d / "agg.csv")]) == 0
    agg = pd.read_csv(d / "agg.csv")
    assert set(agg.method) == set(scoring.METHODS)
    capsys.readouterr()
    assert cli(["score", *base, str(d / "x.csv"), "--reference", str(d / "nope.json"),
                "--variance", str(d / "var.json"), "--cma", str(d / "cma.json")]) == 2
    assert "nope.json: missing" in capsys.readouterr().err
    assert not (d / "x.csv").exists()


def test_paired_tests_effect_size_and_direction():
    rng = np.random.default_rng(3)
    rows = []
    for r in range(30):
        base = rng.uniform(0.5, 0.9)
        for f in (0.5, 1.0):
            rows += [("oe", 0, f"r{r}", f, base), ("wooe", 0, f"r{r}", f, base + 0.05),
                     ("oe-plw", 0, f"r{r}", f, base - 0.01 * (r % 2)),
                     ("dtw", 0, f"r{r}", 1.0, base + 0.1)]
    scores = pd.DataFrame(rows, columns=["method", "fold", "recording", "fraction",
                                         "quality"]).drop_duplicates()
    t = scoring.paired_tests(scores).set_index("method")
    assert t.loc["wooe", "rank_biserial"] == pytest.approx(1.0)
    assert t.loc["wooe", "p_value"] < 1e-5 and t.loc["wooe", "mean_diff"] == pytest.approx(0.05)
    assert t.loc["oe-plw", "rank_biserial"] == pytest.approx(-1.0)  # worse or equal always
    assert t.loc["dtw", "fractions"] == "1.0" and t.loc["dtw", "n"] == 30
    with pytest.raises(ValueError, match="no scores of 'nope'"):
        scoring.paired_tests(scores, [("nope", "oe")])


def test_ablation_grid_methods(small):
    import naive

    grid = scoring.GRID
    assert len(grid) == 14 and set(scoring.METHODS) <= set(grid)  # 6 + 8
    # the paper's six keep their meaning
    assert grid["wooe"].recursion == "plw" and grid["wooe"].weights == "cma-plw"
    assert grid["oe-plw"].weights == "uniform" and grid["dtw"].open_end is False
    folds = make_folds(small, 3, seed=2)
    ref = scoring.training_ids(folds, 0)[0]
    k = len(small.joint_names)
    w = {"variance": np.linspace(0.1, 1, k), "cma": np.linspace(1, 2, k),
         **{f"cma-{r}": np.linspace(2, 1, k) for r in scoring.GRID_CMA}}
    table = scoring.score_fold(small, folds, 0, ref, w, fractions=(0.5, 1.0),
                               methods=list(grid))
    assert set(table.method) == set(grid)
    # wooe-nm: the path-length weighted recursion, open end by D / (n + j)
    row = table[(table.method == "wooe-nm") & (table.fraction == 0.5)].iloc[0]
    q, r = small[row.recording], small[ref]
    n = wooedtw.prefix_length(q.n_frames, 0.5)
    cost = wooedtw.local_cost(q.rotations[:n], r.rotations, w["cma"])
    D, _, _ = naive.accumulate(cost, path_weighting=True)
    assert row.end == int(np.argmin(D[-1] / (n + np.arange(1, r.n_frames + 1))))
