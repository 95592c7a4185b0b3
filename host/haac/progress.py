"""A small progress bar on stderr for long runs (no dependency).

It stays silent for the first ``delay_s`` seconds, so short runs print
nothing, and when stderr is not a terminal it prints a line every 10 %.
"""

import sys
import time


class Progress:
    """A progress bar for `total` units of work, labelled `label`, on `stream` (stderr).

    Parameters
    ----------
    total : int
        The units of work (at least 1 is counted).
    label : str
        The bar's label.
    enabled : bool
        Show anything at all.
    delay_s : float
        Nothing is shown before this much time has passed, s (short work stays silent).
    stream : file, optional
        Where the bar goes (default stderr): a bar on a terminal, a line per 10 % otherwise.
    """
    def __init__(self, total, label="", enabled=True, delay_s=1.5, stream=None):
        self.total = max(int(total), 1)
        self.label = label
        self.enabled = enabled
        self.delay_s = delay_s
        self.stream = stream or sys.stderr
        self.t0 = time.monotonic()
        self.last = 0.0
        self.last_decile = -1
        self.shown = False
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()

    def update(self, done):
        """Show that `done` of the total units are done (rate-limited)."""
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self.t0 < self.delay_s:
            return
        frac = min(max(done / self.total, 0.0), 1.0)
        if self.tty:
            if now - self.last < 0.1 and done < self.total:
                return
            self.last = now
            width = 30
            bar = "#" * int(frac * width)
            eta = (now - self.t0) * (1 - frac) / frac if frac > 0 else 0.0
            self.stream.write(f"\r{self.label} [{bar:<{width}}] {frac * 100:5.1f}% eta {eta:5.1f}s")
            self.stream.flush()
            self.shown = True
        else:
            decile = int(frac * 10)
            if decile > self.last_decile:
                self.last_decile = decile
                self.stream.write(f"{self.label}: {frac * 100:.0f}%\n")
                self.stream.flush()

    def close(self):
        """End the bar's line (terminal only)."""
        if self.enabled and self.shown and self.tty:
            self.stream.write("\n")
            self.stream.flush()
