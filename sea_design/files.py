"""Atomic output folders: a command writes a fresh hidden sibling folder and swaps it in with one rename.

Bottom of the flow (imports nothing of the package). A run that fails or is killed
leaves the target folder either as it was or complete with the new set, never a mix.
A killed run's hidden folder (``.NAME.sea-tmp.PID.*``) is removed by the next run
that writes beside it, once the process PID is gone.
"""

from __future__ import annotations

import ctypes
import errno
import os
import re
import shutil
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path

#: The file every folder written through :func:`atomic_folder` carries, whatever the command.
MARKER = ".sea-output"
#: Files that mark a folder as written by sea (the marker; the mesh, report and simulate outputs of
#: folders written before it existed): only such a folder, or an empty one, is replaced as a whole.
MARKERS = (MARKER, "manifest.json", "report.json", "metrics.json")


class OutputError(ValueError):
    """``--out`` cannot be used (a file, a dangling link, a folder that cannot be written): checked first."""


def check_output_folder(target: Path, markers: tuple[str, ...] = MARKERS) -> Path:
    """The folder ``target`` as it will be written (links resolved); raises OutputError before any work.

    Refuses an existing file, a dangling symbolic link, a non-empty folder that sea did not
    write (it would be replaced as a whole), and a place where no folder can be created.
    """
    target = Path(target)
    if target.is_symlink() and not target.exists():
        raise OutputError(f"{target}: a symbolic link to {os.readlink(target)}, which does not exist")
    target = target.resolve()
    if target.exists() and not target.is_dir():
        raise OutputError(f"{target}: exists and is not a folder; give a folder for the output")
    if target.is_dir() and any(target.iterdir()) and not any((target / m).exists() for m in markers):
        raise OutputError(f"{target}: a folder with other files in it; the output replaces the folder as a whole, "
                          "so give a new or empty folder, or one that sea wrote")
    ancestor = target.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputError(f"{target}: {ancestor} is not a folder")
    try:  # os.access says yes to root on a read-only file system: try it
        Path(tempfile.mkdtemp(prefix=f".{target.name}.sea-probe.{os.getpid()}.", dir=ancestor)).rmdir()
    except OSError as err:
        raise OutputError(f"{target}: cannot write in {ancestor} ({err.strerror})") from None
    return target


@contextmanager
def atomic_folder(target: Path, last: tuple[str, ...] = ("manifest.json",)):
    """Yield a fresh hidden folder beside ``target``; on success it becomes ``target`` in one rename.

    The old folder, if any, is exchanged atomically (Linux ``renameat2(RENAME_EXCHANGE)``;
    elsewhere two renames that the next run repairs) and then removed. ``last`` names the
    files that mark the folder as sea's (see :func:`check_output_folder`).
    """
    target = check_output_folder(target, (*MARKERS, *last))
    target.parent.mkdir(parents=True, exist_ok=True)
    remove_stale(target)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.sea-tmp.{os.getpid()}.", dir=target.parent))
    try:
        tmp.chmod(0o777 & ~_umask())  # mkdtemp makes 0700; the output gets a plain mkdir's mode
        yield tmp
        (tmp / MARKER).write_text("written by sea-design: the next run into this folder replaces it as a whole\n")
        _checkpoint("written")
        _swap_in(tmp, target)
        _checkpoint("swapped")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _umask() -> int:
    """The process's file mode creation mask (read by setting it, then put back at once)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _swap_in(tmp: Path, target: Path) -> None:
    """Make ``tmp`` the target; afterwards ``tmp`` holds the old set (or nothing) for removal."""
    if not target.exists():
        os.rename(tmp, target)
        return
    if _exchange(tmp, target):
        return
    old = Path(tempfile.mkdtemp(prefix=f".{target.name}.sea-old.{os.getpid()}.", dir=target.parent))
    os.rename(target, old / "set")  # the next run puts it back if the process dies before the next line
    _checkpoint("between-renames")
    os.rename(tmp, target)
    shutil.rmtree(old, ignore_errors=True)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically (Linux renameat2 RENAME_EXCHANGE); False where not supported."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    at_fdcwd, rename_exchange = -100, 2
    if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.EINVAL, errno.ENOSYS, errno.EOPNOTSUPP):
        return False
    raise OSError(code, os.strerror(code), str(b))


def remove_stale(target: Path) -> list[Path]:
    """Remove the hidden folders that killed runs left beside ``target``; put back an old set a run lost.

    A folder is stale when the PID in its name is no longer running. Returns what was removed.
    """
    pattern = re.compile(rf"^\.{re.escape(target.name)}\.sea-(tmp|old|probe)\.(\d+)\.")
    removed = []
    for entry in sorted(target.parent.iterdir()) if target.parent.is_dir() else ():
        match = pattern.match(entry.name)
        if not match or _running(int(match.group(2))):
            continue
        kept = entry / "set"
        if match.group(1) == "old" and kept.is_dir() and not target.exists():
            os.rename(kept, target)  # killed between the two renames: the old set is whole, restore it
        shutil.rmtree(entry, ignore_errors=True)
        removed.append(entry)
    return removed


def _running(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OverflowError:
        return False
    return True


def _checkpoint(stage: str) -> None:
    """A no-op the tests replace to kill the process at a given stage ('written', 'between-renames', 'swapped')."""


def json_safe(obj):
    """A payload as plain JSON types: numpy scalars to Python numbers, inf and nan to None, keys to strings.

    Every `--json` output and every JSON file the toolkit writes goes through this (JSON has no infinity).

    >>> json_safe({"a": float("inf"), 1: [2.5, float("nan")]})
    {'a': None, '1': [2.5, None]}
    """
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if getattr(obj, "shape", None) == () and hasattr(obj, "item"):  # a numpy scalar (or 0-d array)
        obj = obj.item()
    if isinstance(obj, float):
        return obj if obj == obj and obj not in (float("inf"), float("-inf")) else None
    return obj
