"""muscle_node: the ROS 2 node. A thin layer: topics, parameters, services and diagnostics around
the Engine (engine.py), which holds the inputs and steps the muscle models.

    ros2 run muscle_ros muscle_node --ros-args --params-file config/example_two_muscles.yaml
"""

from __future__ import annotations

import contextlib
import time
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.qos import QoSProfile, qos_profile_sensor_data
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger

from muscle_ros.bag.recording import CONTROL_ROLE, NodeRecorder
from muscle_ros.core import ParameterError
from muscle_ros.core.bank import DRIVE_CLAMPED, FORCE_HELD, SOLVER_FAILED
from muscle_ros.core.params import ALL_NAMES, validate_muscle
from muscle_ros.nodes.double_parameters import keep_double_types
from muscle_ros.runtime.engine import NEVER, Engine
from muscle_ros.runtime.inputs import PendingInputs
from muscle_ros.runtime.joint_space import UNKNOWN_COORDINATE, name_list
from muscle_ros.runtime.node_parameters import (
    JOINT_KEYS,
    NODE_PARAMETERS,
    apply_changes,
    check_node_value,
    coerce_muscle_value,
    joint_parameter,
    muscle_parameter,
)
from muscle_ros.runtime.node_tick import UNDECODABLE, NodeTick
from muscle_ros.runtime.outputs import parameter_snapshot
from muscle_ros.runtime.record_root import confine, free_bag, resolve_root
from muscle_ros.runtime.roles import DETAIL_ROLES, GEOMETRY_ROLES, REFERENCE_ROLE, TRACKING_ROLES
from muscle_ros.runtime.timing import TimingStats, diagnose

OUTPUT_QOS = QoSProfile(depth=10)  # reliable, volatile, keep last 10
# Best effort, keep last 5: matches reliable and best-effort publishers, and a burst never queues
# old inputs in front of the newest.
INPUT_QOS = qos_profile_sensor_data
DETAIL_TOPICS = DETAIL_ROLES
# Muscle statuses per DiagnosticArray: every muscle's once per diagnostics_period, in slices spread
# over it, so that no callback holds the ticks for long (a status costs a few µs to build and send).
MUSCLE_STATUSES_PER_MESSAGE = 16


class MuscleNodeBehaviour:
    """What muscle_node does, shared by the plain node (MuscleNode) and the managed one
    (managed_node.ManagedMuscleNode): subscribes excitation (or activation) and
    musculotendon_state, publishes tendon_force, muscle_state (and detail topics) every tick; see
    the README for the full interface. Mixed into an rclpy Node (or LifecycleNode)."""

    engine = recorder = None  # until configured, and after _teardown()
    _timer = None  # the tick timer while ticking
    _undecodable = 0  # undecodable inputs counted when the last warning was given

    def _configure(self):
        """Declare and validate the parameters, build the engine, create the topics, services and
        diagnostics, start recording if record.path is set: everything but the ticks
        (ParameterError with the reason for bad parameters). _teardown() undoes it."""
        self._before_configure = self._entities()
        self._clock_handle = self.get_clock().handle  # the node's clock (its ROS time override included)
        self.settings = {
            name: self._declare(name, default, read_only, doc)
            for name, (default, read_only, doc) in NODE_PARAMETERS.items()
        }
        names = self.declare_parameter(
            "muscle_names",
            [""],
            ParameterDescriptor(read_only=True, description="the muscles, in the order of every output"),
        ).value
        names = [n for n in names if n]
        if not names:
            raise ParameterError(
                "muscle_names is empty: give the muscles, e.g. with --params-file config/example_two_muscles.yaml"
            )
        muscles = {name: self._declare_muscle(name) for name in names}
        self.engine = Engine.from_settings(muscles, self.settings)
        self.length_role = "musculotendon_state" if self.engine.joints is None else "joint_states"
        tracking = self.engine.tracking is not None
        input_roles = (self.settings["input_mode"], self.length_role, *((REFERENCE_ROLE,) if tracking else ()))
        self.pending = PendingInputs(input_roles, self.engine.counts)
        self.node_tick = NodeTick(self.engine, self.settings)
        if self.engine.joints is not None:
            self._declare_joints()
        # Fill in every default so the parameter list shows the complete, effective set.
        self.set_parameters(
            [
                rclpy.parameter.Parameter(muscle_parameter(m, k), value=v)
                for m, values in self.engine.bank.params.items()
                for k, v in values.items()
            ]
        )
        self.add_on_set_parameters_callback(self._on_set_parameters)
        keep_double_types(self)

        drive_topic = self.settings["input_mode"]  # 'excitation' or 'activation'
        self.sub_drive = self.create_subscription(JointState, drive_topic, self._on_drive, INPUT_QOS, raw=True)
        self.sub_lengths = self.create_subscription(JointState, self.length_role, self._on_lengths, INPUT_QOS, raw=True)
        self.pub_force = self._create_output_publisher("tendon_force")
        self.pub_state = self._create_output_publisher("muscle_state")
        self.pub_details = [self._create_output_publisher(t) for t in DETAIL_TOPICS]
        self.pub_geometry = {t: self._create_output_publisher(t) for t in GEOMETRY_ROLES} if self.engine.joints else {}
        self.sub_reference = None
        self.pub_tracking = {t: self._create_output_publisher(t) for t in TRACKING_ROLES} if tracking else {}
        if tracking:
            self.sub_reference = self.create_subscription(
                JointState, REFERENCE_ROLE, self._on_reference, INPUT_QOS, raw=True
            )
        self._output_publishers = {
            "tendon_force": self.pub_force,
            "muscle_state": self.pub_state,
            **dict(zip(DETAIL_TOPICS, self.pub_details)),
            **self.pub_geometry,
            **self.pub_tracking,
        }
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", OUTPUT_QOS)
        self.create_service(Trigger, "~/reset", self._on_reset)
        self.create_service(SetBool, "~/record", self._on_record)
        self.recorder = None
        self._record_error = ""
        self.record_root = resolve_root(self.settings["record.root"])
        if self.settings["record.path"]:
            confine(self.record_root, self.settings["record.path"])  # a path outside the root stops the start
            self._start_recording(self.settings["record.path"])

        self.timing = TimingStats()
        self._last_tick_wall = None
        self._flags_period = np.zeros(len(names), np.uint8)
        self._counts_reported = {}
        self._unknown_logged = 0  # joint_states names not in the geometry logged so far
        self.create_timer(self.settings["diagnostics_period"], self._publish_diagnostics)
        self._next_muscle = 0  # the first muscle of the next slice of muscle statuses
        slices = -(-len(names) // MUSCLE_STATUSES_PER_MESSAGE)
        self.create_timer(self.settings["diagnostics_period"] / slices, self._publish_muscle_statuses)
        self.get_logger().info(
            f"{len(names)} muscles at {self.settings['rate_hz']:g} Hz, input '{drive_topic}' and '{self.length_role}'"
        )

    def _create_output_publisher(self, topic):
        return self.create_publisher(JointState, topic, OUTPUT_QOS)

    def _destroy_publisher(self, publisher):
        self.destroy_publisher(publisher)

    def _entities(self) -> dict:
        """{kind: set} of the node's publishers, subscriptions, services, clients, timers and parameter names."""
        return {
            "publishers": set(self.publishers),
            "subscriptions": set(self.subscriptions),
            "services": set(self.services),
            "clients": set(self.clients),
            "timers": set(self.timers),
            "parameters": set(self.list_parameters([], 0).names),
        }

    def _teardown(self):
        """Undo _configure() (also a partial one, after a ParameterError): stop ticking, close the
        recording, destroy every entity created since and forget every parameter declared since."""
        self._stop_ticking()
        self._stop_recording()
        with contextlib.suppress(ValueError):  # not added when the parameters failed first
            self.remove_on_set_parameters_callback(self._on_set_parameters)
        destroy = {
            "publishers": self._destroy_publisher,
            "subscriptions": self.destroy_subscription,
            "services": self.destroy_service,
            "clients": self.destroy_client,
            "timers": self.destroy_timer,
            "parameters": self._undeclare,
        }
        for kind, entities in self._entities().items():
            for entity in entities - self._before_configure[kind]:
                destroy[kind](entity)
        self.engine = None

    def _undeclare(self, name):
        self._descriptors[name].read_only = False  # rclpy undeclares only writable parameters
        self.undeclare_parameter(name)

    def _start_ticking(self):
        self._timer = self.create_timer(1.0 / self.settings["rate_hz"], self._on_tick)
        self._next_slot_ns = None  # when the next tick is due on the timer's clock [ns]

    def _stop_ticking(self):
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None
            self._apply_pending()  # not ticking: the inputs are applied as they come

    # ---- parameters -----------------------------------------------------------------------
    def _declare(self, name, default, read_only, doc):
        descriptor = ParameterDescriptor(
            description=doc, read_only=read_only, dynamic_typing=isinstance(default, float)
        )
        value = self.declare_parameter(name, default, descriptor).value
        checked = check_node_value(name, value)
        if type(checked) is not type(value):  # an integer in YAML for a double: store the double
            self.set_parameters([rclpy.parameter.Parameter(name, value=checked)])
        return checked

    def _declare_muscle(self, muscle):
        """Declare every parameter of one muscle; return the values given (for validation)."""
        given = {}
        for key in ALL_NAMES:
            descriptor = ParameterDescriptor(dynamic_typing=True, description=f"muscle {muscle}: {key}")
            value = self.declare_parameter(muscle_parameter(muscle, key), None, descriptor).value
            if value is not None:
                given[key] = coerce_muscle_value(muscle, key, value)
        return validate_muscle(muscle, given)

    def _declare_joints(self):
        """geometry.joints.<coordinate>.sign/offset (read-only): the joint_states driver's convention."""
        values = {key: {} for key in JOINT_KEYS}
        for c in self.engine.joints.names:
            for key, default in JOINT_KEYS.items():
                descriptor = ParameterDescriptor(
                    read_only=True,
                    dynamic_typing=True,
                    description=f"coordinate {c}: q_model = sign q + offset ({key})",
                )
                values[key][c] = self.declare_parameter(joint_parameter(c, key), default, descriptor).value
        self.engine.joints.set_convention(values["sign"], values["offset"])

    def _on_set_parameters(self, params):
        """Validate a whole request, then apply it between two ticks (this runs in the executor)."""
        if self.settings["lock_parameters"]:
            return SetParametersResult(successful=False, reason="parameters are locked (lock_parameters: true)")
        previous = dict(self.settings)
        values = {p.name: _plain(p.value) for p in params}
        created = None
        self._apply_pending()  # the messages received before the change, as if applied on arrival
        try:
            path = values.get("record.path")
            if isinstance(path, str) and path and path != previous["record.path"]:
                # a path outside record.root, or that cannot be created, is refused here
                created = _claim_recording_directory(confine(self.record_root, path))
            applied = apply_changes(self.engine, self.settings, values)
        except ParameterError as e:
            if created is not None:
                created.rmdir()
            self.get_logger().warning(f"rejected parameter change: {e}")
            return SetParametersResult(successful=False, reason=str(e))
        if self.recorder is not None:
            self.recorder.record_control({"event": "set_parameters", "parameters": values}, self._now_ns())
        if "rate_hz" in applied and applied["rate_hz"] != previous["rate_hz"] and self._timer is not None:
            self._stop_ticking()
            self._start_ticking()
        if "record.path" in applied and applied["record.path"] != previous["record.path"]:
            self._stop_recording()
            if applied["record.path"]:
                self._start_recording(applied["record.path"])
        return SetParametersResult(successful=True)

    # ---- inputs ---------------------------------------------------------------------------
    def _now_ns(self) -> int:
        """The node's clock [ns] (ROS time: /clock with use_sim_time), read without building a Time."""
        return self._clock_handle.get_now().nanoseconds

    def _on_drive(self, data):
        self._receive(self.settings["input_mode"], data)

    def _on_lengths(self, data):
        self._receive(self.length_role, data)

    def _on_reference(self, data):
        self._receive(REFERENCE_ROLE, data)

    def _receive(self, role, data):
        """A subscription's message: held for the next tick (applied now when not ticking)."""
        self.pending.put(role, data, self._now_ns())
        if self._timer is None:
            self._apply_pending()

    def _apply_pending(self) -> None:
        """Apply every message received since the last call, in arrival order, each with its
        receive time (and record them)."""
        taken = self.pending.take()
        if taken:
            self._received(taken, self.node_tick.on_inputs(taken))

    def _received(self, taken, stamps, now=None, messages=()) -> None:
        """After applying the `taken` messages (their header stamps `stamps`): a warning if one did
        not decode; when recording, them (publish time: their stamp) and a tick's `messages` (log
        time `now`) to the recorder in one hand-off."""
        undecodable = self.engine.counts.get(UNDECODABLE, 0)
        if undecodable != self._undecodable:
            self._undecodable = undecodable
            self.get_logger().warning("undecodable JointState input", throttle_duration_sec=5.0)
        if self.recorder is not None:
            items = [
                (role, data, t, stamp if stamp > 0 else t) for (role, data, t), stamp in zip(taken, stamps.tolist())
            ]
            self._record(items + [(role, data, now, None) for role, data in messages])

    def _record(self, items) -> None:
        """Hand (role, data, log time, publish time or None) items to the recorder in one go, if recording."""
        if self.recorder is not None:
            self.recorder.record_many(items)

    # ---- ticks ----------------------------------------------------------------------------
    def _on_tick(self):
        if self._timer is None:  # an event queued before the timer was destroyed (deactivate)
            return
        wall, cpu = time.perf_counter(), time.thread_time()
        now = self._now_ns()
        lateness = None if self._next_slot_ns is None else (now - self._next_slot_ns) * 1e-9
        until = self._timer.time_until_next_call()
        self._next_slot_ns = None if until is None else now + until
        period = 1.0 / self.settings["rate_hz"]
        taken = self.pending.take()
        messages, stamps = self.node_tick.step(taken, now)
        publishers = self._output_publishers
        for role, data in messages:
            publishers[role].publish(data)
        if taken or self.recorder is not None:
            self._received(taken, stamps, now, messages)
        self._flags_period |= self.node_tick.last.outputs.input_flags
        interval = None if self._last_tick_wall is None else wall - self._last_tick_wall
        self._last_tick_wall = wall
        self.timing.record(interval, lateness, time.perf_counter() - wall, time.thread_time() - cpu, period)

    def close(self):
        """Close the recording, if any (called on SIGINT/SIGTERM)."""
        self._stop_recording()

    # ---- recording ------------------------------------------------------------------------
    def _start_recording(self, path) -> str:
        """Start recording to `path` under record.root (or `path`_N when a bag is already there); return
        the path, or "" with the reason in _record_error."""
        try:
            target = free_bag(self.record_root, path)
        except ParameterError as e:
            self._record_error = f"recording not started: {e}"
            self.get_logger().error(self._record_error)
            return ""
        topics = {
            self.settings["input_mode"]: self.sub_drive.topic_name,
            self.length_role: self.sub_lengths.topic_name,
            "tendon_force": self.pub_force.topic_name,
            "muscle_state": self.pub_state.topic_name,
            **{role: pub.topic_name for role, pub in zip(DETAIL_TOPICS, self.pub_details)},
            **{role: pub.topic_name for role, pub in {**self.pub_geometry, **self.pub_tracking}.items()},
            **({REFERENCE_ROLE: self.sub_reference.topic_name} if self.sub_reference is not None else {}),
            CONTROL_ROLE: f"{self.get_fully_qualified_name()}/control",
        }
        self.recorder = NodeRecorder(
            target,
            topics,
            self.get_fully_qualified_name(),
            parameter_snapshot(self.settings, self.engine, self.get_parameter("use_sim_time").value),
            compression=self.settings["record.compression"],
            max_file_size=self.settings["record.max_file_size"],
            max_duration=self.settings["record.max_duration"],
        )
        if self.recorder.status == "failed":
            self._record_error = f"recording to {target} failed: {self.recorder.error}"
            self.get_logger().error(self._record_error)
            self.recorder = None
            return ""
        self._record_error = ""
        self.get_logger().info(f"recording to {target}")
        return str(target)

    def _stop_recording(self):
        if self.recorder is not None:
            recorder, self.recorder = self.recorder, None
            recorder.close()
            self.get_logger().info(
                f"recording closed: {recorder.path} ({recorder.written} messages, {recorder.dropped} dropped)"
            )

    def _check_recorder(self):
        """A recorder that failed while running (disk full...) is stopped and reported."""
        if self.recorder is not None and self.recorder.status == "failed":
            self._record_error = f"recording to {self.recorder.path} stopped: {self.recorder.error}"
            self.get_logger().error(self._record_error)
            self.recorder = None

    def _on_record(self, request, response):
        if not request.data:
            was = self.recorder.path if self.recorder is not None else None
            self._stop_recording()
            response.success, response.message = True, f"recording closed: {was}" if was else "was not recording"
        elif self.recorder is not None:
            response.success, response.message = True, f"already recording to {self.recorder.path}"
        elif not self.settings["record.path"]:
            response.success, response.message = False, "record.path is empty: set it to the bag directory to write"
        else:
            path = self._start_recording(self.settings["record.path"])
            response.success = bool(path)
            response.message = f"recording to {path}" if path else self._record_error
        return response

    # ---- services -------------------------------------------------------------------------
    def _on_reset(self, request, response):
        self._apply_pending()
        if self.recorder is not None:
            self.recorder.record_control({"event": "reset"}, self._now_ns())
        self.engine.reset()
        response.success = True
        response.message = f"{len(self.engine.names)} muscles reset to equilibrium at the current inputs"
        self.get_logger().info(response.message)
        return response

    # ---- diagnostics ----------------------------------------------------------------------
    def _publish_diagnostics(self):
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        self._check_recorder()
        msg.status = [self._timing_status(), self._input_status(), self._recording_status()]
        if self.engine.tracking is not None:
            msg.status.append(self._tracking_status())
        self.pub_diag.publish(msg)

    def _publish_muscle_statuses(self):
        """The next slice of muscle statuses, in a DiagnosticArray of its own."""
        start = self._next_muscle
        stop = min(start + MUSCLE_STATUSES_PER_MESSAGE, len(self.engine.names))
        self._next_muscle = stop % len(self.engine.names)
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.status = self._muscle_statuses(start, stop)
        self.pub_diag.publish(msg)

    @staticmethod
    def _status(name, level, message, values):
        return DiagnosticStatus(
            level=level,
            name=f"muscle_node: {name}",
            message=message,
            hardware_id="muscle_ros",
            values=[KeyValue(key=k, value=f"{v:.4g}" if isinstance(v, float) else str(v)) for k, v in values.items()],
        )

    def _timing_status(self):
        t = self.timing.take(1.0 / self.settings["rate_hz"])
        t["rate_hz"] = self.settings["rate_hz"]
        warn, message = diagnose(t, self.get_parameter("use_sim_time").value)
        level = DiagnosticStatus.WARN if warn else DiagnosticStatus.OK
        return self._status("timing", level, message if self._timer is not None else "not ticking (inactive)", t)

    def _recording_status(self):
        if self.recorder is not None:
            r = self.recorder
            level = DiagnosticStatus.WARN if r.dropped else DiagnosticStatus.OK
            return self._status(
                "recording", level, f"recording to {r.path}", {"written": r.written, "dropped": r.dropped}
            )
        if self._record_error:
            return self._status("recording", DiagnosticStatus.ERROR, self._record_error, {})
        return self._status("recording", DiagnosticStatus.OK, "not recording", {})

    def _input_status(self):
        e, joints = self.engine, self.engine.joints
        limit = e.stale_before(self._now_ns())
        drive_stale = int(np.count_nonzero(e.drive_time < limit))
        missing = int(np.count_nonzero(e.length_time == NEVER))
        length_stale = int(np.count_nonzero(e.length_time < limit))
        counts = dict(e.counts)
        new = {
            k: v - self._counts_reported.get(k, 0) for k, v in counts.items() if v != self._counts_reported.get(k, 0)
        }
        self._counts_reported = counts
        clamped, unknown, joint_values = [], [], {}
        if joints is not None:
            clamped = joints.take_clamped()
            never, stale = joints.unreceived(limit)
            unknown = list(joints.unknown_names)
            self._log_unknown_joints(unknown)
            joint_values = {
                "clamped_coordinates": " ".join(clamped),
                "missing_coordinates": " ".join(never),
                "stale_coordinates": " ".join(stale),
                "ignored_joints": joints.ignored,
                "unknown_joint_names": " ".join(unknown),
            }
        if length_stale:
            level, message = (
                DiagnosticStatus.ERROR,
                f"{length_stale} muscles without a recent {self.length_role} "
                f"(lengths held{', never received' if missing else ''})",
            )
            if joints is not None:
                notes = [f"coordinates never received: {name_list(never)}"] if never else []
                notes += [f"coordinates stale: {name_list(stale)}"] if stale else []
                if unknown:
                    ignored = " (ignored)" if joints.ignore_unknown else ""
                    notes.append(f"joint_states names not in the geometry{ignored}: {name_list(unknown)}")
                message += ": " + "; ".join(notes) if notes else ""
        elif drive_stale:
            level, message = (
                DiagnosticStatus.WARN,
                f"{drive_stale} muscles without a recent {e.bank.input_mode}: treated as 0, forces relax",
            )
        elif new or clamped:
            level, message = (
                DiagnosticStatus.WARN,
                "rejected or clamped inputs: " + ", ".join(f"{k} {v}" for k, v in new.items()),
            )
            if UNKNOWN_COORDINATE in new:
                message += f" (names not in the geometry: {name_list(unknown)})"
            message += f" (outside the geometry's fit range, clamped: {', '.join(clamped)})" if clamped else ""
        else:
            level, message = DiagnosticStatus.OK, "inputs fresh"
        values = {
            "stale_drive": drive_stale,
            "stale_length": length_stale,
            "never_received_length": missing,
            "input_timeout_s": e.input_timeout,
            **{f"total_{k}": v for k, v in counts.items()},
            **joint_values,
        }
        return self._status("inputs", level, message, values)

    def _tracking_status(self):
        """The tracking mode's period: ERROR when a tick fell back (stale reference_torque), WARN
        when a solve did not converge."""
        t = self.engine.tracking
        values = {"mode": t.mode, **t.stats.take(), "iterations_last": t.iterations}
        if values["fallback_ticks"] or not t.fresh:
            level = DiagnosticStatus.ERROR
            message = f"no recent {REFERENCE_ROLE} on every coordinate: tracked muscles open loop, predicted ones at 0"
        elif values["unconverged_solves"]:
            level, message = DiagnosticStatus.WARN, f"{values['unconverged_solves']} solves did not converge"
        else:
            level, message = DiagnosticStatus.OK, f"tracking, residual RMS {values['residual_rms']:.3g}"
        return self._status("tracking", level, message, values)

    def _log_unknown_joints(self, unknown):
        """Log, once each, the joint_states names not in the geometry (INFO when ignored, else WARN)."""
        fresh = unknown[self._unknown_logged :]
        if not fresh:
            return
        self._unknown_logged = len(unknown)
        joints = self.engine.joints
        if joints.ignore_unknown:
            self.get_logger().info(
                f"joint_states: ignoring {', '.join(fresh)}: not coordinates of the geometry "
                "(geometry.ignore_unknown_joints: true)"
            )
        else:
            self.get_logger().warning(
                f"joint_states: {', '.join(fresh)} rejected: not coordinates of the geometry "
                f"({name_list(joints.names, 8)}; geometry.ignore_unknown_joints: false)"
            )

    def _muscle_statuses(self, start, stop):
        """The statuses of muscles start..stop-1, each in every period (ROS convention: a status
        returns to OK when its problem clears): OK, or what was wrong with its inputs or result
        since its last status."""
        e, joints = self.engine, self.engine.joints
        limit = e.stale_before(self._now_ns())
        solved = np.zeros(len(e.names), bool) if e.tracking is None else e.tracking.predicted  # no input needed
        rows = zip(
            range(start, stop),
            e.length_time[start:stop].tolist(),
            e.drive_time[start:stop].tolist(),
            self._flags_period[start:stop].tolist(),
            e.rejected_per_muscle[start:stop].tolist(),
        )
        self._flags_period[start:stop] = 0
        statuses = []
        for i, length_time, drive_time, flags, rejected in rows:
            problems = []
            if length_time < limit:
                problems.append(f"length {'never received' if length_time == NEVER else 'stale'}")
                if joints is not None:
                    late = np.flatnonzero(joints.spans[i] & (joints.time < limit))
                    problems[-1] += f" ({name_list([joints.names[j] for j in late])})"
            if drive_time < limit and not solved[i]:
                problems.append(f"{e.bank.input_mode} {'never received' if drive_time == NEVER else 'stale'}")
            if flags & DRIVE_CLAMPED:
                problems.append("input clamped")
            if flags & (SOLVER_FAILED | FORCE_HELD):
                problems.append("solver held the state")
            if length_time < limit:
                level = DiagnosticStatus.ERROR
            else:
                level = DiagnosticStatus.WARN if problems or flags else DiagnosticStatus.OK
            message = ", ".join(problems) or ("inputs altered" if flags else "inputs fresh")
            values = {"input_flags": flags, "rejected_inputs": rejected}
            statuses.append(self._status(f"muscle {e.names[i]}", level, message, values))
        return statuses


class MuscleNode(MuscleNodeBehaviour, Node):
    """The plain node: configured and ticking from its construction (ParameterError, with the
    reason, for bad parameters)."""

    def __init__(self, **kwargs):
        super().__init__("muscle_node", **kwargs)
        self._configure()
        self._start_ticking()


def _plain(value):
    """A parameter value as plain Python (arrays as lists) for JSON."""
    return list(value) if isinstance(value, (list, tuple)) or hasattr(value, "tolist") else value


def _claim_recording_directory(target: Path):
    """Create the bag directory `target` (confined under record.root) if needed (ParameterError with
    the OS's reason if it cannot be); return it if this call created it (empty), else None."""
    if target.is_dir():
        return None
    try:
        target.mkdir(parents=True)
    except OSError as e:
        raise ParameterError(
            f"record.path = {str(target)!r}: cannot create it ({type(e).__name__}: {e.strerror or e})"
        ) from e
    return target
