"""Speed of the arm panel: the in-kernel slider callback, and key press to new pixels.

    .venv/bin/python bench/bench_widgets.py              # both parts
    .venv/bin/python bench/bench_widgets.py --kernel     # the in-kernel part only (no browser)

1. In the kernel: one slider event of ArmPanel (check, FK, artist update, draw_idle, stream to
   the simulated arm) against the bare minimum a live plot needs, one ``set_data_3d`` +
   ``draw_idle`` on the same ipympl canvas class, timed in the same run.  Goal <= 3x.
2. In the browser (JupyterLab, Debian's chromium): a real key press on the base slider to the
   first animation frame whose plot pixels differ, median of N presses, for the panel and for
   a bare notebook (one IntSlider moving one 3D line with set_data_3d + draw_idle) measured in
   the same run.  Goal: median <= 80 ms.

Prints medians; speeds are never asserted in tests.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))


KERNEL_CODE = r"""
import json, statistics, time, warnings
import numpy as np
from ipympl.backend_nbagg import Canvas, FigureManager
from matplotlib.figure import Figure
from jerimun import Arm
from jerimun.widgets import ArmPanel

def median_us(fn, n):
    times = []
    for i in range(n):
        t = time.perf_counter_ns()
        fn(i)
        times.append(time.perf_counter_ns() - t)
    return statistics.median(times) / 1000

# the baseline: one 3D line on an ipympl canvas, moved with set_data_3d + draw_idle
fig = Figure(figsize=(5.4, 4.4), dpi=100)
canvas = Canvas(fig)
with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    FigureManager(canvas, 0)
ax = fig.add_subplot(projection="3d")
(line,) = ax.plot([0, 100, 200], [0, 0, 0], [0, 150, 150])
r, z = np.array([0.0, 100.0, 200.0]), np.array([0.0, 150.0, 150.0])
import ipywidgets as W
bare_slider = W.IntSlider(value=0, min=-90, max=90)

def move(change):
    t = np.radians(change["new"])
    line.set_data_3d(r * np.cos(t), r * np.sin(t), z)
    canvas.draw_idle()

bare_slider.observe(move, names="value")

def from_browser(slider, v):
    # the comm message a slider drag sends, handled as ipywidgets handles it (no echo back)
    slider._handle_msg({"content": {"data": {"method": "update", "state": {"value": v},
                                             "buffer_paths": []}}, "buffers": []})

panel = ArmPanel(link="sim://?baud=0", poll=0)  # the real link to the simulated arm
assert panel.view == "ipympl" and panel.link is not None
values = list(range(-30, 31)) + list(range(29, -30, -1))
slider = panel.joint_sliders[0]

def bare(i):
    from_browser(bare_slider, values[i % len(values)])

def callback(i):
    from_browser(slider, values[i % len(values)])

arm = Arm()
q = np.array([10.0, 10.0, -20.0, 10.0, 30.0])
def interleaved(n):
    # bare and callback alternate, so both meet the same kernel and iopub conditions
    tb, tc = [], []
    for i in range(n):
        t = time.perf_counter_ns(); bare(i); tb.append(time.perf_counter_ns() - t)
        t = time.perf_counter_ns(); callback(i); tc.append(time.perf_counter_ns() - t)
        if i % 50 == 49:
            time.sleep(0.02)  # a slider drag is ~60 events/s, not an endless burst
    return statistics.median(tb) / 1000, statistics.median(tc) / 1000

out = {}
for _ in range(2):  # warm up, then measure
    b, c = interleaved(N)
    out["bare set_data_3d + draw_idle"] = b
    out["panel slider callback (check, FK, artists, draw_idle, stream)"] = c
    out["  of which arm.check"] = median_us(lambda i: arm.check(q, reasons=True), N)
    out["  of which plot.update (FK, artists, draw_idle)"] = median_us(
        lambda i: panel.plot.update(q), N)
    out["  of which link.stream"] = median_us(
        lambda i: panel.link.stream([float(values[i % len(values)]), 10, -20, 10, 30]), N)
sent = panel.sent
panel.close()
assert sent >= N, f"the panel streamed only {sent} events"
print("JSON" + json.dumps(out))
"""


def kernel_part(n: int) -> dict[str, float]:
    """Run the timing inside a real ipykernel, so every comm message really goes out."""
    import json

    from jupyter_client.manager import start_new_kernel

    km, kc = start_new_kernel(kernel_name="python3")
    try:
        text: list[str] = []

        def collect(msg):
            if msg["msg_type"] == "stream":
                text.append(msg["content"]["text"])
            elif msg["msg_type"] == "error":
                text.append("\n".join(msg["content"]["traceback"]))

        kc.execute_interactive(f"N = {n}\n" + KERNEL_CODE, timeout=600, output_hook=collect)
        out = "".join(text)
        if "JSON" not in out:
            raise SystemExit(f"the kernel part failed:\n{out}")
        return json.loads(out.split("JSON", 1)[1].strip().splitlines()[0])
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


BARE_CELL = """import ipywidgets as W, numpy as np, warnings
from matplotlib.figure import Figure
from ipympl.backend_nbagg import Canvas, FigureManager
fig = Figure(figsize=(5.4, 4.4), dpi=100)
canvas = Canvas(fig)
with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    FigureManager(canvas, 0)
canvas.header_visible = canvas.footer_visible = canvas.toolbar_visible = False
canvas.resizable = False
ax = fig.add_subplot(projection="3d")
ax.set_xlim(-180, 460); ax.set_ylim(-320, 320); ax.set_zlim(0, 420)
(line,) = ax.plot([0, 100, 200], [0, 0, 0], [0, 150, 150], lw=6)
r, z = np.array([0.0, 100.0, 200.0]), [0.0, 150.0, 150.0]
slider = W.IntSlider(value=0, min=-90, max=90, description="θ1")
def move(change):
    t = np.radians(change["new"])
    line.set_data_3d(r * np.cos(t), r * np.sin(t), z)
    canvas.draw_idle()
slider.observe(move, names="value")
canvas.add_class("jerimun-plot")
box = W.HBox([canvas, slider])
box.add_class("jerimun-bare")
print("| angles: ready")
box"""


def browser_part(presses: int) -> dict[str, list[float]]:
    import re

    import browser_kit as bk
    import nbformat

    why = bk.missing()
    if why:
        raise SystemExit(f"browser part: {why}")
    scratch = Path(tempfile.mkdtemp(prefix="jerimun-bench-"))
    bk.copy_notebooks(scratch)
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(BARE_CELL)]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, scratch / "notebooks" / "bare-plot.ipynb")
    results: dict[str, list[float]] = {}
    with bk.serve("lab", scratch / "server", root=scratch) as server, bk.browser() as b:
        for name, nbpath, slider_sel in (
            ("bare plot", "notebooks/bare-plot.ipynb", ".jerimun-bare [role=slider]"),
            ("arm panel", bk.START_HERE, ".jerimun-panel [role=slider]"),
        ):
            page = bk.new_page(b, [], width=1400, height=1000)
            page.goto(server.lab_url(nbpath), wait_until="domcontentloaded", timeout=60_000)
            bk.wait_kernel_idle(page)
            bk.run_all(page, "lab")
            page.get_by_text(re.compile(r"\| angles:")).first.wait_for(timeout=90_000)
            bk.wait_canvas_drawn(page)
            if name == "arm panel":
                page.locator(".jerimun-panel").get_by_role("button", name="joints").click()
            handle = page.locator(slider_sel).first
            handle.click()
            time.sleep(1.0)
            got = []
            for i in range(presses + 2):
                key = "ArrowRight" if (i // 4) % 2 == 0 else "ArrowLeft"
                ms = bk.key_to_pixels_ms(page, handle, key)
                if i >= 2:  # the first two warm the path up
                    got.append(ms)
                time.sleep(0.25)  # let the kernel and the browser go idle between presses
            results[name] = got
            page.context.close()
    return results


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kernel", action="store_true", help="the in-kernel part only")
    ap.add_argument("-n", type=int, default=2000, help="slider events per in-kernel figure")
    ap.add_argument("--presses", type=int, default=15, help="key presses per browser figure")
    args = ap.parse_args()

    print("== in the kernel (medians of", args.n, "events) ==")
    k = kernel_part(args.n)
    for what, us in k.items():
        print(f"{what:64s} {us:8.1f} us")
    base = k["bare set_data_3d + draw_idle"]
    panel = k["panel slider callback (check, FK, artists, draw_idle, stream)"]
    print(f"ratio panel / bare: {panel / base:.2f}  (goal <= 3)")
    if args.kernel:
        return 0
    print(f"== in the browser: key press -> changed plot pixels ({args.presses} presses) ==")
    br = browser_part(args.presses)
    for what, ms in br.items():
        bad = sum(1 for v in ms if v < 0)
        ok = [v for v in ms if v >= 0]
        print(
            f"{what:12s} median {statistics.median(ok):6.1f} ms  min {min(ok):6.1f}  "
            f"max {max(ok):6.1f}  (no change within 5 s: {bad})"
        )
    m_panel = statistics.median([v for v in br["arm panel"] if v >= 0])
    m_bare = statistics.median([v for v in br["bare plot"] if v >= 0])
    print(
        f"panel {m_panel:.1f} ms vs bare plot {m_bare:.1f} ms (ratio {m_panel / m_bare:.2f}); "
        f"goal: panel median <= 80 ms"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
