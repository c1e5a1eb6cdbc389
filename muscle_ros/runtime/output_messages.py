"""JointState output messages encoded into one preallocated buffer (no ROS here): muscle_node's
six per-muscle outputs, emg_node's excitation. The constant parts (CDR header, names, sequence
counts, padding) are written once; each tick only the stamps and the values are patched in place
by one compiled call. The bytes are those of bag/cdr.py's encoder for the same arrays.
"""

from __future__ import annotations

import numpy as np

from muscle_ros.bag import cdr
from muscle_ros.core import kernel
from muscle_ros.jit import jit_noalloc
from muscle_ros.runtime.roles import DETAIL_ROLES

# (role, the kernel output row of position, velocity, effort; -1: empty), in publishing order
LAYOUT = (
    ("tendon_force", (-1, -1, kernel.FORCE)),
    ("muscle_state", (kernel.FIBER_LENGTH, kernel.FIBER_VELOCITY, kernel.FORCE)),  # CEINMS convention
    *zip(
        DETAIL_ROLES,
        (
            (kernel.ACTIVATION, -1, -1),
            (kernel.PENNATION, -1, -1),
            (-1, -1, kernel.ACTIVE),
            (-1, -1, kernel.PASSIVE),
        ),
    ),
)


@jit_noalloc
def write(buffer, starts, copies, sec, nsec, out):
    """Patch the stamp (sec, nsec) into every message (starting at starts[k]) and copy row
    copies[j, 1] of `out` (kernel outputs, rows x muscles) to byte copies[j, 0] of `buffer`."""
    for k in range(starts.size):
        at = starts[k] + 4
        for b in range(4):
            buffer[at + b] = (sec >> (8 * b)) & 0xFF
            buffer[at + 4 + b] = (nsec >> (8 * b)) & 0xFF
    n = out.shape[1]
    for j in range(copies.shape[0]):
        at, row = copies[j, 0], copies[j, 1]
        values = buffer[at : at + 8 * n].view(np.float64)
        for i in range(n):
            values[i] = out[row, i]


@jit_noalloc
def write_run(buffers, starts, copies, secs, nsecs, outs):
    """write() of tick j's stamp (secs[j], nsecs[j]) and outputs outs[j] into buffers[j], each tick."""
    for j in range(outs.shape[0]):
        write(buffers[j], starts, copies, secs[j], nsecs[j], outs[j])


class OutputMessages:
    """The output messages of one name list: muscle_node's, with or without the detail topics, or
    those of `layout` ((role, (row of position, velocity, effort; -1: empty)), ...)."""

    def __init__(self, names, publish_details: bool = True, layout=None):
        n = len(names)
        layout = layout if layout is not None else LAYOUT if publish_details else LAYOUT[:2]
        self.roles = [role for role, _ in layout]
        pieces, starts, copies, at = [], [], [], 0
        for _, rows in layout:
            sizes = tuple(0 if r < 0 else n for r in rows)
            head, vel_head, eff_head = cdr.JointStateEncoder("", names, sizes).pieces
            starts.append(at)
            offset = at + len(cdr.CDR_LE_HEADER) + 8 + len(head)  # the position data
            for row, size, after in zip(rows, sizes, (vel_head, eff_head, b"")):
                if size:
                    copies.append((offset, row))
                offset += 8 * size + len(after)
            message = cdr.encode_joint_state(0, 0, "", names, *(np.zeros(s) for s in sizes))
            pieces.append(message)
            at += len(message)
            assert offset == at, "layout of bag/cdr.py's encoder"
        self.buffer = np.frombuffer(bytearray(b"".join(pieces)), np.uint8)
        self.starts = np.array(starts, np.int64)
        self.copies = np.array(copies, np.int64).reshape(-1, 2)
        self.arguments = (self.buffer, self.starts, self.copies)  # write()'s first three arguments
        self._bounds = list(zip(starts, [*starts[1:], at]))
        self._slices = [(role, slice(a, b)) for role, (a, b) in zip(self.roles, self._bounds)]
        self._view = memoryview(self.buffer)

    def encode(self, time_ns: int, out) -> list:
        """[(role, CDR bytes)] of one tick's values (rows x names: the kernel's outputs for
        muscle_node's layout), stamped time_ns."""
        sec, nsec = divmod(time_ns, 1_000_000_000)
        write(self.buffer, self.starts, self.copies, sec, nsec, out)
        return self.current()

    def current(self) -> list:
        """[(role, CDR bytes)] of the messages as the buffer holds them (after a write)."""
        view = self._view
        return [(role, bytes(view[part])) for role, part in self._slices]

    def encode_run(self, times_ns, outs) -> "EncodedRun":
        """encode() of each tick j of a run: stamped times_ns[j], values outs[j]."""
        secs, nsecs = np.divmod(np.asarray(times_ns, np.int64), 1_000_000_000)
        buffers = np.tile(self.buffer, (len(outs), 1))
        write_run(buffers, self.starts, self.copies, secs, nsecs, outs)
        return EncodedRun(buffers, self.roles, self._bounds)

    def warm_up(self, out) -> None:
        """Compile (or load from numba's cache) write() and write_run() for `out`'s type."""
        self.encode(0, out)
        self.encode_run([0], out[np.newaxis])


class EncodedRun:
    """The output messages of a run's ticks: tick j's in row j of `buffer` (ticks x bytes), message
    `roles[r]` at bytes bounds[r] = (start, end) of its row."""

    def __init__(self, buffer: np.ndarray, roles: list, bounds):
        self.buffer = buffer
        self.roles = roles
        self.bounds = np.array(bounds, np.int64).reshape(-1, 2)

    def __len__(self) -> int:
        return self.buffer.shape[0]

    def messages(self, j: int) -> list:
        """[(role, CDR bytes)] of tick j, as encode() returns them."""
        row = memoryview(self.buffer[j])
        return [(role, bytes(row[a:b])) for role, (a, b) in zip(self.roles, self.bounds.tolist())]

    def slices(self, tick, role) -> tuple[np.ndarray, np.ndarray]:
        """(start, end) in buffer.reshape(-1) of the messages of roles[role[i]] of ticks tick[i]."""
        at = np.asarray(tick, np.int64) * self.buffer.shape[1]
        return at + self.bounds[role, 0], at + self.bounds[role, 1]
