"""The data layer: recordings and data sets (`recording`), rotations, skeletons, the
synthetic squat generator (`synth`), readers of real recordings (`readers`: UI-PRMD, C3D,
BVH, tables, ...), segment truth from a signal (`segmenting`), derived representations
(`features`: turning pseudo-joints, a PCA pose) and data-set summaries (`info`)."""

from .recording import Dataset, Recording, load, save

__all__ = ["Dataset", "Recording", "load", "save"]
