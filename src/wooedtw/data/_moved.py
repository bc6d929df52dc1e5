"""What the modules that moved in 0.5 leave at their old address: every name of the
modules that now hold them, looked up on first use (PEP 562)."""

from __future__ import annotations

from types import ModuleType


def forwarding(here: str, *modules: ModuleType):
    """A module `__getattr__` for module `here` that finds a name in `modules`."""

    def __getattr__(name: str):
        for module in modules:
            if hasattr(module, name):
                return getattr(module, name)
        raise AttributeError(f"module {here!r} has no attribute {name!r}")

    return __getattr__
