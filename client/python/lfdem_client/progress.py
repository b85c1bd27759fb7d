"""Progress display for wait(): a tqdm bar when tqdm is installed, else a plain line on
stderr at most every few seconds, or nothing."""

import sys
import time

try:  # optional
    from tqdm import tqdm as _tqdm  # text bar (tqdm.auto wants ipywidgets in notebooks)
except ImportError:  # pragma: no cover - depends on the machine
    _tqdm = None


class Progress:
    """Shows a fraction in [0, 1] with a label. ``enabled`` False shows nothing."""

    def __init__(self, label, enabled=True, every=5.0, stream=None):
        self.label = label
        self.enabled = enabled
        self.every = every
        self.stream = stream or sys.stderr
        self._bar = None
        self._last = 0.0
        self._shown = -1.0
        if enabled and _tqdm is not None:
            self._bar = _tqdm(total=1000, desc=label, leave=True, mininterval=1.0,
                              bar_format="{desc}: {percentage:3.0f}%|{bar}|{postfix}")

    def update(self, fraction, note=""):
        if not self.enabled:
            return
        fraction = min(max(float(fraction or 0.0), 0.0), 1.0)
        if self._bar is not None:
            target = int(round(fraction * 1000))
            if target > self._bar.n:
                self._bar.update(target - self._bar.n)
            if note:
                self._bar.set_postfix_str(note, refresh=True)
            return
        now = time.monotonic()
        if fraction != self._shown and (now - self._last >= self.every or fraction >= 1.0):
            self.stream.write("%s: %5.1f%% %s\n" % (self.label, 100 * fraction, note))
            self.stream.flush()
            self._last, self._shown = now, fraction

    def close(self):
        if self._bar is not None:
            self._bar.close()
            self._bar = None
