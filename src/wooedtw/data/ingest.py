"""The reader of UI-PRMD, BVH and plain tables at its address before 0.5: it lives in
`wooedtw.data.readers` now (`readers.uiprmd`, `readers.bvh`, `readers.table`); every name is
still reachable here."""

from .readers import bvh as _bvh
from .readers import table as _table
from .readers import uiprmd as _uiprmd


def __getattr__(name: str):
    for module in (_uiprmd, _bvh, _table,):
        if hasattr(module, name):
            return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
