"""The workflow config's reference page, generated from its schema.

``python -m wooedtw.study.config_reference > docs/config-reference.md`` (from the clone's
root) writes it from ``workflow/schemas/config.schema.yaml``: every key with its dotted
name, type, default and description, grouped by top-level section.
``tests/test_config_reference.py`` fails when the committed page differs from what this
makes, so the page follows the schema (and the schema's settings sections follow their
classes, ``wooedtw.study.config``).
"""

from __future__ import annotations

import sys
from collections.abc import Iterator, Mapping
from pathlib import Path

import yaml

#: the schema, relative to the clone's root
SCHEMA = Path("workflow") / "schemas" / "config.schema.yaml"
#: the command that remakes the page (said in the page and in the test's failure)
COMMAND = "python -m wooedtw.study.config_reference > docs/config-reference.md"


def keys(node: Mapping, where: str = "") -> Iterator[tuple[str, Mapping]]:
    """Every key below `node` as (dotted name, its schema), parents before children;
    the items of a list of objects are named ``<list>.<a>.`` (``actions.<a>.name``).

    Parameters
    ----------
    node : Mapping
        A JSON-schema node (the whole schema or a part of it).
    where : str
        The dotted name of `node` with a trailing dot ("" for the root).

    Yields
    ------
    tuple of (str, Mapping)
        The key's dotted name and its schema node.
    """
    for name, sub in (node.get("properties") or {}).items():
        key = f"{where}{name}"
        yield key, sub
        yield from keys(sub, f"{key}.")
        items = sub.get("items")
        if sub.get("type") == "array" and isinstance(items, Mapping) and "properties" in items:
            yield from keys(items, f"{key}.<a>.")


def _type(node: Mapping) -> str:
    """The key's type in words: ``number``, ``[low, high] of number``, ``one of: a, b``."""
    if "oneOf" in node:
        return " or ".join(_type(n) for n in node["oneOf"])
    kind = node.get("type", "any")
    if "enum" in node:
        return "one of: " + ", ".join(str(v) for v in node["enum"])
    if kind == "array":
        items = node.get("items") or {}
        inner = "object" if "properties" in items else _type(items) if items else "any"
        if node.get("minItems") == node.get("maxItems") == 2:
            return f"[low, high] of {inner}"
        return f"list of {inner}"
    if kind == "object" and "additionalProperties" in node and isinstance(
            node["additionalProperties"], Mapping):
        return f"table of {_type(node['additionalProperties'])}"
    return str(kind)


def _flow(value) -> str:
    """A value as YAML flow text on one line (what one writes in a config file)."""
    text = yaml.safe_dump(value, default_flow_style=True, width=10**6, sort_keys=False)
    return text.strip().removesuffix("...").strip()


def _cell(text: str) -> str:
    """Text fit for one cell of a Markdown table."""
    return " ".join(str(text).split()).replace("|", "\\|")


def _default(node: Mapping, required: bool) -> str:
    if required:
        return "(required)"
    if "default" not in node:
        return "(none: the key's presence is the setting)"
    return f"`{_flow(node['default'])}`"


def render(schema: Mapping) -> str:
    """The reference page (Markdown) of a workflow config schema.

    Parameters
    ----------
    schema : Mapping
        The schema as read from ``workflow/schemas/config.schema.yaml``.

    Returns
    -------
    str
        The page: a table of the top-level scalar keys, then one section per top-level
        object or list with a row per key below it.
    """
    top = schema["properties"]
    scalars = [k for k, v in top.items() if "properties" not in v
               and "properties" not in (v.get("items") or {})]
    sections = [k for k in top if k not in scalars]
    head = ("| key | type | default | description |", "| --- | --- | --- | --- |")
    lines = [
        "# Config reference",
        "",
        "Every key of the workflow's config, generated from",
        "`workflow/schemas/config.schema.yaml` (do not edit by hand; after changing the "
        "schema,",
        f"remake it with `{COMMAND}`,",
        "and `tests/test_config_reference.py` checks it is current). What the shipped config",
        "files are for: [config/README.md](../config/README.md). Every key is checked "
        "before any job",
        "runs; an unknown key or a bad value stops the run with one line naming its key "
        "path.",
        "",
        "Sections: " + ", ".join(f"[{k}](#{k})" for k in ["top-level keys", *sections])
        .replace("(#top-level keys)", "(#top-level-keys)") + ".",
        "",
        "## top-level keys",
        "",
        *head,
    ]
    for k in scalars:
        v = top[k]
        lines.append(f"| `{k}` | {_type(v)} | {_default(v, False)} | "
                     f"{_cell(v.get('description', ''))} |")
    for section in sections:
        node = top[section]
        lines += ["", f"## {section}", "", _cell(node.get("description", "")), "", *head]
        lines.append(f"| `{section}` | {_type(node)} | {_default(node, False)} | "
                     f"(the section) |")
        parents = {section: node.get("items", node)}
        for key, sub in keys(schema):
            if not (key == section or key.startswith(section + ".")) or key == section:
                continue
            parent = key.rsplit(".", 1)[0].removesuffix(".<a>")
            pnode = parents.get(parent, {})
            pnode = pnode.get("items", pnode) if pnode.get("type") == "array" else pnode
            required = key.rsplit(".", 1)[1] in (pnode.get("required") or ())
            parents[key] = sub
            lines.append(f"| `{key}` | {_type(sub)} | {_default(sub, required)} | "
                         f"{_cell(sub.get('description', ''))} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Print the page of the schema at ``argv[0]`` (default: the clone's) to stdout."""
    args = sys.argv[1:] if argv is None else argv
    path = Path(args[0]) if args else SCHEMA
    if not path.is_file():
        print(f"error: {path}: no such schema file (run from the clone's root or name it)",
              file=sys.stderr)
        return 2
    sys.stdout.write(render(yaml.safe_load(path.read_text())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
