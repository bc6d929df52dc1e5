"""The alignment layer: numba kernels and their checked public functions.

`align` (offline DTW, Open-End DTW, path-length weighting, diagonal penalty, `Band`),
`OnlineAligner` (one frame per call), `BatchEvaluator` (many pairs for a batch of joint
weights: the CMA-ES fitness), `MultiReferenceAligner` and `k_medoids` (several
references), subsequence DTW with a free start (`Spring` online, `subsequence` offline:
where in a stream a template fits, `best_matches` its best matches that do not overlap),
and the label tools (`alignment_quality`, `transfer_labels`, `warp`).
"""

from .alignment import Alignment, Band, align, local_cost
from .batch import BatchEvaluator, prefix_length
from .labels import alignment_quality, transfer_labels, warp, warp_indices
from .online import OnlineAligner
from .references import MultiReferenceAligner, k_medoids
from .spring import Spring, SubsequenceMatch, best_matches, subsequence

__all__ = [
    "Alignment",
    "Band",
    "BatchEvaluator",
    "MultiReferenceAligner",
    "OnlineAligner",
    "Spring",
    "SubsequenceMatch",
    "align",
    "alignment_quality",
    "best_matches",
    "k_medoids",
    "local_cost",
    "prefix_length",
    "subsequence",
    "transfer_labels",
    "warp",
    "warp_indices",
]
