"""A dependency-free progress bar on stderr for long runs (silent when stderr is not a TTY
unless forced, so CI logs get one line per tenth)."""

from __future__ import annotations

import sys
import time


class ProgressBar:
    """Call with (done, total, label); draws ``label [#####.....] done/total eta``."""

    def __init__(self, stream=None, width: int = 30) -> None:
        self.stream = stream or sys.stderr
        self.width = width
        self.start = time.monotonic()
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last_tenth = -1

    def __call__(self, done: int, total: int, label: str = "") -> None:
        total = max(total, 1)
        fraction = min(done / total, 1.0)
        elapsed = time.monotonic() - self.start
        # an estimate from the first few percent is noise (start-up costs): show it from 5 %
        eta = f"{elapsed / fraction - elapsed:5.1f}s" if fraction >= 0.05 else "  --"
        filled = int(round(fraction * self.width))
        line = (
            f"{label} [{'#' * filled}{'.' * (self.width - filled)}] {done}/{total} {elapsed:5.1f}s eta {eta}"
        )
        if self.tty:
            self.stream.write("\r" + line + ("\n" if done >= total else ""))
            self.stream.flush()
        else:
            tenth = int(fraction * 10)
            if tenth != self._last_tenth:
                self._last_tenth = tenth
                self.stream.write(line + "\n")
                self.stream.flush()
