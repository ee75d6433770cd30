"""Restart checkpoints: everything a run needs to go on from a step end as if it had never stopped.

A checkpoint (``checkpoint.pkl`` in the run folder) holds the solver's device state in its slot
order (positions float64 and float32, velocity, density, code, scene index; dt, time, step count,
exclusion counters), the host state of the observers and the case (next event times, the gauge and
diagnostics series kept for the metrics), how many rows each ``run.h5`` series had and which
ParaView frames existed, and the resolved config. Restoring the slot order as it was makes the
continuation step for step the computation of an uninterrupted run (bit for bit on the CPU; on CUDA
up to the order of atomic additions, which no two runs share anyway).

It is written atomically (temporary file + ``os.replace``) after ``run.h5`` has been flushed, so a
kill at any moment leaves the previous checkpoint or the new one, never half of one, and the file's
series are at least as long as the checkpoint says (longer rows are cut on resume). The format is a
pickle of NumPy arrays and plain Python values with a format number: load only checkpoints you
wrote (unpickling runs code of the file).

DualSPHysics's counterpart is a restart from a PART file (``-partbegin``); as there, the physics may
not change across a restart, while the end time and the output may.
"""

from __future__ import annotations

import os
import pickle
from pathlib import Path
from typing import Any, Mapping

FORMAT = 1
FILENAME = "checkpoint.pkl"

#: Config keys a resumed run may change: when it ends, what it writes, when it stops as unstable or
#: interrupted, and how its objectives are windowed. Everything else fixes the computation.
RESUMABLE_KEYS = ("tmax", "name", "output", "objectives", "stability.wall_time_limit",
                  "stability.max_excluded_fraction", "stability.max_dt_min_steps")


class CheckpointError(ValueError):
    """A checkpoint that is missing, unreadable or does not belong to the config it is resumed with."""


def write_checkpoint(folder: str | os.PathLike, payload: Mapping[str, Any]) -> Path:
    """Write `payload` as the folder's checkpoint (atomic); returns its path."""
    path = Path(folder) / FILENAME
    tmp = path.with_name(f".{FILENAME}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as f:
            pickle.dump({"format": FORMAT, **payload}, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def read_checkpoint(folder: str | os.PathLike) -> dict[str, Any]:
    """The checkpoint of run folder `folder`; a :class:`CheckpointError` saying why when there is none."""
    path = Path(folder) / FILENAME
    if not path.is_file():
        raise CheckpointError(
            f"{folder}: no {FILENAME} to resume from: the run wrote none (it ended unstable or failed, or was "
            "killed before its first output.checkpoint_interval, or output.checkpoint was false); run it again "
            "without --resume (--overwrite replaces the folder)")
    try:
        with open(path, "rb") as f:
            data = pickle.load(f)
    except Exception as exc:
        raise CheckpointError(f"{path}: unreadable checkpoint ({type(exc).__name__}: {exc}); run again without "
                              "--resume") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CheckpointError(f"{path}: checkpoint format {data.get('format') if isinstance(data, dict) else '?'}, "
                              f"this sphwarp reads format {FORMAT}; run again without --resume")
    return data


def _flatten(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _resumable(key: str) -> bool:
    return any(key == r or key.startswith(r + ".") for r in RESUMABLE_KEYS)


def config_changes(old: Mapping[str, Any], new: Mapping[str, Any]) -> list[str]:
    """Keys (dotted) whose values differ between two config dumps and that a resumed run may not change."""
    a, b = _flatten(old), _flatten(new)
    return sorted(k for k in set(a) | set(b) if not _resumable(k) and a.get(k, "<unset>") != b.get(k, "<unset>"))


def check_resumable(checkpoint: Mapping[str, Any], config_dump: Mapping[str, Any], folder) -> None:
    """Raise a :class:`CheckpointError` naming the keys if `config_dump` changes the computation of the
    checkpointed run, or if the checkpoint is already at or past the new tmax."""
    changed = config_changes(checkpoint["config"], config_dump)
    if changed:
        shown = ", ".join(f"{k} ({_flatten(checkpoint['config']).get(k, '<unset>')!r} -> "
                          f"{_flatten(config_dump).get(k, '<unset>')!r})" for k in changed[:6])
        more = f" and {len(changed) - 6} more" if len(changed) > 6 else ""
        raise CheckpointError(
            f"{folder}: cannot resume: the config changes {shown}{more}; a resumed run may change only "
            f"{', '.join(RESUMABLE_KEYS)}. Resume with the run's own config ({folder}/config.resolved.yaml) or "
            "start a new run")
    t = float(checkpoint["solver"]["time"])
    if t >= float(config_dump["tmax"]) - 1e-12:
        raise CheckpointError(f"{folder}: the checkpoint is at t = {t:.6g} s, already at or past tmax = "
                              f"{config_dump['tmax']:g} s; resume with a larger tmax (--tmax T)")
