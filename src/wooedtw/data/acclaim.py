"""The reader of ASF/AMC at its address before 0.5: it lives in
`wooedtw.data.readers` now (`readers.acclaim`); every name is
still reachable here."""

from .readers import acclaim as _acclaim


def __getattr__(name: str):
    for module in (_acclaim,):
        if hasattr(module, name):
            return getattr(module, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
