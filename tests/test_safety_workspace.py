"""The sampled workspace and its plot (matplotlib imported only by plot)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from jerimun import Arm, InvalidInput
from jerimun.workspace import plot, sample

ARM = Arm()


def test_sample_keeps_only_valid_poses_and_their_tool_points():
    ws = sample(ARM, 3000, seed=4)
    assert ws.tried == 3000 and 0.3 < ws.fraction_valid < 1.0
    assert ARM.check(ws.q).ok.all()
    np.testing.assert_allclose(ws.points, ARM.fk(ws.q)[:, :3, 3], atol=1e-9)
    cal = ARM.calibration
    assert (ws.q >= cal.joint_min_deg).all() and (ws.q <= cal.joint_max_deg).all()
    heavy = ws.holding(0.5)
    assert 0 < len(heavy) < len(ws.points)


def test_sample_with_a_payload_is_a_subset():
    light = sample(ARM, 3000, seed=9)
    heavy = sample(ARM, 3000, seed=9, payload=0.5)
    assert len(heavy.q) < len(light.q)
    assert (light.max_payload >= 0.5).sum() == len(heavy.q)  # same draws, same rule


def test_bad_sample_count():
    with pytest.raises(InvalidInput, match="n must be a whole number"):
        sample(ARM, 0)


def test_workspace_import_does_not_import_matplotlib():
    code = "import jerimun.workspace, jerimun.safety, sys; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_plot_draws_both_views():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ws = sample(ARM, 2000, seed=1)
    fig = plot(ws, kg=0.5)
    side, top = fig.axes[:2]
    assert len(side.collections) == 2 and len(top.collections) == 2
    assert side.get_xlabel().startswith("reach")
    plt.close(fig)
