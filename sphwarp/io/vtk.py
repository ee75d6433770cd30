"""ParaView output without pyvista: VTK XML PolyData files (``.vtp``) and ``.pvd`` time series.

Format (VTK XML file formats, https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html):
``PolyData`` with every point also a vertex cell (``Verts``), so ParaView shows the particles
without a Glyph filter. All arrays live in one appended raw section (``header_type="UInt64"``,
``byte_order="LittleEndian"``, no compression): each block is a UInt64 byte count followed by the
values, and a DataArray's ``offset`` is the position of its byte count, counted from the first byte
after the ``_`` marker.

Every file is written under a temporary name in its own folder and moved into place with
``os.replace``, so a reader (ParaView, a notebook) never sees half a file.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .resume_files import with_filename

_VTK_TYPE_NAMES = {
    np.dtype(np.int8): "Int8",
    np.dtype(np.uint8): "UInt8",
    np.dtype(np.int16): "Int16",
    np.dtype(np.uint16): "UInt16",
    np.dtype(np.int32): "Int32",
    np.dtype(np.uint32): "UInt32",
    np.dtype(np.int64): "Int64",
    np.dtype(np.uint64): "UInt64",
    np.dtype(np.float32): "Float32",
    np.dtype(np.float64): "Float64",
}


def _write_atomic(path: str | os.PathLike, chunks: Iterable[bytes | np.ndarray]) -> None:
    """Write ``chunks`` one after another to ``path`` through a temporary file and ``os.replace``.

    The temporary file sits beside ``path`` (same file system, so the replace is atomic) and is
    removed if writing fails.
    """
    path = Path(path)
    temp_path = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(temp_path, "wb") as file:
            for chunk in chunks:
                file.write(chunk)
        os.replace(temp_path, path)
    except OSError as exc:  # e.g. a full disk: named by the file meant, not the temporary one
        temp_path.unlink(missing_ok=True)
        raise with_filename(exc, path) from exc
    except BaseException:
        temp_path.unlink(missing_ok=True)
        raise


def _as_point_array(name: str, values, point_count: int) -> np.ndarray:
    """``values`` as a C-contiguous little-endian (N,) or (N, k) array of a VTK type.

    Booleans become UInt8; other dtypes outside ``_VTK_TYPE_NAMES`` are rejected.
    """
    array = np.asarray(values)
    if array.dtype == np.bool_:
        array = array.astype(np.uint8)
    if array.dtype.newbyteorder("=") not in _VTK_TYPE_NAMES:
        raise TypeError(f"point array {name!r}: dtype {array.dtype} has no VTK type")
    if array.ndim not in (1, 2) or array.shape[0] != point_count:
        raise ValueError(
            f"point array {name!r}: shape {array.shape}, expected ({point_count},) or ({point_count}, k)"
        )
    return np.ascontiguousarray(array, dtype=array.dtype.newbyteorder("<"))


def write_vtp(
    path: str | os.PathLike,
    points,
    point_data: Mapping[str, np.ndarray] | None = None,
) -> Path:
    """Write particles as a VTK XML PolyData file with one vertex cell per point.

    Args:
        path: output file, conventionally ending in ``.vtp``.
        points: (N, 3) positions in m; float32 stays float32, any other dtype is written as float64.
        point_data: name -> (N,) or (N, k) array (float32/64, signed or unsigned 8-64 bit integers,
            or bool, written as UInt8); a 2-D array gets ``NumberOfComponents=k`` (3 for vectors).

    Returns:
        ``path`` as a Path.
    """
    points = np.asarray(points)
    if points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points: shape {points.shape}, expected (N, 3)")
    if points.dtype != np.float32:
        points = points.astype(np.float64)
    point_count = len(points)
    point_arrays = [
        (name, _as_point_array(name, values, point_count)) for name, values in (point_data or {}).items()
    ]
    connectivity = np.arange(point_count, dtype="<i4" if point_count < 2**31 else "<i8")
    sections = {
        "PointData": point_arrays,
        "Points": [("Points", _as_point_array("Points", points, point_count))],
        "Verts": [("connectivity", connectivity), ("offsets", connectivity + 1)],
    }

    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
        "  <PolyData>",
        f'    <Piece NumberOfPoints="{point_count}" NumberOfVerts="{point_count}" '
        'NumberOfLines="0" NumberOfStrips="0" NumberOfPolys="0">',
    ]
    blocks: list[np.ndarray] = []
    offset = 0
    for section, arrays in sections.items():
        lines.append(f"      <{section}>")
        for name, array in arrays:
            components = 1 if array.ndim == 1 else array.shape[1]
            lines.append(
                f'        <DataArray type="{_VTK_TYPE_NAMES[array.dtype.newbyteorder("=")]}" '
                f'Name={quoteattr(name)} NumberOfComponents="{components}" '
                f'format="appended" offset="{offset}"/>'
            )
            blocks.append(array)
            offset += 8 + array.nbytes
        lines.append(f"      </{section}>")
    lines += ["    </Piece>", "  </PolyData>", '  <AppendedData encoding="raw">', "   _"]

    def chunks():
        yield "\n".join(lines).encode()
        for array in blocks:
            yield np.array(array.nbytes, dtype="<u8").tobytes()
            yield array.reshape(-1).view(np.uint8)  # no copy
        yield b"\n  </AppendedData>\n</VTKFile>\n"

    path = Path(path)
    _write_atomic(path, chunks())
    return path


class ParticleSeries:
    """A time series of ``.vtp`` frames plus a ``.pvd`` collection that ParaView opens as one dataset.

    Frame ``i`` is written to ``<folder>/<name>_<i:05d>.vtp``; after every frame ``<name>.pvd`` is
    rewritten atomically to list all frames so far with their times, so the series on disk is valid
    whenever the run stops. A new series starts at frame 0 and overwrites files of an earlier one;
    ``frames`` (time, file name) continues one instead (a restart: its frames stay, the next is
    numbered after them). ``on_file(path)`` is called before a file is written for the first time
    (a run lists it in its folder's manifest).
    """

    def __init__(self, folder: str | os.PathLike, name: str = "particles",
                 frames: Iterable[tuple[float, str]] = (), on_file: Callable[[Path], None] | None = None):
        self.folder = Path(folder)
        self.name = name
        self.on_file = on_file
        self.folder.mkdir(parents=True, exist_ok=True)
        self._frames: list[tuple[float, Path]] = [(float(t), self.folder / Path(f).name) for t, f in frames]

    @property
    def pvd_path(self) -> Path:
        """The collection file, ``<folder>/<name>.pvd``."""
        return self.folder / f"{self.name}.pvd"

    @property
    def frames(self) -> list[tuple[float, Path]]:
        """(time in s, path) of every frame written so far, in order."""
        return list(self._frames)

    def add(self, time: float, points, point_data: Mapping[str, np.ndarray] | None = None) -> Path:
        """Write the next frame at simulation ``time`` (s) and update the collection; see ``write_vtp``."""
        time = float(time)
        if not math.isfinite(time):
            raise ValueError(f"time must be finite, got {time}")
        path = self.folder / f"{self.name}_{len(self._frames):05d}.vtp"
        if self.on_file is not None:
            self.on_file(path)
            self.on_file(self.pvd_path)
        path = write_vtp(path, points, point_data)
        self._frames.append((time, path))
        self.write_collection()
        return path

    def write_collection(self) -> Path:
        """(Re)write ``<name>.pvd`` listing the frames so far (a restart rewrites it from its frame list)."""
        datasets = "".join(
            f'    <DataSet timestep="{frame_time!r}" group="" part="0" file={quoteattr(frame_path.name)}/>\n'
            for frame_time, frame_path in self._frames
        )
        _write_atomic(
            self.pvd_path,
            [
                b'<?xml version="1.0"?>\n'
                b'<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">\n'
                b"  <Collection>\n",
                datasets.encode(),
                b"  </Collection>\n</VTKFile>\n",
            ],
        )
        return self.pvd_path
