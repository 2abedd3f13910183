"""What the firmware tests share: finding the tools (skip locally, fail in CI) and make."""

from __future__ import annotations

import fcntl
import os
import shutil
import subprocess
import sys
from collections.abc import Iterable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FIRMWARE = ROOT / "firmware"
BUILD = FIRMWARE / "build"


def crc16(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE, the firmware's EEPROM records' check (jm::crc16).

    >>> hex(crc16(b"123456789"))
    '0x29b1'
    """
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def require(tools: Iterable[str], files: Iterable[str] = (), *, what: str, install: str) -> None:
    """Skip (locally) or fail (in CI, env CI set) when a tool or file is missing: the firmware
    is never silently untested where it must be tested."""
    missing = [t for t in tools if shutil.which(t) is None]
    missing += [f for f in files if not os.path.exists(f)]
    if missing:
        msg = (f"{what} missing: {', '.join(missing)}. Install it with "
               f"`apt-get install {install}` (.ci/run does)")
        if os.environ.get("CI"):
            pytest.fail(msg, pytrace=False)
        pytest.skip(msg)


def make_firmware(*targets: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """``make -C firmware <targets>`` under a lock (pytest-xdist workers share the tree)."""
    BUILD.mkdir(exist_ok=True)
    with open(BUILD / ".make.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        r = subprocess.run(
            ["make", "-C", str(FIRMWARE), *targets, f"PYTHON={sys.executable}"],
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    if r.returncode != 0:
        pytest.fail(
            f"make -C firmware {' '.join(targets)} failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
        )
    return r
