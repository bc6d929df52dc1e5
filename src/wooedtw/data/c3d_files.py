"""The reader of C3D files at its address before 0.5: it lives in
`wooedtw.data.readers` now (`readers.c3d`); every name is
still reachable here."""

from .readers import c3d as _c3d


def __getattr__(name: str):
    for module in (_c3d,):
        if hasattr(module, name):
            return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
