"""Cost as an objective, the report (Table 2 and Figs. 4, 5, 6, 8, 9), the CLI and the archive file."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from calib.analytic import SPACE, pareto5
from calib.archive import Archive, ArchiveMismatch, read_archive
from calib.config import parse_config
from calib.evaluate import Evaluation
from calib.report import format_summary, write_report
from calib.workflow import calibrate

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def calibration(tmp_path_factory):
    out = tmp_path_factory.mktemp("calib") / "out"
    config = parse_config(
        {
            "evaluator": "calib.analytic:pareto5_failing",
            "objectives": ["F_S", "F_T", "cost"],
            "cost_key": "particle_steps",
            "phase1": {"population": 16, "generations": 4},
            "phase2": {"population": 24, "generations": 20, "restarts": 0},
            "phase3": {"iterations": 2},
        }
    )
    return out, calibrate(config, out)


def test_cost_is_an_objective(calibration):
    out, summary = calibration
    archive = read_archive(out / "archive.h5")
    assert archive.objective_names == ("F_S", "F_T", "cost")
    done = [i for i, s in enumerate(archive.status) if s == "completed"]
    expected = [pareto5(SPACE.as_dict(archive.X[i]))["particle_steps"] for i in done]
    assert np.allclose(archive.F[done, 2], expected, rtol=1e-12)
    assert set(summary["kriging_best"]["real"]) == {"F_S", "F_T", "cost"}


def test_report_draws_the_papers_figures(calibration):
    out, summary = calibration
    names = {p.name for p in write_report(out)}
    assert names == {"fig4_history.png", "fig5_sensitivity.png", "fig6_pareto.png", "fig8_bubble.png", "fig9_cost.png"}
    for name in names:
        assert (out / "plots" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = format_summary(summary, ["F_S", "F_T", "cost"])
    assert "Best Phase 1" in table and "Kriging (real)" in table and "H_dp" in table


@pytest.mark.slow
def test_cli_report_and_refusal_to_overwrite(calibration, tmp_path):
    out, _ = calibration
    report = subprocess.run(
        [sys.executable, "-m", "calib", "report", str(out)], cwd=REPO, capture_output=True, text=True, timeout=120
    )
    assert report.returncode == 0 and "fig9_cost.png" in report.stdout, report.stderr
    config = tmp_path / "calib.yaml"
    config.write_text("evaluator: calib.analytic:pareto5\n")
    run = subprocess.run(
        [sys.executable, "-m", "calib", "run", str(config), "--out", str(out)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 2 and "pass --resume" in run.stderr and "Traceback" not in run.stderr


def test_archive_rows_and_identity(tmp_path):
    path = tmp_path / "archive.h5"
    archive = Archive(path, ["a", "b"], ["F"], {"evaluator": "x"})
    archive.append(np.array([1.0, 2.0]), Evaluation(np.array([0.5]), "completed", "", 1.5, "w", {"steps": 3}), phase=1)
    archive.append(np.array([3.0, 4.0]), Evaluation.failed(1, "boom"), phase=3)
    data = read_archive(path)
    assert data.parameter_names == ("a", "b") and data.objective_names == ("F",)
    assert data.X.tolist() == [[1.0, 2.0], [3.0, 4.0]] and data.F[0, 0] == 0.5 and np.isnan(data.F[1, 0])
    assert data.status == ["completed", "failed"] and data.reason == ["", "boom"] and data.phase.tolist() == [1, 3]
    assert data.info[0] == {"steps": 3} and data.wall_time_s[0] == 1.5 and data.workdir[0] == "w"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["archive.h5", "archive.jsonl"]  # no temporary left behind
    assert len(Archive(path, ["a", "b"], ["F"], {"evaluator": "x"}).read()) == 2
    with pytest.raises(ArchiveMismatch, match="belongs to another setup"):
        Archive(path, ["a", "b"], ["F"], {"evaluator": "y"})
