"""Every format behind one interface (`base.Reader`), registered by name.

| name | files | |
| --- | --- | --- |
| ``ui-prmd`` | UI-PRMD's angle and position files of one movement | `uiprmd` |
| ``c3d`` | C3D files of optical motion capture | `c3d` |
| ``asf-amc`` | Acclaim ASF/AMC (the CMU database) | `acclaim` |
| ``bvh`` | BVH files | `bvh` |
| ``table`` | a long table of quaternions | `table` |
| ``imu-table`` | inertial units as a table | `imu_table` |
| ``physio-imu`` | the Physical Therapy Exercises Dataset's layout | `physio_imu` |
| ``landmarks`` | camera pose landmarks (MediaPipe's 33) | `landmarks` |

Each takes a file, a folder or a manifest of many recordings, the common options
(`ReadOptions`: frame rate, units, subject, joints, gaps) the same way and its own
(`Reader.options`), gives whole recordings (`Reader.takes`, `wooedtw.data.takes.Take`)
and, where each file holds one repetition, a data set (`Reader.dataset`). ``wooedtw
ingest``, ``wooedtw info --moves``, the workflow's sources and the continuous route all
go through `reader`, so a format added here works everywhere::

    >>> from wooedtw.data.readers import reader
    >>> reader("asf-amc").name
    'asf-amc'
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import pandas as pd

from ..info import movement_ranges
from .acclaim import AcclaimReader
from .base import DatasetSpec, Reader, ReadOptions, SourceFile, source_files
from .bvh import BvhReader
from .c3d import C3DReader
from .imu_table import ImuTableReader
from .landmarks import LandmarksReader
from .physio_imu import PhysioReader
from .table import TableReader
from .uiprmd import UIPRMDReader

__all__ = ["READERS", "DatasetSpec", "ReadOptions", "Reader", "SourceFile", "formats",
           "option_classes", "reader", "source_files", "what_moves"]

#: every reader, by its name
READERS: dict[str, Reader] = {r.name: r for r in (
    UIPRMDReader(), C3DReader(), AcclaimReader(), BvhReader(), TableReader(),
    ImuTableReader(), PhysioReader(), LandmarksReader())}


def option_classes() -> list[type]:
    """Every reader's own options class (for what a config may set)."""
    return [r.options for r in READERS.values() if r.options is not None]


def formats() -> list[str]:
    """The names of the formats, in the order of the table above."""
    return list(READERS)


def reader(name: str) -> Reader:
    """The reader of format `name`; ValueError naming the formats there are."""
    try:
        return READERS[name]
    except (KeyError, TypeError):
        raise ValueError(f"format: {name!r} is not one of {', '.join(READERS)}") from None


def what_moves(name: str, source, opts: ReadOptions | None = None,
               own: Mapping | None = None,
               progress: Callable[[int, int], None] | None = None) -> pd.DataFrame:
    """What moves in the recordings of a source, for any format: per marker axis, angle
    component and raw triad axis its range per recording, the 90th percentile over
    recordings and the median, with its side (`wooedtw.data.info.movement_ranges`)."""
    r = reader(name)
    takes = r.takes(source, opts, r.own_options(own), progress)
    tables = {t.id: t.tables() for t in takes}
    if not any(tables.values()):
        raise ValueError(f"{source}: format {name} gives no positions, angles or raw triads "
                         "to measure what moves")
    return movement_ranges(list(tables), tables.get)
