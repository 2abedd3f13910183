# ruff: noqa: E501  (the variant table holds answer code as one string per line)
"""Every graded check decides correctly: right answers written differently pass, plausible wrong
answers (and answers that call what they were asked to write) fail.

The labs run in-process (no kernel): each lab's solution runs once up to each check; a variant
answer replaces one answer cell and the cells between it and the check run again on a copy of
that namespace. The blank labs and the kernel-level grading are tested in test_labs.py and
test_grade_labs.py.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

import pytest

from jerimun.checking import CheckFailed

ROOT = Path(__file__).resolve().parent.parent


@cache
def _cells(name: str) -> tuple[tuple[str, str, str], ...]:
    nb = json.loads((ROOT / "solutions" / name).read_text(encoding="utf-8"))
    out = []
    for c in nb["cells"]:
        if c["cell_type"] != "code":
            continue
        meta = c["metadata"]["jerimun"]
        source = "".join(c["source"])
        code = "\n".join(ln for ln in source.splitlines() if not ln.startswith("%"))
        out.append((meta["id"], meta["role"], code))
    return tuple(out)


@cache
def _before(name: str, answer_id: str) -> dict:
    """The namespace of lab ``name``'s solution just before answer cell ``answer_id``."""
    import matplotlib

    matplotlib.use("Agg")
    ns: dict = {"__name__": "__lab__"}
    for cid, role, code in _cells(name):
        if cid == answer_id:
            return ns
        if role != "check":
            exec(compile(code, cid, "exec"), ns)
    raise AssertionError(f"{name} has no answer {answer_id}")


def verdict(name: str, answer_id: str, check_id: str, answer: str | None) -> BaseException | None:
    """What check ``check_id`` raises when answer ``answer_id`` is ``answer`` (None: the
    solution's own); None when it passes."""
    ns = dict(_before(name, answer_id))
    started = False
    for cid, role, code in _cells(name):
        if cid == answer_id:
            started = True
            code = answer if answer is not None else code
        if not started:
            continue
        if cid == check_id:
            try:
                exec(compile(code, cid, "exec"), ns)
            except BaseException as exc:  # noqa: BLE001 - the verdict is the point
                return exc
            return None
        if role != "check":
            exec(compile(code, cid, "exec"), ns)
    raise AssertionError(f"{check_id} does not follow {answer_id} in {name}")


L1, L2, L3, L4, L5, L6 = ("lab1-rotations.ipynb", "lab2-chain.ipynb", "lab3-ik.ipynb",
                          "lab4-round-trip.ipynb", "lab5-safety.ipynb", "lab6-driving.ipynb")

ROT_Z = ("\ndef rot_z(theta):\n    c, s = np.cos(np.radians(theta)), np.sin(np.radians(theta))\n"
         "    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])\n")
IS_ROT = "def is_rotation(m, tol=1e-9):\n    m = np.asarray(m, dtype=float)\n    return {}\n"
SV = ("def side_view(w, z):\n    a1, a2, a3 = arm.a1, arm.a2, arm.a3\n    h = z - a1\n"
      "    k = math.hypot(w, h)\n    alpha = math.degrees({alpha})\n"
      "    beta = math.degrees(math.acos((a2**2 + a3**2 - k**2) / (2 * a2 * a3)))\n"
      "    gamma = math.degrees(math.acos((a2**2 + k**2 - a3**2) / (2 * a2 * k)))\n"
      "    return k, alpha, beta, gamma\n")
IK = ("def ik_{b}(x, y, z):\n{guard}    k, alpha, beta, gamma = side_view(top_view(x, y), z)\n"
      "    t2, t3 = {t23}\n    return np.array([theta1(x, y), t2, t3, {t4}, 0.0])\n")
REACH = "    if not reachable(x, y, z):\n        raise ValueError(f'({x}, {y}, {z}) is out of reach')\n"
WITHIN = ("def within_limits(q):\n    q = np.asarray(q, dtype=float)\n"
          "    lo, hi = arm.calibration.joint_min_deg, arm.calibration.joint_max_deg\n"
          "    return {}\n")
HOLDS = "def holds(q, kg):\n    t = statics.gravity_torque(arm, q, payload=kg)\n    return {}\n"
CRC = ("def crc8(data):\n    crc = {init}\n    for byte in data:\n        crc ^= byte\n"
       "        for _ in range(8):\n"
       "            crc = ((crc << 1) ^ {poly}) {mask} if crc & 0x80 else (crc << 1) {mask}\n"
       "    return crc\n")
FRAME = ("def frame(seq, verb, *args):\n    body = ' '.join([f'#{{seq}}', verb, *(str(a) for a in args)])\n"
         "    return f'{{body}}*{{{crc}}}\\n'\n")

# check id -> (lab, answer id, right answers, wrong answers)
VARIANTS: dict[str, tuple[str, str, dict[str, str], dict[str, str]]] = {
    "lab1-check-rot-yz": (L1, "lab1-rot-yz", {
        "math instead of numpy": "import math\ndef rot_y(t):\n    c, s = math.cos(math.radians(t)), math.sin(math.radians(t))\n"
                                 "    return [[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]]\n" + ROT_Z,
        "built from rot_x's pattern with np.array of lists": "def rot_y(theta):\n    r = np.radians(theta)\n"
            "    return np.array([[np.cos(r), 0.0, np.sin(r), 0.0], [0.0, 1.0, 0.0, 0.0], [-np.sin(r), 0.0, np.cos(r), 0.0], [0.0, 0.0, 0.0, 1.0]])\n" + ROT_Z,
    }, {
        "the sign of sin flipped": "def rot_y(theta):\n    c, s = np.cos(np.radians(theta)), np.sin(np.radians(theta))\n"
                                   "    return np.array([[c, 0, -s, 0], [0, 1, 0, 0], [s, 0, c, 0], [0, 0, 0, 1.0]])\n" + ROT_Z,
        "degrees for radians": "def rot_y(theta):\n    c, s = np.cos(theta), np.sin(theta)\n"
                               "    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])\n" + ROT_Z,
        "rot_y = kin.rot_y": "rot_y = kin.rot_y\n" + ROT_Z,
        "a wrapper around kin.rot_y": "def rot_y(theta):\n    return kin.rot_y(theta)\n" + ROT_Z,
        "rot_z transposed": "def rot_y(theta):\n    c, s = np.cos(np.radians(theta)), np.sin(np.radians(theta))\n"
            "    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])\n" + ROT_Z.replace("[c, -s", "[c, s").replace("[s, c", "[-s, c"),
    }),
    "lab1-check-trans": (L1, "lab1-trans", {
        "a list of lists": "def trans(dx, dy, dz):\n    return [[1, 0, 0, dx], [0, 1, 0, dy], [0, 0, 1, dz], [0, 0, 0, 1]]\n",
        "np.identity and column assignment": "def trans(dx, dy, dz):\n    m = np.identity(4)\n    m[0, 3], m[1, 3], m[2, 3] = dx, dy, dz\n    return m\n",
    }, {
        "the offsets in the last row": "def trans(dx, dy, dz):\n    m = np.eye(4)\n    m[3, :3] = dx, dy, dz\n    return m\n",
        "the offsets in the last column with a 0 corner": "def trans(dx, dy, dz):\n    m = np.eye(4)\n    m[:, 3] = dx, dy, dz, 0\n    return m\n",
        "trans = kin.trans": "trans = kin.trans\n",
        "dy ignored": "def trans(dx, dy, dz):\n    m = np.eye(4)\n    m[:3, 3] = dx, 0, dz\n    return m\n",
    }),
    "lab1-check-is-rotation": (L1, "lab1-is-rotation", {
        "numpy's bool": IS_ROT.format("np.allclose(m.T @ m, np.eye(3), atol=tol) and abs(np.linalg.det(m) - 1) < tol"),
        "np.isclose on the determinant": IS_ROT.format("np.allclose(m.T @ m, np.eye(3), atol=tol) and np.isclose(np.linalg.det(m), 1, atol=tol)"),
        "m @ m.T instead of m.T @ m": IS_ROT.format("bool(np.allclose(m @ m.T, np.eye(3), atol=tol) and abs(np.linalg.det(m) - 1) <= tol)"),
    }, {
        "the determinant alone": IS_ROT.format("bool(abs(np.linalg.det(m) - 1) <= tol)"),
        "orthonormal alone": IS_ROT.format("np.allclose(m.T @ m, np.eye(3), atol=tol)"),
        "an int, not a bool": IS_ROT.format("int(np.allclose(m.T @ m, np.eye(3)) and abs(np.linalg.det(m) - 1) < tol)"),
        "no tolerance": IS_ROT.format("bool((m.T @ m == np.eye(3)).all() and np.linalg.det(m) == 1)"),
    }),
    "lab1-check-invert": (L1, "lab1-invert", {
        "np.block": "def invert(m):\n    m = np.asarray(m, dtype=float)\n    R, p = m[:3, :3], m[:3, 3:]\n"
                    "    return np.block([[R.T, -R.T @ p], [np.zeros((1, 3)), np.ones((1, 1))]])\n",
        "a loop over rows": "def invert(m):\n    out = np.eye(4)\n    for i in range(3):\n        for j in range(3):\n            out[i, j] = m[j][i]\n"
                            "    for i in range(3):\n        out[i, 3] = -sum(out[i, j] * m[j][3] for j in range(3))\n    return out\n",
    }, {
        "invert = np.linalg.inv": "invert = np.linalg.inv\n",
        "a call of np.linalg.inv": "def invert(m):\n    return np.linalg.inv(np.asarray(m, dtype=float))\n",
        "R.T with +R.T @ p": "def invert(m):\n    m = np.asarray(m, dtype=float)\n    out = np.eye(4)\n    out[:3, :3], out[:3, 3] = m[:3, :3].T, m[:3, :3].T @ m[:3, 3]\n    return out\n",
        "the translation negated only": "def invert(m):\n    m = np.asarray(m, dtype=float)\n    out = m.copy()\n    out[:3, 3] = -m[:3, 3]\n    return out\n",
        "the whole transpose": "def invert(m):\n    return np.asarray(m, dtype=float).T\n",
    }),
    "lab1-check-shoulder-frame": (L1, "lab1-shoulder-frame", {
        "kin's matrices": "def shoulder_frame(theta1, theta2):\n    return kin.trans(0, 0, 63) @ kin.rot_z(theta1) @ kin.rot_y(theta2)\n",
        "np.dot": "def shoulder_frame(theta1, theta2):\n    return np.dot(np.dot(trans(0, 0, 63), rot_z(theta1)), rot_y(theta2))\n",
    }, {
        "the order reversed": "def shoulder_frame(theta1, theta2):\n    return rot_y(theta2) @ rot_z(theta1) @ trans(0, 0, 63)\n",
        "the rotations swapped": "def shoulder_frame(theta1, theta2):\n    return trans(0, 0, 63) @ rot_y(theta2) @ rot_z(theta1)\n",
        "element-wise *": "def shoulder_frame(theta1, theta2):\n    return trans(0, 0, 63) * rot_z(theta1) * rot_y(theta2)\n",
        "kin.link_matrices": "def shoulder_frame(theta1, theta2):\n    return kin.link_matrices([theta1, theta2, 0, 0, 0])[0]\n",
    }),
    "lab3-check-theta1": (L3, "lab3-theta1", {
        "numpy": "def theta1(x, y):\n    return float(np.degrees(np.arctan2(y, x)))\n",
        "0..360 instead of -180..180": "def theta1(x, y):\n    return math.degrees(math.atan2(y, x)) % 360\n",
    }, {
        "atan(y / x)": "def theta1(x, y):\n    return math.degrees(math.atan(y / x))\n",
        "atan2(x, y)": "def theta1(x, y):\n    return math.degrees(math.atan2(x, y))\n",
        "radians": "def theta1(x, y):\n    return math.atan2(y, x)\n",
        "a constant": "def theta1(x, y):\n    return 0.0\n",
    }),
    "lab3-check-side-view-behind": (L3, "lab3-side-view", {
        "atan2 (the solution, numpy)": SV.format(alpha="np.arctan2(h, w)"),
        "atan with the quadrant fixed by hand": SV.format(alpha="(math.atan(h / w) + (math.pi if w < 0 else 0))"),
    }, {
        "atan(h / w)": SV.format(alpha="math.atan(h / w)"),
        "atan2(w, h)": SV.format(alpha="math.atan2(w, h)"),
        "atan2 of |w|": SV.format(alpha="math.atan2(h, abs(w))"),
    }),
    "lab3-check-ik-up": (L3, "lab3-ik-up", {
        "the solution with numpy degrees": IK.format(b="up", guard=REACH, t23="90 - alpha - gamma, 90 - beta", t4="-t2 - t3"),
        "theta4 written out": IK.format(b="up", guard=REACH, t23="90 - alpha - gamma, 90 - beta", t4="-(90 - alpha - gamma) - (90 - beta)"),
    }, {
        "no reach test (math.acos raises by accident)": IK.format(b="up", guard="", t23="90 - alpha - gamma, 90 - beta", t4="-t2 - t3"),
        "theta4 = theta3 (eq. 1.9 as printed)": IK.format(b="up", guard=REACH, t23="90 - alpha - gamma, 90 - beta", t4="t3"),
        "the elbow-down branch": IK.format(b="up", guard=REACH, t23="90 - alpha + gamma, 90 + beta", t4="-t2 - t3"),
        "a4 left tilted": IK.format(b="up", guard=REACH, t23="90 - alpha - gamma, 90 - beta", t4="0.0"),
        "ik_up calls kin.ik": "def ik_up(x, y, z):\n    return kin.ik((x, y, z))\n",
    }),
    "lab3-check-ik-down": (L3, "lab3-ik-down", {
        "the solution": IK.format(b="down", guard=REACH, t23="90 - alpha + gamma, 90 + beta", t4="-t2 - t3"),
        "theta3 off by 360°": IK.format(b="down", guard=REACH, t23="90 - alpha + gamma, 90 + beta - 360", t4="-t2 - t3"),
    }, {
        "elbow up": IK.format(b="down", guard=REACH, t23="90 - alpha - gamma, 90 - beta", t4="-t2 - t3"),
        "only theta3 mirrored": IK.format(b="down", guard=REACH, t23="90 - alpha - gamma, 90 + beta", t4="-t2 - t3"),
        "a4 left tilted": IK.format(b="down", guard=REACH, t23="90 - alpha + gamma, 90 + beta", t4="0.0"),
        "kin.ik(elbow='down')": "def ik_down(x, y, z):\n    return kin.ik((x, y, z), elbow='down')\n",
    }),
    "lab4-check-round-trip": (L4, "lab4-round-trip", {
        "the solution with math.dist": "import math\ndef round_trip_mm(q, elbow='up', ik=kin.ik):\n    p = kin.fk(q)[:3, 3]\n"
                                       "    return math.dist(kin.fk(ik(p, elbow=elbow))[:3, 3], p)\n",
        "np.sqrt of the sum of squares": "def round_trip_mm(q, elbow='up', ik=kin.ik):\n    p = kin.fk(q)[:3, 3]\n"
                                        "    d = kin.fk(ik(p, elbow=elbow))[:3, 3] - p\n    return np.sqrt(np.sum(d * d))\n",
    }, {
        "a constant 0.0": "def round_trip_mm(q, elbow='up', ik=kin.ik):\n    return 0.0\n",
        "the ik argument ignored": "def round_trip_mm(q, elbow='up', ik=kin.ik):\n    p = kin.fk(q)[:3, 3]\n"
                                   "    return float(np.linalg.norm(kin.fk(kin.ik(p, elbow=elbow))[:3, 3] - p))\n",
        "the angles compared, not the points": "def round_trip_mm(q, elbow='up', ik=kin.ik):\n    p = kin.fk(q)[:3, 3]\n"
                                               "    return float(np.linalg.norm(ik(p, elbow=elbow) - np.asarray(q)))\n",
        "kin.round_trip_error": "def round_trip_mm(q, elbow='up', ik=kin.ik):\n    return kin.round_trip_error(q, elbow=elbow)\n",
    }),
    "lab4-check-angles-come-back": (L4, "lab4-angles-come-back", {
        "numpy's bool": "def angles_come_back(q, tol=1e-6):\n    q = np.asarray(q, dtype=float)\n    back = kin.ik(kin.fk(q)[:3, 3])\n"
                        "    return np.all(np.abs((back[:4] - q[:4] + 180) % 360 - 180) <= tol)\n",
        "kin.wrap180": "def angles_come_back(q, tol=1e-6):\n    back = kin.ik(kin.fk(q)[:3, 3])\n"
                       "    return all(abs(kin.wrap180(b - a)) <= tol for a, b in zip(q[:4], back[:4]))\n",
    }, {
        "no wrap": "def angles_come_back(q, tol=1e-6):\n    q = np.asarray(q, dtype=float)\n    back = kin.ik(kin.fk(q)[:3, 3])\n"
                   "    return bool(np.allclose(back[:4], q[:4], atol=tol))\n",
        "positions compared": "def angles_come_back(q, tol=1e-6):\n    p = kin.fk(q)[:3, 3]\n"
                              "    return bool(np.allclose(kin.fk(kin.ik(p))[:3, 3], p, atol=tol))\n",
        "a constant True": "def angles_come_back(q, tol=1e-6):\n    return True\n",
    }),
    "lab5-check-within-limits": (L5, "lab5-within-limits", {
        "numpy's bool": WITHIN.format("np.all((lo <= q) & (q <= hi))"),
        "a loop of Python bools": WITHIN.format("all(a <= x <= b for a, x, b in zip(lo, q, hi))"),
    }, {
        "strict at the limits swapped": WITHIN.format("bool(np.all((lo >= q) | (q >= hi)))"),
        "any instead of all": WITHIN.format("bool(np.any((lo <= q) & (q <= hi)))"),
        "the upper limit alone": WITHIN.format("bool(np.all(q <= hi))"),
        "the first four joints only": WITHIN.format("bool(np.all((lo[:4] <= q[:4]) & (q[:4] <= hi[:4])))"),
    }),
    "lab5-check-holds": (L5, "lab5-holds", {
        "numpy's bool": HOLDS.format("np.all(np.abs(t) <= RATING)"),
        "a Python loop": HOLDS.format("all(abs(x) <= RATING for x in t)"),
    }, {
        "the shoulder alone": HOLDS.format("bool(t[1] <= RATING)"),
        "the sum of the torques": HOLDS.format("bool(np.sum(t) <= RATING)"),
        "the payload ignored": "def holds(q, kg):\n    return bool(np.all(statics.gravity_torque(arm, q) <= RATING))\n",
        "statics.max_payload": "def holds(q, kg):\n    return bool(statics.max_payload(arm, q) >= kg)\n",
    }),
    "lab6-check-crc8": (L6, "lab6-crc8", {
        "numpy's uint8": "def crc8(data):\n    crc = 0\n    for byte in data:\n        crc ^= byte\n        for _ in range(8):\n"
                         "            crc = ((crc << 1) ^ 0x07) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF\n    return np.uint8(crc)\n",
        "a table": "TABLE = []\nfor i in range(256):\n    c = i\n    for _ in range(8):\n        c = ((c << 1) ^ 0x07) & 0xFF if c & 0x80 else (c << 1) & 0xFF\n"
                   "    TABLE.append(c)\ndef crc8(data):\n    crc = 0\n    for byte in data:\n        crc = TABLE[crc ^ byte]\n    return crc\n",
    }, {
        "no 8-bit mask": CRC.format(init="0", poly="0x07", mask=""),
        "the wrong polynomial": CRC.format(init="0", poly="0x31", mask="& 0xFF"),
        "starts at 0xFF": CRC.format(init="0xFF", poly="0x07", mask="& 0xFF"),
        "the protocol's crc8": "def crc8(data):\n    return P.crc8(data)\n",
    }),
    "lab6-check-to-wire": (L6, "lab6-to-wire", {
        "numpy integers": "def to_wire(q):\n    q = np.asarray(q, dtype=float)\n    return tuple(np.sign(q).astype(int) * np.floor(np.abs(q) * 10 + 0.5).astype(int))\n",
        "decimal rounding": "from decimal import Decimal, ROUND_HALF_UP\ndef to_wire(q):\n"
                            "    return tuple(int(Decimal(repr(float(x)) ).scaleb(1).quantize(Decimal(1), rounding=ROUND_HALF_UP)) for x in q)\n",
    }, {
        "Python's round (half to even)": "def to_wire(q):\n    return tuple(round(x * 10) for x in q)\n",
        "int() truncates": "def to_wire(q):\n    return tuple(int(x * 10) for x in q)\n",
        "floats on the wire": "def to_wire(q):\n    return tuple(float(math.floor(abs(x) * 10 + 0.5)) * (1 if x >= 0 else -1) for x in q)\nimport math\n",
        "the protocol's joints_to_wire": "def to_wire(q):\n    return P.joints_to_wire(q)\n",
    }),
    "lab6-check-frame": (L6, "lab6-frame", {
        "format()": FRAME.format(crc='format(crc8(body.encode()), "02X")'),
        "%-formatting": "def frame(seq, verb, *args):\n    body = ' '.join(['#%d' % seq, verb] + [str(a) for a in args])\n"
                        "    return '%s*%02X\\n' % (body, crc8(body.encode()))\n",
    }, {
        "no zero padding": FRAME.format(crc="crc8(body.encode()):X"),
        "lower-case hex": FRAME.format(crc="crc8(body.encode()):02x"),
        "no newline": "def frame(seq, verb, *args):\n    body = ' '.join([f'#{seq}', verb, *(str(a) for a in args)])\n"
                      "    return f'{body}*{crc8(body.encode()):02X}'\n",
        "the protocol's encode_command": "def frame(seq, verb, *args):\n    return P.encode_command(seq, verb, *args).decode()\n",
    }),
}  # fmt: skip


def _ids(kind: str) -> list[tuple[str, str]]:
    return [(cid, label) for cid, (_, _, right, wrong) in VARIANTS.items()
            for label in (right if kind == "right" else wrong)]


def test_every_variant_table_has_two_right_and_three_wrong_answers():
    for cid, (_, _, right, wrong) in VARIANTS.items():
        assert len(right) >= 2 and len(wrong) >= 3, cid


@pytest.mark.parametrize("check_id", list(VARIANTS))
def test_the_solution_passes(check_id):
    name, answer_id, _, _ = VARIANTS[check_id]
    assert verdict(name, answer_id, check_id, None) is None


@pytest.mark.parametrize("check_id, label", _ids("right"))
def test_a_right_answer_written_another_way_passes(check_id, label):
    name, answer_id, right, _ = VARIANTS[check_id]
    failure = verdict(name, answer_id, check_id, right[label])
    assert failure is None, f"{check_id} fails a right answer ({label}): {failure}"


@pytest.mark.parametrize("check_id, label", _ids("wrong"))
def test_a_plausible_wrong_answer_fails(check_id, label):
    name, answer_id, _, wrong = VARIANTS[check_id]
    failure = verdict(name, answer_id, check_id, wrong[label])
    assert isinstance(failure, CheckFailed), f"{check_id} passes a wrong answer ({label})"
    assert "not answered yet" not in str(failure)


SHORTCUTS = [
    ("lab1-check-rot-yz", "rot_y = kin.rot_y", "rot_y uses jerimun.kinematics.rot_y"),
    ("lab1-check-rot-yz", "a wrapper around kin.rot_y", "rot_y uses jerimun.kinematics.rot_y"),
    ("lab1-check-invert", "invert = np.linalg.inv", "invert uses numpy.linalg.inv"),
    ("lab1-check-invert", "a call of np.linalg.inv", "invert uses numpy.linalg.inv"),
    ("lab3-check-ik-up", "ik_up calls kin.ik", "ik_up uses jerimun.kinematics.ik"),
    ("lab4-check-round-trip", "kin.round_trip_error", "round_trip_mm uses jerimun.kinematics.round_trip"),
    ("lab5-check-holds", "statics.max_payload", "holds uses jerimun.statics.max_payload"),
    ("lab6-check-crc8", "the protocol's crc8", "crc8 uses jerimun.protocol.crc8"),
    ("lab6-check-frame", "the protocol's encode_command", "frame uses jerimun.protocol."),
]


@pytest.mark.parametrize("check_id, label, says", SHORTCUTS)
def test_an_answer_calling_what_it_should_write_earns_nothing_and_says_why(check_id, label, says):
    name, answer_id, _, wrong = VARIANTS[check_id]
    failure = verdict(name, answer_id, check_id, wrong[label])
    assert isinstance(failure, CheckFailed) and says in str(failure), failure
    assert "does not allow (write it yourself)" in str(failure)


def test_a_check_with_several_cases_lists_every_failing_case():
    # holds() on the shoulder alone fails more than one of the check's cases: each is named
    _, answer_id, _, wrong = VARIANTS["lab5-check-holds"]
    failure = verdict(L5, answer_id, "lab5-check-holds", HOLDS.format("True"))
    text = str(failure)
    assert "of 6 cases fail" in text and text.count("should be False, got True") >= 2, text
