"""Inertial tables in: one CSV or Parquet table per recording, a time column and per unit
its accelerometer, gyroscope and (optionally) magnetometer columns."""

from __future__ import annotations

import re
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import pandas as pd

from ..imu import AXES, TRIADS, ImuRecording, ImuRepresentation
from ..takes import Take, take_id
from .base import Reader, ReadOptions, SourceFile, frame_rate_of, subject_of

_COLUMN = re.compile(r"^(?P<unit>.+)_(?P<triad>acc|gyr|mag)_(?P<axis>[xyz])$")


def read_imu_table(path, frame_rate: float | None = None,
                   time_column: str = "time") -> ImuRecording:
    """A table of inertial samples (CSV, or Parquet with pyarrow): a `time_column`
    (seconds, increasing at a steady rate, which gives the frame rate unless `frame_rate`
    is given) and, per unit, ``<unit>_acc_x`` ... ``<unit>_gyr_z`` and optionally
    ``<unit>_mag_x`` ... ``<unit>_mag_z``; empty cells are missing samples."""
    path = Path(path)
    try:
        if path.suffix == ".parquet":
            table = pd.read_parquet(path)
        else:
            table = pd.read_csv(path)
    except FileNotFoundError:
        raise ValueError(f"{path}: missing") from None
    except ImportError:
        raise ValueError(f"{path}: reading Parquet needs pyarrow (pip install "
                         "'wooedtw[parquet]')") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError,
            OSError) as exc:
        raise ValueError(f"{path}: not a table ({str(exc).splitlines()[0]})") from None
    units: dict[str, dict[str, str]] = {}
    for col in table.columns:
        m = _COLUMN.match(str(col))
        if m:
            units.setdefault(m["unit"], {})[f"{m['triad']}_{m['axis']}"] = col
        elif col != time_column:
            raise ValueError(f"{path}: column {col!r} is neither {time_column!r} nor "
                             "<unit>_<acc|gyr|mag>_<x|y|z>")
    if not units:
        raise ValueError(f"{path}: no <unit>_acc_x ... columns")
    for u, cols in units.items():
        for t in ("acc", "gyr"):
            for a in AXES:
                if f"{t}_{a}" not in cols:
                    raise ValueError(f"{path}: unit {u!r} has no column {u}_{t}_{a}")
        mags = [a for a in AXES if f"mag_{a}" in cols]
        if mags and len(mags) != 3:
            raise ValueError(f"{path}: unit {u!r} has {len(mags)} of the 3 mag columns")
    try:
        values = table.drop(columns=[time_column], errors="ignore").apply(
            pd.to_numeric, errors="raise")
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{path}: a value is not a number ({exc})") from None
    n = len(table)
    if n < 2:
        raise ValueError(f"{path}: fewer than two samples")
    stamps = None
    if time_column in table:
        t = pd.to_numeric(table[time_column], errors="coerce").to_numpy(dtype=np.float64)
        if np.isfinite(t).all() and (np.diff(t) > 0).all():
            stamps = t - t[0]
    if frame_rate is None:
        if time_column not in table:
            raise ValueError(f"{path}: no {time_column!r} column (or give the frame rate)")
        if stamps is None:
            raise ValueError(f"{path}: {time_column!r} must increase, sample by sample")
        dt = np.diff(stamps)
        step = float(np.median(dt))
        if np.abs(dt - step).max() > 0.25 * step:
            raise ValueError(f"{path}: samples are not at a steady rate (steps "
                             f"{dt.min():.4g}-{dt.max():.4g} s): give the frame rate "
                             "(--frame-rate), and times in annotations go by the stamps")
        frame_rate = 1.0 / step
    if not (np.isfinite(frame_rate) and frame_rate > 0):
        raise ValueError(f"frame rate: must be a positive number, got {frame_rate}")
    names = tuple(units)
    samples = np.full((n, len(names), 9), np.nan)
    for k, u in enumerate(names):
        for i, key in enumerate(f"{t}_{a}" for t in TRIADS for a in AXES):
            if key in units[u]:
                samples[:, k, i] = values[units[u][key]].to_numpy(dtype=np.float64)
    if np.isinf(samples).any():
        raise ValueError(f"{path}: an infinite value")
    return ImuRecording(samples, names, float(frame_rate), str(path), stamps)




#: what one unit of each accepted unit is in the units the representation works in
#: (``counts``: raw integers, scaled by `ImuReadOptions.acc_factor` / `gyr_factor`)
ACC_UNITS = {"m/s^2": 1.0, "g": 9.80665, "counts": 1.0}
GYR_UNITS = {"rad/s": 1.0, "deg/s": np.pi / 180.0, "counts": 1.0}


@dataclass(frozen=True)
class ImuReadOptions(ImuRepresentation):
    """The inertial readers' own options: the representation (`ImuRepresentation`:
    which channels, the orientation filter, the scales) and how the table says it.

    Attributes
    ----------
    time_column : str
        The column of time stamps in seconds (imu-table).
    acc_unit : {'m/s^2', 'g', 'counts'}
        The accelerometer columns' unit (converted to m/s^2).
    gyr_unit : {'rad/s', 'deg/s', 'counts'}
        The gyroscope columns' unit (converted to rad/s).
    acc_factor, gyr_factor : float
        What one unit of the columns is in m/s^2 or rad/s besides `acc_unit` and
        `gyr_unit`: for raw counts of a serial log, the sensor's scale (an MPU-6050 at
        +-2 g: 9.80665 / 16384; at +-250 deg/s: 0.0174533 / 131).
    """

    section = "options"
    time_column: str = "time"
    acc_unit: str = "m/s^2"
    gyr_unit: str = "rad/s"
    acc_factor: float = 1.0
    gyr_factor: float = 1.0

    def check(self) -> None:
        super().check()
        if self.acc_unit not in ACC_UNITS:
            raise ValueError(f"acc_unit: one of {', '.join(ACC_UNITS)}, got {self.acc_unit!r}")
        if self.gyr_unit not in GYR_UNITS:
            raise ValueError(f"gyr_unit: one of {', '.join(GYR_UNITS)}, got {self.gyr_unit!r}")
        if not self.time_column:
            raise ValueError("time_column: needs a name")
        for key in ("acc_factor", "gyr_factor"):
            if not 0 < getattr(self, key) <= 1e6:
                raise ValueError(f"{key}: must be in (0, 1e6], got {getattr(self, key)}")

    def representation(self) -> ImuRepresentation:
        return ImuRepresentation(**{f.name: getattr(self, f.name)
                                    for f in fields(ImuRepresentation)})


def imu_take(raw: ImuRecording, rep: ImuRepresentation, tid: str, subject: str) -> Take:
    """The take of an inertial recording: its channels by `rep`, its raw triads for the
    "what moves" table."""
    channels = rep.channel_list(raw.units)
    acc = raw.samples[:, :, 0:3]
    gyr = raw.samples[:, :, 3:6]
    return Take(tid, subject, rep.frames(raw), raw.frame_rate,
                tuple(c.name for c in channels), tuple(channels), raw.source, None, False,
                raw={"acc": (acc, raw.units, "m/s^2"), "gyr": (gyr, raw.units, "rad/s")},
                times=raw.times)


class ImuTableReader(Reader):
    """Inertial tables: each file one take."""

    name = "imu-table"
    summary = ("inertial units as a table (CSV, Parquet): a time column and "
               "<unit>_<acc|gyr|mag>_<x|y|z> columns")
    suffixes = (".csv", ".csv.gz", ".parquet")
    options = ImuReadOptions

    def take(self, f: SourceFile, opts: ReadOptions, own=None) -> Take:
        own = own or ImuReadOptions()
        rate = opts.frame_rate or f.frame_rate or None
        raw = read_imu_table(f.path, rate, own.time_column)
        samples = raw.samples.copy()
        samples[:, :, 0:3] *= ACC_UNITS[own.acc_unit] * own.acc_factor
        samples[:, :, 3:6] *= GYR_UNITS[own.gyr_unit] * own.gyr_factor
        raw = ImuRecording(samples, raw.units, frame_rate_of(f, opts, raw.frame_rate),
                           raw.source, raw.times)
        subject = subject_of(f, opts)
        return imu_take(raw, own.representation(), take_id(subject, f.relative), subject)
