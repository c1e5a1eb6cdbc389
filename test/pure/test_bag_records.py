"""bag/records.py: Message records packed from arrays are the MCAP specification's bytes (head fields
little-endian: opcode 0x05, record length, channel id u16, sequence u32, log and publish time u64,
then the data), and read back as such; equal_slices is Python's bytes equality."""

import struct

import numpy as np

from muscle_ros.bag import records


def test_records_packed_from_two_buffers_are_the_specifications_bytes():
    rng = np.random.default_rng(5)
    sources = [np.frombuffer(rng.bytes(5000), np.uint8), np.frombuffer(rng.bytes(3000), np.uint8)]
    n = 40
    source = rng.integers(0, 2, n)
    start = np.array([int(rng.integers(0, len(sources[k]) - 200)) for k in source])
    end = start + rng.integers(0, 200, n)  # empty data too
    channel, sequence = rng.integers(0, 2**16, n), rng.integers(0, 2**32, n)
    log, publish = rng.integers(0, 2**62, n), rng.integers(0, 2**62, n)
    data, offsets = records.pack(channel, sequence, log, publish, sources, source, start, end)
    expected, at = b"", []
    for i in range(n):
        payload = sources[source[i]][start[i] : end[i]].tobytes()
        at.append(len(expected))
        expected += struct.pack("<BQHIQQ", 5, 22 + len(payload), channel[i], sequence[i], log[i], publish[i]) + payload
    assert data.tobytes() == expected
    assert offsets.tolist() == at
    heads = records.heads(data, offsets[::-1])  # read back, in any order
    fields = [struct.unpack_from("<BQHIQQ", expected, a) for a in at[::-1]]
    assert [tuple(int(h[f]) for f in records.HEAD.names) for h in heads] == fields


def test_equal_slices_is_bytes_equality():
    rng = np.random.default_rng(6)
    a = np.frombuffer(rng.bytes(4000), np.uint8)
    b = a.copy()
    b[[100, 1999, 3999]] ^= 1  # one byte differs in three places: first, middle and last of their slices
    a_start = np.array([0, 100, 1000, 1999, 3000, 3999, 50, 10])
    a_end = np.array([100, 200, 1999, 2500, 3999, 4000, 60, 10])
    b_start, b_end = a_start.copy(), a_end.copy()
    b_end[6] += 1  # another length
    equal = np.empty(len(a_start), bool)
    records.equal_slices(a, a_start, a_end, b, b_start, b_end, equal)
    expected = [a[s:e].tobytes() == b[t:u].tobytes() for s, e, t, u in zip(a_start, a_end, b_start, b_end)]
    assert equal.tolist() == expected == [True, False, True, False, True, False, False, True]
