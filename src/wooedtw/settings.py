"""Settings dataclasses built from config mappings, shared by the generator and CMA-ES."""

from __future__ import annotations

from dataclasses import asdict, fields


class Settings:
    """Mixin for frozen dataclasses of settings: `from_dict` checks keys and values, lists
    become tuples (YAML has no tuples), `as_dict` turns them back for JSON and YAML."""

    #: config section named in error messages, e.g. "synth"
    section = "settings"

    @classmethod
    def from_dict(cls, values: dict):
        """Build from a config mapping; an unknown key raises ValueError naming it."""
        known = {f.name for f in fields(cls)}
        for key in values:
            if key not in known:
                raise ValueError(f"{cls.section}.{key}: unknown setting "
                                 f"(known: {sorted(known)})")
        cfg = cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in values.items()})
        cfg.check()
        return cfg

    def check(self) -> None:
        """Raise ValueError naming the setting that is out of range."""

    def as_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}
