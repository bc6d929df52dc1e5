"""The reader of UI-PRMD, BVH and plain tables at its address before 0.5; it lives in
`wooedtw.data.readers` now (`readers.uiprmd`, `readers.bvh`, `readers.table`)."""

from ._moved import forwarding
from .readers import bvh, table, uiprmd

__getattr__ = forwarding(__name__, uiprmd, bvh, table)
