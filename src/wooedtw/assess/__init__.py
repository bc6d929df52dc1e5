"""Movement assessment: is a repetition correct, how sure, and what went wrong where.

`Assessor` judges one repetition from its alignment to a template (`features`), fit on
training subjects; `evaluate` is the study (correct vs incorrect on test subjects, with
the baselines and the personal-reference variant).
"""

from .features import FeatureMaker, align_repetition, feature_names, free_features
from .model import Assessor, Deviation, LinearModel, Verdict

__all__ = ["Assessor", "Deviation", "FeatureMaker", "LinearModel", "Verdict",
           "align_repetition", "feature_names", "free_features"]
