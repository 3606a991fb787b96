"""A text progress bar on stderr: cases done / failed / running, and an ETA.

On a terminal the bar is redrawn in place; otherwise (a log file, CI) a line is printed when
a case finishes, and once a minute. The ETA is the mean wall time per case finished in this session times the
cases left, so it is only shown once a case has finished.
"""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, stream=None, width: int = 30, enabled: bool = True):
        self.total, self.width, self.enabled = total, width, enabled
        self.stream = stream or sys.stderr
        self.t0 = time.monotonic()
        self.initial = None  # cases finished before this session
        self.last = None
        self.printed = 0.0  # when the last line was printed (not on a terminal)
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()

    def line(self, counts: dict) -> str:
        finished = counts["done"] + counts["failed"]
        if self.initial is None:
            self.initial = finished
        fill = int(self.width * finished / max(self.total, 1))
        bar = "#" * fill + "." * (self.width - fill)
        elapsed = time.monotonic() - self.t0
        new = finished - self.initial
        left = self.total - finished
        if left == 0:
            eta = "done"
        elif new > 0:
            eta = "ETA " + _clock(elapsed / new * left)
        else:
            eta = "ETA -"
        return (f"[{bar}] {finished}/{self.total}: {counts['done']} done, {counts['failed']} failed, "
                f"{counts['running']} running, {counts['pending']} pending, {_clock(elapsed)} elapsed, {eta}")

    def update(self, counts: dict, force: bool = False) -> None:
        if not self.enabled:
            return
        text = self.line(counts)
        key = counts["done"] + counts["failed"]
        if self.tty:
            self.stream.write("\r" + text.ljust(120)[:160])
            self.stream.flush()
        elif force or key != self.last or time.monotonic() - self.printed > 60:
            self.stream.write(text + "\n")
            self.stream.flush()
            self.printed = time.monotonic()
        self.last = key

    def close(self, counts: dict) -> None:
        if not self.enabled:
            return
        self.update(counts, force=not self.tty)
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _clock(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"
