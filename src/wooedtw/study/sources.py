"""The recordings of a study's actions as data sets: what the ``dataset`` and
``physio_dataset`` rules call. A workflow source (``actions[].source`` of the config) is
generated (synthetic squats) or read by a format of `wooedtw.data.readers`, with its
reading options, segments and features; a bad key is refused by its key path.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

from .._messages import progress as _progress
from .._messages import say, say_progress
from ..data import features as data_features
from ..data import readers, synth
from ..data.annotated_takes import read_annotated
from ..data.annotations import AnnotationFormat
from ..data.imu import ImuRepresentation
from ..data.mirroring import Reflection
from ..data.readers import physio_imu
from ..data.recording import Dataset, save
from ..data.segmenting import PhaseRule, SegmentSignal
from ..data.sides import to_one_side_said
from ..data.skeleton import SQUAT_SEGMENTS


def make_dataset(source: Mapping, out) -> Dataset:
    """Generate or ingest the recordings of one motor action, as `source` describes:
    ``{"source": "synthetic", "synth": {...}}`` or a format of `wooedtw.data.readers`
    with its path, the common reading options (`ReadOptions`: ``frame_rate``, ``units``,
    ``subject``, ``joints``, ``max_gap``), the format's own (e.g. ``movement`` of
    ui-prmd, ``vectors`` of c3d) and the segments (``segments``, ``signal``,
    ``phase_rule``, ``min_share``): e.g. ``{"source": "ui-prmd", "path": ...,
    "movement": "m01"}``, ``{"source": "bvh", "path": ..., "segments": [...],
    "joint_map": {...}}``, ``{"source": "table", "path": ..., "frame_rate": 100}``."""
    kind = source.get("source")
    name = source.get("name", "action")
    segments = tuple(source.get("segments", SQUAT_SEGMENTS))
    if kind == "synthetic":
        ds = synth.generate(synth.SquatConfig.from_dict(source.get("synth"),
                                                        f"actions.{name}.synth"),
                            progress=_progress("synth"),
                            correctness=source.get("correctness", "correct"))
    else:
        if kind not in readers.READERS:
            raise ValueError(f"source: unknown kind {kind!r} (synthetic, "
                             f"{', '.join(readers.READERS)})")
        r = readers.reader(kind)
        opts, own = reading_options(r, source, f"actions.{name}")
        rule = source.get("phase_rule")
        spec = readers.DatasetSpec(name, segments, SegmentSignal.from_dict(
            source.get("signal"), r.default_signal), PhaseRule(**rule) if rule else None,
                                   float(source.get("min_share", 1.0)))
        if source.get("annotations"):  # whole recordings: the executions of one label
            ds = executions_of_source(r, source, opts, own, name)
        else:
            extra = {"joint_map": source.get("joint_map")} if kind == "bvh" else {}
            ds = r.dataset(source["path"], spec, opts, own, progress=_progress("ingest"),
                           report=say, **extra).renamed(name)
    if source.get("mirror_axes"):
        ds = replace(ds, reflection=Reflection.of(
            ds.joint_names, source["mirror_axes"], f"stated in actions.{name}.mirror_axes"))
    if source.get("one_side"):
        ds = to_one_side_said(ds, name)
    for key, settings in dict(source.get("features") or {}).items():
        if key != "turning":
            raise ValueError(f"features: unknown feature {key!r} (known: turning)")
        ds = data_features.with_turning(ds, **dict(settings or {}))
    save(ds, out)
    return ds


#: keys of a workflow source that are not reading options
_SOURCE_KEYS = {"source", "name", "path", "segments", "signal", "phase_rule", "min_share",
                "joint_map", "mirror_axes", "one_side", "features", "synth", "exercise",
                "subjects", "min_range", "annotations", "representation", "options",
                "found_templates",
                "label", "annotation_format", "signals"}


def executions_of_source(r, source: Mapping, opts, own, name: str) -> Dataset:
    """A source of whole recordings with an annotation table: the executions of its label
    ``label`` (default: the action's name), as ``wooedtw ingest --annotations`` cuts
    them, for the per-action study (folds, references, CMA-ES)."""
    fmt = AnnotationFormat.from_dict(source.get("annotation_format"),
                                     f"actions.{name}.annotation_format")
    signals = {str(k): SegmentSignal.from_dict(v)
               for k, v in dict(source.get("signals") or {}).items()}
    datasets, _ = read_annotated(r.name, source["path"], source["annotations"], opts,
                                 own.as_dict() if own is not None else None, fmt, signals,
                                 progress=_progress("read"), say=say)
    label = source.get("label") or name
    if label not in datasets:
        raise ValueError(f"actions.{name}.label: {label!r} is not a label of "
                         f"{source['annotations']} ({', '.join(datasets)})")
    return datasets[label].renamed(name)


def reading_options(r, source: Mapping, where: str):
    """The common and the format's own reading options of a workflow source (its keys
    other than `_SOURCE_KEYS`), each refused by its key path where bad."""
    from dataclasses import fields

    common = {f.name for f in fields(readers.ReadOptions)}
    mine = {f.name for f in fields(r.options)} if r.options is not None else set()
    given = {k: v for k, v in source.items() if k not in _SOURCE_KEYS}
    given |= dict(source.get("representation") or {}) | dict(source.get("options") or {})
    # the schema fills in every key of every format: another format's key is refused only
    # where it was set to something else than its default
    defaults = {f.name: f.default for c in readers.option_classes() for f in fields(c)}
    for key in sorted(set(given) - common - mine):
        value = given.pop(key)
        if key in defaults and value not in (defaults[key], list(defaults[key]) if isinstance(
                defaults[key], tuple) else defaults[key]):
            raise ValueError(f"{where}.{key}: not an option of format {r.name} (common: "
                             f"{sorted(common)}; its own: {sorted(mine)})")
    opts = readers.ReadOptions.from_dict({k: v for k, v in given.items() if k in common},
                                         where)
    own = r.own_options({k: v for k, v in given.items() if k in mine}, where)
    return opts, own


def make_physio(source: Mapping, dataset_out, templates_out, sessions_out) -> Dataset:
    """One exercise of the physiotherapy data set (``{"source": "physio-imu", "path": ...,
    "exercise": 5, "representation": {...}, "min_range": 5, "found_templates": 2}``): its
    test executions (a data set), the template sessions' chosen templates (with
    `found_templates` > 0 also that many more per type found in the template sessions)
    and the test sessions with truth (`wooedtw.data.readers.physio_imu`)."""
    rep = ImuRepresentation.from_dict(source.get("representation"),
                                      f"actions.{source.get('name', '?')}.representation")
    ds, tm, sessions = physio_imu.read_exercise(
        source["path"], int(source.get("exercise", 1)), rep,
        tuple(source.get("subjects") or physio_imu.SUBJECTS),
        min_range=float(source.get("min_range", 5.0)), progress=say_progress,
        found=int(source.get("found_templates", 0)))
    name = source.get("name", ds.action)
    ds, tm = ds.renamed(name), tm.renamed(name)
    physio_imu.write_exercise(ds, tm, sessions, dataset_out, templates_out, sessions_out)
    return ds
