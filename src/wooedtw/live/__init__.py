"""Live use: continuous sessions with truth, templates, the stream monitor and its metrics.

This layer uses the alignment kernels and the data sets, never the reverse.
"""

from .monitor import FrameResult, Monitor, MonitorConfig, Repetition
from .sessions import Session, SessionConfig, make_session
from .templates import Template, load_templates, make_template, save_templates

__all__ = ["FrameResult", "Monitor", "MonitorConfig", "Repetition", "Session",
           "SessionConfig", "Template", "load_templates", "make_session", "make_template",
           "save_templates"]
