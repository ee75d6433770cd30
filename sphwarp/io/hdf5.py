"""One HDF5 file per run: buffered, extendable time series plus one-off datasets and attributes.

Layout: a time-series group ``/<group>`` (e.g. ``diagnostics``, ``gauges/G1``) holds ``time`` (s,
1-D) and one dataset per quantity: a scalar quantity gives a 1-D dataset, a fixed-shape array gives
one row per time, shape (rows, *shape). These datasets are chunked with ``maxshape=(None, ...)``.

Crash safety: rows are buffered in memory and written by ``RunFile.flush``, which opens the file,
appends and closes it; between flushes the file is closed and valid, so Ctrl-C, a kill or a crash
loses at most the unflushed rows. ``sync`` (a flush and an ``fsync``) is what a restart checkpoint
takes its row counts from, so the rows a checkpoint counts are on disk before it is written. Within
a flush the datasets of a group are extended with ``time`` last, so the length of ``time`` is the
number of complete rows; a flush interrupted by an exception (Ctrl-C) leaves at most surplus rows,
which ``read_group`` ignores, and keeps its rows buffered for the next flush to rewrite. (A hard
kill in the milliseconds of a flush can still damage the file: HDF5 keeps no journal; a resume then
refuses it, naming it.)

The writer opens the file with HDF5 file locking off, so a reader that keeps the file open (a
notebook, HDFView) cannot make a flush fail; such a reader sees new rows after reopening the file.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from .resume_files import with_filename

_CHUNK_BYTES = 1 << 20  # upper bound on the size of one chunk of a time-series dataset


def _json_default(value):
    """JSON form of NumPy scalars and arrays inside attribute dicts."""
    if isinstance(value, (np.generic, np.ndarray)):
        return value.tolist()
    raise TypeError(f"attribute value of type {type(value).__name__} is not JSON serialisable")


def _attr_value(value):
    """An HDF5-storable form of an attribute value.

    Strings, numbers, booleans, lists of strings and numeric lists or arrays are stored as they are;
    anything else (dicts, None, mixed or ragged lists) as a JSON string.
    """
    if isinstance(value, (str, bool, int, float, np.generic)):
        return value
    if isinstance(value, (list, tuple)) and value and all(isinstance(item, str) for item in value):
        return np.array(value, dtype=h5py.string_dtype())
    if isinstance(value, (list, tuple, np.ndarray)):
        try:
            array = np.asarray(value)
        except ValueError:  # ragged
            array = None
        if array is not None and array.dtype.kind in "biuf":
            return array
    return json.dumps(value, default=_json_default)


def _write_attrs(obj: h5py.HLObject, attrs: Mapping[str, object]) -> None:
    for key, value in attrs.items():
        obj.attrs[key] = _attr_value(value)


class RunFile:
    """Writer of one run's HDF5 file; see the module docstring for layout and crash safety.

    Args:
        path: the file to create (an existing file is replaced); parent folders are created.
        attrs: root attributes, e.g. the resolved config (dict, stored as JSON), versions, device.
        flush_rows: number of buffered rows of one group that triggers an automatic ``flush``.

        resume_rows: continue an existing file instead (a restart): each time-series group keeps its
            first ``resume_rows[group]`` rows (the rest, and groups not named, are cut) and later
            ``append`` calls go on from there; ``attrs`` are updated. See :meth:`row_counts`.

    Usable as a context manager; leaving the block flushes. Rows not flushed are lost when the
    object is dropped, so call ``flush`` or ``close`` (or use ``with``).
    """

    def __init__(
        self, path: str | os.PathLike, attrs: Mapping[str, object] | None = None, flush_rows: int = 256,
        resume_rows: Mapping[str, int] | None = None,
    ):
        if int(flush_rows) < 1:
            raise ValueError(f"flush_rows must be >= 1, got {flush_rows}")
        self.path = Path(path)
        self.flush_rows = int(flush_rows)
        # group -> {quantity: (dtype, shape)}, fixed by the group's first row
        self._schemas: dict[str, dict[str, tuple[np.dtype, tuple[int, ...]]]] = {}
        # group -> (index in the file of the first buffered row, buffered (time, row) pairs)
        self._buffers: dict[str, tuple[int, list[tuple[float, dict[str, np.ndarray]]]]] = {}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if resume_rows is not None:
            self._resume(dict(resume_rows), attrs or {})
            return
        with self._open("w") as file:
            _write_attrs(file, attrs or {})

    def _resume(self, rows: dict[str, int], attrs: Mapping[str, object]) -> None:
        if not self.path.is_file():
            raise FileNotFoundError(f"{self.path}: no run file to resume")
        with self._open("a") as file:
            _write_attrs(file, attrs)
            groups: list[str] = []
            file.visititems(lambda name, obj: groups.append(name)
                            if isinstance(obj, h5py.Group) and "time" in obj else None)
            for group in groups:
                h5group, keep = file[group], rows.get(group, 0)
                series = [name for name, ds in h5group.items()
                          if isinstance(ds, h5py.Dataset) and ds.maxshape and ds.maxshape[0] is None]
                if keep > len(h5group["time"]):
                    raise ValueError(f"{self.path}: holds {len(h5group['time'])} rows of {group}, the checkpoint "
                                     f"expects {keep}: the file was replaced or truncated; restore it or start "
                                     "again with --overwrite")
                for name in series:
                    if keep == 0:
                        del h5group[name]
                    else:
                        h5group[name].resize(keep, axis=0)
                if keep:
                    self._schemas[group] = {name: (h5group[name].dtype, h5group[name].shape[1:])
                                            for name in series if name != "time"}
                    self._buffers[group] = (keep, [])

    def row_counts(self) -> dict[str, int]:
        """Rows of each time-series group in the file after a flush and fsync (what ``resume_rows`` takes):
        a checkpoint taking them finds them on disk."""
        self.sync()
        return {group: start for group, (start, _) in self._buffers.items()}

    def _open(self, mode: str = "a") -> h5py.File:
        return h5py.File(self.path, mode, locking=False)

    def append(self, group: str, time: float, values: Mapping[str, float | np.ndarray]) -> None:
        """Buffer one row of ``group`` at simulation ``time`` (s).

        ``values`` maps quantity name -> scalar or array (bool, integer or float). The first row of a
        group fixes its quantities, their shapes and dtypes; later rows must match (a float may not go
        into an integer quantity). Values are copied, so the caller may reuse its arrays.
        """
        group = group.strip("/")
        if "time" in values:
            raise ValueError(f"group {group!r}: 'time' is reserved for the row time")
        row = {name: np.array(value) for name, value in values.items()}
        schema = self._schemas.get(group)
        if schema is None:
            for name, array in row.items():
                if array.dtype.kind not in "biuf" or array.size == 0:
                    raise TypeError(
                        f"{group}/{name}: need a non-empty numeric value, got {array.dtype} {array.shape}"
                    )
            schema = self._schemas[group] = {name: (array.dtype, array.shape) for name, array in row.items()}
        if row.keys() != schema.keys():
            raise ValueError(f"group {group!r}: quantities {sorted(row)}, expected {sorted(schema)}")
        for name, array in row.items():
            dtype, shape = schema[name]
            if array.shape != shape or not np.can_cast(array.dtype, dtype, "same_kind"):
                raise ValueError(f"{group}/{name}: got {array.dtype} {array.shape}, expected {dtype} {shape}")
        rows = self._buffers.setdefault(group, (0, []))[1]
        rows.append((float(time), row))
        if len(rows) >= self.flush_rows:
            self.flush()

    def flush(self) -> None:
        """Append all buffered rows to the file (opened and closed here); a no-op when none are buffered."""
        pending = {group: buffer for group, buffer in self._buffers.items() if buffer[1]}
        if not pending:
            return
        try:
            self._flush(pending)
        except OSError as exc:  # e.g. a full disk: the error names the file (h5py's do not)
            raise with_filename(exc, self.path) from exc

    def sync(self) -> None:
        """Flush, then ask the operating system to put the file on disk (``fsync``), so that what the
        file holds survives a crash of the machine as well as a kill of the run."""
        self.flush()
        try:
            fd = os.open(self.path, os.O_RDONLY)
        except OSError:
            return
        try:
            os.fsync(fd)
        except OSError:  # a file system without fsync: the flush is what there is
            pass
        finally:
            os.close(fd)

    def _flush(self, pending) -> None:
        with self._open() as file:
            for group, (start, rows) in pending.items():
                h5group = file.require_group(group)
                for name, (dtype, _) in self._schemas[group].items():
                    data = np.stack([row[name] for _, row in rows]).astype(dtype)
                    self._write_rows(h5group, name, start, data)
                self._write_rows(
                    h5group, "time", start, np.array([time for time, _ in rows], dtype=np.float64)
                )
                # One assignment commits the group; interrupted before it, the next flush rewrites these rows.
                self._buffers[group] = (start + len(rows), [])

    def _write_rows(self, h5group: h5py.Group, name: str, start: int, data: np.ndarray) -> None:
        """Write ``data`` (rows, ...) into extendable dataset ``name`` from row ``start``, creating it."""
        if name not in h5group:
            row_shape = data.shape[1:]
            chunk_rows = max(1, min(self.flush_rows, _CHUNK_BYTES // data[0].nbytes))
            h5group.create_dataset(
                name,
                shape=(0, *row_shape),
                maxshape=(None, *row_shape),
                dtype=data.dtype,
                chunks=(chunk_rows, *row_shape),
            )
        dataset = h5group[name]
        dataset.resize(start + len(data), axis=0)
        dataset[start:] = data

    def write_dataset(self, name: str, array, attrs: Mapping[str, object] | None = None) -> None:
        """Create dataset ``name`` (e.g. ``gauges/L1/x``) from ``array``, replacing any existing one.

        For one-off data; the space of a replaced dataset is not reclaimed by HDF5.
        """
        array = np.asarray(array)
        if array.dtype.kind == "U":
            array = array.astype(h5py.string_dtype())
        with self._open() as file:
            if name in file:
                del file[name]
            _write_attrs(file.create_dataset(name, data=array), attrs or {})

    def set_attrs(self, group_or_dataset: str, attrs: Mapping[str, object]) -> None:
        """Set attributes of a group or dataset (``"/"`` is the root); a missing group is created."""
        with self._open() as file:
            obj = file[group_or_dataset] if group_or_dataset in file else file.create_group(group_or_dataset)
            _write_attrs(obj, attrs)

    def close(self) -> None:
        """Flush; the file is already closed between flushes."""
        self.flush()

    def __enter__(self) -> RunFile:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()


def read_group(path: str | os.PathLike, group: str) -> dict[str, np.ndarray]:
    """All datasets directly in ``group`` of HDF5 file ``path``, as NumPy arrays.

    Extendable (time-series) datasets are cut to the length of the group's ``time``, i.e. to the
    complete rows; other datasets are returned whole.
    """
    with h5py.File(path, "r") as file:
        return _tree(file[group], recursive=False).datasets


@dataclass
class H5Tree:
    """A group of a run file read whole: its datasets (time series cut to the complete rows, as
    :func:`read_group` cuts them), its attributes (as stored) and its subgroups, in the file's order."""

    datasets: dict[str, np.ndarray] = field(default_factory=dict)
    attrs: dict[str, object] = field(default_factory=dict)
    groups: dict[str, H5Tree] = field(default_factory=dict)


def read_tree(path: str | os.PathLike, group: str = "/") -> H5Tree:
    """``group`` of HDF5 file ``path`` with everything below it (see :class:`H5Tree`)."""
    with h5py.File(path, "r") as file:
        return _tree(file[group])


def _tree(h5group: h5py.Group, recursive: bool = True) -> H5Tree:
    row_count = len(h5group["time"]) if "time" in h5group else None
    tree = H5Tree(attrs=dict(h5group.attrs))
    for name, item in h5group.items():
        if isinstance(item, h5py.Group):
            if recursive:
                tree.groups[name] = _tree(item)
        elif row_count is not None and item.maxshape[0] is None:
            tree.datasets[name] = item[:row_count]
        else:
            tree.datasets[name] = item[()]
    return tree
