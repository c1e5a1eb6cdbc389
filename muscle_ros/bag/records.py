"""MCAP Message records as arrays: their packed head, and many records built or compared in one
compiled call each (no Python step per message).

A Message record is its 31-byte head (:data:`HEAD`: opcode, record length, channel id, sequence,
log and publish time [ns]) followed by the message's data.  :func:`pack` writes the records of many
messages, whose data are slices of one or more buffers, into one array; :func:`heads` reads the
heads of many records; :func:`equal_slices` tells which of many pairs of byte slices are equal.
"""

from __future__ import annotations

import numpy as np
from mcap.opcode import Opcode

from muscle_ros.jit import jit_noalloc

HEAD = np.dtype(
    [("opcode", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"), ("log", "<u8"), ("publish", "<u8")]
)  # a Message record's head, packed
HEAD_SIZE = HEAD.itemsize  # 31
HEAD_FIELDS = HEAD_SIZE - 9  # the head's bytes after the opcode and the record length


@jit_noalloc
def scatter(out, at, source, start, end):
    """Copy source[start[i]:end[i]] to out[at[i]:], for each i."""
    for i in range(at.size):
        n = end[i] - start[i]
        to, data = out[at[i] : at[i] + n], source[start[i] : end[i]]
        for j in range(n):  # indices of views from 0: compiled as a vector copy (20x faster than out[a + j])
            to[j] = data[j]


@jit_noalloc
def equal_slices(a, a_start, a_end, b, b_start, b_end, equal):
    """equal[i] = whether a[a_start[i]:a_end[i]] and b[b_start[i]:b_end[i]] hold the same bytes."""
    for i in range(equal.size):
        n = a_end[i] - a_start[i]
        if n != b_end[i] - b_start[i]:
            equal[i] = False
            continue
        x, y = a[a_start[i] : a_end[i]], b[b_start[i] : b_end[i]]
        diff = 0
        for j in range(n):  # no early exit: compiled as a vector loop (5x faster)
            diff |= x[j] ^ y[j]
        equal[i] = diff == 0


@jit_noalloc
def _gather(out, source, start):
    """out[i] = source[start[i]:start[i] + out.shape[1]], for each row i."""
    n = out.shape[1]
    for i in range(out.shape[0]):
        row, data = out[i], source[start[i] : start[i] + n]
        for j in range(n):
            row[j] = data[j]


def heads(buffer: np.ndarray, offsets) -> np.ndarray:
    """The heads (HEAD records) of the Message records at `offsets` of `buffer` (uint8; each offset
    at most len(buffer) - HEAD_SIZE)."""
    out = np.empty((len(offsets), HEAD_SIZE), np.uint8)
    _gather(out, buffer, np.asarray(offsets, np.int64))
    return out.view(HEAD).reshape(len(offsets))


def pack(channel, sequence, log, publish, sources, source, start, end) -> tuple[np.ndarray, np.ndarray]:
    """The Message records of messages i = 0, 1, ... in order, in one uint8 array, and the offset of
    each record in it. Message i's data is sources[source[i]][start[i]:end[i]] (sources: uint8
    arrays); the other arguments are its head's fields, one array each."""
    start, end, source = np.asarray(start, np.int64), np.asarray(end, np.int64), np.asarray(source)
    size = end - start
    offsets = np.zeros(len(size) + 1, np.int64)
    np.cumsum(size + HEAD_SIZE, out=offsets[1:])
    heads = np.empty(len(size), HEAD)
    heads["opcode"] = Opcode.MESSAGE
    heads["length"] = size + HEAD_FIELDS
    heads["channel"], heads["sequence"], heads["log"], heads["publish"] = channel, sequence, log, publish
    out = np.empty(offsets[-1], np.uint8)
    at = offsets[:-1]
    head_starts = np.arange(len(size), dtype=np.int64) * HEAD_SIZE
    scatter(out, at, heads.view(np.uint8), head_starts, head_starts + HEAD_SIZE)
    for k, buffer in enumerate(sources):
        mine = np.flatnonzero(source == k)
        if mine.size:
            scatter(out, at[mine] + HEAD_SIZE, buffer, start[mine], end[mine])
    return out, at
