"""The package's layers hold: no import cycle, no arrow upward, no import inside a
function to dodge one, and the app components import nothing from a study."""

from pathlib import Path

import layers
import pytest

ROOT = Path(__file__).resolve().parents[1] / "src" / "wooedtw"
EDGES = layers.imports(ROOT)


def test_no_import_cycle_even_through_functions():
    assert layers.cycles(EDGES) == []


def test_no_arrow_runs_upward():
    assert layers.upward(EDGES) == []


def test_no_package_import_inside_a_function():
    assert layers.lazy(EDGES) == []


@pytest.mark.parametrize("layer", ["dtw", "data", "live", "fitting"])
def test_app_layers_import_no_study(layer):
    bad = {(a, b) for a, b, _ in EDGES if a.split(".")[0] == layer
           and b.split(".")[0] in ("study", "cli", "bench")}
    assert bad == set()


def test_the_live_route_reaches_no_study_module():
    """``templates-from``, ``monitor``, ``ingest`` and what they call (`layers.LIVE_ROUTE`)
    run without the study package, not even through a module they import."""
    reached = layers.reached(EDGES, layers.LIVE_ROUTE)
    assert sorted(m for m in reached if m.split(".")[0] == "study") == []


def test_the_checker_sees_a_cycle_and_an_upward_arrow(tmp_path):
    """The rules can fail: a made-up package with both faults."""
    pkg = tmp_path / "wooedtw"
    (pkg / "dtw").mkdir(parents=True)
    (pkg / "study").mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "dtw" / "__init__.py").write_text("")
    (pkg / "study" / "__init__.py").write_text("")
    (pkg / "dtw" / "a.py").write_text("from ..study import b\n")
    (pkg / "study" / "b.py").write_text("def f():\n    from ..dtw import a\n")
    edges = layers.imports(pkg)
    assert layers.cycles(edges) == [["dtw.a", "study.b"]]
    assert layers.upward(edges) == [("dtw.a", "study.b")]
    assert layers.lazy(edges) == [("study.b", "dtw.a")]
    assert layers.reached(edges, ["dtw"]) == {"study.b", "dtw.a"}
