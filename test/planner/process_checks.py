"""What the daemon's process tests share: the bus they listen on, waiting on it, and the checks
they print ("ok: ..." or "FAILED: ...", then "N failed", which ctest looks for)."""
import select
import sys
import time

import lcm


class Bus:
    """LCM at url, its messages by channel in lists (decode: the type's decode, or None for
    the raw bytes)."""

    def __init__(self, url, channels):
        self.lcm = lcm.LCM(url)
        self.received = {}
        for channel, decode in channels.items():
            self.received[channel] = []
            self.lcm.subscribe(channel, lambda c, raw, d=decode: self.received[c].append(
                d(raw) if d else raw))

    def __getitem__(self, channel):
        return self.received[channel]

    def spin(self, seconds, done=lambda: False):
        """Handles messages for `seconds` or until done()."""
        end = time.monotonic() + seconds
        while time.monotonic() < end and not done():
            if select.select([self.lcm.fileno()], [], [], 0.02)[0]:
                self.lcm.handle()


class Checks:
    def __init__(self):
        self.failures = 0

    def __call__(self, ok, what):
        print(("ok: " if ok else "FAILED: ") + what)
        self.failures += 0 if ok else 1

    def finish(self):
        print(f"{self.failures} failed")
        sys.exit(1 if self.failures else 0)
