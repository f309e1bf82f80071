"""Plot smoke tests (Agg), and that `import vdamp` does not import matplotlib."""

from __future__ import annotations

import io
import subprocess
import sys

import pytest

import vdamp

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")


def png(fig: object) -> bytes:
    out = io.BytesIO()
    fig.savefig(out, format="png", dpi=50)  # type: ignore[attr-defined]
    return out.getvalue()


def test_crossing_of_a_result_and_of_a_log() -> None:
    from matplotlib.figure import Figure

    from vdamp import plot

    result = vdamp.check("fixtures/logs/front_degraded.csv")
    fig = plot.crossing(result)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    assert "front_degraded" in fig.axes[0].get_title()
    assert png(fig).startswith(b"\x89PNG")
    assert len(plot.crossing(vdamp.simulate(), title="simulated").axes) == 2


def test_crossing_of_a_refused_log_raises() -> None:
    with pytest.raises(vdamp.RefusedCrossing):
        vdamp.plot.crossing(vdamp.check("fixtures/bad/truncated.csv"))


def test_fleet() -> None:
    fig = vdamp.plot.fleet(vdamp.fleet(top=20))
    assert len(fig.axes) >= 3 and png(fig).startswith(b"\x89PNG")


def test_import_vdamp_does_not_import_matplotlib() -> None:
    code = "import sys, vdamp; vdamp.check('fixtures/logs/intact.csv'); assert 'matplotlib' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
