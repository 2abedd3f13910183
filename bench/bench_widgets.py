"""Speed of the arm panel: the in-kernel slider callback, key press to new pixels, a burst.

    .venv/bin/python bench/bench_widgets.py              # every part
    .venv/bin/python bench/bench_widgets.py --kernel     # the in-kernel part only (no browser)

1. In the kernel: one slider event of ArmPanel with its browser view (check, FK, the ~400-byte
   pose message, the light, stream to the simulated arm) and with its ipympl view (check, FK,
   artist update, draw_idle, stream), against the bare minimum a live matplotlib plot needs,
   one ``set_data_3d`` + ``draw_idle`` on the same ipympl canvas class, all in the same run.
   Goals: browser-view callback <= 1 ms; ipympl callback <= 3x the bare plot.
2. In the browser (JupyterLab, Debian's chromium): a real key press on the base slider to the
   first animation frame whose plot pixels differ, median of N presses, for the browser view,
   the ipympl panel and a bare ipympl notebook, measured in the same run.  For the browser
   view also the key press to the first frame drawn from the kernel's checked pose.  Goal:
   browser view median <= 30 ms and >= 4x faster than the ipympl panel.
3. A burst on the browser view: 50 key presses a second for 10 s; each press's lag to the
   picture that shows it; goal: median lag of the last second <= 1.5x that of the first.
4. A mouse drag of the base slider's handle (60 moves a second, as a mouse sends them) on
   the browser view in JupyterLab, Notebook 7 and Voila: each move that changes the slider's
   value, to the first frame that shows that value, and to the first frame whose verdict
   (colour, reasons) is the kernel's answer for it.  Key presses too in Voila (Notebook 7
   keeps arrow keys for its own shortcuts, so there a teacher drags).

How pixels are detected: in the page, a capture-phase ``keydown`` listener takes
``performance.now()``; then each ``requestAnimationFrame`` callback reads the plot's canvas
(``getImageData``, every pixel) and hashes its RGB values; the first frame whose hash differs
from the hash taken before the key press ends the measurement.  The browser view's canvas also
carries ``data-drawn`` (the kernel's pose number, or "pending" for a slider's pose drawn before
the kernel's answer) and ``data-q0`` (θ1 drawn), written by the same draw call: they tell which
press a picture shows, and whether it is the kernel's checked pose.  For a drag, a
capture-phase ``pointermove`` listener takes the time and a ``MutationObserver`` on the
handle's ``aria-valuenow`` pairs it with the value that move gave the slider.

Prints medians; speeds are never asserted in tests.
"""

from __future__ import annotations

import argparse
import bisect
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

import browser_kit as bk  # noqa: E402  (tests/ is put on the path just above)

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

panel = ArmPanel(link="sim://?baud=0", poll=0, view="matplotlib")  # the real simulated arm
assert panel.view == "ipympl" and panel.link is not None
view_panel = ArmPanel(link="sim://?baud=0", poll=0)  # the browser view (the default)
assert view_panel.view == "browser" and view_panel.link is not None
values = list(range(-30, 31)) + list(range(29, -30, -1))
slider = panel.joint_sliders[0]

def bare(i):
    from_browser(bare_slider, values[i % len(values)])

def callback(i):
    from_browser(slider, values[i % len(values)])

def view_callback(i):
    from_browser(view_panel.joint_sliders[0], values[i % len(values)])

arm = Arm()
q = np.array([10.0, 10.0, -20.0, 10.0, 30.0])
def interleaved(n):
    # the three alternate, so all meet the same kernel and iopub conditions
    tb, tc, tv = [], [], []
    for i in range(n):
        t = time.perf_counter_ns(); bare(i); tb.append(time.perf_counter_ns() - t)
        t = time.perf_counter_ns(); callback(i); tc.append(time.perf_counter_ns() - t)
        t = time.perf_counter_ns(); view_callback(i); tv.append(time.perf_counter_ns() - t)
        if i % 50 == 49:
            time.sleep(0.02)  # a slider drag is ~60 events/s, not an endless burst
    return (statistics.median(tb) / 1000, statistics.median(tc) / 1000,
            statistics.median(tv) / 1000)

out = {}
for _ in range(2):  # warm up, then measure
    b, c, v = interleaved(N)
    out["bare set_data_3d + draw_idle"] = b
    out["panel slider callback (check, FK, artists, draw_idle, stream)"] = c
    out["browser-view panel slider callback (check, FK, pose message, stream)"] = v
    out["  of which arm.check"] = median_us(lambda i: arm.check(q, reasons=True), N)
    out["  of which plot.update (FK, artists, draw_idle)"] = median_us(
        lambda i: panel.plot.update(q), N)
    out["  of which view.update (FK, pose message)"] = median_us(
        lambda i: view_panel.plot.update(q), N)
    out["  of which link.stream"] = median_us(
        lambda i: panel.link.stream([float(values[i % len(values)]), 10, -20, 10, 30]), N)
sent, vsent = panel.sent, view_panel.sent
panel.close()
view_panel.close()
assert sent >= N and vsent >= N, f"the panels streamed only {sent} and {vsent} events"
with open(OUT, "w") as f:
    json.dump(out, f)
"""


def kernel_part(n: int) -> dict[str, float]:
    """Run the timing inside a real ipykernel, so every comm message really goes out.

    The kernel writes its figures to a file and the bench waits for the shell channel's
    reply: thousands of comm messages can overflow iopub, whose PUB socket then drops
    messages (once it dropped the "idle" status an iopub-driven wait needs, and hung)."""
    import json

    from jupyter_client.manager import start_new_kernel

    km, kc = start_new_kernel(kernel_name="python3")
    out = Path(tempfile.mkdtemp(prefix="jerimun-bench-")) / "kernel.json"
    try:
        msg_id = kc.execute(f"N = {n}\nOUT = {str(out)!r}\n" + KERNEL_CODE)
        while True:
            reply = kc.get_shell_msg(timeout=900)
            if reply["parent_header"].get("msg_id") == msg_id:
                break
        content = reply["content"]
        if content["status"] != "ok":
            raise SystemExit("the kernel part failed:\n" + "\n".join(content.get("traceback", [])))
        return json.loads(out.read_text())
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


MPL_NB = "notebooks/start-here-matplotlib.ipynb"


def _notebooks(scratch: Path) -> None:
    """The bare plot, and the start-here notebook with the panel's ipympl view, beside the
    start-here notebook itself (the browser view)."""
    bk.copy_notebooks(scratch)
    bk.write_notebook(scratch / "notebooks" / "bare-plot.ipynb", BARE_CELL)
    text = (scratch / bk.START_HERE).read_text(encoding="utf-8")
    if text.count("ArmPanel(link=PORT)") != 1:
        raise SystemExit(
            "the start-here notebook no longer builds its panel with ArmPanel(link=PORT)"
        )
    mpl = text.replace("ArmPanel(link=PORT)", 'ArmPanel(link=PORT, view=\\"matplotlib\\")')
    (scratch / MPL_NB).write_text(mpl, encoding="utf-8")


def _open(b, server, nbpath: str, joints: bool, kind: str = "lab"):
    """Open a notebook in JupyterLab, Notebook 7 or Voila, run it, show joint mode."""
    page = bk.new_page(b, [], width=1400, height=1000)
    if kind == "voila":
        page.goto(server.url, wait_until="domcontentloaded", timeout=60_000)
    else:
        url = server.lab_url(nbpath) if kind == "lab" else server.notebook7_url(nbpath)
        page.goto(url, wait_until="domcontentloaded", timeout=60_000)
        if kind == "lab":
            bk.wait_kernel_idle(page)
        else:  # Notebook 7 may ask which kernel: take the one offered
            try:
                page.get_by_role("button", name="Select", exact=True).click(timeout=10_000)
            except Exception:  # noqa: BLE001  (no dialog: the kernel was already chosen)
                pass
            page.get_by_role("menuitem", name="Run", exact=True).wait_for(timeout=60_000)
        bk.run_all(page, kind)
    page.get_by_text(re.compile(r"\| angles:")).first.wait_for(timeout=90_000)
    bk.wait_canvas_drawn(page)
    if joints:
        page.locator(".jerimun-panel").get_by_role("button", name="joints").click()
    return page


def _presses(page, handle, name: str, presses: int, results: dict[str, Any]) -> None:
    """Key presses on the base slider, each to changed pixels (and, for the browser view, to
    the kernel's checked pose drawn), into ``results[name]``."""
    got, checked = [], []
    for i in range(presses + 2):
        key = "ArrowRight" if (i // 4) % 2 == 0 else "ArrowLeft"
        if name.startswith("browser view"):
            ms = bk.view_key_latency_ms(page, handle, key)
            if i >= 2:
                got.append(ms["pixels"])
                checked.append(ms["checked"])
        else:
            ms = bk.key_to_pixels_ms(page, handle, key)
            if i >= 2:  # the first two warm the path up
                got.append(ms)
        time.sleep(0.25)  # let the kernel and the browser go idle between presses
    results[name] = got
    if checked:
        results[name + ", kernel's checked pose"] = checked


NB7_COPY = "notebooks/00-start-here-notebook7.ipynb"  # its own copy: its own kernel


def browser_part(presses: int, burst_s: float, rate: float, drag_s: float) -> dict[str, Any]:
    why = bk.missing()
    if why:
        raise SystemExit(f"browser part: {why}")
    scratch = Path(tempfile.mkdtemp(prefix="jerimun-bench-"))
    _notebooks(scratch)
    bk.copy_notebooks(scratch, {NB7_COPY: bk.START_HERE})
    results: dict[str, Any] = {"drag": {}}
    slider = ".jerimun-panel [role=slider]"
    with bk.serve("lab", scratch / "server", root=scratch) as server, bk.browser() as b:
        for name, nbpath, slider_sel in (
            ("bare plot", "notebooks/bare-plot.ipynb", ".jerimun-bare [role=slider]"),
            ("ipympl panel", MPL_NB, slider),
            ("browser view", bk.START_HERE, slider),
        ):
            page = _open(b, server, nbpath, joints=name != "bare plot")
            handle = page.locator(slider_sel).first
            handle.click()
            time.sleep(1.0)
            _presses(page, handle, name, presses, results)
            if name == "browser view" and burst_s > 0:
                time.sleep(1.0)
                results["burst"] = burst(page, handle, burst_s, rate)
            if name == "browser view" and drag_s > 0:
                time.sleep(1.0)
                results["drag"]["JupyterLab"] = drag(page, handle, drag_s)
            page.context.close()
        if drag_s > 0:  # Notebook 7, served by the same server
            page = _open(b, server, NB7_COPY, joints=True, kind="notebook")
            handle = page.locator(slider).first
            time.sleep(1.0)
            results["drag"]["Notebook 7"] = drag(page, handle, drag_s)
            page.context.close()
    with bk.serve("voila", scratch / "voila", root=scratch) as server, bk.browser() as b:
        page = _open(b, server, bk.START_HERE, joints=True, kind="voila")
        handle = page.locator(slider).first
        handle.click()
        time.sleep(1.0)
        _presses(page, handle, "browser view, Voila", presses, results)
        if drag_s > 0:
            time.sleep(1.0)
            results["drag"]["Voila"] = drag(page, handle, drag_s)
        page.context.close()
    return results


def burst(page, handle, seconds: float, rate: float) -> dict[str, Any]:
    """``rate`` key presses a second for ``seconds`` on the base slider; per press, the lag to
    the first frame that shows it (its θ1 stamp, pixels changed) and to the first frame drawn
    from the kernel's checked pose that has caught up with it."""
    lo, hi = (float(handle.get_attribute(k)) for k in ("aria-valuemin", "aria-valuemax"))
    v = float(handle.get_attribute("aria-valuenow"))
    n = int(round(seconds * rate))
    keys, want = [], []
    for i in range(n):  # 60 steps one way, 60 back, within the slider's range
        step = 1 if (i // 60) % 2 == 0 else -1
        keys.append("ArrowRight" if step > 0 else "ArrowLeft")
        v = min(hi, max(lo, v + step))
        want.append(v)
    handle.focus()
    page.evaluate(bk.BURST_RECORDER_JS, [".jerimun-plot", None])
    t0 = time.perf_counter()
    for i, key in enumerate(keys):
        delay = t0 + i / rate - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        page.keyboard.press(key)
    time.sleep(2.0)  # let the last answers land
    rec = page.evaluate(bk.STOP_RECORDER_JS)
    final = float(handle.get_attribute("aria-valuenow"))
    kt, frames = rec["keys"], rec["frames"]
    if len(kt) != n or final != want[-1]:
        raise SystemExit(f"burst: {len(kt)} keydowns of {n}, slider at {final} not {want[-1]}")

    # during a drag the freshest slider pose is drawn at once and takes its colour from the
    # kernel's latest answer: the verdict lag is to the first frame whose answer is for this
    # press or a later one
    pixels = follow_lags(kt, want, frames, verdict=False)
    checked = follow_lags(kt, want, frames, verdict=True)
    return {"presses": n, **_seconds(kt, pixels, checked)}


def _seconds(times: list[float], pixels: list[float], verdict: list[float]) -> dict[str, Any]:
    """Median lags (ms) of the first second, the last second and all of them; the rate."""

    def med(xs: list[float], idx: list[int]) -> float:
        vals = [xs[i] for i in idx if xs[i] == xs[i]]
        return statistics.median(vals) if vals else float("nan")

    first = [i for i, t in enumerate(times) if t - times[0] < 1000]
    last = [i for i, t in enumerate(times) if t > times[-1] - 1000]
    every = list(range(len(times)))
    elapsed = (times[-1] - times[0]) / 1000
    return {
        "rate": (len(times) - 1) / elapsed if elapsed > 0 else float("nan"),
        "pixels": (med(pixels, first), med(pixels, last), med(pixels, every)),
        "verdict": (med(verdict, first), med(verdict, last), med(verdict, every)),
        "missed": sum(1 for v in pixels if v != v),
    }


def follow_lags(
    times: list[float], values: list[float], frames: list, verdict: bool
) -> list[float]:
    """Per slider change (at ``times[k]`` the slider took ``values[k]``): the lag to the first
    animation frame that shows it, pixels changed and its θ1 stamp that value or a later
    change's; with ``verdict``, to the first frame whose verdict is the kernel's answer to
    it or to a later change.  NaN: never shown."""

    def shown_index(t: float, q0: float) -> int:
        j = bisect.bisect_right(times, t) - 1
        while j >= 0 and values[j] != q0:
            j -= 1
        return j

    out = []
    f = 0
    for k, tk in enumerate(times):
        before = None
        while f < len(frames) and frames[f][0] <= tk:
            before = frames[f][1]
            f += 1
        lag = float("nan")
        for t, h, _drawn, q0, vq0 in frames[f:]:
            if verdict:
                if shown_index(t, vq0) >= k:
                    lag = t - tk
                    break
            elif h != before and shown_index(t, q0) >= k:
                lag = t - tk
                break
        out.append(lag)
    return out


def drag(page, handle, seconds: float, rate: float = 60.0, steps: int = 2) -> dict[str, Any]:
    """Drag the handle with the mouse, ``rate`` moves a second for ``seconds``, ``steps``
    slider steps a move, back and forth within the slider's range; per move that changed
    the value, the lag to the picture showing it and to the verdict for it."""
    lo, hi = (float(handle.get_attribute(k)) for k in ("aria-valuemin", "aria-valuemax"))
    handle.scroll_into_view_if_needed()
    box = handle.bounding_box()
    track = handle.locator("xpath=ancestor::*[contains(@class,'noUi-target')]").first
    width = track.bounding_box()["width"]
    px = width / (hi - lo) * steps
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    value = float(handle.get_attribute("aria-valuenow"))
    page.evaluate(bk.BURST_RECORDER_JS, [".jerimun-plot", ".jerimun-panel [role=slider]"])
    page.mouse.move(x, y)
    page.mouse.down()
    n = int(round(seconds * rate))
    direction = 1.0
    t0 = time.perf_counter()
    for i in range(n):
        if not lo + 3 * steps < value + direction * steps < hi - 3 * steps:
            direction = -direction
        value += direction * steps
        x += direction * px
        delay = t0 + i / rate - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        page.mouse.move(x, y)
    page.mouse.up()
    time.sleep(2.0)  # let the last answers land
    rec = page.evaluate(bk.STOP_RECORDER_JS)
    times = [v[0] for v in rec["values"]]
    values = [v[1] for v in rec["values"]]
    if len(times) < n // 2:
        raise SystemExit(f"drag: {n} mouse moves changed the slider only {len(times)} times")
    pixels = follow_lags(times, values, rec["frames"], verdict=False)
    verdict = follow_lags(times, values, rec["frames"], verdict=True)
    return {"changes": len(times), **_seconds(times, pixels, verdict)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kernel", action="store_true", help="the in-kernel part only")
    ap.add_argument("-n", type=int, default=2000, help="slider events per in-kernel figure")
    ap.add_argument("--presses", type=int, default=15, help="key presses per browser figure")
    ap.add_argument("--burst", type=float, default=10.0, help="seconds of the burst (0: none)")
    ap.add_argument("--rate", type=float, default=50.0, help="key presses a second in the burst")
    ap.add_argument("--drag", type=float, default=5.0, help="seconds of each mouse drag (0: none)")
    args = ap.parse_args()

    print("== in the kernel (medians of", args.n, "events) ==")
    k = kernel_part(args.n)
    for what, us in k.items():
        print(f"{what:72s} {us:8.1f} us")
    base = k["bare set_data_3d + draw_idle"]
    panel = k["panel slider callback (check, FK, artists, draw_idle, stream)"]
    view = k["browser-view panel slider callback (check, FK, pose message, stream)"]
    print(f"ratio ipympl panel / bare: {panel / base:.2f}  (goal <= 3)")
    print(f"browser-view callback: {view:.0f} us  (goal <= 1000 us)")
    if args.kernel:
        return 0
    print(f"== in the browser: key press -> changed plot pixels ({args.presses} presses) ==")
    br = browser_part(args.presses, args.burst, args.rate, args.drag)
    for what, ms in br.items():
        if what in ("burst", "drag"):
            continue
        bad = sum(1 for v in ms if v < 0)
        ok = [v for v in ms if v >= 0]
        print(
            f"{what:36s} median {statistics.median(ok):6.1f} ms  min {min(ok):6.1f}  "
            f"max {max(ok):6.1f}  (no change within 5 s: {bad})"
        )
    m = {
        w: statistics.median([v for v in ms if v >= 0])
        for w, ms in br.items()
        if w not in ("burst", "drag")
    }
    print(
        f"browser view {m['browser view']:.1f} ms vs ipympl panel {m['ipympl panel']:.1f} ms: "
        f"{m['ipympl panel'] / m['browser view']:.1f}x faster (goal >= 4x, and <= 30 ms); "
        f"bare ipympl plot {m['bare plot']:.1f} ms"
    )
    if "burst" in br:
        r = br["burst"]
        _print_lags(f"burst: {r['presses']} presses at {r['rate']:.1f}/s", r, ", goal <= 1.5")
        print(f"presses never shown: {r['missed']}")
    for where, r in br["drag"].items():
        _print_lags(f"mouse drag in {where}: {r['changes']} slider changes at {r['rate']:.1f}/s", r)
        print(f"changes never shown: {r['missed']}")
    return 0


def _print_lags(title: str, r: dict[str, Any], goal: str = "") -> None:
    print(f"== {title} ==")
    for what in ("pixels", "verdict"):
        a, b, c = r[what]
        print(
            f"lag to the {what:8s} picture: first second {a:6.1f} ms, last second "
            f"{b:6.1f} ms (ratio {b / a:.2f}{goal}), all {c:6.1f} ms"
        )


if __name__ == "__main__":
    sys.exit(main())
