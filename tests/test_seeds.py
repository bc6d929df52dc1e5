"""The spread over CMA-ES seeds: what summary.csv and seeds.csv say of several searches."""

import numpy as np
import pandas as pd
import pytest

from wooedtw.study import scoring
from wooedtw.study.headline import study_headline


def scores(method_quality, folds=2, recordings=2, fractions=(0.5, 1.0)):
    rows = []
    for method, q in method_quality.items():
        for fold in range(folds):
            for r in range(recordings):
                for f in fractions:
                    rows.append({"method": method, "fraction": f, "fold": fold,
                                 "recording": f"r{fold}{r}", "quality": q(fold, r, f)})
    return pd.DataFrame(rows)


FIRST = scores({"oe": lambda fo, r, f: 0.70, "oe-plw": lambda fo, r, f: 0.60,
                "wooe": lambda fo, r, f: 0.80 if f < 1 else 0.65})


def test_one_seed_leaves_no_spread_of_the_searched_method_and_none_of_the_others():
    agg = scoring.aggregate(FIRST)
    assert (agg["n_seeds"] == 1).all()
    assert agg.loc[agg.method == "wooe", "sd_seeds"].isna().all()
    assert (agg.loc[agg.method != "wooe", "sd_seeds"] == 0).all()
    np.testing.assert_array_equal(agg["mean_seeds"], agg["mean"])


def test_further_seeds_move_only_the_searched_method():
    second = scores({"wooe": lambda fo, r, f: 0.70 if f < 1 else 0.75})
    agg = scoring.aggregate(FIRST, {2: second}).set_index(["method", "fraction"])
    assert agg.loc[("wooe", 0.5), "mean"] == pytest.approx(0.80)  # the first seed's
    assert agg.loc[("wooe", 0.5), "mean_seeds"] == pytest.approx(0.75)
    assert agg.loc[("wooe", 0.5), "sd_seeds"] == pytest.approx(np.std([0.8, 0.7], ddof=1))
    assert agg.loc[("wooe", 1.0), ["min_seeds", "max_seeds"]].tolist() == pytest.approx(
        [0.65, 0.75])
    assert (agg.loc["oe", "sd_seeds"] == 0).all() and (agg["n_seeds"] == 2).all()


def test_a_seed_with_a_method_the_first_has_not_is_refused():
    with pytest.raises(ValueError, match="seed 2"):
        scoring.aggregate(FIRST, {2: scores({"sym2": lambda fo, r, f: 0.5})})


def test_seed_table_counts_the_fractions_a_seed_is_best_online():
    second = scores({"wooe": lambda fo, r, f: 0.70 if f < 1 else 0.75})
    table = scoring.seed_table(FIRST, {2: second}, first_seed=1).set_index("seed")
    assert table.loc[1, "best online at fractions"] == 1  # 0.80 > 0.70 at 0.5, not at 1.0
    assert table.loc[2, "best online at fractions"] == 1  # level with oe at 0.5, above at 1
    assert table.loc[1, "paired difference to oe"] == pytest.approx((0.10 - 0.05) / 2)
    assert table.loc[2, "mean over fractions"] == pytest.approx(0.725)


def test_the_headline_states_the_spread_over_seeds():
    second = scores({"wooe": lambda fo, r, f: 0.70})
    head = study_headline(scoring.aggregate(FIRST, {2: second})).set_index("method")
    assert head.loc["oe", "sd over seeds"] == 0
    assert head.loc["wooe", "sd over seeds"] > 0


def test_a_method_with_cma_weights_no_further_seed_scored_has_no_spread():
    first = scores({"oe": lambda fo, r, f: 0.70, "oe-cma": lambda fo, r, f: 0.75,
                    "wooe": lambda fo, r, f: 0.80})
    agg = scoring.aggregate(first, {2: scores({"wooe": lambda fo, r, f: 0.7})})
    cma = agg[agg.method == "oe-cma"]
    assert cma["sd_seeds"].isna().all() and (cma["n_seeds"] == 1).all()
    assert (agg.loc[agg.method == "oe", "sd_seeds"] == 0).all()
