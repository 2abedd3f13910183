# ruff: noqa: E501  (the variant table holds answer code as one string per line)
"""Every graded check decides correctly: right answers written differently pass, plausible wrong
answers (and answers that call what they were asked to write) fail.

The labs run in-process (no kernel): each lab's solution runs once up to each check; a variant
answer replaces one answer cell and the cells between it and the check run again on a copy of
that namespace. The blank labs and the kernel-level grading are tested in test_labs.py and
test_grade_labs.py.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from answer_kit import copy_namespace, namespace_before, notebook_cells

from jerimun.checking import CheckFailed

ROOT = Path(__file__).resolve().parent.parent


def verdict(name: str, answer_id: str, check_id: str, answer: str | None) -> BaseException | None:
    """What check ``check_id`` raises when answer ``answer_id`` is ``answer`` (None: the
    solution's own); None when it passes."""
    ns = copy_namespace(namespace_before(name, answer_id))  # one namespace, as in a notebook
    started = False
    for cid, role, code in notebook_cells(name):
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

LINKS = ("def links(q):\n    t1, t2, t3, t4, t5 = q\n    M10 = {m10}\n    M21 = {m21}\n"
         "    M32 = kin.trans(0, 0, arm.a3) @ kin.rot_y(t4)\n    M43 = {m43}\n    return M10, M21, M32, M43\n")
M10 = "kin.trans(0, 0, arm.a1) @ kin.rot_z(t1) @ kin.rot_y(t2)"
M21 = "kin.trans(0, 0, arm.a2) @ kin.rot_y(90 + t3)"
M43 = "kin.trans(0, 0, arm.a4) @ kin.rot_z(t5)"
DH = ("def dh_link(theta, d, a, alpha):\n    return {link}\n\ndef fk_from_dh(q, table):\n    M = np.eye(4)\n"
      "    for theta, row in zip(q, table):\n        M = M @ dh_link({theta}, row['d'], row['a'], row['alpha'])\n    return M\n")
DH_LINK = "kin.rot_z(theta) @ kin.trans(0, 0, d) @ kin.trans(a, 0, 0) @ kin.rot_x(alpha)"
SVF = ("def side_view(w, z):\n    a1, a2, a3 = arm.a1, arm.a2, arm.a3\n    h = {h}\n    k = math.hypot(w, h)\n"
       "    alpha = math.degrees(math.atan2(h, w))\n    beta = {beta}\n    gamma = {gamma}\n    return k, alpha, beta, gamma\n")
BETA = "math.degrees(math.acos((a2**2 + a3**2 - k**2) / (2 * a2 * a3)))"
GAMMA = "math.degrees(math.acos((a2**2 + k**2 - a3**2) / (2 * a2 * k)))"
REACHABLE = "def reachable(x, y, z):\n    k = {k}\n    return {test}\n"
K = "math.hypot(top_view(x, y), z - arm.a1)"
ALL = ("def all_solutions(p):\n    found = []\n    for reach in {reaches}:\n        for tool in {tools}:\n"
       "            for elbow in {elbows}:\n                try:\n"
       "                    q = kin.ik(p, reach=reach, elbow=elbow, tool=tool)\n"
       "                except Unreachable:\n                    continue\n"
       "                if {new}:\n                    found.append(q)\n    return found\n")
BOTH_TOOLS = "('forward', 'backward')"
NEW = "not any(np.allclose((q - s + 180) % 360 - 180, 0, atol=1e-9) for s in found)"
JAC = ("def jacobian(q, h=1e-6):\n    q = np.asarray(q, dtype=float)\n    J = np.zeros((3, 4))\n    for i in range(4):\n"
       "        d = np.zeros(5)\n        d[i] = h\n        J[:, i] = {col}\n    return J\n")
CENTRAL = "(kin.fk(q + d)[:3, 3] - kin.fk(q - d)[:3, 3]) / (2 * h)"
DLS = ("def dls_ik(p, q0, lam=1.0, steps=100):\n    q = np.array(q0, dtype=float)\n    for _ in range({steps}):\n"
       "        e = {e}\n        J = jacobian(q)\n        q[:4] += {step}\n    return q\n")
E_OK = "np.asarray(p, dtype=float) - kin.fk(q)[:3, 3]"
STEP = "J.T @ np.linalg.solve(J @ J.T + lam**2 * np.eye(3), e)"
BM = "def bench_margin(q):\n    pts = arm.joint_positions(q)\n    return {expr}\n"
PS = ("def point_segment_distance(p, a, b):\n    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))\n"
      "    ab = b - a\n    t = {t}\n    return float(np.linalg.norm(p - (a + t * ab)))\n")
FR = ("def first_refused(q0, q1, n=200):\n    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)\n"
      "    for k in range({count}):\n        s = k / {div}\n        if not arm.check(q0 + s * (q1 - q0)):\n"
      "            return {ret}\n    return None\n")
PL = "def payload_lever_cm(q):\n    x, y, z = arm.fk(q)[:3, 3]\n    return {expr}\n"
PR = ("def parse_reply(line):\n    text = line.decode('ascii').rstrip('\\r\\n')\n    body, _, crc = text.rpartition('*')\n"
      "{test}    seq, *words = body[1:].split(' ')\n    return {ret}\n")
PR_TEST = "    if int(crc, 16) != crc8(body.encode()):\n        raise ValueError('bad CRC')\n"
EASED = ("def eased(q0, q1, u):\n    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)\n"
         "    s = {s}\n    return {ret}\n")
GO = "def go_to(link, p, duration=0.5):\n{body}"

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
        "a servo's ±90° hard-coded": "def within_limits(q):\n    q = np.asarray(q, dtype=float)\n"
                                    "    return bool(np.all((-90 <= q) & (q <= 90)) and -90 <= q[2] <= 60)\n",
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
    "lab2-check-links": (L2, "lab2-links", {
        "a tuple of a list": "def links(q):\n    t1, t2, t3, t4, t5 = q\n    return tuple([kin.trans(0, 0, arm.a1) @ kin.rot_z(t1) @ kin.rot_y(t2), kin.trans(0, 0, arm.a2) @ kin.rot_y(90 + t3), kin.trans(0, 0, arm.a3) @ kin.rot_y(t4), kin.trans(0, 0, arm.a4) @ kin.rot_z(t5)])\n",
        "np.dot": LINKS.format(m10="np.dot(np.dot(kin.trans(0, 0, arm.a1), kin.rot_z(t1)), kin.rot_y(t2))", m21=M21, m43=M43),
    }, {
        "the translation last": LINKS.format(m10="kin.rot_z(t1) @ kin.rot_y(t2) @ kin.trans(0, 0, arm.a1)", m21=M21, m43=M43),
        "the elbow's 90° offset left out": LINKS.format(m10=M10, m21="kin.trans(0, 0, arm.a2) @ kin.rot_y(t3)", m43=M43),
        "the gripper's turn left out": LINKS.format(m10=M10, m21=M21, m43="kin.trans(0, 0, arm.a4)"),
        "kin.link_matrices": "def links(q):\n    return tuple(kin.link_matrices(q))\n",
        "the lengths typed in (right only for the default arm)": LINKS.format(m10="kin.trans(0, 0, 63) @ kin.rot_z(t1) @ kin.rot_y(t2)", m21="kin.trans(0, 0, 145) @ kin.rot_y(90 + t3)", m43="kin.trans(0, 0, 110) @ kin.rot_z(t5)"),
    }),
    "lab2-check-tool-position": (L2, "lab2-tool-position", {
        "np.linalg.multi_dot": "def tool_position(q):\n    return np.linalg.multi_dot(links(q))[:3, 3]\n",
        "functools.reduce": "import functools\ndef tool_position(q):\n    return list(functools.reduce(np.matmul, links(q))[:3, 3])\n",
    }, {
        "the order reversed": "def tool_position(q):\n    M10, M21, M32, M43 = links(q)\n    return (M43 @ M32 @ M21 @ M10)[:3, 3]\n",
        "the last row": "def tool_position(q):\n    M10, M21, M32, M43 = links(q)\n    return (M10 @ M21 @ M32 @ M43)[3, :3]\n",
        "the wrist, not the tool": "def tool_position(q):\n    M10, M21, M32, M43 = links(q)\n    return (M10 @ M21 @ M32)[:3, 3]\n",
        "kin.fk": "def tool_position(q):\n    return kin.fk(q)[:3, 3]\n",
    }),
    "lab2-check-joint-points": (L2, "lab2-joint-points", {
        "a list of arrays": "def joint_points(q):\n    points, M = [np.zeros(3)], np.eye(4)\n    for link in links(q):\n        M = M @ link\n        points.append(M[:3, 3].copy())\n    return points\n",
        "products by index": "def joint_points(q):\n    ms = links(q)\n    return np.array([np.zeros(3)] + [np.linalg.multi_dot([np.eye(4), *ms[:i + 1]])[:3, 3] for i in range(4)])\n",
    }, {
        "no base point": "def joint_points(q):\n    points, M = [], np.eye(4)\n    for link in links(q):\n        M = M @ link\n        points.append(M[:3, 3])\n    return np.array(points)\n",
        "each link alone": "def joint_points(q):\n    return np.array([np.zeros(3)] + [link[:3, 3] for link in links(q)])\n",
        "the product in the wrong order": "def joint_points(q):\n    points, M = [np.zeros(3)], np.eye(4)\n    for link in links(q):\n        M = link @ M\n        points.append(M[:3, 3])\n    return np.array(points)\n",
        "kin.joint_positions": "def joint_points(q):\n    return kin.joint_positions(q)\n",
    }),
    "lab2-check-dh": (L2, "lab2-dh", {
        "one translation": DH.format(link="kin.rot_z(theta) @ kin.trans(a, 0, d) @ kin.rot_x(alpha)", theta="theta + row['offset']"),
        "np.dot": DH.format(link="np.dot(np.dot(np.dot(kin.rot_z(theta), kin.trans(0, 0, d)), kin.trans(a, 0, 0)), kin.rot_x(alpha))", theta="row['offset'] + theta"),
    }, {
        "the offsets left out": DH.format(link=DH_LINK, theta="theta"),
        "rot_x first": DH.format(link="kin.rot_x(alpha) @ kin.trans(a, 0, 0) @ kin.trans(0, 0, d) @ kin.rot_z(theta)", theta="theta + row['offset']"),
        "d and a swapped": DH.format(link="kin.rot_z(theta) @ kin.trans(0, 0, a) @ kin.trans(d, 0, 0) @ kin.rot_x(alpha)", theta="theta + row['offset']"),
        "kin.fk": DH.format(link=DH_LINK, theta="theta + row['offset']") + "fk_from_dh = kin.fk\n",
    }),
    "lab3-check-atan-counterexample": (L3, "lab3-atan-counterexample", {
        "behind and right": "def atan_counterexample():\n    return (-100.0, -50.0)\n",
        "integers": "def atan_counterexample():\n    return [-1, 1]\n",
    }, {
        "in front": "def atan_counterexample():\n    return (100.0, 50.0)\n",
        "on the y axis": "def atan_counterexample():\n    return (0.0, 100.0)\n",
        "in front, below the x axis": "def atan_counterexample():\n    return (100.0, -50.0)\n",
    }),
    "lab3-check-top-view": (L3, "lab3-top-view", {
        "np.hypot": "def top_view(x, y):\n    return float(np.hypot(x, y)) - arm.a4\n",
        "math.sqrt": "def top_view(x, y):\n    return math.sqrt(x * x + y * y) - arm.a4\n",
    }, {
        "a4 typed in as 110 (right only for the default arm)": "def top_view(x, y):\n    return math.sqrt(x * x + y * y) - 110\n",
        "a4 left out": "def top_view(x, y):\n    return math.hypot(x, y)\n",
        "abs of the result": "def top_view(x, y):\n    return abs(math.hypot(x, y) - arm.a4)\n",
        "x + y": "def top_view(x, y):\n    return x + y - arm.a4\n",
        "a3 for a4": "def top_view(x, y):\n    return math.hypot(x, y) - arm.a3\n",
    }),
    "lab3-check-side-view": (L3, "lab3-side-view", {
        "numpy": SVF.format(h="z - a1", beta="np.degrees(np.arccos((a2**2 + a3**2 - k**2) / (2 * a2 * a3)))", gamma="np.degrees(np.arccos((a2**2 + k**2 - a3**2) / (2 * a2 * k)))"),
        "gamma from the sum of angles": SVF.format(h="z - a1", beta=BETA, gamma="180 - beta - math.degrees(math.acos((a3**2 + k**2 - a2**2) / (2 * a3 * k)))"),
    }, {
        "beta and gamma swapped": SVF.format(h="z - a1", beta=GAMMA, gamma=BETA),
        "radians": SVF.format(h="z - a1", beta="math.acos((a2**2 + a3**2 - k**2) / (2 * a2 * a3))", gamma="math.acos((a2**2 + k**2 - a3**2) / (2 * a2 * k))"),
        "h = z (a1 left out)": SVF.format(h="z", beta=BETA, gamma=GAMMA),
        "a2 and a3 swapped in gamma": SVF.format(h="z - a1", beta=BETA, gamma="math.degrees(math.acos((a3**2 + k**2 - a2**2) / (2 * a3 * k)))"),
    }),
    "lab3-check-reachable": (L3, "lab3-reachable", {
        "squares, numpy's bool": REACHABLE.format(k=K, test="np.logical_and((arm.a2 - arm.a3)**2 <= k * k, k * k <= (arm.a2 + arm.a3)**2)"),
        "two ifs": "def reachable(x, y, z):\n    k = math.hypot(top_view(x, y), z - arm.a1)\n    if k > arm.a2 + arm.a3:\n        return False\n    if k < abs(arm.a2 - arm.a3):\n        return False\n    return True\n",
    }, {
        "the upper bound alone": REACHABLE.format(k=K, test="k <= arm.a2 + arm.a3"),
        "a4 left out": REACHABLE.format(k="math.hypot(math.hypot(x, y), z - arm.a1)", test="abs(arm.a2 - arm.a3) <= k <= arm.a2 + arm.a3"),
        "a1 left out": REACHABLE.format(k="math.hypot(top_view(x, y), z)", test="abs(arm.a2 - arm.a3) <= k <= arm.a2 + arm.a3"),
        "a constant True": "def reachable(x, y, z):\n    return True\n",
    }),
    "lab4-check-all-solutions": (L4, "lab4-all-solutions", {
        "reach innermost, kin.wrap180": ALL.format(reaches="('back', 'front')", tools="('backward', 'forward')", elbows="('down', 'up')", new="all(np.abs(kin.wrap180(q - s)).max() > 1e-9 for s in found)").replace("for reach in ('back', 'front'):\n        for tool in ('backward', 'forward'):\n            for elbow in ('down', 'up'):", "for elbow in ('down', 'up'):\n        for tool in ('backward', 'forward'):\n            for reach in ('back', 'front'):"),
        "tuples rounded": ALL.format(reaches="['front', 'back']", tools="['forward', 'backward']", elbows="['up', 'down']", new="tuple(np.round(kin.wrap180(q), 6)) not in {tuple(np.round(kin.wrap180(s), 6)) for s in found}"),
        "kin.BRANCHES": "def all_solutions(p):\n    found = []\n    for name in kin.BRANCHES:\n        reach, elbow, tool = name.split('/')\n        try:\n"
                        "            q = kin.ik(p, reach=reach, elbow=elbow, tool=tool)\n        except Unreachable:\n            continue\n"
                        f"        if {NEW}:\n            found.append(q)\n    return found\n",
    }, {
        "the four tool-forward branches only (before tool=)": ALL.format(reaches="('front', 'back')", tools="('forward',)", elbows="('up', 'down')", new=NEW),
        "elbow up only": ALL.format(reaches="('front', 'back')", tools=BOTH_TOOLS, elbows="('up',)", new=NEW),
        "front only": ALL.format(reaches="('front',)", tools=BOTH_TOOLS, elbows="('up', 'down')", new=NEW),
        "duplicates kept": ALL.format(reaches="('front', 'back')", tools=BOTH_TOOLS, elbows="('up', 'down')", new="True"),
        "the first one only": "def all_solutions(p):\n    try:\n        return [kin.ik(p)]\n    except Unreachable:\n        return []\n",
        "kin.ik_all": "def all_solutions(p):\n    return kin.ik_all(p)\n",
    }),
    "lab4-check-position-error": (L4, "lab4-position-error", {
        "math.dist": "import math\ndef position_error(ik_function, q):\n    p = kin.fk(q)[:3, 3]\n    return math.dist(kin.fk(ik_function(p))[:3, 3], p)\n",
        "sum of squares": "def position_error(ik_function, q):\n    p = kin.fk(q)[:3, 3]\n    d = kin.fk(ik_function(p))[:3, 3] - p\n    return float(np.sqrt(d @ d))\n",
    }, {
        "ik_function ignored": "def position_error(ik_function, q):\n    p = kin.fk(q)[:3, 3]\n    return float(np.linalg.norm(kin.fk(kin.ik(p))[:3, 3] - p))\n",
        "squared": "def position_error(ik_function, q):\n    p = kin.fk(q)[:3, 3]\n    d = kin.fk(ik_function(p))[:3, 3] - p\n    return float(d @ d)\n",
        "the angles compared": "def position_error(ik_function, q):\n    return float(np.linalg.norm(ik_function(kin.fk(q)[:3, 3]) - np.asarray(q)))\n",
        "a constant 0": "def position_error(ik_function, q):\n    return 0.0\n",
    }),
    "lab4-check-jacobian": (L4, "lab4-jacobian", {
        "np.eye steps": "def jacobian(q, h=1e-6):\n    q = np.asarray(q, dtype=float)\n    return np.column_stack([(kin.fk(q + h * e)[:3, 3] - kin.fk(q - h * e)[:3, 3]) / (2 * h) for e in np.eye(5)[:4]])\n",
        "copies of q": "def jacobian(q, h=1e-6):\n    q = np.asarray(q, dtype=float)\n    J = np.zeros((3, 4))\n    for i in range(4):\n        a, b = q.copy(), q.copy()\n        a[i] += h\n        b[i] -= h\n        J[:, i] = (kin.fk(a)[:3, 3] - kin.fk(b)[:3, 3]) / (2 * h)\n    return J\n",
    }, {
        "forward differences (the text asks for central ones)": JAC.format(col="(kin.fk(q + d)[:3, 3] - kin.fk(q)[:3, 3]) / h"),
        "divided by h, not 2h": JAC.format(col="(kin.fk(q + d)[:3, 3] - kin.fk(q - d)[:3, 3]) / h"),
        "per radian": JAC.format(col=CENTRAL + " * 180 / np.pi"),
        "transposed": "def jacobian(q, h=1e-6):\n    q = np.asarray(q, dtype=float)\n    return np.array([(kin.fk(q + h * e)[:3, 3] - kin.fk(q - h * e)[:3, 3]) / (2 * h) for e in np.eye(5)[:4]])\n",
        "the next joint": JAC.format(col=CENTRAL).replace("d[i] = h", "d[i + 1] = h"),
    }),
    "lab4-check-dls": (L4, "lab4-dls", {
        "np.linalg.inv": DLS.format(steps="steps", e=E_OK, step="J.T @ np.linalg.inv(J @ J.T + lam**2 * np.eye(3)) @ e"),
        "stops when close": DLS.format(steps="steps", e=E_OK, step=STEP).replace("        J = jacobian(q)\n", "        if np.linalg.norm(e) < 1e-12:\n            break\n        J = jacobian(q)\n"),
    }, {
        "the error's sign flipped": DLS.format(steps="steps", e="kin.fk(q)[:3, 3] - np.asarray(p, dtype=float)", step=STEP),
        "five steps": DLS.format(steps="5", e=E_OK, step=STEP),
        "the transpose alone, no damping": DLS.format(steps="steps", e=E_OK, step="1e-6 * J.T @ e"),
        "kin.ik": "def dls_ik(p, q0, lam=1.0, steps=100):\n    return kin.ik(p)\n",
    }),
    "lab5-check-bench-margin": (L5, "lab5-bench-margin", {
        "a loop": "def bench_margin(q):\n    pts = arm.joint_positions(q)\n    best = float('inf')\n    for a, b, r in CAPSULES.values():\n        best = min(best, pts[a][2] - r - CLEARANCE, pts[b][2] - r - CLEARANCE)\n    return best\n",
        "numpy": BM.format(expr="float(np.min([min(pts[a, 2], pts[b, 2]) - r for a, b, r in CAPSULES.values()]) - CLEARANCE)"),
    }, {
        "no clearance": BM.format(expr="min(min(pts[a][2], pts[b][2]) - r for a, b, r in CAPSULES.values())"),
        "no radius": BM.format(expr="min(min(pts[a][2], pts[b][2]) - CLEARANCE for a, b, r in CAPSULES.values())"),
        "the higher end": BM.format(expr="min(max(pts[a][2], pts[b][2]) - r - CLEARANCE for a, b, r in CAPSULES.values())"),
        "the kit's margins": "def bench_margin(q):\n    return min(v for k, v in arm.check(q).margins.items() if k.endswith('above the bench'))\n",
    }),
    "lab5-check-point-segment": (L5, "lab5-point-segment", {
        "branches": "def point_segment_distance(p, a, b):\n    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))\n    ab = b - a\n    if not ab.any():\n        return float(np.linalg.norm(p - a))\n    t = np.dot(p - a, ab) / np.dot(ab, ab)\n"
                    "    if t <= 0:\n        return float(np.linalg.norm(p - a))\n    if t >= 1:\n        return float(np.linalg.norm(p - b))\n    return float(np.linalg.norm(p - (a + t * ab)))\n",
        # (a = b, a segment of length zero, is a point: the text's hint warns of the 0 / 0)
        "min and max": PS.format(t="max(0.0, min(1.0, float((p - a) @ ab / (ab @ ab)))) if ab @ ab else 0.0"),
    }, {
        "not clamped (the whole line)": PS.format(t="np.dot(p - a, ab) / np.dot(ab, ab)"),
        "not divided by |ab|²": PS.format(t="np.clip(np.dot(p - a, ab), 0.0, 1.0)"),
        "clamped to [-1, 1]": PS.format(t="np.clip(np.dot(p - a, ab) / np.dot(ab, ab), -1.0, 1.0)"),
        "the nearer end": "def point_segment_distance(p, a, b):\n    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))\n    return float(min(np.linalg.norm(p - a), np.linalg.norm(p - b)))\n",
    }),
    "lab5-check-first-refused": (L5, "lab5-first-refused", {
        "a loop": FR.format(count="n + 1", div="n", ret="s"),
        "np.argmax": "def first_refused(q0, q1, n=200):\n    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)\n    s = np.linspace(0, 1, n + 1)\n"
                     "    bad = ~arm.check(q0 + s[:, None] * (q1 - q0)).ok\n    return float(s[np.argmax(bad)]) if bad.any() else None\n",
    }, {
        "only the target": "def first_refused(q0, q1, n=200):\n    return None if arm.check(q1) else 1.0\n",
        "the step number": FR.format(count="n + 1", div="n", ret="k"),
        "the last valid pose": FR.format(count="n + 1", div="n", ret="s - 1 / n"),
        "ten steps, n ignored": FR.format(count="11", div="10", ret="s"),
    }),
    "lab5-check-payload-lever": (L5, "lab5-payload-lever", {
        "math.hypot": "import math\ndef payload_lever_cm(q):\n    x, y, _ = arm.fk(q)[:3, 3]\n    return math.hypot(x, y) / 10\n",
        "the norm of the first two": "def payload_lever_cm(q):\n    return np.linalg.norm(arm.fk(q)[:2, 3]) / 10\n",
    }, {
        "in mm": PL.format(expr="float(np.hypot(x, y))"),
        "with the height": PL.format(expr="float(np.linalg.norm([x, y, z])) / 10"),
        "the wrist, not the tool": "def payload_lever_cm(q):\n    x, y, _ = arm.joint_positions(q)[3]\n    return float(np.hypot(x, y)) / 10\n",
        "from statics": "def payload_lever_cm(q):\n    t1, t0 = statics.gravity_torque(arm, q, payload=1.0)[1], statics.gravity_torque(arm, q)[1]\n    return abs(t1 - t0)\n",
    }),
    "lab6-check-parse-reply": (L6, "lab6-parse-reply", {
        "partition and a list": PR.format(test=PR_TEST, ret="int(seq), list(words)"),
        "a regex": "import re\ndef parse_reply(line):\n    m = re.fullmatch(rb'(\\$(\\d+) ([^*]*))\\*([0-9A-F]{2})\\r?\\n?', line)\n"
                   "    if not m or int(m.group(4), 16) != crc8(m.group(1)):\n        raise ValueError('damaged')\n    return int(m.group(2)), m.group(3).decode().split(' ')\n",
    }, {
        "the CRC not checked": PR.format(test="", ret="int(seq), words"),
        "the sequence number as text": PR.format(test=PR_TEST, ret="seq, words"),
        "the CRC over the body without '$'": PR.format(test=PR_TEST.replace("crc8(body.encode())", "crc8(body[1:].encode())"), ret="int(seq), words"),
        "the CRC kept in the words": "def parse_reply(line):\n    text = line.decode('ascii').rstrip('\\r\\n')\n    body, _, crc = text.rpartition('*')\n"
                                     "    if int(crc, 16) != crc8(body.encode()):\n        raise ValueError('bad CRC')\n    seq, *words = text[1:].split(' ')\n    return int(seq), words\n",
    }),
    "lab6-check-eased": (L6, "lab6-eased", {
        "a list": "def eased(q0, q1, u):\n    s = u * u * (3 - 2 * u)\n    return [a + (b - a) * s for a, b in zip(q0, q1)]\n",
        "np.polyval": EASED.format(s="np.polyval([-2, 3, 0, 0], u)", ret="q0 + s * (q1 - q0)"),
    }, {
        "linear": EASED.format(s="u", ret="q0 + (q1 - q0) * s"),
        "u squared": EASED.format(s="u**2", ret="q0 + (q1 - q0) * s"),
        "q0 and q1 swapped": EASED.format(s="3 * u**2 - 2 * u**3", ret="q1 + (q0 - q1) * s"),
        "3u - 2u²": EASED.format(s="3 * u - 2 * u**2", ret="q0 + (q1 - q0) * s"),
    }),
    "lab6-check-go-to": (L6, "lab6-go-to", {
        "no near pose": GO.format(body="    link.move(arm.ik(p, valid_only=True), duration=duration)\n    return link.state().pose\n"),
        "the pose read once": GO.format(body="    q = arm.ik(p, valid_only=True, near=link.state().pose)\n    link.move(q, duration=duration)\n    pose = link.state().pose\n    return pose\n"),
    }, {
        "the commanded pose returned": GO.format(body="    q = arm.ik(p, valid_only=True)\n    link.move(q, duration=duration)\n    return q\n"),
        "never moves": GO.format(body="    arm.ik(p, valid_only=True)\n    return link.state().pose\n"),
        "Unreachable swallowed": GO.format(body="    try:\n        link.move(arm.ik(p, valid_only=True), duration=duration)\n    except Exception:\n        pass\n    return link.state().pose\n"),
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
    assert "of 8 cases fail" in text and text.count("should be False, got True") >= 2, text
