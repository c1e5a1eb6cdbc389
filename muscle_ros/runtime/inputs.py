"""Raw input messages held between ticks: a subscription callback only appends, the tick takes them all.

No ROS here. Each topic (role) has a pending list of (raw CDR bytes, receive time [ns]) bounded
at `bound` messages; a full list drops its oldest message and counts it under SUPERSEDED. The
tick takes every pending message of every topic in the order they arrived and applies each with
its own receive time, so the engine's state is exactly what handling each message on arrival
gives. Messages may name any subset of the muscles, so older messages are kept rather than only
the newest: dropping one can lose the only recent value of a muscle.

The bound caps the work of one tick (each pending message is decoded and applied in it) when a
publisher floods the node: PENDING_PER_TOPIC holds 64 ms of a 1 kHz stream, and a full list on
both inputs costs the tick well under a period (bench/bench_node.py's flood row).
"""

from __future__ import annotations

PENDING_PER_TOPIC = 64
SUPERSEDED = "input_superseded_before_a_tick"  # count key: a pending message dropped unread (the list was full)


class PendingInputs:
    """Bounded per-role pending messages, taken in arrival order at each tick.

    roles: the input roles; counts: a Counter that receives SUPERSEDED. The messages of every
    role are kept in one list in arrival order, so that neither a message nor a tick sorts."""

    def __init__(self, roles, counts, bound: int = PENDING_PER_TOPIC):
        if bound < 1:
            raise ValueError(f"bound = {bound!r}: must be >= 1")
        self.bound = bound
        self.counts = counts
        self._roles = tuple(roles)
        self._pending = dict.fromkeys(self._roles, 0)  # messages pending per role
        self._items = []

    def put(self, role: str, data: bytes, receive_ns: int) -> None:
        """A message as received (what a subscription callback does, and nothing else)."""
        pending = self._pending[role]
        if pending < self.bound:
            self._pending[role] = pending + 1
        else:  # a flood: the role's oldest message goes (a scan of at most a few bounds)
            oldest = next(k for k, item in enumerate(self._items) if item[0] == role)
            del self._items[oldest]
            self.counts[SUPERSEDED] += 1
        self._items.append((role, data, receive_ns))

    def __len__(self) -> int:
        return len(self._items)

    def take(self) -> list:
        """Every pending message as (role, data, receive_ns), in arrival order; none is pending after."""
        taken = self._items
        if taken:
            self._items = []
            self._pending = dict.fromkeys(self._roles, 0)
        return taken
