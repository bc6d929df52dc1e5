"""The reader of C3D files at its address before 0.5; it lives in
`wooedtw.data.readers` now (`readers.c3d`)."""

from ._moved import forwarding
from .readers import c3d

__getattr__ = forwarding(__name__, c3d)
