"""Progress of a long grading run: a tqdm bar on a terminal, plain log lines otherwise.

On a terminal: notebooks done of total, the rate and the time left (tqdm). Not on a terminal (a
log, CI, cron): one line each time another tenth of the batch is done, and at the end.

>>> import io
>>> log = io.StringIO()
>>> p = Progress(4, stream=log, clock=iter(range(0, 100, 10)).__next__)
>>> for _ in range(4):
...     p.update()
>>> p.close()
>>> print(log.getvalue().strip())
graded 1/4 notebooks (25 %), 0.10 per s, about 30 s left
graded 2/4 notebooks (50 %), 0.10 per s, about 20 s left
graded 3/4 notebooks (75 %), 0.10 per s, about 10 s left
graded 4/4 notebooks (100 %), 0.10 per s, done in 40 s
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import IO, Any


class Progress:
    """Count finished notebooks; ``done``: already finished when the run began (resumed)."""

    def __init__(self, total: int, *, done: int = 0, stream: IO[str] | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.total, self.done, self.first = total, done, done
        self.stream = stream if stream is not None else sys.stderr
        self.clock = clock
        self.started = clock()
        self.step = max(1, total // 10)
        self.next_line = done + self.step
        self.bar: Any = None
        isatty = getattr(self.stream, "isatty", None)
        if isatty is not None and isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=done, unit="nb", file=self.stream,
                            desc="grading", dynamic_ncols=True, smoothing=0.1)

    def update(self, n: int = 1) -> None:
        self.done += n
        if self.bar is not None:
            self.bar.update(n)
        elif self.done >= self.next_line or self.done >= self.total:
            self._line()
            self.next_line = (self.done // self.step + 1) * self.step

    def _line(self) -> None:
        elapsed = max(1e-9, self.clock() - self.started)
        rate = (self.done - self.first) / elapsed
        pct = 100 * self.done // max(1, self.total)
        if self.done >= self.total:
            tail = f"done in {elapsed:.0f} s"
        else:
            tail = (f"about {(self.total - self.done) / rate:.0f} s left" if rate > 0
                    else "time left unknown")
        print(f"graded {self.done}/{self.total} notebooks ({pct} %), {rate:.2f} per s, {tail}",
              file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
