# SPDX-License-Identifier: GPL-3.0-or-later
"""The one kind of cache the add-on keeps: a few recent results, so that redo steps and panel redraws
reuse what was computed instead of computing it again (main thread only: not locked)."""

import collections


class Recent:
    """At most ``size`` entries; reading or putting an entry makes it the most recent one."""

    def __init__(self, size: int):
        self.size = size
        self.entries = collections.OrderedDict()

    def get(self, key):
        got = self.entries.get(key)
        if got is not None:
            self.entries.move_to_end(key)
        return got

    def put(self, key, value):
        """Store ``value`` under ``key`` (dropping the least recent entry when full); returns it."""
        self.entries[key] = value
        self.entries.move_to_end(key)
        while len(self.entries) > self.size:
            self.entries.popitem(last=False)
        return value

    def clear(self) -> None:
        self.entries.clear()

    def __len__(self) -> int:
        return len(self.entries)
