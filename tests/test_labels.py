import numpy as np
import pytest

import wooedtw


def test_quality_counts_agreeing_pairs():
    path = np.array([[0, 0], [1, 1], [1, 2], [2, 3]])
    qs = np.array(["a", "b", "b"])
    rs = np.array(["a", "a", "b", "b"])
    # pairs: a-a yes, b-a no, b-b yes, b-b yes
    assert wooedtw.alignment_quality(path, qs, rs) == pytest.approx(0.75)
    assert wooedtw.alignment_quality(path, ["b", "a", "a"], rs) == pytest.approx(0.25)


def test_quality_rejects_short_labels_and_bad_paths():
    path = np.array([[0, 0], [1, 1]])
    with pytest.raises(ValueError, match="query_segments: need a label for query frame 1"):
        wooedtw.alignment_quality(path, [0], [0, 0])
    with pytest.raises(ValueError, match="reference_segments: need a label"):
        wooedtw.alignment_quality(path, [0, 0], [0])
    with pytest.raises(ValueError, match="path: expected a"):
        wooedtw.alignment_quality(np.zeros((0, 2), int), [0], [0])
    with pytest.raises(ValueError, match="path: expected integer"):
        wooedtw.alignment_quality(path.astype(float), [0, 0], [0, 0])


def test_transfer_labels_and_warp():
    path = np.array([[0, 0], [0, 1], [1, 2], [2, 2], [3, 3]])
    rs = np.array([10, 11, 12, 13])
    np.testing.assert_array_equal(wooedtw.transfer_labels(path, rs), [11, 12, 12, 13])
    np.testing.assert_array_equal(wooedtw.warp_indices(path), [0, 0, 1, 3])
    q = np.arange(4) * 10
    np.testing.assert_array_equal(wooedtw.warp(q, path), [0, 0, 10, 30])
    with pytest.raises(ValueError, match="n_query"):
        wooedtw.transfer_labels(path, rs, n_query=7)


def test_prefix_length():
    assert wooedtw.prefix_length(100, 0.05) == 5
    assert wooedtw.prefix_length(20, 0.05) == 3  # at least three frames
    assert wooedtw.prefix_length(2, 0.5) == 2  # never more than there are
    assert wooedtw.prefix_length(99, 1.0) == 99
    assert wooedtw.prefix_length(10, 0.45) == 5  # halves round up
    with pytest.raises(ValueError, match="fraction"):
        wooedtw.prefix_length(10, 0)
