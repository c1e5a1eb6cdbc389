"""Raw input messages (excitation or activation, musculotendon_state, joint_states,
reference_torque) decoded and applied in one compiled call per batch (no ROS here): the same
result, count for count and bit for bit, as decoding each with bag/cdr.py and handing it to
Engine.on_drive / on_lengths / on_joint_states / on_reference, whose rules are the same compiled
functions.

The CDR is XCDR1 little-endian as bag/cdr.py reads it (alignment counted from byte 4). The name
section (frame_id and names, from byte 12) is not parsed here: a message whose name section has
the same bytes as the last one of its topic reuses that topic's layout (which muscles, where);
any other message stops the batch and is handled in Python (bag/cdr.py, the engine's methods),
which then caches its layout. Every decode error the Python decoder raises for such a message
(bytes that end inside an array count or an array) is counted as undecodable here too.
"""

from __future__ import annotations

import numpy as np

from muscle_ros.jit import jit
from muscle_ros.runtime.input_rules import NEVER, take_drive, take_lengths
from muscle_ros.runtime.joint_space import take_joint_states
from muscle_ros.runtime.tracking_mode import take_reference

DRIVE, LENGTHS, JOINTS, REFERENCE, PYTHON = range(5)  # role codes of a batch (PYTHON: always the Python path)
TOPICS = 4  # the role codes with a compiled path
# counts_out columns (per role; for JOINTS, CLAMPED is a pose outside the fit range, INVALID a clamped speed)
UNDECODABLE, MISMATCHED, UNKNOWN, DUPLICATE, NON_FINITE, CLAMPED, INVALID = range(7)
# layout columns per topic: name section length [bytes], known names, unknown, duplicate, names
SECTION, KNOWN, N_UNKNOWN, N_DUPLICATE, N_NAMES = range(5)
NO_LAYOUT = -1  # SECTION of a topic with no layout yet


@jit
def _u32(buf, at):
    """The little-endian uint32 at byte `at`."""
    return np.int64(buf[at]) | np.int64(buf[at + 1]) << 8 | np.int64(buf[at + 2]) << 16 | np.int64(buf[at + 3]) << 24


@jit
def _array(buf, start, offset, end):
    """(data offset, count, next offset) of a float64 sequence at `offset` of the message at
    buf[start:end] (offsets absolute, alignment counted from start + 4), or count -1 when the
    bytes end first (where bag/cdr.py raises)."""
    offset += (4 - (offset - start - 4) % 4) % 4
    if offset + 4 > end:
        return offset, -1, offset
    count = _u32(buf, offset)
    offset += 4
    if count:
        offset += (8 - (offset - start - 4) % 8) % 8
        if offset + 8 * count > end:
            return offset, -1, offset
    return offset, count, offset + 8 * count


@jit
def apply_message(
    buf,
    start,
    end,
    role,
    now,
    k,
    sections,
    layout,
    layout_idx,
    layout_pos,
    values,
    times_held,
    first_input,
    filter_time_constant,
    max_speed,
    joint_rows,
    joint_held,
    joint_times,
    joint_clamped,
    joint_time_constant,
    max_joint_speed,
    reference,
    reference_time,
    stamps_out,
    counts_out,
):
    """Apply message k (bytes buf[start:end], of role code `role`, received at `now` [ns]); return
    False, having changed nothing, when the Python path must handle it. The other arguments as
    apply_batch's."""
    if role == PYTHON or layout[role, SECTION] == NO_LAYOUT:
        return False
    counts = counts_out[role]
    if end - start < 2 or buf[start] != 0 or buf[start + 1] != 1 or end - start < 12:
        counts[UNDECODABLE] += 1
        stamps_out[k] = -1
        return True
    section = layout[role, SECTION]
    if end - start < 12 + section:
        return False
    cached = sections[role]
    for j in range(section):
        if buf[start + 12 + j] != cached[j]:
            return False
    sec = _u32(buf, start + 4)
    if sec >= 2**31:
        sec -= 2**32
    stamp = sec * 1_000_000_000 + _u32(buf, start + 8)
    if stamp < 0:
        stamp = 0
    p_at, p_n, offset = _array(buf, start, start + 12 + section, end)
    v_at, v_n, e_at, e_n = p_at, -1, p_at, -1
    if p_n >= 0:
        v_at, v_n, offset = _array(buf, start, offset, end)
    if v_n >= 0:
        e_at, e_n, offset = _array(buf, start, offset, end)
    if e_n < 0:
        counts[UNDECODABLE] += 1
        stamps_out[k] = -1
        return True
    stamps_out[k] = stamp
    names = layout[role, N_NAMES]
    if role == REFERENCE:
        mismatched = e_n != names
    else:
        mismatched = p_n != names or (role != DRIVE and v_n != 0 and v_n != names)
    if mismatched:
        counts[MISMATCHED] += 1
        return True
    counts[UNKNOWN] += layout[role, N_UNKNOWN]
    counts[DUPLICATE] += layout[role, N_DUPLICATE]
    known = layout[role, KNOWN]
    idx, pos = layout_idx[role, :known], layout_pos[role, :known]
    position = buf[p_at : p_at + 8 * p_n].view(np.float64)
    if role == DRIVE:
        non_finite, clamped = take_drive(idx, pos, position, now, values[0], times_held[0], times_held[3], first_input)
        counts[NON_FINITE] += non_finite
        counts[CLAMPED] += clamped
    elif role == REFERENCE:
        effort = buf[e_at : e_at + 8 * e_n].view(np.float64)
        counts[NON_FINITE] += take_reference(idx, pos, effort, now, joint_rows[0], reference, reference_time)
    elif role == JOINTS:
        velocity = buf[v_at : v_at + 8 * v_n].view(np.float64)
        non_finite, outside, fast = take_joint_states(
            idx,
            pos,
            position,
            velocity,
            stamp if stamp > 0 else now,
            now,
            joint_rows,
            joint_held,
            joint_times,
            joint_clamped,
            joint_time_constant,
            max_joint_speed,
        )
        counts[NON_FINITE] += non_finite
        counts[CLAMPED] += outside
        counts[INVALID] += fast
    else:
        velocity = buf[v_at : v_at + 8 * v_n].view(np.float64)
        non_finite, invalid = take_lengths(
            idx,
            pos,
            position,
            velocity,
            stamp if stamp > 0 else now,
            now,
            values[1],
            values[2],
            times_held[1],
            times_held[2],
            times_held[3],
            first_input,
            filter_time_constant,
            max_speed,
        )
        counts[NON_FINITE] += non_finite
        counts[INVALID] += invalid
    return True


@jit
def apply_batch(
    data,
    meta,
    first,
    sections,
    layout,
    layout_idx,
    layout_pos,
    values,
    times_held,
    first_input,
    filter_time_constant,
    max_speed,
    joint_rows,
    joint_held,
    joint_times,
    joint_clamped,
    joint_time_constant,
    max_joint_speed,
    reference,
    reference_time,
    stamps_out,
    counts_out,
):
    """Apply messages first.. of `data` (bytes: the messages back to back; meta[k]: message k's
    length, role code and receive time [ns]) in order; return the index of the first one the
    Python path must handle (len(meta) when none).

    sections[topic]: the cached name section bytes; layout[topic]: its SECTION ... N_NAMES;
    layout_idx / layout_pos[topic]: the known muscles (coordinates) and their positions. values:
    rows drive, L^MT, dL^MT/dt; times_held: rows drive time, length time, last length stamp,
    rejected inputs. joint_*: JointInputs' rows, held, times_held, clamped_since_report and
    filter time constant [s]; reference, reference_time: TrackingMode's (empty without them).
    stamps_out[k]: message k's header stamp [ns] (0: none, -1: undecodable); counts_out[role, column]."""
    buf = np.frombuffer(data, np.uint8)
    end = 0
    for k in range(first):
        end += meta[k, 0]
    for k in range(first, meta.shape[0]):
        start = end
        end = start + meta[k, 0]
        if not apply_message(
            buf,
            start,
            end,
            meta[k, 1],
            meta[k, 2],
            k,
            sections,
            layout,
            layout_idx,
            layout_pos,
            values,
            times_held,
            first_input,
            filter_time_constant,
            max_speed,
            joint_rows,
            joint_held,
            joint_times,
            joint_clamped,
            joint_time_constant,
            max_joint_speed,
            reference,
            reference_time,
            stamps_out,
            counts_out,
        ):
            return k
    return meta.shape[0]


def warm_up(n: int) -> None:
    """Compile (or load from numba's cache) apply_batch for the engine's argument types."""
    layout = np.full((TOPICS, 5), NO_LAYOUT, np.int64)
    apply_batch(
        b"\x00" * 16,
        np.array([[16, DRIVE, 0]], np.int64),
        0,
        np.zeros((TOPICS, 1), np.uint8),
        layout,
        np.zeros((TOPICS, n), np.intp),
        np.zeros((TOPICS, n), np.intp),
        np.zeros((3, n)),
        np.full((4, n), NEVER, np.int64),
        np.zeros(n, np.bool_),
        0.01,
        1e3,
        np.zeros((4, 0)),
        np.zeros((2, 0)),
        np.zeros((3, 0), np.int64),
        np.zeros(0, np.bool_),
        0.01,
        1e3,
        np.zeros(0),
        np.zeros(0, np.int64),
        np.zeros(1, np.int64),
        np.zeros((TOPICS, 7), np.int64),
    )
