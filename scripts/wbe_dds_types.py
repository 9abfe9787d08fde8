"""wbe's DDS types for Python tools (scripts/wbe_view.py, tests/scenarios/suite.py), written by
hand from idl/ros2.idl and idl/wbe.idl.

These tools talk to `wbe serve` and `wbe sim --dds` as any other client would, through the PyPI
`cyclonedds` package: if a field here differs from the IDL, the two sides never match (the
scenario suite then fails on its first wait). The layouts are ROS 2's (@final, keyless, XCDR1).
"""

from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.idl import IdlStruct  # noqa: F401  (also used by callers to tell data from
#                                                   instance-state changes)
from cyclonedds.idl.annotations import final
from cyclonedds.idl.types import byte, float64, int32, sequence, uint32, uint64
from cyclonedds.util import duration


@final
@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@final
@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@final
@dataclass
class MultiArrayDimension(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayDimension_"):
    label: str
    size: uint32
    stride: uint32


@final
@dataclass
class MultiArrayLayout(IdlStruct, typename="std_msgs::msg::dds_::MultiArrayLayout_"):
    dim: sequence[MultiArrayDimension]
    data_offset: uint32


@final
@dataclass
class Float64MultiArray(IdlStruct, typename="std_msgs::msg::dds_::Float64MultiArray_"):
    layout: MultiArrayLayout
    data: sequence[float64]


@final
@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@final
@dataclass
class Wrench(IdlStruct, typename="geometry_msgs::msg::dds_::Wrench_"):
    force: Vector3
    torque: Vector3


@final
@dataclass
class WrenchStamped(IdlStruct, typename="geometry_msgs::msg::dds_::WrenchStamped_"):
    header: Header
    wrench: Wrench


@final
@dataclass
class Point(IdlStruct, typename="geometry_msgs::msg::dds_::Point_"):
    x: float64
    y: float64
    z: float64


@final
@dataclass
class PointStamped(IdlStruct, typename="geometry_msgs::msg::dds_::PointStamped_"):
    header: Header
    point: Point


@final
@dataclass
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]


@final
@dataclass
class InputStatus(IdlStruct, typename="wbe::msg::dds_::InputStatus_"):
    name: str
    health: str
    received: uint64
    dropped: uint64
    age: float64
    writers: int32


@final
@dataclass
class LimbStatus(IdlStruct, typename="wbe::msg::dds_::LimbStatus_"):
    name: str
    mode: str


@final
@dataclass
class FtOffsetStatus(IdlStruct, typename="wbe::msg::dds_::FtOffsetStatus_"):
    name: str
    status: str    # tracking, frozen or unobservable
    offset: Wrench  # [N, N m] the sensor's URDF frame and direction


@final
@dataclass
class EstimatorStatus(IdlStruct, typename="wbe::msg::dds_::EstimatorStatus_"):
    header: Header
    status_number: uint64
    estimates_valid: bool
    inputs_stale: bool
    estimates: uint64
    stale_events: uint64
    deadline_missed: uint64
    dropped_wrong_names: uint64
    dropped_wrong_count: uint64
    dropped_non_finite: uint64
    dropped_wrong_length: uint64
    dropped_time_backwards: uint64
    dropped_unknown_frame: uint64
    estimator_errors: uint64
    cycle_time_last: float64
    cycle_time_mean: float64
    cycle_time_max: float64
    inputs: sequence[InputStatus]
    limbs: sequence[LimbStatus]
    contact_frames: sequence[str]
    setpoints: str
    late_samples: uint64
    holds: uint64
    ramps: uint64
    ft_offsets: sequence[FtOffsetStatus]  # empty when offset tracking is off


@final
@dataclass
class Command(IdlStruct, typename="wbe::msg::dds_::Command_"):
    request_id: uint64
    command: str
    limb: str
    mode: str
    gains: sequence[float64]
    frames: sequence[str]
    samples: uint32


@final
@dataclass
class CommandReply(IdlStruct, typename="wbe::msg::dds_::CommandReply_"):
    request_id: uint64
    success: bool
    command: str
    reason: str
    result: str


@final
@dataclass
class KeyValue(IdlStruct, typename="diagnostic_msgs::msg::dds_::KeyValue_"):
    key: str
    value: str


@final
@dataclass
class DiagnosticStatus(IdlStruct, typename="diagnostic_msgs::msg::dds_::DiagnosticStatus_"):
    level: byte  # the message's `byte` (IDL octet): OK 0, WARN 1, ERROR 2, STALE 3
    name: str
    message: str
    hardware_id: str
    values: sequence[KeyValue]


@final
@dataclass
class DiagnosticArray(IdlStruct, typename="diagnostic_msgs::msg::dds_::DiagnosticArray_"):
    header: Header
    status: sequence[DiagnosticStatus]


DIAGNOSTIC_LEVELS = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}


def stamp_seconds(header):
    """A header's stamp in seconds."""
    return header.stamp.sec + 1e-9 * header.stamp.nanosec


def stamp_of(t):
    """builtin_interfaces/Time for t seconds (t >= 0)."""
    sec = int(t)
    return Time(sec=sec, nanosec=int(round((t - sec) * 1e9)))


def reliable_qos(depth):
    """Reliable, keep-last `depth`, XCDR1: matches wbe's writers and readers."""
    return Qos(
        Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
        Policy.History.KeepLast(depth),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    )
