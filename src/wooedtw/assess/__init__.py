"""The assessor's public names, kept where code written before the layers found them.

The assessor is an app component and lives in `wooedtw.live` (`live.assessor`,
`live.repetition_features`); the assessment study is `wooedtw.study.assessment`.
"""

from ..live.assessor import Assessor, Deviation, LinearModel, Verdict
from ..live.repetition_features import (
    FeatureMaker,
    align_repetition,
    feature_names,
    free_features,
)

__all__ = ["Assessor", "Deviation", "FeatureMaker", "LinearModel", "Verdict",
           "align_repetition", "feature_names", "free_features"]
