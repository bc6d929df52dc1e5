"""Regression check of alignment quality against a committed baseline summary."""

from __future__ import annotations

import pandas as pd

from ..data.files import atomic_write_csv

KEY = ["method", "fraction"]


def _read(path, what: str) -> pd.DataFrame:
    try:
        table = pd.read_csv(path)
    except FileNotFoundError:
        raise ValueError(f"{path}: missing ({what})") from None
    missing = [c for c in [*KEY, "mean"] if c not in table.columns]
    if missing:
        raise ValueError(f"{path}: missing columns {missing} (a summary.csv is expected)")
    return table


def compare(current, baseline, tolerance: float = 0.02) -> pd.DataFrame:
    """Per (method, fraction): baseline mean, current mean, change, and whether the drop
    exceeds `tolerance`. A (method, fraction) of the baseline missing from the current
    summary counts as a regression."""
    if not tolerance >= 0:
        raise ValueError(f"tolerance: must be >= 0, got {tolerance}")
    cur = _read(current, "current summary")
    base = _read(baseline, "baseline summary")
    cur["fraction"] = cur["fraction"].round(6)
    base["fraction"] = base["fraction"].round(6)
    table = base[[*KEY, "mean"]].merge(cur[[*KEY, "mean"]], on=KEY, how="left",
                                       suffixes=("_baseline", "_current"))
    table["change"] = table["mean_current"] - table["mean_baseline"]
    table["regressed"] = table["mean_current"].isna() | (table["change"] < -tolerance)
    return table


def check(current, baseline, tolerance: float = 0.02) -> tuple[bool, str]:
    """(passed, readable report)."""
    table = compare(current, baseline, tolerance)
    bad = table[table["regressed"]]
    worst = table["change"].min()
    if bad.empty:
        return True, (f"quality regression check passed: {len(table)} (method, fraction) "
                      f"values within {tolerance:.3f} of {baseline} (largest drop "
                      f"{max(0.0, -worst):.4f})")
    lines = [f"quality regression: {len(bad)} of {len(table)} (method, fraction) values fell "
             f"by more than {tolerance:.3f} against {baseline}",
             bad.to_string(index=False, float_format="%.4f")]
    return False, "\n".join(lines)


def accept(current, baseline) -> None:
    """Make `current` the new baseline (on purpose, after checking the change)."""
    atomic_write_csv(baseline, _read(current, "current summary"))
