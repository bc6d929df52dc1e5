"""Files the project writes and reads: atomically, with the user's permissions.

Every output is written to a temporary name beside its destination and renamed into place,
so an interrupted run leaves either the old file or the new one, never half of one. The
temporary file is created private (0600, as `tempfile` makes it) and given the mode a
plain ``open()`` would have made (0666 less the user's umask) before the rename; a folder
gets 0777 less the umask. So a templates file or a report can be read by the service or
the colleague it is meant for, exactly as far as the user's umask allows.
"""

from __future__ import annotations

import gzip
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pandas as pd


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def file_mode() -> int:
    """The mode ``open(path, "w")`` gives a new file: 0666 less the umask."""
    return 0o666 & ~_umask()


def folder_mode() -> int:
    """The mode ``mkdir`` gives a new folder: 0777 less the umask."""
    return 0o777 & ~_umask()


def writable_parent(path: Path, folder: bool = False) -> None:
    """Make `path`'s folder; ValueError naming the path if it has no name (``''``, the
    current folder), if a file stands in its way, if the folder may not be written, or if
    `path` is a folder where a file is to be written (or the reverse, with `folder`).
    Called before the work, so that a run does not end, after it, on its output."""
    path = Path(path)
    if path.name in ("", ".", ".."):
        raise ValueError(f"{str(path) or repr('')}: no name to write to (name a "
                         f"{'folder' if folder else 'file'} to make)")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise ValueError(f"{path}: cannot write here, a part of its folder is a file") from None
    except PermissionError:
        raise ValueError(f"{path}: cannot make its folder (permission denied)") from None
    if not folder and path.is_dir():
        raise ValueError(f"{path}: is a folder, expected a file name")
    if folder and path.exists() and not path.is_dir():
        raise ValueError(f"{path}: is a file, expected a folder to write")
    if not os.access(path.parent, os.W_OK | os.X_OK):
        raise ValueError(f"{path}: its folder {path.parent} may not be written (permission "
                         "denied)")


def atomic_write(path, write: Callable[[str], None], suffix: str = ".tmp") -> Path:
    """Call ``write(tmp)`` on a temporary file beside `path`, then rename it into place
    with the user's file mode; nothing is left behind if `write` fails."""
    path = Path(path)
    writable_parent(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    except OSError as exc:  # named by the file wanted, not the temporary one
        raise OSError(exc.errno, exc.strerror, str(path)) from None
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, file_mode())
        os.replace(tmp, path)
    except BaseException as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.errno is not None:  # a full disk, ...
            raise OSError(exc.errno, exc.strerror, str(path)) from None
        raise
    return path


def atomic_write_text(path, text: str) -> Path:
    """Write `text` to `path` via a temporary file and a rename."""
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def atomic_write_csv(path, frame: pd.DataFrame) -> Path:
    """Write a table to CSV via a temporary file and a rename."""
    return atomic_write(path, lambda tmp: frame.to_csv(tmp, index=False))


def temporary_folder(folder: Path) -> Path:
    """A new empty folder beside `folder`, with the user's folder mode, to fill and rename
    into place."""
    writable_parent(folder, folder=True)
    try:
        tmp = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}.",
                                    suffix=".tmp"))
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror, str(folder)) from None
    os.chmod(tmp, folder_mode())
    return tmp


def replace_folder(tmp: Path, folder: Path) -> None:
    """Move the filled temporary folder `tmp` to `folder`, replacing an old one."""
    if folder.exists():
        old = folder.with_name(f".{folder.name}.old")
        shutil.rmtree(old, ignore_errors=True)
        os.replace(folder, old)
        os.replace(tmp, folder)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(tmp, folder)


@contextmanager
def folder_in_place(folder: Path) -> Iterator[Path]:
    """A temporary folder to fill (`temporary_folder`), moved to `folder` when the block
    ends (`replace_folder`), removed if it raises: an interrupted write leaves the old
    folder, or none."""
    tmp = temporary_folder(folder)
    try:
        yield tmp
        replace_folder(tmp, folder)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OSError) and exc.errno is not None and exc.filename and str(
                exc.filename).startswith(str(tmp)):  # named by the folder wanted
            inner = str(exc.filename)[len(str(tmp)):].lstrip("/")
            raise OSError(exc.errno, exc.strerror, str(folder / inner)) from None
        if isinstance(exc, OSError) and exc.errno is not None and not exc.filename:
            # a write that names no file (a full disk in the middle of a .npz)
            raise OSError(exc.errno, exc.strerror, str(folder)) from None
        raise


#: the kinds of folder `wooedtw ingest` writes: what each holds, and the file that marks it
OUTPUT_KINDS = {"dataset": ("a data set", "dataset.json"),
                "annotated": ("executions and sessions", "executions.csv"),
                "exercise": ("an exercise's data set, templates and sessions",
                             "dataset/dataset.json")}


def folder_holds(folder) -> str:
    """What `folder` holds, in words: "" (missing or empty), one of `OUTPUT_KINDS`', or
    "other files (N, e.g. NAME)"."""
    folder = Path(folder)
    if not folder.is_dir() or not any(folder.iterdir()):
        return ""
    for what, marker in OUTPUT_KINDS.values():
        if (folder / marker).is_file():
            return what
    names = sorted(p.name for p in folder.iterdir())
    return f"other files ({len(names)}, e.g. {names[0]})"


def replaceable(folder, kind: str, force: bool = False,
                say: Callable[[str], None] | None = None) -> bool:
    """Check, before the work, that `kind` (a key of `OUTPUT_KINDS`) may be written into
    `folder`: a missing or empty folder, or one holding that kind already (it is
    replaced); one holding anything else only with `force`, said in one line through
    `say`. ValueError naming the folder and what it holds otherwise. True if the folder
    holds another kind (to be replaced as a whole)."""
    wanted = OUTPUT_KINDS[kind][0]
    held = folder_holds(folder)
    if not held or held == wanted:
        return False
    if not force:
        raise ValueError(f"{folder}: holds {held}, not {wanted}; name a new or empty "
                         "folder, or replace what it holds with --force")
    if say is not None:
        say(f"replacing {folder}: {held}, with {wanted} (--force)")
    return True


def read_json(path, what: str) -> dict:
    """A JSON file holding an object; ValueError naming the file if it is missing, a
    folder, not text, not valid JSON or not an object."""
    try:
        doc = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ValueError(f"{path}: missing ({what})") from None
    except IsADirectoryError:
        raise ValueError(f"{path}: is a folder, expected a {what} file") from None
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text file ({what})") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    except RecursionError:
        raise ValueError(f"{path}: JSON nested too deeply ({what})") from None
    if not isinstance(doc, dict):
        raise ValueError(f"{path}: not a {what} file (no JSON object)")
    return doc


def read_csv(path, what: str, **options) -> pd.DataFrame:
    """A CSV table (`pandas.read_csv` with `options`); ValueError naming the file and
    `what` it should be (``"folds table"``) if it is missing, a folder, not text or not a
    table."""
    kind = f"{'an' if what[:1] in 'aeiou' else 'a'} {what}"
    try:
        return pd.read_csv(path, **options)
    except FileNotFoundError:
        raise ValueError(f"{path}: missing ({what})") from None
    except IsADirectoryError:
        raise ValueError(f"{path}: is a folder, expected {kind}") from None
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: not {kind} ({str(exc).splitlines()[0]})") from None


def read_lines(path) -> list[str]:
    """The lines of a text file; ValueError naming the file if it is missing or cannot be
    read as text."""
    path = Path(path)
    try:
        return path.read_text(errors="strict").splitlines()
    except FileNotFoundError:
        raise ValueError(f"{path}: missing") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: unreadable ({exc})") from None


def files_below(folder, suffix: str) -> list[Path]:
    """The files ending in `suffix` (any case) anywhere below `folder`, sorted; ValueError
    if `folder` is not a folder or holds none."""
    folder = Path(folder)
    if not folder.is_dir():
        raise ValueError(f"{folder}: not a folder")
    files = sorted(p for p in folder.rglob("*") if p.suffix.lower() == suffix)
    if not files:
        raise ValueError(f"{folder}: no {suffix} files")
    return files


def read_text(path) -> str:
    """A text file (gzip-compressed if it ends in .gz) as UTF-8 text; ValueError naming
    the file if it is missing, a folder, a cut gzip stream or not UTF-8."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ValueError(f"{path}: missing") from None
    except IsADirectoryError:
        raise ValueError(f"{path}: is a folder, expected a data file") from None
    except OSError as exc:
        raise ValueError(f"{path}: unreadable ({exc.strerror or exc})") from None
    if path.suffix == ".gz":
        try:
            data = gzip.decompress(data)
        except (OSError, EOFError) as exc:
            raise ValueError(f"{path}: not a complete gzip file ({exc})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{path}: not UTF-8 text (byte {exc.start})") from None
