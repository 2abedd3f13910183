"""The panel's record button (:class:`jerimun.views.widgets.ArmPanel`): a toggle that records the
panel's link (:class:`jerimun.link.recording.Recorder`) to a file, and a line saying where it went.

>>> import os, tempfile
>>> from jerimun.widgets import ArmPanel
>>> panel = ArmPanel(link="sim://?baud=0&time_scale=20", poll=0, view="inline")
>>> panel.recorder.path = os.path.join(tempfile.mkdtemp(), "panel.jsonl")
>>> panel.recorder.start()
True
>>> _ = panel.set_joints([10, 0, 0, 0, 0])
>>> panel.recorder.stop().arm_name == panel.link.arm_name
True
>>> panel.close()
"""

from __future__ import annotations

import datetime as _dt
import html
from typing import Any

import ipywidgets as W

from jerimun.i18n import gettext, translate
from jerimun.link.recording import Recorder, Recording


class RecordButton:
    """``widget`` (the toggle and its note) for ``panel``; ``path`` is the next file (default:
    ``recording-<UTC time>.jsonl`` in the working folder); ``recording`` the last one written."""

    def __init__(self, panel: Any) -> None:
        self.panel = panel
        self.path: str | None = None
        self.recording: Recording | None = None
        self._rec: Recorder | None = None
        self.button = W.ToggleButton(value=False, description=gettext("record"), icon="circle",
                                     tooltip=gettext("record every frame to a file"),
                                     layout=W.Layout(width="auto"))
        self.note = W.HTML(value="")
        self.button.observe(self._on_toggle, names="value")
        self.widget = W.HBox([self.button, self.note])

    def _on_toggle(self, change: Any) -> None:
        if change["new"]:
            if not self.start():
                self.button.value = False
        else:
            self.stop()

    def start(self) -> bool:
        """Start recording the panel's link; False (and why, in the note) when it has none."""
        if self._rec is not None:
            return True
        link = self.panel.link
        if link is None or getattr(link, "info", None) is None:
            self.note.value = html.escape(translate("connect first: nothing to record"))
            return False
        stamp = _dt.datetime.now(_dt.UTC).strftime("%Y%m%d-%H%M%S")
        path = self.path or f"recording-{stamp}.jsonl"
        self._rec = Recorder(link, path).start()
        self.note.value = html.escape(translate(f"recording to {path}"))
        self.button.description = gettext("stop recording")
        if not self.button.value:
            self.button.value = True
        return True

    def stop(self) -> Recording | None:
        """Stop recording and write the file; the recording (None if none was running)."""
        rec, self._rec = self._rec, None
        if rec is None:
            return None
        self.recording = rec.stop()
        n = len(self.recording.entries)
        self.note.value = html.escape(translate(f"wrote {rec.path}: {n} frames"))
        self.button.description = gettext("record")
        if self.button.value:
            self.button.value = False
        return self.recording
