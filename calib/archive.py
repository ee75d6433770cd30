"""The append-only archive of real evaluations (``archive.h5``), which is also the resume cache.

One row per finished evaluation, appended the moment it finishes: ``X`` (n, d) with the parameter
names as attribute ``names``, ``F`` (n, m) with the objective names (NaN where failed), ``status``,
``reason``, ``phase`` (1, 3, or 4 for ``calib verify``), ``case`` (the verify case, "" otherwise),
``wall_time_s``, ``workdir``, ``info`` (the evaluator's other scalar results, JSON) and ``key``
(:func:`design_key`). The file attribute ``identity`` (JSON) records the evaluator setup that the
rows belong to; a resume with another setup is refused.

Each append copies the file, writes the row into the copy and renames the copy over the original
(an atomic ``os.replace``), so a ``kill -9`` at any moment leaves the last complete file. Archives
hold hundreds of rows, so the copy costs milliseconds.

Every row is also appended, before it goes into the HDF5 file, to the journal ``archive.jsonl``
beside it (a header line with the names and identity, then one JSON line per row, flushed to disk).
A damaged ``archive.h5`` (truncated, zero bytes, not HDF5) is refused with :class:`ArchiveCorrupt`;
:func:`repair_archive` (``python -m calib repair DIR``) rebuilds it from the journal.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from calib.evaluate import Evaluation

_STRINGS = ("key", "status", "reason", "case", "workdir", "info")


class ArchiveCorrupt(ValueError):
    """``archive.h5`` cannot be read as an archive (one-line message naming the way to repair it)."""


def _damaged(path: Path, error: Exception) -> ArchiveCorrupt:
    why = " ".join(str(error).split()).removeprefix("Unable to synchronously open file ").strip("()")
    return ArchiveCorrupt(
        f"{path}: damaged, not a readable archive ({why}); rebuild it from its journal with: "
        f"python -m calib repair {path.parent}"
    )


def _journal(path: Path) -> Path:
    return path.with_name(path.stem + ".jsonl")


def _append_line(path: Path, record: dict) -> None:
    with open(path, "a") as handle:
        handle.write(json.dumps(record, default=str) + "\n")
        handle.flush()
        os.fsync(handle.fileno())


class ArchiveMismatch(ValueError):
    """The archive on disk belongs to another evaluator setup (one-line message)."""


def design_key(x: np.ndarray, case: str = "") -> str:
    """A stable identity of a design: SHA-1 of its float64 values (and the verify case name)."""
    return hashlib.sha1(np.asarray(x, dtype=np.float64).tobytes() + case.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class ArchiveData:
    """The archive's columns, read into memory (row i of each belongs to evaluation i)."""

    parameter_names: tuple[str, ...]
    objective_names: tuple[str, ...]
    X: np.ndarray
    F: np.ndarray
    phase: np.ndarray
    wall_time_s: np.ndarray
    key: list[str]
    status: list[str]
    reason: list[str]
    case: list[str]
    workdir: list[str]
    info: list[dict[str, Any]]

    def __len__(self) -> int:
        return len(self.key)

    def evaluation(self, row: int) -> Evaluation:
        return Evaluation(
            self.F[row].copy(),
            self.status[row],
            self.reason[row],
            float(self.wall_time_s[row]),
            self.workdir[row],
            self.info[row],
        )


def read_archive(path: str | Path) -> ArchiveData:
    """Read a whole archive file; :class:`ArchiveCorrupt` if it is damaged."""
    try:
        return _read(path)
    except (OSError, KeyError) as error:
        raise _damaged(Path(path), error) from None


def _read(path: str | Path) -> ArchiveData:
    with h5py.File(path, "r") as f:
        strings = {name: [s.decode() if isinstance(s, bytes) else s for s in f[name][()]] for name in _STRINGS}
        return ArchiveData(
            tuple(f["X"].attrs["names"]),
            tuple(f["F"].attrs["names"]),
            f["X"][()],
            f["F"][()],
            f["phase"][()],
            f["wall_time_s"][()],
            strings["key"],
            strings["status"],
            strings["reason"],
            strings["case"],
            strings["workdir"],
            [json.loads(s) for s in strings["info"]],
        )


class Archive:
    """The archive file of one calibration; :meth:`append` writes one row crash-safely."""

    def __init__(self, path: str | Path, parameter_names, objective_names, identity: dict[str, Any]):
        """Open ``path``, creating it if absent; an existing file must match names and identity."""
        self.path = Path(path)
        self.identity = json.dumps(identity, sort_keys=True, default=str)
        self.journal = _journal(self.path)
        if self.path.exists():
            try:
                with h5py.File(self.path, "r") as f:
                    found = (tuple(f["X"].attrs["names"]), tuple(f["F"].attrs["names"]), f.attrs["identity"])
            except (OSError, KeyError) as error:
                raise _damaged(self.path, error) from None
            if found != (tuple(parameter_names), tuple(objective_names), self.identity):
                differ = [] if found[0] == tuple(parameter_names) else ["parameters"]
                theirs, ours = json.loads(found[2]), json.loads(self.identity)
                differ += [k for k in sorted(set(theirs) | set(ours)) if theirs.get(k) != ours.get(k)]
                if found[1] != tuple(objective_names) and "objectives" not in differ:
                    differ.append("objectives")
                folder = self.path.parent
                raise ArchiveMismatch(
                    f"{self.path} belongs to another setup (it differs in: {', '.join(differ)}); continue it with "
                    f"the config it was made with (python -m calib run {folder / 'config.yaml'} --out {folder} "
                    "--resume) or choose another --out"
                )
            if not self.journal.is_file():  # an archive from before the journal: start one with its rows
                self._start_journal(parameter_names, objective_names, read_archive(self.path))
            return
        self._start_journal(parameter_names, objective_names)
        self._create(parameter_names, objective_names)

    def _start_journal(self, parameter_names, objective_names, data: ArchiveData | None = None) -> None:
        tmp = self.journal.with_name(self.journal.name + ".tmp")
        tmp.unlink(missing_ok=True)
        _append_line(tmp, {"identity": self.identity, "parameters": list(parameter_names),
                           "objectives": list(objective_names)})
        for i in range(len(data) if data is not None else 0):
            _append_line(tmp, _record(data.X[i], data.evaluation(i), int(data.phase[i]), data.case[i]))
        os.replace(tmp, self.journal)

    def _create(self, parameter_names, objective_names, rows: list[dict] = ()) -> None:
        tmp = self.path.with_name(self.path.name + ".tmp")
        with h5py.File(tmp, "w") as f:
            f.attrs["identity"] = self.identity
            for name, width in (("X", len(parameter_names)), ("F", len(objective_names))):
                f.create_dataset(name, (0, width), maxshape=(None, width), dtype="f8", chunks=(64, width))
            f["X"].attrs["names"] = list(parameter_names)
            f["F"].attrs["names"] = list(objective_names)
            f.create_dataset("phase", (0,), maxshape=(None,), dtype="i1", chunks=(256,))
            f.create_dataset("wall_time_s", (0,), maxshape=(None,), dtype="f8", chunks=(256,))
            for name in _STRINGS:
                f.create_dataset(name, (0,), maxshape=(None,), dtype=h5py.string_dtype(), chunks=(256,))
            for n, row in enumerate(rows):
                _write_row(f, n, row)
        os.replace(tmp, self.path)

    def read(self) -> ArchiveData:
        return read_archive(self.path)

    def append(self, x: np.ndarray, evaluation: Evaluation, phase: int, case: str = "") -> None:
        """Append one finished evaluation (journal line; then copy, write, fsync, atomic rename)."""
        row = _record(x, evaluation, phase, case)
        _append_line(self.journal, row)
        tmp = self.path.with_name(self.path.name + ".tmp")
        shutil.copyfile(self.path, tmp)
        with h5py.File(tmp, "a") as f:
            _write_row(f, f["key"].shape[0], row)
        with open(tmp, "rb+") as handle:
            os.fsync(handle.fileno())
        os.replace(tmp, self.path)


def _record(x, evaluation: Evaluation, phase: int, case: str) -> dict[str, Any]:
    """One archive row as plain JSON-able values (the journal's line, the HDF5 row)."""
    return {
        "X": np.asarray(x, dtype=float).tolist(),
        "F": np.asarray(evaluation.objectives, dtype=float).tolist(),
        "phase": int(phase),
        "wall_time_s": float(evaluation.wall_time_s),
        "key": design_key(x, case),
        "status": evaluation.status,
        "reason": evaluation.reason,
        "case": case,
        "workdir": evaluation.workdir,
        "info": json.dumps(evaluation.info, default=str),
    }


def _write_row(f: h5py.File, n: int, row: dict[str, Any]) -> None:
    for name, value in row.items():
        f[name].resize(n + 1, axis=0)
        f[name][n] = value


def repair_archive(out_dir: str | Path) -> str:
    """Rebuild ``out_dir/archive.h5`` from its journal ``archive.jsonl``; the damaged file is kept as
    ``archive.h5.damaged``. Returns a one-line account; :class:`ArchiveCorrupt` if there is nothing to
    rebuild from. A readable archive is left alone."""
    path = Path(out_dir) / "archive.h5"
    journal = _journal(path)
    if path.is_file():
        try:
            return f"{path} is readable ({len(_read(path))} evaluations); nothing to repair"
        except (OSError, KeyError):
            pass
    if not journal.is_file():
        raise ArchiveCorrupt(
            f"{journal}: no journal to rebuild {path.name} from (calibrations made before it had none); start the "
            f"calibration again into another folder (python -m calib run {Path(out_dir) / 'config.yaml'} --out NEW)"
        )
    lines = journal.read_text().splitlines()
    try:
        header = json.loads(lines[0])
        header["identity"], header["parameters"], header["objectives"]  # noqa: B018
    except (IndexError, ValueError, KeyError, TypeError):
        raise ArchiveCorrupt(f"{journal}: its header line is damaged; it cannot rebuild {path.name}") from None
    rows, skipped = {}, 0
    for line in lines[1:]:
        try:
            row = json.loads(line)
            rows[row["key"]] = row  # a design journaled twice (a crash between journal and archive) counts once
        except (ValueError, KeyError, TypeError):
            skipped += 1  # a line cut short by a crash while it was written
    if path.exists():
        os.replace(path, path.with_name(path.name + ".damaged"))
    archive = Archive.__new__(Archive)
    archive.path, archive.identity, archive.journal = path, header["identity"], journal
    archive._create(header["parameters"], header["objectives"], list(rows.values()))
    kept = f"; the damaged file is {path.name}.damaged" if path.with_name(path.name + ".damaged").exists() else ""
    cut = f" ({skipped} damaged journal lines skipped)" if skipped else ""
    return f"rebuilt {path} from {journal.name}: {len(rows)} evaluations{cut}{kept}; continue with --resume"
