"""A small per-process cache of replay work that depends only on its inputs.

The replays of one log under several networks or predictors repeat work that does not
depend on the network: the IK's settle on the first reference, the non-delayed pass.
:class:`ProcessCache` keeps the latest results by key (least recently used evicted
first), safe to share between threads (a Dask worker runs several); a value is computed
outside the lock, so two threads may compute the same one once each.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

Value = TypeVar("Value")


class ProcessCache(Generic[Value]):
    """At most ``size`` values by key; callers copy what they must not share."""

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self._values: OrderedDict[Hashable, Value] = OrderedDict()
        self._lock = threading.Lock()

    def get_or_compute(self, key: Hashable, compute: Callable[[], Value]) -> Value:
        """The value cached for ``key``, or ``compute()``'s, then cached."""
        with self._lock:
            if key in self._values:
                self._values.move_to_end(key)
                return self._values[key]
        value = compute()
        with self._lock:
            self._values[key] = value
            while len(self._values) > self.size:
                self._values.popitem(last=False)
        return value

    def clear(self) -> None:
        """Forget every value."""
        with self._lock:
            self._values.clear()

    def __len__(self) -> int:
        return len(self._values)
