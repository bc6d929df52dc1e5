"""Several references (k-medoids, side-by-side online alignment) and the PCA pose."""

import itertools
import json

import numpy as np
import pandas as pd
import pytest
from conftest import smooth_motion
from sklearn.decomposition import PCA

import wooedtw
from wooedtw.data import synth
from wooedtw.data.features import PosePCA, represent
from wooedtw.dtw.references import MultiReferenceAligner, k_medoids
from wooedtw.study.scoring import EXTENSIONS, choose_reference, choose_references, score_fold


def _cost(rng, n=12):
    x = rng.normal(size=(n, 3))
    return np.linalg.norm(x[:, None] - x[None], axis=-1)


def test_k_medoids_starts_at_the_medoid_and_reaches_a_local_optimum(rng):
    c = _cost(rng)
    assert k_medoids(c, 1) == [int(np.argmin(c.sum(1)))]
    for k in (2, 3, 5):
        med = k_medoids(c, k)
        assert len(set(med)) == k
        total = c[:, med].min(axis=1).sum()
        # no single swap of a medoid for another item lowers the summed cost much
        # (the alternating rounds reach a local optimum of their own kind)
        best_swap = min(c[:, [x if x != old else new for x in med]].min(axis=1).sum()
                        for old in med for new in range(len(c)) if new not in med)
        assert total <= best_swap * 1.10
        assert k_medoids(c, k) == med  # deterministic
    # on four tight clusters the four medoids are one per cluster
    pts = np.concatenate([rng.normal(center, 0.01, size=(5, 2)) for center in
                          ((0, 0), (5, 0), (0, 5), (5, 5))])
    c = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    assert sorted(i // 5 for i in k_medoids(c, 4)) == [0, 1, 2, 3]
    with pytest.raises(ValueError, match="k: must be in 1 .. 20"):
        k_medoids(c, 21)


def test_choose_references_k1_is_the_fold_medoid(tmp_path):
    ds = synth.generate(synth.SquatConfig(n_subjects=3, n_recordings=6))
    ids = [r.id for r in ds]
    refs = choose_references(ds, ids, (1, 3))
    assert refs[1] == [choose_reference(ds, ids)[0]]
    assert len(set(refs[3])) == 3 and set(refs[3]) <= set(ids)
    # the reference stage writes both from one cost matrix
    from wooedtw.data.recording import save
    from wooedtw.study.folds import make_folds
    from wooedtw.study.training import choose_reference as stage

    save(ds, tmp_path / "ds")
    make_folds(ds, 2, 1).to_csv(tmp_path / "folds.csv", index=False)
    table = pd.read_csv(tmp_path / "folds.csv", dtype={"recording": str, "subject": str})
    stage(tmp_path / "ds", tmp_path / "folds.csv", 0, tmp_path / "ref.json", ks=(1, 2, 50))
    doc = json.loads((tmp_path / "ref.json").read_text())
    train = table.loc[table.fold != 0, "recording"].tolist()
    # k beyond the training recordings is left out
    assert doc["references"] == {str(k): v for k, v in choose_references(ds, train,
                                                                          (1, 2)).items()}
    assert doc["references"]["1"] == [doc["reference"]]


def test_multi_reference_aligner_follows_the_best_fitting_reference(rng):
    refs = [smooth_motion(rng, m, 4) for m in (30, 45, 60)]
    segs = [np.minimum(np.arange(len(r)) * 5 // len(r), 4) for r in refs]
    q = refs[1][::2] + 0.01 * rng.normal(size=refs[1][::2].shape)
    w = rng.uniform(0.5, 1.5, 4)
    multi = MultiReferenceAligner(refs, w, reference_segments=segs, path_weighting=True)
    singles = [wooedtw.OnlineAligner(r, w, path_weighting=True) for r in refs]
    for f in q:
        est = multi.push(f)
        for s in singles:
            s.push(f)
        fits = [s.normalized_distance for s in singles]
        assert multi.best == int(np.argmin(fits))
        assert est == singles[multi.best].end
        np.testing.assert_array_equal(multi.distances, fits)
        assert multi.segment() == segs[multi.best][est]
    assert multi.best == 1  # the input is a sped-up copy of reference 1
    a = wooedtw.align(q, refs[1], w, path_weighting=True)
    assert singles[1].normalized_distance == pytest.approx(a.cost / (len(q) + a.end + 1), rel=1e-12)
    np.testing.assert_array_equal(multi.path(), a.path)
    multi.reset()
    assert multi.n_frames == 0
    with pytest.raises(ValueError, match="reference_segments: expected 3"):
        MultiReferenceAligner(refs, reference_segments=segs[:2])


def test_score_fold_with_several_references_is_the_online_choice():
    ds = synth.generate(synth.SquatConfig(n_subjects=4, n_recordings=8))
    folds = pd.DataFrame({"recording": [r.id for r in ds],
                          "subject": [r.subject for r in ds],
                          "fold": [0 if r.subject in ds.subjects[:2] else 1 for r in ds]})
    train = folds.loc[folds.fold == 1, "recording"].tolist()
    refs = choose_references(ds, train, (3,))
    w = np.linspace(0.5, 1.5, len(ds.joint_names))
    fracs = (0.3, 1.0)
    table = score_fold(ds, folds, 0, refs[3][0], {"cma-plain": w}, fractions=fracs,
                       methods=["oe-cma-k3"], references=refs)
    for rid in folds.loc[folds.fold == 0, "recording"]:
        q = ds[rid]
        multi = MultiReferenceAligner([ds[r].rotations for r in refs[3]], w,
                                      path_weighting=False)
        est = [multi.push(f) for f in q.rotations]
        bests = []
        for frac in fracs:
            n = wooedtw.prefix_length(q.n_frames, frac)
            multi.reset()
            for f in q.rotations[:n]:
                multi.push(f)
            bests.append((multi.end, ds[refs[3][multi.best]].n_frames))
            assert est[n - 1] == multi.end
        row = table[table.recording == rid].sort_values("fraction")
        assert list(zip(row.end, row.reference_length, strict=True)) == bests


def test_pose_pca_scores_are_sklearns_and_the_cost_grows_with_their_distance(rng):
    ds = synth.generate(synth.SquatConfig(n_subjects=3, n_recordings=5))
    train = [r.id for r in ds][:4]
    pca = PosePCA.fit([ds[r] for r in train], components=4)
    view = pca.dataset(ds)
    assert view.joint_names == ("pc1", "pc2", "pc3", "pc4")
    rec = ds.recordings[-1]
    x = np.concatenate([wooedtw.data.features._rotvecs(ds[r].rotations) for r in train])
    ref_scores = PCA(4, svd_solver="full").fit(x).transform(
        wooedtw.data.features._rotvecs(rec.rotations))
    q = view[rec.id].rotations
    angle = 2 * np.arctan2(q[..., 1], q[..., 0])
    np.testing.assert_allclose(np.abs(angle), np.minimum(np.abs(pca.scale * ref_scores),
                                                         np.pi / 2), atol=1e-9)
    train_angles = np.concatenate([2 * np.arctan2(view[r].rotations[..., 1],
                                                  view[r].rotations[..., 0]) for r in train])
    assert np.abs(train_angles).max() == pytest.approx(np.pi / 2)
    # one component: the cost is 1 - cos(a (s - t) / 2), increasing in |s - t|
    cost = wooedtw.local_cost(q[:, :1], q[:, :1])
    i = 0
    d = np.abs(angle[:, 0] - angle[i, 0])
    order = np.argsort(d)
    assert np.all(np.diff(cost[i, order]) >= -1e-12)
    np.testing.assert_allclose(cost[i], 1 - np.cos(d / 2), atol=1e-9)
    for t in (0, 7, len(q) - 1):  # one frame at a time, for live use
        np.testing.assert_allclose(pca.project_frame(rec.rotations[t]), q[t], atol=1e-9)
    with pytest.raises(ValueError, match="components: must be in 1 .. "):
        PosePCA.fit([ds[r] for r in train], components=1000)
    with pytest.raises(ValueError, match="unknown representation"):
        represent(ds, "wavelets")


def test_extension_methods_are_named_once_and_use_known_pieces():
    for name, m in EXTENSIONS.items():
        assert m.features in ("pose", "turning", "pca") and m.references in (1, 3, 5)
        assert ("turning" in name) == (m.features == "turning")
        assert ("band" in name) == m.band
    assert len({(m.recursion, m.weights, m.features, m.band, m.references)
                for m in EXTENSIONS.values()}) == len(EXTENSIONS)
    assert not set(itertools.chain(EXTENSIONS)) & set(wooedtw.study.scoring.GRID)


def test_retime_keeps_the_movement_and_scales_its_length(rng):
    from wooedtw.study.tempo import retime

    ds = synth.generate(synth.SquatConfig(n_subjects=1, n_recordings=1))
    rec = ds.recordings[0]
    fast, slow = retime(rec, 2.0), retime(rec, 0.5)
    assert fast.n_frames == round((rec.n_frames - 1) / 2) + 1
    assert slow.n_frames == 2 * (rec.n_frames - 1) + 1
    # every other frame of the slow copy is an original frame; the fast one is every
    # other original frame
    np.testing.assert_allclose(np.abs(np.einsum("tkc,tkc->tk", slow.rotations[::2],
                                                rec.rotations)), 1.0, atol=1e-9)
    np.testing.assert_allclose(np.abs(np.einsum("tkc,tkc->tk", fast.rotations,
                                                rec.rotations[::2])), 1.0, atol=1e-9)
    np.testing.assert_array_equal(fast.segments, rec.segments[::2])
    np.testing.assert_allclose(slow.truth[::2], rec.truth)
    with pytest.raises(ValueError, match="factor: must be > 0"):
        retime(rec, 0)


def test_the_layers_keep_the_old_top_level_names():
    import wooedtw.data.synth

    assert wooedtw.synth is wooedtw.data.synth
    assert wooedtw.scoring.EXTENSIONS is EXTENSIONS
    assert callable(wooedtw.align) and wooedtw.Band is wooedtw.dtw.Band
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        wooedtw.nothing  # noqa: B018
