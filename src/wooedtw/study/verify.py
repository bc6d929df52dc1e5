"""``wooedtw verify RESULTS REPORTS``: a finished run's tables against published ones.

Every CSV and JSON table under the published folder is paired by its path relative to
it with the run's file of the same path, and compared cell by cell, as text: a cell agrees
*exactly* when the two texts are equal or name the same number (``0.50`` and ``0.5``, two
NaNs). Where the table has a column `SEED_SD` (``sd_seeds``: the standard deviation over
CMA-ES seeds of the fold mean), a cell of ``mean`` whose numbers differ agrees *within
the seed spread* when ``|run - published| <= SD_FACTOR * sd_seeds`` (2 sds, the published
row's ``sd_seeds``; a row without one is held to exact); a column ``<name>_sd_seeds``
gives column ``<name>`` the same rule, and a headline's ``sd over seeds`` its ``mean over
fractions`` (`SEED_SPREAD`). Every other difference does not
agree, nor does a column or a row only one side has. Rows are paired by the columns that
name them (`KEY_COLUMNS`, where they tell the rows apart in both tables), else in order.

Each published table ends as one of `EXACT`, `WITHIN_SPREAD`, `DIFFERS` (with its first
cell that differs: row, column, both values) or `MISSING` (not in the run); tables the
run wrote that were not published are `EXTRA`: listed, not compared, and no failure (a
run writes more than it publishes). A verification agrees when no table differs or is
missing.

Not compared: timings, which depend on the machine and its load: the tables
`TIMING_FILES` (``latency.csv``, ``timing.csv``, and the CSV behind the latency figure)
and the columns `TIMING_COLUMN` matches (microseconds per frame, median microseconds);
delays in ms of a stream's own time are compared like every other column. Figures (PNG,
GIF) are skipped: the CSV of the numbers behind each figure is compared instead. The
records beside the tables (`RECORDS`: the publish stamp and ``provenance.json``, which
names the machine and differs by design) are not tables.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from .provenance import RECORD

#: files beside the tables that describe a run rather than measure anything
RECORDS = ("published.json", RECORD)
#: whole tables of timings (machine- and load-dependent)
TIMING_FILES = ("latency.csv", "timing.csv")
#: columns of machine time inside other tables: time per frame, median microseconds
TIMING_COLUMN = re.compile(r"(^|[ _.])(us|ms|seconds?)[ _]per[ _]frame|(^|[_.])median_(us|ms)$|"
                           r"^(us|ms|seconds)$", re.IGNORECASE)
#: the column of a row's standard deviation over CMA-ES seeds (of the fold mean)
SEED_SD = "sd_seeds"
#: sd column -> the column it is the spread of: summary.csv's, and the headline's (whose
#: "sd over seeds" is the mean of the summary's sd_seeds over fractions)
SEED_SPREAD = {SEED_SD: "mean", "sd over seeds": "mean over fractions"}
#: a value within this many seed sds of the published agrees within the seed spread
SD_FACTOR = 2.0
#: columns that name a row (to pair rows; shown with a cell that differs)
KEY_COLUMNS = ("part", "protocol", "design", "panel", "action", "action_given", "method",
               "baseline", "recursion", "weights", "measure", "fraction", "fractions",
               "reference_length", "reference_frames", "fold", "subject", "exercise",
               "session", "recording", "video", "templates_from", "left_out", "templates",
               "variants", "joint", "segment", "label", "fault", "iteration", "tempo",
               "query_frame", "repetition", "frame", "seed")
#: table files, by suffix
TABLE_SUFFIXES = (".csv", ".json")
#: figures: skipped, the CSV behind each is compared
FIGURE_SUFFIXES = (".png", ".gif", ".svg", ".pdf")

EXACT = "agree exactly"
WITHIN_SPREAD = "agree within the seed spread"
DIFFERS = "differ"
MISSING = "missing from the run"
EXTRA = "only in the run, not published (not compared)"
TIMING = "timings (machine-dependent, not compared)"


@dataclass
class Difference:
    """One cell that does not agree: its row (number and key), column, both texts."""

    row: str
    column: str
    published: str
    got: str

    def __str__(self) -> str:
        return f"{self.row}, column {self.column}: published {self.published}, run {self.got}"


@dataclass
class TableCheck:
    """The comparison of one published table with the run's.

    Attributes
    ----------
    file : str
        The table's path relative to both folders.
    exact, within_spread : int
        Cells that agree exactly, and within the seed spread.
    differences : list of Difference
        Cells that do not agree.
    missing_columns, extra_columns : list of str
        Columns only the published table has, only the run's has.
    missing_rows, extra_rows : int
        Rows only the published table has, only the run's has.
    timing_columns : list of str
        Columns of machine time, not compared.
    """

    file: str
    exact: int = 0
    within_spread: int = 0
    differences: list[Difference] = field(default_factory=list)
    missing_columns: list[str] = field(default_factory=list)
    extra_columns: list[str] = field(default_factory=list)
    missing_rows: int = 0
    extra_rows: int = 0
    timing_columns: list[str] = field(default_factory=list)

    @property
    def status(self) -> str:
        """`EXACT`, `WITHIN_SPREAD` or `DIFFERS`."""
        if (self.differences or self.missing_columns or self.extra_columns
                or self.missing_rows or self.extra_rows):
            return DIFFERS
        return WITHIN_SPREAD if self.within_spread else EXACT

    def first(self) -> str:
        """What differs: the columns and rows only one side has, and the first cell."""
        said = []
        if self.missing_columns:
            said.append("columns only published: " + ", ".join(self.missing_columns))
        if self.extra_columns:
            said.append("columns only in the run: " + ", ".join(self.extra_columns))
        if self.missing_rows or self.extra_rows:
            said.append(f"{self.missing_rows} rows only published, {self.extra_rows} only "
                        f"in the run")
        if self.differences:
            said.append(str(self.differences[0]))
        return "; ".join(said)


@dataclass
class Verification:
    """A run's folder against a published folder (`verify`); ``text()`` is the screen."""

    results: str
    reports: str
    tables: list[TableCheck] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)  # published tables not in the run
    extra: list[str] = field(default_factory=list)  # the run's tables not published
    timing: list[str] = field(default_factory=list)  # timing tables, not compared
    figures: list[str] = field(default_factory=list)  # figures, skipped
    other: list[str] = field(default_factory=list)  # other files, neither table nor figure

    def by_status(self, status: str) -> list[TableCheck]:
        """The compared tables that ended as `status`."""
        return [t for t in self.tables if t.status == status]

    @property
    def agrees(self) -> bool:
        """True when every published table is in the run and agrees (exactly or within
        the seed spread)."""
        return not self.missing and not self.by_status(DIFFERS)

    def text(self, limit: int = 10) -> str:
        """The report, one screen: the tables by what they ended as (the first `limit`
        that differ, each with its first cell that differs), then what was not compared."""
        t = self.tables
        cells = [sum(x.exact for x in t), sum(x.within_spread for x in t),
                 sum(len(x.differences) for x in t)]
        lines = [f"{self.results} against {self.reports}: {len(t)} tables, "
                 f"{sum(cells):,} cells compared ({cells[0]:,} exact, {cells[1]:,} within "
                 f"the seed spread, {cells[2]:,} differ)"]
        exact = self.by_status(EXACT)
        lines.append(f"{EXACT} ({len(exact)}): {_listed([x.file for x in exact])}")
        spread = self.by_status(WITHIN_SPREAD)
        if spread:
            lines.append(f"{WITHIN_SPREAD}, |run - published| <= {SD_FACTOR:g} x "
                         f"{SEED_SD} ({len(spread)}): "
                         + _listed([f"{x.file}{_cells(x.within_spread)}" for x in spread]))
        differs = self.by_status(DIFFERS)
        if differs:
            lines.append(f"{DIFFERS} ({len(differs)}), each with its first difference:")
            lines += [f"  {x.file}{_cells(len(x.differences))}: {x.first()}"
                      for x in differs[:limit]]
            if len(differs) > limit:
                lines.append(f"  and {len(differs) - limit} more (--show N lists more)")
        if self.missing:
            lines.append(f"{MISSING} ({len(self.missing)}): {_listed(self.missing)}")
        if self.extra:
            lines.append(f"{EXTRA} ({len(self.extra)}): {_listed(self.extra, 4)}")
        timed = self.timing + [f"{x.file} [{', '.join(x.timing_columns)}]" for x in t
                               if x.timing_columns]
        if timed:
            lines.append(f"{TIMING} ({len(timed)}): {_listed(timed, 4)}")
        if self.figures:
            lines.append(f"figures skipped, their CSVs compared ({len(self.figures)}): "
                         f"{_listed(self.figures, 3)}")
        if self.other:
            lines.append(f"other files, not compared ({len(self.other)}): "
                         f"{_listed(self.other, 3)}")
        if not self.agrees:
            lines.append("does not agree")
        elif spread:
            lines.append("agrees, within the seed spread")
        else:
            lines.append("agrees exactly")
        return "\n".join(lines)


def _cells(n: int) -> str:
    return f" ({n} cell{'s' * (n != 1)})" if n else ""


def _listed(items, limit: int = 6) -> str:
    if not items:
        return "none"
    more = len(items) - limit
    return ", ".join(items[:limit]) + (f" and {more} more" if more > 0 else "")


def _number(text: str) -> float | None:
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def _same(a: str, b: str) -> bool:
    if a == b:
        return True
    x, y = _number(a), _number(b)
    return x is not None and y is not None and (x == y or (math.isnan(x) and math.isnan(y)))


def _key(text: str) -> str:
    """A key cell as it pairs rows: a number by its value (``0.50`` pairs ``0.5``)."""
    x = _number(text)
    return repr(x) if x is not None else text


def is_timing_column(name) -> bool:
    """Whether a column holds machine time (`TIMING_COLUMN`)."""
    return bool(TIMING_COLUMN.search(str(name)))


def _spread_of(columns) -> dict[str, str]:
    """Column -> the column of its sd over seeds (``mean`` -> ``sd_seeds``,
    ``<name>`` -> ``<name>_sd_seeds``)."""
    cols = set(columns)
    out = {of: sd for sd, of in SEED_SPREAD.items() if sd in cols and of in cols}
    suffix = f"_{SEED_SD}"
    out.update({c[: -len(suffix)]: c for c in cols
                if c.endswith(suffix) and c[: -len(suffix)] in cols})
    return out


def _allowed(published_row, sd_column: str) -> float | None:
    """`SD_FACTOR` x the published row's sd over seeds, or None where it has none."""
    sd = _number(published_row.get(sd_column))
    return SD_FACTOR * abs(sd) if sd is not None and math.isfinite(sd) else None


def _row_name(row, keys, number: int) -> str:
    said = ", ".join(f"{k}={row[k]}" for k in keys[:4])
    return f"row {number + 1}" + (f" ({said})" if said else "")


def _paired(published: pd.DataFrame, got: pd.DataFrame, keys: list[str]):
    """Pairs of row positions (published, run), and the counts of rows left unpaired.

    By the key columns where they tell every row apart in both tables and pair rows
    (the same set of keys, or tables of unequal length); else in order.
    """
    if keys:
        a = [tuple(_key(v) for v in r) for r in published[keys].itertuples(index=False)]
        b = [tuple(_key(v) for v in r) for r in got[keys].itertuples(index=False)]
        unique = len(set(a)) == len(a) and len(set(b)) == len(b)
        if unique and (set(a) == set(b) or len(a) != len(b)):
            where = {k: j for j, k in enumerate(b)}
            pairs = [(i, where[k]) for i, k in enumerate(a) if k in where]
            return pairs, len(a) - len(pairs), len(b) - len(pairs)
    n = min(len(published), len(got))
    return [(i, i) for i in range(n)], len(published) - n, len(got) - n


def compare_tables(published: pd.DataFrame, got: pd.DataFrame, file: str = "") -> TableCheck:
    """Compare two tables of text cells (as `read_table` reads them) cell by cell.

    Parameters
    ----------
    published, got : pandas.DataFrame
        The published table and the run's, every cell a string.
    file : str
        The table's path, for the report.

    Returns
    -------
    TableCheck
        Counts of cells that agree exactly and within the seed spread, the cells that do
        not, and the columns and rows only one side has (the module's description has
        the rules).
    """
    check = TableCheck(file)
    check.timing_columns = [c for c in published.columns if is_timing_column(c)]
    check.missing_columns = [c for c in published.columns
                             if c not in got.columns and not is_timing_column(c)]
    check.extra_columns = [c for c in got.columns
                           if c not in published.columns and not is_timing_column(c)]
    common = [c for c in published.columns if c in got.columns and not is_timing_column(c)]
    keys = [c for c in common if c in KEY_COLUMNS]
    pairs, check.missing_rows, check.extra_rows = _paired(published, got, keys)
    spread = _spread_of(common)
    pub = published.to_dict("records")
    run = got.to_dict("records")
    for i, j in pairs:
        a, b = pub[i], run[j]
        for c in common:
            if _same(a[c], b[c]):
                check.exact += 1
                continue
            x, y = _number(a[c]), _number(b[c])
            allowed = _allowed(a, spread[c]) if c in spread else None
            if x is not None and y is not None and allowed is not None \
                    and abs(x - y) <= allowed:
                check.within_spread += 1
            else:
                check.differences.append(Difference(_row_name(a, keys, i), str(c), a[c],
                                                    b[c]))
    return check


def _flat(doc, prefix: str = "") -> dict[str, str]:
    """A JSON document's leaves by their path (``a.b.0``), as text."""
    if isinstance(doc, dict | list):
        out = {}
        items = doc.items() if isinstance(doc, dict) else enumerate(doc)
        for k, v in items:
            out.update(_flat(v, f"{prefix}{k}."))
        return out
    return {prefix[:-1] or "value": doc if isinstance(doc, str) else json.dumps(doc)}


def read_table(path) -> pd.DataFrame:
    """A CSV table with every cell as its text (empty cells ""), or a JSON document as
    one row of its leaves.

    Raises
    ------
    ValueError
        One line naming the file, when it cannot be read as a table.
    """
    path = Path(path)
    try:
        if path.suffix == ".json":
            return pd.DataFrame([_flat(json.loads(path.read_text()))], dtype=str)
        return pd.read_csv(path, dtype=str, keep_default_na=False)
    except pd.errors.EmptyDataError:
        return pd.DataFrame()
    except (OSError, UnicodeDecodeError, ValueError, pd.errors.ParserError) as exc:
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"{path}: not a readable table ({why})") from None


def _files(folder: Path) -> list[str]:
    """Every file under `folder` by relative path, hidden files and folders left out."""
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*")
                  if p.is_file() and not any(part.startswith(".")
                                             for part in p.relative_to(folder).parts))


def _is_table(name: str) -> bool:
    return name.endswith(TABLE_SUFFIXES) and Path(name).name not in RECORDS


def verify(results, reports) -> Verification:
    """Compare the run's folder `results` with the published folder `reports`, table by
    table and cell by cell (the module's description has the rules).

    Parameters
    ----------
    results : path
        A finished run's folder, e.g. ``results/squat`` (or a whole ``results``).
    reports : path
        The published folder it should reproduce, e.g. ``reports/squat``.

    Returns
    -------
    Verification
        What agrees, what does not; ``.agrees`` and ``.text()``.

    Raises
    ------
    ValueError
        One line, when a folder is missing, the published one holds no table, or a
        table cannot be read.
    """
    results, reports = Path(results), Path(reports)
    for name, folder in (("RESULTS", results), ("REPORTS", reports)):
        if not folder.is_dir():
            raise ValueError(f"{folder}: not a folder ({name})")
    published = _files(reports)
    tables = [f for f in published if _is_table(f)]
    if not tables:
        raise ValueError(f"{reports}: no CSV or JSON table to compare (REPORTS)")
    out = Verification(str(results), str(reports))
    out.figures = [f for f in published if f.lower().endswith(FIGURE_SUFFIXES)]
    out.other = [f for f in published if not f.lower().endswith(FIGURE_SUFFIXES)
                 and not _is_table(f) and Path(f).name not in RECORDS]
    ran = _files(results)
    have = set(ran)
    for f in tables:
        if Path(f).name in TIMING_FILES:
            out.timing.append(f)
        elif f not in have:
            out.missing.append(f)
        else:
            out.tables.append(compare_tables(read_table(reports / f), read_table(results / f),
                                             f))
    listed = set(published)
    out.extra = [f for f in ran if _is_table(f) and f not in listed]
    return out
