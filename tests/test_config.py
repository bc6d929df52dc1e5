"""The configuration: the schema's settings sections agree with the settings classes, and
every bad value is refused with its real key path, before any job."""

from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from wooedtw.data.sessions import SessionConfig
from wooedtw.live.monitor import MonitorConfig
from wooedtw.study.config import SECTIONS, check_config

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())


def section(path: str) -> dict:
    node = SCHEMA
    for part in path.split("."):
        node = node["items"] if part == "*" else node["properties"][part]
    return node


@pytest.mark.parametrize("path", list(SECTIONS))
def test_schema_section_agrees_with_its_settings_class(path):
    cls = SECTIONS[path]
    props = section(path)["properties"]
    generated = cls.schema()["properties"]
    assert section(path).get("additionalProperties") is False
    assert set(props) == set(generated), path
    for key, p in props.items():
        assert p.get("description"), f"{path}.{key}: no description"
        if path == "cma" and key == "fractions":  # [] means "the scoring fractions"
            continue
        assert p["default"] == generated[key]["default"], f"{path}.{key}"
        assert p["type"] == generated[key]["type"], f"{path}.{key}"


#: keys whose presence is the setting (no default): a signal's parts, a feature
OPTIONAL = ("actions.*.signal.", "actions.*.features.")


def test_every_schema_key_has_a_description_and_a_default():
    def walk(node, where):
        if node.get("type") == "object" and "properties" in node:
            for k, v in node["properties"].items():
                key = f"{where}{k}"
                assert v.get("description"), key
                assert "default" in v or key.startswith(OPTIONAL), f"{key}: no default"
                walk(v, f"{key}.")
        if node.get("type") == "array" and isinstance(node.get("items"), dict):
            walk(node["items"], f"{where.rstrip('.')}.*.")
    walk(SCHEMA, "")


@pytest.mark.parametrize(("cfg", "message"), [
    ({"sessions": {"monitor": {"onset": "abc"}}}, "sessions.monitor.onset: expected a number"),
    ({"sessions": {"monitor": {"settle_s": float("nan")}}}, "sessions.monitor.settle_s: must "
                                                            "be finite"),
    ({"sessions": {"session": {"seed": 0}}}, "sessions.session.seed: must be a positive"),
    ({"sessions": {"session": {"reps_per_set": [1, 100000]}}}, "sessions.session.reps_per_set"),
    ({"sessions": {"session": {"sway_deg": float("nan")}}}, "sessions.session.sway_deg: must "
                                                            "be finite"),
    ({"assessment": {"settings": {"c_grid": []}}}, "assessment.settings.c_grid"),
    ({"actions": [{"name": "sq", "source": "synthetic", "synth": {"n_subjects": 0}}]},
     "actions.sq.synth.n_subjects"),
    ({"cma": {"seed": 0}}, "cma.seed"),
    ({"actions": [{"name": "sq", "source": "synthetic", "found_templates": 2}]},
     "actions.sq.found_templates: only for a physio-imu"),
    ({"sessions": {"monitor": {"detektor": "x"}}}, "sessions.monitor.detektor: unknown"),
])
def test_bad_settings_are_named_by_their_key_path(cfg, message):
    with pytest.raises(ValueError, match=message.replace(".", r"\.")):
        check_config(cfg)


def test_the_default_config_passes():
    check_config(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()))


values = st.one_of(st.none(), st.booleans(), st.integers(-10**9, 10**9),
                   st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=5),
                   st.lists(st.floats(-10, 10), max_size=3))


@settings(max_examples=200, deadline=None)
@given(key=st.sampled_from(sorted(f for f in MonitorConfig.__dataclass_fields__)),
       value=values)
def test_any_monitor_setting_is_taken_or_refused_by_name(key, value):
    """Whatever a user types after --set: a config, or one ValueError naming the key."""
    try:
        cfg = MonitorConfig.from_dict({key: value}, "--set")
    except ValueError as exc:
        assert str(exc).startswith(f"--set.{key}")
    else:
        assert getattr(cfg, key) == value or getattr(cfg, key) == float(value)


@settings(max_examples=200, deadline=None)
@given(key=st.sampled_from(sorted(f for f in SessionConfig.__dataclass_fields__)),
       value=values)
def test_any_session_setting_is_taken_or_refused_by_name(key, value):
    try:
        SessionConfig.from_dict({key: value}, "--set")
    except ValueError as exc:
        assert str(exc).startswith(f"--set.{key}")
