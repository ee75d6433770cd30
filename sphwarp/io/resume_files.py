"""The files a resume continues, checked against what the checkpoint recorded, before anything in the folder
changes; and write failures (a full disk, a read-only folder) told apart from other errors.

A resumed run appends to ``run.h5`` from the row counts the checkpoint holds and numbers its frames after
the checkpoint's frame list, so each of those files must still be the one the checkpoint saw: ``run.h5``
readable, of this run (its ``run_id``, and a config that computes the same), with at least the recorded
rows in every series; each listed frame present with its recorded size. A file that is not is refused with
one line naming it and what to do (:class:`~sphwarp.io.checkpoint.CheckpointError`): a resume never goes on
without rows or frames. Files derived from the checkpoint (``particles.pvd``, rewritten from its frame list;
``summary.json``, rewritten at the start) are rebuilt, with a line saying so.
"""

from __future__ import annotations

import errno
import json
import os
from pathlib import Path
from typing import Any, Mapping

from .checkpoint import CheckpointError, config_changes

_FIX = "restore it (a backup, or the copy you moved) or start again with --overwrite"
_VTK_END = b"</VTKFile>\n"
#: errno values of a write that failed because the disk (or quota) is full, or the folder cannot be written
DISK_FULL = {errno.ENOSPC, getattr(errno, "EDQUOT", errno.ENOSPC)}
READ_ONLY = {errno.EROFS, errno.EACCES, errno.EPERM}


def check_run_files(folder: str | os.PathLike, checkpoint: Mapping[str, Any], hdf5: bool = True,
                    frames: bool = True) -> list[str]:
    """Raise a CheckpointError for the first file the resume from `checkpoint` cannot continue (`hdf5`: run.h5
    is continued; `frames`: the ParaView series is); returns a line for each derived file that will be rebuilt."""
    folder = Path(folder)
    notes = []
    if hdf5:
        _check_h5(folder / "run.h5", checkpoint)
    if frames:
        _check_frames(folder, checkpoint)
        pvd = folder / "particles.pvd"
        if checkpoint.get("frames") and not _ends_with(pvd, _VTK_END):
            what = "missing" if not pvd.exists() else "truncated or damaged"
            notes.append(f"{pvd}: {what}; rewritten from the checkpoint's list of {len(checkpoint['frames'])} frames")
    if not (folder / "summary.json").is_file():
        notes.append(f"{folder / 'summary.json'}: missing; rewritten from the checkpoint (the run's status, "
                     "restarts and wall time go on from it)")
    return notes


def _check_h5(path: Path, ck: Mapping[str, Any]) -> None:
    import h5py

    rows = {g: int(n) for g, n in ck.get("h5_rows", {}).items()}
    if not path.exists():
        if rows:
            raise CheckpointError(f"{path}: missing; the checkpoint expects {_rows(rows)}; {_FIX}")
        return  # the run wrote no run.h5 (output.hdf5 was false): the resume starts one
    if not os.access(path, os.W_OK):
        raise CheckpointError(f"{path}: read-only, a resume appends to it; make it writable (chmod u+w) or copy "
                              "the run folder somewhere writable and resume there")
    size = path.stat().st_size
    if size == 0:
        raise CheckpointError(f"{path}: empty (0 bytes), the checkpoint expects {_rows(rows)}: the file was "
                              f"replaced or truncated; {_FIX}")
    try:
        with h5py.File(path, "r", locking=False) as f:
            run_id = f.attrs.get("run_id")
            config = f.attrs.get("config")
            found = {g: _group_rows(f, g) for g in rows}
    except (OSError, KeyError, ValueError) as exc:
        raise CheckpointError(f"{path}: not a readable HDF5 file ({size} bytes; {str(exc).split(';')[0][:120]}): "
                              f"the file is truncated or damaged; {_FIX}") from None
    if isinstance(run_id, bytes):
        run_id = run_id.decode()
    if ck.get("run_id") and run_id != ck["run_id"]:
        raise CheckpointError(f"{path}: the run.h5 of another run (run id {run_id or 'none'}, the checkpoint's is "
                              f"{ck['run_id']}); put back this run's own run.h5, or start again with --overwrite")
    try:
        changed = config_changes(ck["config"], json.loads(config)) if config is not None else []
    except (TypeError, ValueError):
        changed = ["config"]
    if changed:
        raise CheckpointError(f"{path}: the run.h5 of another run (its config differs in {', '.join(changed[:4])}); "
                              "put back this run's own run.h5, or start again with --overwrite")
    for group, expected in rows.items():
        have = found[group]
        if have < expected:
            raise CheckpointError(f"{path}: holds {have} rows of {group}, the checkpoint expects {expected}: the file "
                                  f"was replaced or truncated; {_FIX}")


def _group_rows(f, group: str) -> int:
    """Complete rows of a time-series group: the shortest of its extendable datasets (0 if absent)."""
    if group not in f or "time" not in f[group]:
        return 0
    lengths = [len(ds) for ds in f[group].values() if hasattr(ds, "maxshape") and ds.maxshape
               and ds.maxshape[0] is None]
    return min(lengths) if lengths else 0


def _rows(rows: Mapping[str, int]) -> str:
    return ", ".join(f"{n} rows of {g}" for g, n in list(rows.items())[:3]) or "no rows"


def _check_frames(folder: Path, ck: Mapping[str, Any]) -> None:
    sizes = ck.get("frame_sizes") or {}
    for t, name in ck.get("frames", []):
        path = folder / Path(name).name
        if not path.is_file():
            raise CheckpointError(f"{path}: missing, a ParaView frame of the run (t = {float(t):.4g} s) the "
                                  f"checkpoint lists; {_FIX}")
        size, expected = path.stat().st_size, sizes.get(path.name)
        if (size != expected) if expected is not None else not _ends_with(path, _VTK_END):
            was = f"is {size} bytes, the checkpoint recorded {expected}" if expected is not None else "is incomplete"
            raise CheckpointError(f"{path}: {was}, a ParaView frame of the run (t = {float(t):.4g} s): the file was "
                                  f"truncated or replaced; {_FIX}")


def _ends_with(path: Path, tail: bytes) -> bool:
    try:
        with open(path, "rb") as f:
            f.seek(max(path.stat().st_size - len(tail), 0))
            return f.read() == tail
    except OSError:
        return False


def write_failure(exc: BaseException) -> str | None:
    """"the disk is full" or "the folder is read-only" when `exc` is a write that failed for that reason
    (h5py's errors carry no errno, only the text), else None."""
    if not isinstance(exc, OSError):
        return None
    text = str(exc)
    if exc.errno in DISK_FULL or "No space left" in text or "errno = 28" in text or "Disk quota" in text:
        return "the disk is full"
    if exc.errno in READ_ONLY or "Read-only file system" in text or "Permission denied" in text:
        return "the folder is read-only"
    return None


def with_filename(exc: OSError, path: str | os.PathLike) -> OSError:
    """`exc` naming `path` (errors from h5py or a temporary file name none, or the temporary one)."""
    if exc.filename and Path(exc.filename).name == Path(path).name:
        return exc
    named = OSError(exc.errno, exc.strerror or str(exc), str(path))
    named.__cause__ = exc
    return named
