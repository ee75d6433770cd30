"""What the notebooks in notebooks/ share: the set-up cell, small stored figures, and particle pictures.

``setup`` finds the repository of the imported package, makes it the working directory (the configs
are named relative to it), picks the device and the run folder, and quiets Warp and tqdm. ``show``
and ``show_png`` display figures as small palette PNGs (a few tens of KB), so that a notebook saved
with its outputs stays small and reads on GitHub without being run. ``render_frame`` draws one
ParaView frame (``particles_NNNNN.vtp``) coloured by speed, from the side (x–z) or, for a 3D frame, obliquely:
PyVista off-screen where VTK can open an OpenGL context (EGL or OSMesa; probed in a separate process, so that a
machine without any OpenGL does not crash the kernel), a matplotlib scatter of the same frame otherwise.

Nothing here is needed to run sphwarp; it imports IPython, matplotlib and (optionally) PyVista lazily.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

DPI = 60  # stored figures [dots per inch]: legible, a few tens of KB each
OUT_ENV = "SPHWARP_NOTEBOOK_OUT"  # run folders go under this directory when it is set (tests/test_notebooks.py)


@dataclass(frozen=True)
class Setup:
    """The repository root, this notebook's run folder, and the device of its runs."""

    root: Path
    out: Path
    device: str

    def rel(self, path: str | Path) -> str:
        """``path`` relative to the repository root where it lies inside it (for printing)."""
        p = Path(path)
        try:
            return str(p.resolve().relative_to(self.root))
        except ValueError:
            return str(p)


def repository_root() -> Path:
    """The checkout the imported sphwarp package comes from (it holds configs/ and notebooks/)."""
    return Path(__file__).resolve().parents[1]


def setup(name: str, full: bool = False, device: str | None = None) -> Setup:
    """The set-up cell of a notebook: working directory, run folder, device, quiet libraries.

    ``device`` defaults to ``cuda:0`` for the full setting and ``cpu`` for the small one. The run
    folder is ``runs/notebooks/<name>`` under the repository, or ``$SPHWARP_NOTEBOOK_OUT/<name>``.
    """
    root = repository_root()
    if not (root / "configs").is_dir():
        raise RuntimeError(f"sphwarp is imported from {root}, which holds no configs/: install the checkout "
                           "with `pip install -e .` from its root, or start Jupyter there")
    os.chdir(root)
    out = Path(os.environ.get(OUT_ENV) or root / "runs" / "notebooks") / name
    import warp as wp

    wp.config.quiet = True  # no Warp banner in the cell outputs
    warnings.filterwarnings("ignore", message="IProgress not found")  # tqdm without ipywidgets
    _inline_matplotlib()
    return Setup(root=root, out=out, device=device or ("cuda:0" if full else "cpu"))


def _inline_matplotlib() -> None:
    try:
        from IPython import get_ipython
    except ImportError:
        return
    shell = get_ipython()
    if shell is not None:
        shell.run_line_magic("matplotlib", "inline")


def _small_png(image) -> bytes:
    """A PIL image as an optimised palette PNG (256 colours: lines, text and colour maps survive)."""
    buf = io.BytesIO()
    image.convert("RGB").quantize(colors=256, method=2).save(buf, format="PNG", optimize=True)
    return buf.getvalue()


def show(fig, dpi: int = DPI) -> None:
    """Display a matplotlib figure as a small PNG and close it (whatever backend is active)."""
    import matplotlib.pyplot as plt
    from IPython.display import Image, display
    from PIL import Image as PILImage

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    buf.seek(0)
    display(Image(data=_small_png(PILImage.open(buf))))


def show_png(path: str | Path, width: int = 560) -> None:
    """Display a PNG file (a report figure, a run's plot) scaled down to ``width`` pixels."""
    from IPython.display import Image, display
    from PIL import Image as PILImage

    image = PILImage.open(path)
    if image.width > width:
        image = image.resize((width, round(image.height * width / image.width)), PILImage.LANCZOS)
    display(Image(data=_small_png(image)))


# --------------------------------------------------------------------------------------------------
# particles


_PROBE = ("import pyvista as pv; p = pv.Plotter(off_screen=True, window_size=(64, 64)); "
          "p.add_mesh(pv.Sphere()); p.screenshot(); p.close()")
_renderer: str | None = None  # what render_frame uses, decided once per process


def _can_render(env: dict) -> bool:
    try:
        run = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, timeout=120, check=False)
    except (OSError, subprocess.SubprocessError):
        return False
    return run.returncode == 0


def pyvista_renderer() -> str:
    """'egl', 'default' (PyVista can render off-screen) or '' (it cannot, or is not installed)."""
    global _renderer
    if _renderer is None:
        try:
            import pyvista  # noqa: F401
        except ImportError:
            _renderer = ""
            return _renderer
        egl = {**os.environ, "VTK_DEFAULT_OPENGL_WINDOW": "vtkEGLRenderWindow"}
        if not os.environ.get("DISPLAY") and _can_render(egl):
            os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"  # headless GPU/Mesa EGL, no X warning
            _renderer = "egl"
        elif _can_render(dict(os.environ)):
            _renderer = "default"
        else:
            _renderer = ""
    return _renderer


def read_frame(path: str | Path) -> dict:
    """One ParaView frame as arrays: points (n, 3), type, velocity, speed, excluded (where stored)."""
    try:
        import pyvista as pv
    except ImportError:
        raise ImportError("reading the ParaView frames needs pyvista: pip install -e '.[vtk]' (or pip install "
                          "pyvista), then restart the kernel") from None
    mesh = pv.read(str(path))
    data = {"points": np.asarray(mesh.points), "type": np.asarray(mesh["type"])}
    data["velocity"] = np.asarray(mesh["velocity"])
    data["speed"] = np.linalg.norm(data["velocity"], axis=1)
    data["excluded"] = np.asarray(mesh["excluded"]) if "excluded" in mesh.point_data else np.zeros(len(data["type"]))
    return data


def frames(run_folder: str | Path) -> list[tuple[float, Path]]:
    """The (time [s], file) of every frame in a run folder's ParaView collection ``particles.pvd``."""
    import xml.etree.ElementTree as ET

    folder = Path(run_folder)
    pvd = ET.parse(folder / "particles.pvd")
    return [(float(e.get("timestep")), folder / e.get("file")) for e in pvd.iter("DataSet")]


def scatter_frame(ax, path: str | Path, size: float = 4.0, vmax: float | None = None):
    """A matplotlib scatter of one frame on ``ax`` (x–z plane; boundary grey, fluid by speed)."""
    f = read_frame(path)
    fluid = f["type"] == 0
    ax.scatter(f["points"][~fluid, 0], f["points"][~fluid, 2], s=size / 2, c="0.5", lw=0)
    points = ax.scatter(f["points"][fluid, 0], f["points"][fluid, 2], s=size, c=f["speed"][fluid], cmap="viridis",
                        vmin=0.0, vmax=vmax, lw=0)
    ax.set(aspect="equal", xlabel="x [m]", ylabel="z [m]")
    return points


VIEWS = ("side", "oblique")  # render_frame's views


def _pyvista_side(f: dict, dp: float, width: int):
    """The plotter of a side view (x–z, parallel projection): the frame in the lower three quarters, the colour
    bar above it."""
    import pyvista as pv

    pts = f["points"]
    x0, x1 = float(pts[:, 0].min()), float(pts[:, 0].max())
    z0, z1 = float(pts[:, 2].min()), float(pts[:, 2].max())
    height = int(np.clip(width * (z1 - z0) / (x1 - x0) / 0.75 * 1.12, 160, 600))  # room for the colour bar
    half = 0.51 * max((x1 - x0) * height / width, (z1 - z0) / 0.75)  # half the height shown [m]
    plotter = pv.Plotter(off_screen=True, window_size=(width, height))
    _add_particles(plotter, f, size=max(1.0, 0.9 * dp * height / (2 * half)),  # a particle's diameter [px]
                   bar={"position_x": 0.3, "position_y": 0.72, "width": 0.4, "height": 0.14})
    plotter.view_xz()
    plotter.enable_parallel_projection()
    zc = z0 + half * 0.75
    plotter.camera.focal_point = (0.5 * (x0 + x1), 0.0, zc)
    plotter.camera.position = (0.5 * (x0 + x1), -10.0, zc)
    plotter.camera.up = (0.0, 0.0, 1.0)
    plotter.camera.parallel_scale = half
    return plotter


def _pyvista_oblique(f: dict, dp: float, width: int):
    """The plotter of an oblique view of a 3D frame: from the front (-y), downstream (+x) and above, in
    perspective, the colour bar below."""
    import pyvista as pv

    extent = np.ptp(f["points"], axis=0)
    height = int(np.clip(width * 0.6, 160, 600))
    plotter = pv.Plotter(off_screen=True, window_size=(width, height))
    size = max(1.0, 0.9 * dp * width / (1.25 * max(float(extent[0]), 1e-9)))  # a particle's diameter [px]
    _add_particles(plotter, f, size=size, bar={"position_x": 0.3, "position_y": 0.02, "width": 0.4, "height": 0.1})
    plotter.view_vector((0.45, -1.0, 0.55), viewup=(0.0, 0.0, 1.0))
    plotter.reset_camera()
    plotter.camera.zoom(1.3)
    return plotter


def _crop_background(image: np.ndarray, margin: int = 6) -> np.ndarray:
    """``image`` (rows, columns, RGB) without the rows and columns of its border that are all background (the
    colour of its corner pixel), but for ``margin`` pixels."""
    ink = np.any(image != image[0, 0], axis=-1)
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    if not len(rows):
        return image
    r0, r1 = max(rows[0] - margin, 0), min(rows[-1] + margin + 1, image.shape[0])
    c0, c1 = max(cols[0] - margin, 0), min(cols[-1] + margin + 1, image.shape[1])
    return image[r0:r1, c0:c1]


def _add_particles(plotter, f: dict, size: float, bar: dict) -> None:
    """The boundary grey and the fluid by speed, as spheres of ``size`` pixels; the colour bar at ``bar``."""
    import pyvista as pv

    fluid = f["type"] == 0
    if (~fluid).any():  # a frame of fluid only (output.frame_particles: fluid) has no boundary to draw
        plotter.add_mesh(pv.PolyData(f["points"][~fluid]), color="gray", point_size=size,
                         render_points_as_spheres=True)
    water = pv.PolyData(f["points"][fluid])
    water["speed [m/s]"] = f["speed"][fluid]
    plotter.add_mesh(water, scalars="speed [m/s]", cmap="viridis", point_size=size, render_points_as_spheres=True,
                     scalar_bar_args={**bar, "title_font_size": 12, "label_font_size": 11, "fmt": "%.2f"})


def _matplotlib_frame(f: dict, path, png, dp: float, width: int, view: str) -> None:
    """The matplotlib fallback of render_frame: the x–z scatter, or for ``oblique`` a 3D scatter."""
    import matplotlib.pyplot as plt

    pts = f["points"]
    x0, x1 = float(pts[:, 0].min()), float(pts[:, 0].max())
    z0, z1 = float(pts[:, 2].min()), float(pts[:, 2].max())
    diameter = 0.9 * dp / (x1 - x0) * 0.8 * width / 100 * 72  # a particle on these axes [pt]
    if view == "oblique":
        fluid = f["type"] == 0
        fig = plt.figure(figsize=(8.0, 4.0))
        ax = fig.add_subplot(projection="3d")
        size = max(0.3, (0.4 * dp / (x1 - x0) * 8.0 * 72) ** 2)  # a particle on the (smaller) 3D box [pt^2]
        ax.scatter(*pts[~fluid].T, s=size, c="0.6", lw=0, alpha=0.5)
        points = ax.scatter(*pts[fluid].T, s=size, c=f["speed"][fluid], cmap="viridis", lw=0)
        ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
        ax.set_box_aspect(tuple(np.maximum(np.ptp(pts, axis=0), 0.05 * (x1 - x0))))
        ax.set_yticks(np.round([pts[:, 1].min(), pts[:, 1].max()], 2))  # a narrow channel: its two sides
        ax.view_init(elev=25, azim=-65)
        fig.colorbar(points, ax=ax, label="|v| [m/s]", shrink=0.5, pad=0.12)
    else:
        fig, ax = plt.subplots(figsize=(width / 100, max(1.6, width / 100 * (z1 - z0) / (x1 - x0) + 0.8)))
        points = scatter_frame(ax, path, size=max(0.5, diameter**2))
        fig.colorbar(points, ax=ax, label="|v| [m/s]", fraction=0.03)
    fig.savefig(png, dpi=100, bbox_inches="tight")
    plt.close(fig)


def render_frame(path: str | Path, png: str | Path, dp: float, width: int = 720, view: str = "side") -> str:
    """Draw one frame into ``png`` (fluid by speed, boundary grey) and say what drew it.

    PyVista off-screen, as ParaView would show the frame's points as spheres, where an OpenGL context
    can be had; else a matplotlib scatter. ``dp`` [m] sizes the particles. ``view``: ``side`` (the x–z
    plane, parallel projection; a 3D frame is seen through its side) or ``oblique`` (for a 3D frame: from the
    front, downstream and above, in perspective).
    """
    if view not in VIEWS:
        raise ValueError(f"render_frame: view {view!r} is not one of {VIEWS}; give view='side' or 'oblique'")
    f = read_frame(path)
    kind = pyvista_renderer()
    if kind:
        plotter = (_pyvista_side if view == "side" else _pyvista_oblique)(f, dp, width)
        image = plotter.screenshot(None, return_img=True)
        plotter.close()
        if view == "oblique":
            image = _crop_background(image)
        from PIL import Image as PILImage

        Path(png).write_bytes(_small_png(PILImage.fromarray(image)))
        return "PyVista, off-screen" + (" (EGL)" if kind == "egl" else "")
    _matplotlib_frame(f, path, png, dp, width, view)
    return "matplotlib scatter (PyVista could not render off-screen here)"
