"""sphwarp.notebook's particle pictures: render_frame draws a frame of fluid only (output.frame_particles: fluid),
a 3D frame from the side and obliquely, by PyVista where it can render off-screen and by the matplotlib fallback;
an unknown view is refused naming the choices; the oblique picture's blank border is cropped.

The frames are small synthetic ParaView files (a block of 'fluid' on a 'bottom' row), written with PyVista; CPU
only, a few seconds (PyVista's off-screen probe runs once, in a subprocess).
"""

import numpy as np
import pytest

pv = pytest.importorskip("pyvista")
pytest.importorskip("matplotlib")
PIL = pytest.importorskip("PIL.Image")

from sphwarp import notebook  # noqa: E402

DP = 0.04  # m


def write_frame(path, dim3: bool, boundary: bool = True):
    """A frame: a block of fluid particles (8 x 4 x 5 in 3D, 8 x 5 in 2D) at speeds 0..1 m/s, on a row of boundary
    particles below it unless ``boundary`` is False."""
    ny = 4 if dim3 else 1
    grid = np.stack(np.meshgrid(np.arange(8), np.arange(ny), np.arange(1, 6), indexing="ij"), -1).reshape(-1, 3)
    pts = (grid + 0.5) * DP
    kinds = [np.zeros(len(pts), dtype=np.int32)]
    if boundary:
        bottom = pts[pts[:, 2] < 2 * DP] - [0.0, 0.0, DP]
        pts = np.vstack([pts, bottom])
        kinds.append(np.ones(len(bottom), dtype=np.int32))
    if not dim3:
        pts[:, 1] = 0.0
    mesh = pv.PolyData(pts)
    mesh["type"] = np.concatenate(kinds)
    speed = np.linspace(0.0, 1.0, len(pts))
    mesh["velocity"] = np.stack([speed, np.zeros_like(speed), np.zeros_like(speed)], -1)
    mesh.save(str(path))
    return path


@pytest.fixture(params=["pyvista", "matplotlib"])
def renderer(request, monkeypatch):
    """Each test once with PyVista off-screen (skipped where it cannot render) and once with the fallback."""
    if request.param == "pyvista":
        if not notebook.pyvista_renderer():
            pytest.skip("PyVista cannot render off-screen here")
    else:
        monkeypatch.setattr(notebook, "_renderer", "")
    return request.param


@pytest.mark.parametrize("dim3, boundary, view", [(False, True, "side"), (False, False, "side"), (True, True, "side"),
                                                  (True, True, "oblique"), (True, False, "oblique")])
def test_render_frame_draws_each_view(tmp_path, renderer, dim3, boundary, view):
    frame = write_frame(tmp_path / "particles_00000.vtp", dim3, boundary)
    png = tmp_path / "frame.png"
    drawn_by = notebook.render_frame(frame, png, dp=DP, width=320, view=view)
    assert drawn_by.startswith("PyVista" if renderer == "pyvista" else "matplotlib")
    image = np.asarray(PIL.open(png).convert("RGB"))
    assert image.shape[0] > 40 and image.shape[1] > 40
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 8  # particles drawn in colours, not a blank picture


def test_render_frame_refuses_an_unknown_view(tmp_path):
    frame = write_frame(tmp_path / "particles_00000.vtp", True)
    with pytest.raises(ValueError, match=r"view 'top' is not one of \('side', 'oblique'\); give view='side'"):
        notebook.render_frame(frame, tmp_path / "frame.png", dp=DP, view="top")


def test_crop_background_keeps_the_drawing_and_a_margin():
    image = np.full((50, 80, 3), 255, dtype=np.uint8)
    image[10:20, 30:45] = (10, 120, 200)
    image[25, 60] = (0, 0, 0)
    out = notebook._crop_background(image, margin=3)
    assert out.shape == (25 + 1 + 3 - 7, 60 + 1 + 3 - 27, 3)  # rows 7..28, columns 27..63
    assert np.array_equal(out, image[7:29, 27:64])
    assert notebook._crop_background(np.zeros((5, 6, 3), np.uint8)).shape == (5, 6, 3)  # nothing drawn: unchanged
