"""The app layer: what an app ships to find, follow and judge repetitions live.

`Template` (one action's reference, weights, segments and recursion), the templates file
(`save_templates`, `load_templates`), the `ActionClassifier` that tells actions apart, the
`Monitor` that finds and follows repetitions in a stream, the `Assessor` that judges each
one, and the stream parser behind ``wooedtw monitor``.

This layer uses the alignment kernels (`wooedtw.dtw`) and the data layer, never a study.
"""

from ..data.sessions import Session, SessionConfig, make_session
from .assessor import Assessor, Deviation, LinearModel, Verdict, fit_assessor
from .classify import ActionClassifier
from .monitor import FrameResult, Monitor, MonitorConfig, Repetition
from .repetition_features import FeatureMaker, align_repetition, feature_names, free_features
from .template import Template, make_template
from .templates_file import TemplateSet, load_assessors, load_templates, save_templates

__all__ = ["ActionClassifier", "Assessor", "Deviation", "FeatureMaker", "FrameResult",
           "LinearModel", "Monitor", "MonitorConfig", "Repetition", "Session",
           "SessionConfig", "Template", "TemplateSet", "Verdict", "align_repetition",
           "feature_names", "fit_assessor", "free_features", "load_assessors", "load_templates",
           "make_session", "make_template", "save_templates"]
