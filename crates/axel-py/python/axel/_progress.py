"""The text progress bar behind ``progress=True`` (stderr; no dependency)."""

from __future__ import annotations

import sys
import time


class Bar:
    """A callable ``(stage, done, total)`` that redraws one stderr line per event."""

    def __init__(self, what: str) -> None:
        self.what = what
        self.start = time.monotonic()

    def __call__(self, stage: str, done: int, total: int | None) -> None:
        elapsed = time.monotonic() - self.start
        if total:
            width = 24
            filled = min(width, width * done // total)
            bar = "#" * filled + "-" * (width - filled)
            text = f"\r{self.what}: [{bar}] {done}/{total} {stage} {elapsed:5.1f} s"
        else:
            text = f"\r{self.what}: {stage} {done} {elapsed:5.1f} s"
        sys.stderr.write(text)
        if stage == "done":
            sys.stderr.write("\n")
        sys.stderr.flush()
