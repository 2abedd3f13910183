"""`jerimun fk` and `jerimun ik` as a user types them."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from jerimun.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_fk_prints_the_rest_pose(capsys):
    code, out, _ = run(capsys, "fk", "0", "0", "0", "0", "0")
    assert code == 0
    assert "x = 280.000 mm, y = 0.000 mm, z = 208.000 mm" in out


def test_fk_json_and_negative_angles(capsys):
    code, out, _ = run(capsys, "fk", "90", "-10", "20", "-10", "0", "--json")
    data = json.loads(out)
    assert code == 0 and data["q_deg"] == [90, -10, 20, -10, 0]
    assert abs(data["position_mm"][0]) < 1e-9 and data["position_mm"][1] > 0


def test_ik_branches_and_elbow_choice(capsys):
    code, out, _ = run(capsys, "ik", "200", "0", "150", "--all")
    assert code == 0
    assert "front, elbow up: base 0.000°, shoulder -31.631°" in out
    assert "front, elbow down" in out
    code, out, _ = run(capsys, "ik", "200", "0", "150", "--elbow", "down", "--json")
    assert json.loads(out)["solutions_deg"]["front/down"][1] == pytest.approx(123.573, abs=1e-3)


def test_unreachable_is_one_line_and_exit_2(capsys):
    code, out, err = run(capsys, "ik", "500", "0", "100")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "76.751 mm beyond" in err


def test_bad_number_is_one_line_and_exit_2():
    proc = subprocess.run([sys.executable, "-m", "jerimun.cli", "fk", "1", "2", "x", "3", "4"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "'x' is not a number" in proc.stderr


def test_help_lists_the_commands():
    proc = subprocess.run([sys.executable, "-m", "jerimun.cli", "--help"],
                          capture_output=True, text=True)
    assert proc.returncode == 0
    for name in ("fk", "ik"):
        assert f"    {name} " in proc.stdout


def test_ik_says_which_solutions_the_validator_refuses(capsys):
    code, out, _ = run(capsys, "ik", "200", "0", "150", "--all")
    lines = out.splitlines()
    up = lines.index(next(x for x in lines if x.startswith("front, elbow up")))
    down = lines.index(next(x for x in lines if x.startswith("front, elbow down")))
    assert not lines[up + 1].startswith("    refused")  # elbow up is valid here
    assert lines[down + 1].startswith("    refused by the validator: ")
    code, out, _ = run(capsys, "ik", "200", "0", "150", "--all", "--json")
    refused = json.loads(out)["refused"]
    assert "front/down" in refused and "front/up" not in refused
