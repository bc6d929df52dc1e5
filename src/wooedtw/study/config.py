"""The workflow's configuration, checked before any job runs.

``workflow/schemas/config.schema.yaml`` checks types and ranges of the keys the workflow
reads itself; the sections that are settings classes (`SECTIONS`) are checked here by the
classes themselves (`wooedtw.settings.Settings.from_dict`), with the real key path in each
error, and their part of the schema is generated from them (``python -m
wooedtw.study.config`` prints it; ``tests/test_config.py`` checks the schema file agrees).
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from ..data.imu import ImuRepresentation
from ..data.segmenting import PhaseRule, SegmentSignal
from ..data.sessions import SessionConfig
from ..data.synth import SquatConfig
from ..fitting.weights import CMAConfig
from ..live.monitor import MonitorConfig
from . import counting, recordings
from .assessment import AssessmentConfig

#: schema path of each settings section -> its class ("*" is every action)
SECTIONS = {
    "actions.*.synth": SquatConfig,
    "sessions.session": SessionConfig,
    "sessions.monitor": MonitorConfig,
    "assessment.settings": AssessmentConfig,
    "cma": CMAConfig,
}


def validate_schema(config: dict, schema) -> None:
    """Snakemake's `validate` (which also fills in the defaults), with a failure as one
    line naming the key path, not the schema's whole text."""
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate

    try:
        validate(config, schema)
    except WorkflowError as exc:
        err = next((a for a in (*exc.args, exc.__context__, exc.__cause__)
                    if hasattr(a, "absolute_path")), None)
        if err is None:
            raise
        where = ".".join(str(k) for k in err.absolute_path) or "the config"
        text = re.sub(r"\d{21,}", lambda m: f"<a number of {len(m.group())} digits>",
                      " ".join(str(err.message).split()))
        if len(text) > 200:
            text = text[:200] + " ..."
        raise ValueError(f"{where}: {text}") from None


def check_config(config: Mapping) -> None:
    """Every settings section of a (schema-validated) workflow config built once, so a bad
    value stops the run before any job with one ValueError naming its key path."""
    for action in config.get("actions", []):
        name = action.get("name", "?")
        if action.get("source") == "synthetic":
            SquatConfig.from_dict(action.get("synth"), f"actions.{name}.synth")
        if action.get("source") in ("ui-prmd", "c3d", "asf-amc"):
            try:
                SegmentSignal.from_dict(action.get("signal"))
                PhaseRule(**dict(action.get("phase_rule") or {})).check()
            except (TypeError, ValueError) as exc:
                raise ValueError(f"actions.{name}: {exc}") from None
        if action.get("source") == "physio-imu":
            ImuRepresentation.from_dict(action.get("representation"),
                                        f"actions.{name}.representation")
        elif action.get("found_templates"):
            raise ValueError(f"actions.{name}.found_templates: only for a physio-imu "
                             f"source, not {action.get('source')!r}")
    MonitorConfig.from_dict(config.get("continuous", {}).get("monitor"), "continuous.monitor")
    if (config.get("recordings") or {}).get("enabled"):
        recordings.checked(config["recordings"])
    if (config.get("counting") or {}).get("enabled"):
        counting.checked(config["counting"])
    sessions = config.get("sessions", {})
    SessionConfig.from_dict(sessions.get("session"), "sessions.session")
    MonitorConfig.from_dict(sessions.get("monitor"), "sessions.monitor")
    AssessmentConfig.from_dict(config.get("assessment", {}).get("settings"),
                               "assessment.settings")
    cma = dict(config.get("cma") or {})
    if not cma.get("fractions"):
        cma.pop("fractions", None)
    CMAConfig.from_dict(cma, "cma")


if __name__ == "__main__":  # the generated schema sections, for workflow/schemas
    import yaml

    for path, cls in SECTIONS.items():
        print(f"# {path}")
        print(yaml.safe_dump(cls.schema(), sort_keys=False, width=100))
