//! Sans-IO codec for Universal Robots' RTDE protocol (versions 1 and 2).
//!
//! Bytes in, typed packages out, and back; no sockets. Every package is
//! `uint16 size | uint8 type | payload`, big-endian, where `size` counts the 3-byte header.
//! [`Framer`] splits a byte stream (fed in arbitrary pieces) into [`RawPackage`]s;
//! [`Request`] (client → controller) and [`Reply`] (controller → client) give them meaning;
//! [`Recipe`] turns a data package payload into typed [`Value`]s using the field table
//! ([`output_type`], [`input_type`]).
//!
//! Protocol differences (v1 → v2): 'O' requests gain a `double` frequency, 'O' replies and
//! output 'U' packages gain a recipe-id byte, and 'M' changes from `level + message` to
//! length-prefixed message and source followed by the level. Input data packages and 'I'
//! replies carry the recipe id in both versions.
//!
//! Architecture Invariant: nothing here panics on arbitrary bytes; every failure is a
//! [`CodecError`] naming the package or field.

use thiserror::Error;

/// Size of the package header (`uint16 size`, `uint8 type`).
pub const HEADER_SIZE: usize = 3;
/// Largest package the 16-bit size field can describe.
pub const MAX_PACKAGE_SIZE: usize = u16::MAX as usize;

/// Errors of the codec, each naming the package or field concerned.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CodecError {
    /// The size field is smaller than the header itself.
    #[error("package size {size} is smaller than the {HEADER_SIZE}-byte header")]
    SizeTooSmall {
        /// The size field as received.
        size: u16,
    },
    /// The type byte is not an RTDE package type.
    #[error("unknown package type 0x{kind:02x}")]
    UnknownPackage {
        /// The type byte.
        kind: u8,
    },
    /// A payload has the wrong length.
    #[error("package '{package}': payload is {got} bytes, expected {expected}")]
    PayloadLength {
        /// Package type character.
        package: char,
        /// What was expected, e.g. `1` or `at least 8`.
        expected: String,
        /// Bytes received.
        got: usize,
    },
    /// A package would not fit the 16-bit size field.
    #[error("package '{package}': {size} bytes do not fit the 16-bit size field")]
    TooLarge {
        /// Package type character.
        package: char,
        /// Total size it would have.
        size: usize,
    },
    /// A text field is not ASCII.
    #[error("package '{package}': {what} is not ascii text")]
    NotAscii {
        /// Package type character.
        package: char,
        /// Which text (`names`, `types`, `message`, `source`).
        what: &'static str,
    },
    /// A name contains a comma, or a string is longer than its 8-bit length prefix allows.
    #[error("package '{package}': invalid {what} `{text}`")]
    InvalidText {
        /// Package type character.
        package: char,
        /// Which text.
        what: &'static str,
        /// The offending text.
        text: String,
    },
    /// A type name in a setup reply is not an RTDE type.
    #[error("unknown data type `{name}`")]
    UnknownDataType {
        /// The type name as received.
        name: String,
    },
    /// A data package does not match its recipe length.
    #[error("data package for recipe {recipe_id}: {got} payload bytes, recipe needs {expected}")]
    DataLength {
        /// The recipe id.
        recipe_id: u8,
        /// Bytes the recipe needs.
        expected: usize,
        /// Bytes received.
        got: usize,
    },
    /// A data package names another recipe.
    #[error("data package for recipe {got}, expected recipe {expected}")]
    RecipeMismatch {
        /// The recipe expected.
        expected: u8,
        /// The recipe id received.
        got: u8,
    },
    /// Wrong number of values for a recipe.
    #[error("recipe {recipe_id} has {expected} fields, got {got} values")]
    ValueCount {
        /// The recipe id.
        recipe_id: u8,
        /// Fields in the recipe.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A value does not have its field's type.
    #[error("field `{field}` is {expected}, value is {got}")]
    ValueType {
        /// Field name.
        field: String,
        /// The field's type name.
        expected: &'static str,
        /// The value's type name.
        got: &'static str,
    },
}

/// Protocol version negotiated with 'V'.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ProtocolVersion {
    /// Version 1 (no frequency, no output recipe ids).
    V1,
    /// Version 2.
    V2,
}

impl ProtocolVersion {
    /// The number sent in a 'V' request.
    pub fn number(self) -> u16 {
        match self {
            Self::V1 => 1,
            Self::V2 => 2,
        }
    }

    /// The version with this number, if supported.
    pub fn from_number(n: u16) -> Option<Self> {
        match n {
            1 => Some(Self::V1),
            2 => Some(Self::V2),
            _ => None,
        }
    }
}

/// Package type bytes.
pub mod kind {
    /// RTDE_REQUEST_PROTOCOL_VERSION.
    pub const REQUEST_PROTOCOL_VERSION: u8 = b'V';
    /// RTDE_GET_URCONTROL_VERSION.
    pub const GET_URCONTROL_VERSION: u8 = b'v';
    /// RTDE_TEXT_MESSAGE.
    pub const TEXT_MESSAGE: u8 = b'M';
    /// RTDE_DATA_PACKAGE.
    pub const DATA_PACKAGE: u8 = b'U';
    /// RTDE_CONTROL_PACKAGE_SETUP_OUTPUTS.
    pub const SETUP_OUTPUTS: u8 = b'O';
    /// RTDE_CONTROL_PACKAGE_SETUP_INPUTS.
    pub const SETUP_INPUTS: u8 = b'I';
    /// RTDE_CONTROL_PACKAGE_START.
    pub const START: u8 = b'S';
    /// RTDE_CONTROL_PACKAGE_PAUSE.
    pub const PAUSE: u8 = b'P';
    /// Every known type byte.
    pub const ALL: [u8; 8] = [
        REQUEST_PROTOCOL_VERSION,
        GET_URCONTROL_VERSION,
        TEXT_MESSAGE,
        DATA_PACKAGE,
        SETUP_OUTPUTS,
        SETUP_INPUTS,
        START,
        PAUSE,
    ];
}

/// An RTDE data type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DataType {
    /// 1 byte, 0 = false.
    Bool,
    /// 1 byte.
    Uint8,
    /// 4 bytes.
    Uint32,
    /// 8 bytes.
    Uint64,
    /// 4 bytes, two's complement.
    Int32,
    /// IEEE-754 binary64.
    Double,
    /// 3 doubles.
    Vector3d,
    /// 6 doubles.
    Vector6d,
    /// 6 int32.
    Vector6Int32,
    /// 6 uint32.
    Vector6Uint32,
}

impl DataType {
    /// Every data type.
    pub const ALL: [DataType; 10] = [
        Self::Bool,
        Self::Uint8,
        Self::Uint32,
        Self::Uint64,
        Self::Int32,
        Self::Double,
        Self::Vector3d,
        Self::Vector6d,
        Self::Vector6Int32,
        Self::Vector6Uint32,
    ];

    /// The wire name, e.g. `VECTOR6D`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bool => "BOOL",
            Self::Uint8 => "UINT8",
            Self::Uint32 => "UINT32",
            Self::Uint64 => "UINT64",
            Self::Int32 => "INT32",
            Self::Double => "DOUBLE",
            Self::Vector3d => "VECTOR3D",
            Self::Vector6d => "VECTOR6D",
            Self::Vector6Int32 => "VECTOR6INT32",
            Self::Vector6Uint32 => "VECTOR6UINT32",
        }
    }

    /// The type with this wire name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }

    /// Encoded size in bytes.
    pub fn size(self) -> usize {
        match self {
            Self::Bool | Self::Uint8 => 1,
            Self::Uint32 | Self::Int32 => 4,
            Self::Uint64 | Self::Double => 8,
            Self::Vector3d | Self::Vector6Int32 | Self::Vector6Uint32 => 24,
            Self::Vector6d => 48,
        }
    }
}

/// One entry of a setup reply: a type, or why the field cannot be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FieldType {
    /// The field exists with this type.
    Type(DataType),
    /// The controller does not know the name.
    NotFound,
    /// Another client (or a fieldbus) owns the input.
    InUse,
}

impl FieldType {
    /// The wire name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Type(t) => t.name(),
            Self::NotFound => "NOT_FOUND",
            Self::InUse => "IN_USE",
        }
    }

    /// Parses a wire name.
    pub fn from_name(name: &str) -> Result<Self, CodecError> {
        match name {
            "NOT_FOUND" => Ok(Self::NotFound),
            "IN_USE" => Ok(Self::InUse),
            _ => DataType::from_name(name)
                .map(Self::Type)
                .ok_or_else(|| CodecError::UnknownDataType { name: name.to_owned() }),
        }
    }
}

/// A typed value of a data package field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// BOOL.
    Bool(bool),
    /// UINT8.
    Uint8(u8),
    /// UINT32.
    Uint32(u32),
    /// UINT64.
    Uint64(u64),
    /// INT32.
    Int32(i32),
    /// DOUBLE.
    Double(f64),
    /// VECTOR3D.
    Vector3d([f64; 3]),
    /// VECTOR6D.
    Vector6d([f64; 6]),
    /// VECTOR6INT32.
    Vector6Int32([i32; 6]),
    /// VECTOR6UINT32.
    Vector6Uint32([u32; 6]),
}

impl Value {
    /// The value's data type.
    pub fn data_type(&self) -> DataType {
        match self {
            Self::Bool(_) => DataType::Bool,
            Self::Uint8(_) => DataType::Uint8,
            Self::Uint32(_) => DataType::Uint32,
            Self::Uint64(_) => DataType::Uint64,
            Self::Int32(_) => DataType::Int32,
            Self::Double(_) => DataType::Double,
            Self::Vector3d(_) => DataType::Vector3d,
            Self::Vector6d(_) => DataType::Vector6d,
            Self::Vector6Int32(_) => DataType::Vector6Int32,
            Self::Vector6Uint32(_) => DataType::Vector6Uint32,
        }
    }

    /// The all-zero value of a type.
    pub fn zero(t: DataType) -> Self {
        match t {
            DataType::Bool => Self::Bool(false),
            DataType::Uint8 => Self::Uint8(0),
            DataType::Uint32 => Self::Uint32(0),
            DataType::Uint64 => Self::Uint64(0),
            DataType::Int32 => Self::Int32(0),
            DataType::Double => Self::Double(0.0),
            DataType::Vector3d => Self::Vector3d([0.0; 3]),
            DataType::Vector6d => Self::Vector6d([0.0; 6]),
            DataType::Vector6Int32 => Self::Vector6Int32([0; 6]),
            DataType::Vector6Uint32 => Self::Vector6Uint32([0; 6]),
        }
    }

    /// Appends the big-endian encoding.
    pub fn encode_into(&self, out: &mut Vec<u8>) {
        match self {
            Self::Bool(b) => out.push(u8::from(*b)),
            Self::Uint8(v) => out.push(*v),
            Self::Uint32(v) => out.extend_from_slice(&v.to_be_bytes()),
            Self::Uint64(v) => out.extend_from_slice(&v.to_be_bytes()),
            Self::Int32(v) => out.extend_from_slice(&v.to_be_bytes()),
            Self::Double(v) => out.extend_from_slice(&v.to_be_bytes()),
            Self::Vector3d(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
            Self::Vector6d(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
            Self::Vector6Int32(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
            Self::Vector6Uint32(v) => v.iter().for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        }
    }

    /// Decodes a value of type `t` from the front of `bytes` (which must hold `t.size()` bytes).
    fn decode(t: DataType, bytes: &[u8]) -> Option<Self> {
        let mut r = Reader::new(bytes);
        Some(match t {
            DataType::Bool => Self::Bool(r.u8()? != 0),
            DataType::Uint8 => Self::Uint8(r.u8()?),
            DataType::Uint32 => Self::Uint32(r.u32()?),
            DataType::Uint64 => Self::Uint64(r.u64()?),
            DataType::Int32 => Self::Int32(r.u32()? as i32),
            DataType::Double => Self::Double(r.f64()?),
            DataType::Vector3d => Self::Vector3d([r.f64()?, r.f64()?, r.f64()?]),
            DataType::Vector6d => {
                Self::Vector6d([r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?, r.f64()?])
            }
            DataType::Vector6Int32 => Self::Vector6Int32([
                r.u32()? as i32,
                r.u32()? as i32,
                r.u32()? as i32,
                r.u32()? as i32,
                r.u32()? as i32,
                r.u32()? as i32,
            ]),
            DataType::Vector6Uint32 => {
                Self::Vector6Uint32([r.u32()?, r.u32()?, r.u32()?, r.u32()?, r.u32()?, r.u32()?])
            }
        })
    }
}

/// A big-endian cursor that returns `None` instead of reading past the end.
struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Self { bytes }
    }

    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (head, rest) = self.bytes.split_first_chunk::<N>()?;
        self.bytes = rest;
        Some(*head)
    }

    fn u8(&mut self) -> Option<u8> {
        self.take::<1>().map(|b| b[0])
    }

    fn u32(&mut self) -> Option<u32> {
        self.take::<4>().map(u32::from_be_bytes)
    }

    fn u64(&mut self) -> Option<u64> {
        self.take::<8>().map(u64::from_be_bytes)
    }

    fn f64(&mut self) -> Option<f64> {
        self.take::<8>().map(f64::from_be_bytes)
    }
}

/// Type of an output field (controller → client), including the input registers, which can
/// be read back as outputs. `None` for unknown names (the controller answers `NOT_FOUND`).
pub fn output_type(name: &str) -> Option<DataType> {
    use DataType::*;
    let fixed = match name {
        "timestamp"
        | "payload"
        | "actual_execution_time"
        | "speed_scaling"
        | "target_speed_fraction"
        | "actual_momentum"
        | "actual_main_voltage"
        | "actual_robot_voltage"
        | "actual_robot_current"
        | "tcp_force_scalar"
        | "joint_position_deviation_ratio"
        | "standard_analog_input0"
        | "standard_analog_input1"
        | "standard_analog_output0"
        | "standard_analog_output1"
        | "io_current"
        | "tool_analog_input0"
        | "tool_analog_input1"
        | "tool_output_current"
        | "tool_temperature" => Double,
        "target_q"
        | "target_qd"
        | "target_qdd"
        | "target_current"
        | "target_moment"
        | "actual_q"
        | "actual_qd"
        | "actual_current"
        | "actual_current_window"
        | "actual_current_as_torque"
        | "joint_control_output"
        | "actual_TCP_pose"
        | "actual_TCP_speed"
        | "actual_TCP_force"
        | "ft_raw_wrench"
        | "target_TCP_pose"
        | "target_TCP_speed"
        | "tcp_offset"
        | "payload_inertia"
        | "joint_temperatures"
        | "actual_joint_voltage" => Vector6d,
        "actual_tool_accelerometer" | "elbow_position" | "elbow_velocity" | "payload_cog" => Vector3d,
        "robot_mode" | "safety_mode" | "safety_status" | "tool_output_voltage" => Int32,
        "joint_mode" => Vector6Int32,
        "runtime_state"
        | "robot_status_bits"
        | "safety_status_bits"
        | "analog_io_types"
        | "script_control_line"
        | "tool_mode"
        | "tool_analog_input_types"
        | "output_bit_registers0_to_31"
        | "output_bit_registers32_to_63" => Uint32,
        "actual_digital_input_bits"
        | "actual_digital_output_bits"
        | "actual_configurable_digital_input_bits"
        | "actual_configurable_digital_output_bits" => Uint64,
        "tool_output_mode" | "tool_digital_output0_mode" | "tool_digital_output1_mode" => Uint8,
        _ => return register_type(name, "output").or_else(|| input_type(name)),
    };
    Some(fixed)
}

/// Type of an input field (client → controller). `None` for unknown names.
pub fn input_type(name: &str) -> Option<DataType> {
    use DataType::*;
    let fixed = match name {
        "speed_slider_mask" => Uint32,
        "speed_slider_fraction" | "standard_analog_output_0" | "standard_analog_output_1" => Double,
        "standard_digital_output_mask"
        | "standard_digital_output"
        | "configurable_digital_output_mask"
        | "configurable_digital_output"
        | "tool_digital_output_mask"
        | "tool_digital_output"
        | "standard_analog_output_mask"
        | "standard_analog_output_type" => Uint8,
        "external_force_torque" => Vector6d,
        _ => return register_type(name, "input"),
    };
    Some(fixed)
}

/// General-purpose registers: `{dir}_int_register_0..47`, `{dir}_double_register_0..47`,
/// `{dir}_bit_register_64..127`, `{dir}_bit_registers0_to_31` and `…32_to_63`.
fn register_type(name: &str, dir: &str) -> Option<DataType> {
    let rest = name.strip_prefix(dir)?.strip_prefix('_')?;
    if rest == "bit_registers0_to_31" || rest == "bit_registers32_to_63" {
        return Some(DataType::Uint32);
    }
    let (kind, index) = rest.rsplit_once("_register_")?;
    if index.is_empty()
        || !index.bytes().all(|b| b.is_ascii_digit())
        || (index.len() > 1 && index.starts_with('0'))
    {
        return None;
    }
    let index: u32 = index.parse().ok()?;
    match kind {
        "int" if index < 48 => Some(DataType::Int32),
        "double" if index < 48 => Some(DataType::Double),
        "bit" if (64..128).contains(&index) => Some(DataType::Bool),
        _ => None,
    }
}

/// A framed package: its type byte and payload (the header stripped).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawPackage {
    /// Type byte.
    pub kind: u8,
    /// Payload.
    pub payload: Vec<u8>,
}

impl RawPackage {
    /// Header plus payload, ready to send.
    pub fn to_bytes(&self) -> Result<Vec<u8>, CodecError> {
        frame(self.kind, &self.payload)
    }
}

/// Prefixes `payload` with the header for package `kind`.
pub fn frame(kind: u8, payload: &[u8]) -> Result<Vec<u8>, CodecError> {
    let mut out = Vec::with_capacity(HEADER_SIZE + payload.len());
    frame_into(&mut out, kind, |out| {
        out.extend_from_slice(payload);
        Ok(())
    })?;
    Ok(out)
}

/// Appends one package of type `kind` to `out`: the header, then whatever `body` appends, with
/// the size field patched afterwards. On an error `out` is left as it was. Allocates nothing
/// once `out` has the capacity (the control loop reuses one buffer per connection).
pub fn frame_into(
    out: &mut Vec<u8>,
    kind: u8,
    body: impl FnOnce(&mut Vec<u8>) -> Result<(), CodecError>,
) -> Result<(), CodecError> {
    let start = out.len();
    out.extend_from_slice(&[0, 0, kind]);
    let size = body(out).and_then(|()| {
        let size = out.len() - start;
        u16::try_from(size).map_err(|_| CodecError::TooLarge { package: char::from(kind), size })
    });
    match size {
        Ok(size) => {
            out[start..start + 2].copy_from_slice(&size.to_be_bytes());
            Ok(())
        }
        Err(e) => {
            out.truncate(start);
            Err(e)
        }
    }
}

/// Splits a byte stream into packages. Feed it whatever `read` returned; take packages out.
///
/// Once it has returned an error the stream is out of step and the connection should be
/// closed; further calls return the same error.
#[derive(Debug, Default, Clone)]
pub struct Framer {
    buf: Vec<u8>,
    start: usize,
}

impl Framer {
    /// An empty framer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        if self.start > 0 && self.start == self.buf.len() {
            self.buf.clear();
            self.start = 0;
        } else if self.start > 4096 {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// Bytes received but not yet returned as packages.
    pub fn buffered(&self) -> usize {
        self.buf.len() - self.start
    }

    /// The next complete package, `Ok(None)` if more bytes are needed.
    pub fn next_package(&mut self) -> Result<Option<RawPackage>, CodecError> {
        let mut payload = Vec::new();
        Ok(self.next_package_into(&mut payload)?.map(|kind| RawPackage { kind, payload }))
    }

    /// Like [`Framer::next_package`], but copies the payload into `payload` (cleared first) and
    /// returns the type byte: no allocation once `payload` has the capacity.
    pub fn next_package_into(&mut self, payload: &mut Vec<u8>) -> Result<Option<u8>, CodecError> {
        let pending = &self.buf[self.start..];
        let Some(&[hi, lo, kind]) = pending.first_chunk::<3>() else {
            return Ok(None);
        };
        let size = u16::from_be_bytes([hi, lo]);
        if usize::from(size) < HEADER_SIZE {
            return Err(CodecError::SizeTooSmall { size });
        }
        let size = usize::from(size);
        if pending.len() < size {
            return Ok(None);
        }
        payload.clear();
        payload.extend_from_slice(&pending[HEADER_SIZE..size]);
        self.start += size;
        Ok(Some(kind))
    }
}

/// A text message ('M'), either direction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TextMessage {
    /// 0 EXCEPTION, 1 ERROR, 2 WARNING, 3 INFO.
    pub level: u8,
    /// The message.
    pub message: String,
    /// Its source (v2 only; empty in v1).
    pub source: String,
}

/// Text message levels.
pub mod level {
    /// EXCEPTION.
    pub const EXCEPTION: u8 = 0;
    /// ERROR.
    pub const ERROR: u8 = 1;
    /// WARNING.
    pub const WARNING: u8 = 2;
    /// INFO.
    pub const INFO: u8 = 3;
}

impl TextMessage {
    fn encode(&self, version: ProtocolVersion) -> Result<Vec<u8>, CodecError> {
        let mut out = Vec::new();
        match version {
            ProtocolVersion::V1 => {
                out.push(self.level);
                out.extend_from_slice(ascii(kind::TEXT_MESSAGE, "message", &self.message)?);
            }
            ProtocolVersion::V2 => {
                for (what, text) in [("message", &self.message), ("source", &self.source)] {
                    let bytes = ascii(kind::TEXT_MESSAGE, what, text)?;
                    let len = u8::try_from(bytes.len()).map_err(|_| CodecError::InvalidText {
                        package: 'M',
                        what,
                        text: text.clone(),
                    })?;
                    out.push(len);
                    out.extend_from_slice(bytes);
                }
                out.push(self.level);
            }
        }
        Ok(out)
    }

    fn decode(version: ProtocolVersion, payload: &[u8]) -> Result<Self, CodecError> {
        let short = |expected: &str| CodecError::PayloadLength {
            package: 'M',
            expected: expected.to_owned(),
            got: payload.len(),
        };
        match version {
            ProtocolVersion::V1 => {
                let (&level, rest) = payload.split_first().ok_or_else(|| short("at least 1"))?;
                Ok(Self { level, message: from_ascii(b'M', "message", rest)?, source: String::new() })
            }
            ProtocolVersion::V2 => {
                let (&mlen, rest) = payload.split_first().ok_or_else(|| short("at least 3"))?;
                let message = rest.get(..usize::from(mlen)).ok_or_else(|| short("more (message length)"))?;
                let rest = &rest[usize::from(mlen)..];
                let (&slen, rest) = rest.split_first().ok_or_else(|| short("more (source length)"))?;
                let source = rest.get(..usize::from(slen)).ok_or_else(|| short("more (source)"))?;
                let rest = &rest[usize::from(slen)..];
                let [level] = rest else {
                    return Err(short("exactly 1 level byte after the source"));
                };
                Ok(Self {
                    level: *level,
                    message: from_ascii(b'M', "message", message)?,
                    source: from_ascii(b'M', "source", source)?,
                })
            }
        }
    }
}

/// Controller software version, the reply to 'v'.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ControllerVersion {
    /// Major (3 for CB3, 5 for e-Series).
    pub major: u32,
    /// Minor.
    pub minor: u32,
    /// Bugfix.
    pub bugfix: u32,
    /// Build.
    pub build: u32,
}

impl std::fmt::Display for ControllerVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}.{}.{}", self.major, self.minor, self.bugfix, self.build)
    }
}

/// A package sent by a client.
#[derive(Debug, Clone, PartialEq)]
pub enum Request {
    /// 'V': ask for a protocol version (the number, possibly unsupported).
    RequestProtocolVersion {
        /// Requested version number.
        version: u16,
    },
    /// 'v'.
    GetUrcontrolVersion,
    /// 'O': subscribe to outputs.
    SetupOutputs {
        /// Frequency in Hz (v2; `None` in v1).
        frequency: Option<f64>,
        /// Field names (empty names dropped on decode; a non-ASCII byte decodes as U+FFFD).
        names: Vec<String>,
    },
    /// 'I': register an input recipe.
    SetupInputs {
        /// Field names (empty names dropped on decode; a non-ASCII byte decodes as U+FFFD).
        names: Vec<String>,
    },
    /// 'S'.
    Start,
    /// 'P'.
    Pause,
    /// 'U': input data; decode `payload` with the input [`Recipe`].
    Data {
        /// Input recipe id.
        recipe_id: u8,
        /// Encoded field values.
        payload: Vec<u8>,
    },
    /// 'M' sent by a client.
    Text(TextMessage),
}

/// A package sent by the controller.
#[derive(Debug, Clone, PartialEq)]
pub enum Reply {
    /// 'V'.
    ProtocolVersion {
        /// Whether the version was accepted.
        accepted: bool,
    },
    /// 'v'.
    UrcontrolVersion(ControllerVersion),
    /// 'O'.
    SetupOutputs {
        /// Output recipe id (v2; `None` in v1). 0 when a field is `NOT_FOUND`.
        recipe_id: Option<u8>,
        /// One entry per requested name.
        types: Vec<FieldType>,
    },
    /// 'I'.
    SetupInputs {
        /// Input recipe id.
        recipe_id: u8,
        /// One entry per requested name.
        types: Vec<FieldType>,
    },
    /// 'S'.
    Start {
        /// Whether streaming started.
        accepted: bool,
    },
    /// 'P'.
    Pause {
        /// Whether streaming paused.
        accepted: bool,
    },
    /// 'U': output data; decode `payload` with the output [`Recipe`].
    Data {
        /// Output recipe id (v2; `None` in v1).
        recipe_id: Option<u8>,
        /// Encoded field values.
        payload: Vec<u8>,
    },
    /// 'M'.
    Text(TextMessage),
}

fn ascii<'a>(package: u8, what: &'static str, text: &'a str) -> Result<&'a [u8], CodecError> {
    if text.is_ascii() {
        Ok(text.as_bytes())
    } else {
        Err(CodecError::NotAscii { package: char::from(package), what })
    }
}

fn from_ascii(package: u8, what: &'static str, bytes: &[u8]) -> Result<String, CodecError> {
    if bytes.is_ascii() {
        Ok(bytes.iter().map(|&b| char::from(b)).collect())
    } else {
        Err(CodecError::NotAscii { package: char::from(package), what })
    }
}

fn join_names(
    package: u8,
    what: &'static str,
    names: &[String],
    out: &mut Vec<u8>,
) -> Result<(), CodecError> {
    for (i, name) in names.iter().enumerate() {
        let bytes = ascii(package, what, name)?;
        if name.is_empty() || name.contains(',') {
            return Err(CodecError::InvalidText { package: char::from(package), what, text: name.clone() });
        }
        if i > 0 {
            out.push(b',');
        }
        out.extend_from_slice(bytes);
    }
    Ok(())
}

/// Splits a comma-separated list and drops empty entries (ur_rtde's trailing comma).
fn split_names(package: u8, what: &'static str, bytes: &[u8]) -> Result<Vec<String>, CodecError> {
    let text = from_ascii(package, what, bytes)?;
    Ok(text.split(',').filter(|s| !s.is_empty()).map(str::to_owned).collect())
}

/// Splits the names of a setup request ('O', 'I') and drops empty entries. A byte that is not
/// ASCII decodes as U+FFFD, one per byte: no field name has one, so the controller answers
/// `NOT_FOUND` for that name instead of failing the whole package, and a name keeps one char
/// per byte sent (docs/rtde.md §2).
fn split_request_names(bytes: &[u8]) -> Vec<String> {
    let name = |s: &[u8]| {
        s.iter().map(|&b| if b.is_ascii() { char::from(b) } else { char::REPLACEMENT_CHARACTER }).collect()
    };
    bytes.split(|b| *b == b',').filter(|s| !s.is_empty()).map(name).collect()
}

fn split_types(package: u8, bytes: &[u8]) -> Result<Vec<FieldType>, CodecError> {
    split_names(package, "types", bytes)?.iter().map(|n| FieldType::from_name(n)).collect()
}

fn one_byte(package: u8, payload: &[u8]) -> Result<bool, CodecError> {
    match payload {
        [b] => Ok(*b != 0),
        _ => Err(CodecError::PayloadLength {
            package: char::from(package),
            expected: "1".into(),
            got: payload.len(),
        }),
    }
}

fn empty(package: u8, payload: &[u8]) -> Result<(), CodecError> {
    if payload.is_empty() {
        Ok(())
    } else {
        Err(CodecError::PayloadLength {
            package: char::from(package),
            expected: "0".into(),
            got: payload.len(),
        })
    }
}

fn split_id(package: u8, payload: &[u8]) -> Result<(u8, &[u8]), CodecError> {
    // `ok_or_else`: the error names its field in a String, built only when it is needed (the
    // streaming path must not allocate).
    payload.split_first().map(|(id, rest)| (*id, rest)).ok_or_else(|| CodecError::PayloadLength {
        package: char::from(package),
        expected: "at least 1".into(),
        got: 0,
    })
}

/// Appends an input data package ('U', client → controller) for `recipe_id` to `out`; `fields`
/// appends the field bytes. The recipe id is sent in both protocol versions.
pub fn encode_input_data_into(
    out: &mut Vec<u8>,
    recipe_id: u8,
    fields: impl FnOnce(&mut Vec<u8>) -> Result<(), CodecError>,
) -> Result<(), CodecError> {
    frame_into(out, kind::DATA_PACKAGE, |out| {
        out.push(recipe_id);
        fields(out)
    })
}

/// Splits the payload of an output data package ('U', controller → client) into its recipe id
/// (v2 only) and the field bytes.
pub fn split_output_data(
    version: ProtocolVersion,
    payload: &[u8],
) -> Result<(Option<u8>, &[u8]), CodecError> {
    match version {
        ProtocolVersion::V2 => {
            let (id, rest) = split_id(kind::DATA_PACKAGE, payload)?;
            Ok((Some(id), rest))
        }
        ProtocolVersion::V1 => Ok((None, payload)),
    }
}

impl Request {
    /// Type byte of this package.
    pub fn kind(&self) -> u8 {
        match self {
            Self::RequestProtocolVersion { .. } => kind::REQUEST_PROTOCOL_VERSION,
            Self::GetUrcontrolVersion => kind::GET_URCONTROL_VERSION,
            Self::SetupOutputs { .. } => kind::SETUP_OUTPUTS,
            Self::SetupInputs { .. } => kind::SETUP_INPUTS,
            Self::Start => kind::START,
            Self::Pause => kind::PAUSE,
            Self::Data { .. } => kind::DATA_PACKAGE,
            Self::Text(_) => kind::TEXT_MESSAGE,
        }
    }

    /// The full package (header included) in protocol `version`.
    ///
    /// In v1 a `SetupOutputs` frequency is not sent.
    pub fn encode(&self, version: ProtocolVersion) -> Result<Vec<u8>, CodecError> {
        let k = self.kind();
        let mut p = Vec::new();
        match self {
            Self::RequestProtocolVersion { version } => p.extend_from_slice(&version.to_be_bytes()),
            Self::GetUrcontrolVersion | Self::Start | Self::Pause => {}
            Self::SetupOutputs { frequency, names } => {
                if version == ProtocolVersion::V2 {
                    p.extend_from_slice(&frequency.unwrap_or(0.0).to_be_bytes());
                }
                join_names(k, "names", names, &mut p)?;
            }
            Self::SetupInputs { names } => join_names(k, "names", names, &mut p)?,
            Self::Data { recipe_id, payload } => {
                let mut out = Vec::with_capacity(HEADER_SIZE + 1 + payload.len());
                encode_input_data_into(&mut out, *recipe_id, |out| {
                    out.extend_from_slice(payload);
                    Ok(())
                })?;
                return Ok(out);
            }
            Self::Text(m) => p = m.encode(version)?,
        }
        frame(k, &p)
    }

    /// Decodes a framed package sent by a client.
    pub fn decode(version: ProtocolVersion, raw: &RawPackage) -> Result<Self, CodecError> {
        let p = raw.payload.as_slice();
        let k = raw.kind;
        Ok(match k {
            kind::REQUEST_PROTOCOL_VERSION => match p {
                [hi, lo] => Self::RequestProtocolVersion { version: u16::from_be_bytes([*hi, *lo]) },
                _ => {
                    return Err(CodecError::PayloadLength {
                        package: 'V',
                        expected: "2".into(),
                        got: p.len(),
                    })
                }
            },
            kind::GET_URCONTROL_VERSION => {
                empty(k, p)?;
                Self::GetUrcontrolVersion
            }
            kind::START => {
                empty(k, p)?;
                Self::Start
            }
            kind::PAUSE => {
                empty(k, p)?;
                Self::Pause
            }
            kind::SETUP_OUTPUTS => match version {
                ProtocolVersion::V1 => Self::SetupOutputs { frequency: None, names: split_request_names(p) },
                ProtocolVersion::V2 => {
                    let (freq, names) =
                        p.split_first_chunk::<8>().ok_or_else(|| CodecError::PayloadLength {
                            package: 'O',
                            expected: "at least 8".into(),
                            got: p.len(),
                        })?;
                    Self::SetupOutputs {
                        frequency: Some(f64::from_be_bytes(*freq)),
                        names: split_request_names(names),
                    }
                }
            },
            kind::SETUP_INPUTS => Self::SetupInputs { names: split_request_names(p) },
            kind::DATA_PACKAGE => {
                let (recipe_id, rest) = split_id(k, p)?;
                Self::Data { recipe_id, payload: rest.to_vec() }
            }
            kind::TEXT_MESSAGE => Self::Text(TextMessage::decode(version, p)?),
            other => return Err(CodecError::UnknownPackage { kind: other }),
        })
    }
}

impl Reply {
    /// Type byte of this package.
    pub fn kind(&self) -> u8 {
        match self {
            Self::ProtocolVersion { .. } => kind::REQUEST_PROTOCOL_VERSION,
            Self::UrcontrolVersion(_) => kind::GET_URCONTROL_VERSION,
            Self::SetupOutputs { .. } => kind::SETUP_OUTPUTS,
            Self::SetupInputs { .. } => kind::SETUP_INPUTS,
            Self::Start { .. } => kind::START,
            Self::Pause { .. } => kind::PAUSE,
            Self::Data { .. } => kind::DATA_PACKAGE,
            Self::Text(_) => kind::TEXT_MESSAGE,
        }
    }

    /// The full package (header included) in protocol `version`.
    ///
    /// In v1 the output recipe id of `SetupOutputs` and `Data` is not sent.
    pub fn encode(&self, version: ProtocolVersion) -> Result<Vec<u8>, CodecError> {
        let k = self.kind();
        let mut p = Vec::new();
        let types = |types: &[FieldType], p: &mut Vec<u8>| {
            let names: Vec<String> = types.iter().map(|t| t.name().to_owned()).collect();
            join_names(k, "types", &names, p)
        };
        match self {
            Self::ProtocolVersion { accepted } | Self::Start { accepted } | Self::Pause { accepted } => {
                p.push(u8::from(*accepted))
            }
            Self::UrcontrolVersion(v) => {
                for n in [v.major, v.minor, v.bugfix, v.build] {
                    p.extend_from_slice(&n.to_be_bytes());
                }
            }
            Self::SetupOutputs { recipe_id, types: t } => {
                if version == ProtocolVersion::V2 {
                    p.push(recipe_id.unwrap_or(0));
                }
                types(t, &mut p)?;
            }
            Self::SetupInputs { recipe_id, types: t } => {
                p.push(*recipe_id);
                types(t, &mut p)?;
            }
            Self::Data { recipe_id, payload } => {
                if version == ProtocolVersion::V2 {
                    p.push(recipe_id.unwrap_or(0));
                }
                p.extend_from_slice(payload);
            }
            Self::Text(m) => p = m.encode(version)?,
        }
        frame(k, &p)
    }

    /// Decodes a framed package sent by the controller.
    pub fn decode(version: ProtocolVersion, raw: &RawPackage) -> Result<Self, CodecError> {
        let p = raw.payload.as_slice();
        let k = raw.kind;
        let v2 = version == ProtocolVersion::V2;
        Ok(match k {
            kind::REQUEST_PROTOCOL_VERSION => Self::ProtocolVersion { accepted: one_byte(k, p)? },
            kind::START => Self::Start { accepted: one_byte(k, p)? },
            kind::PAUSE => Self::Pause { accepted: one_byte(k, p)? },
            kind::GET_URCONTROL_VERSION => {
                let bytes: &[u8; 16] = p.try_into().map_err(|_| CodecError::PayloadLength {
                    package: 'v',
                    expected: "16".into(),
                    got: p.len(),
                })?;
                let word =
                    |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
                Self::UrcontrolVersion(ControllerVersion {
                    major: word(0),
                    minor: word(4),
                    bugfix: word(8),
                    build: word(12),
                })
            }
            kind::SETUP_OUTPUTS => {
                if v2 {
                    let (id, rest) = split_id(k, p)?;
                    Self::SetupOutputs { recipe_id: Some(id), types: split_types(k, rest)? }
                } else {
                    Self::SetupOutputs { recipe_id: None, types: split_types(k, p)? }
                }
            }
            kind::SETUP_INPUTS => {
                let (recipe_id, rest) = split_id(k, p)?;
                Self::SetupInputs { recipe_id, types: split_types(k, rest)? }
            }
            kind::DATA_PACKAGE => {
                let (recipe_id, rest) = split_output_data(version, p)?;
                Self::Data { recipe_id, payload: rest.to_vec() }
            }
            kind::TEXT_MESSAGE => Self::Text(TextMessage::decode(version, p)?),
            other => return Err(CodecError::UnknownPackage { kind: other }),
        })
    }
}

/// A recipe: an ordered list of typed fields with the id the controller gave it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Recipe {
    /// Recipe id (0 for v1 outputs, which have none).
    pub id: u8,
    /// Field names and types, in wire order.
    pub fields: Vec<(String, DataType)>,
}

impl Recipe {
    /// Payload bytes of a data package of this recipe (the id byte excluded).
    pub fn payload_len(&self) -> usize {
        self.fields.iter().map(|(_, t)| t.size()).sum()
    }

    /// Position of a field.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.fields.iter().position(|(n, _)| n == name)
    }

    /// Encodes one value per field, checking each value's type.
    pub fn encode(&self, values: &[Value]) -> Result<Vec<u8>, CodecError> {
        let mut out = Vec::with_capacity(self.payload_len());
        self.encode_into(values, &mut out)?;
        Ok(out)
    }

    /// Like [`Recipe::encode`], appending to `out`; checks every value before writing any, so
    /// `out` is unchanged on an error.
    pub fn encode_into(&self, values: &[Value], out: &mut Vec<u8>) -> Result<(), CodecError> {
        if values.len() != self.fields.len() {
            return Err(CodecError::ValueCount {
                recipe_id: self.id,
                expected: self.fields.len(),
                got: values.len(),
            });
        }
        if let Some(((name, t), v)) = self.fields.iter().zip(values).find(|((_, t), v)| v.data_type() != *t) {
            return Err(CodecError::ValueType {
                field: name.clone(),
                expected: t.name(),
                got: v.data_type().name(),
            });
        }
        for v in values {
            v.encode_into(out);
        }
        Ok(())
    }

    /// Decodes a data package payload (the id byte excluded) into one value per field.
    pub fn decode(&self, payload: &[u8]) -> Result<Vec<Value>, CodecError> {
        let mut values = Vec::with_capacity(self.fields.len());
        self.decode_into(payload, &mut values)?;
        Ok(values)
    }

    /// Like [`Recipe::decode`], into `values` (cleared first): no allocation once `values` has
    /// the capacity.
    pub fn decode_into(&self, payload: &[u8], values: &mut Vec<Value>) -> Result<(), CodecError> {
        let length_error = || CodecError::DataLength {
            recipe_id: self.id,
            expected: self.payload_len(),
            got: payload.len(),
        };
        values.clear();
        if payload.len() != self.payload_len() {
            return Err(length_error());
        }
        let mut offset = 0;
        for (_, t) in &self.fields {
            let bytes = payload.get(offset..offset + t.size()).ok_or_else(length_error)?;
            values.push(Value::decode(*t, bytes).ok_or_else(length_error)?);
            offset += t.size();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn one(bytes: &[u8]) -> RawPackage {
        let mut f = Framer::new();
        f.push(bytes);
        let p = f.next_package().unwrap().unwrap();
        assert_eq!(f.buffered(), 0);
        p
    }

    fn hex(s: &str) -> Vec<u8> {
        s.split_whitespace().map(|b| u8::from_str_radix(b, 16).unwrap()).collect()
    }

    #[test]
    fn protocol_version_vectors() {
        let v2 = Request::RequestProtocolVersion { version: 2 };
        assert_eq!(v2.encode(ProtocolVersion::V2).unwrap(), hex("00 05 56 00 02"));
        let v1 = Request::RequestProtocolVersion { version: 1 };
        assert_eq!(v1.encode(ProtocolVersion::V2).unwrap(), hex("00 05 56 00 01"));
        assert_eq!(Request::decode(ProtocolVersion::V2, &one(&hex("00 05 56 00 02"))).unwrap(), v2);
        let ok = Reply::ProtocolVersion { accepted: true };
        assert_eq!(ok.encode(ProtocolVersion::V2).unwrap(), hex("00 04 56 01"));
        assert_eq!(
            Reply::decode(ProtocolVersion::V2, &one(&hex("00 04 56 00"))).unwrap(),
            Reply::ProtocolVersion { accepted: false }
        );
    }

    /// The buffer-reusing forms used by the control loop give the same bytes and values as the
    /// allocating ones, and leave their buffer as it was on an error.
    #[test]
    fn into_forms_match_and_are_atomic() {
        let recipe = Recipe {
            id: 3,
            fields: vec![
                ("input_double_register_24".into(), DataType::Double),
                ("x".into(), DataType::Int32),
            ],
        };
        let values = [Value::Double(1.5), Value::Int32(-2)];
        let mut tx = vec![0xaa];
        encode_input_data_into(&mut tx, 3, |out| recipe.encode_into(&values, out)).unwrap();
        let want = Request::Data { recipe_id: 3, payload: recipe.encode(&values).unwrap() };
        assert_eq!(&tx[1..], want.encode(ProtocolVersion::V1).unwrap().as_slice());
        assert_eq!(&tx[..4], &[0xaa, 0x00, 0x10, b'U'], "3 + 1 + 8 + 4 bytes, big-endian");
        // A type error writes nothing: neither a header nor part of a payload.
        let bad = [Value::Double(1.5), Value::Double(2.0)];
        let before = tx.clone();
        assert!(encode_input_data_into(&mut tx, 3, |out| recipe.encode_into(&bad, out)).is_err());
        assert_eq!(tx, before);
        // A body too long for the size field is refused and rolled back.
        let err = frame_into(&mut tx, b'U', |out| {
            out.resize(out.len() + MAX_PACKAGE_SIZE, 0);
            Ok(())
        });
        assert!(matches!(err, Err(CodecError::TooLarge { .. })));
        assert_eq!(tx, before);
        // Framing into a reused payload buffer, and decoding into a reused value buffer.
        let mut f = Framer::new();
        f.push(&tx[1..]);
        f.push(&tx[1..]);
        let mut payload = vec![9; 40];
        assert_eq!(f.next_package_into(&mut payload).unwrap(), Some(b'U'));
        assert_eq!(payload, want_payload(&want));
        assert_eq!(f.next_package().unwrap(), Some(RawPackage { kind: b'U', payload: payload.clone() }));
        let mut decoded = vec![Value::Bool(true); 5];
        recipe.decode_into(&payload[1..], &mut decoded).unwrap();
        assert_eq!(decoded, values);
        assert!(recipe.decode_into(&payload[2..], &mut decoded).is_err());
        assert!(decoded.is_empty(), "cleared, not left half-filled");
    }

    fn want_payload(r: &Request) -> Vec<u8> {
        match r {
            Request::Data { recipe_id, payload } => [&[*recipe_id][..], payload].concat(),
            _ => unreachable!("only data requests"),
        }
    }

    #[test]
    fn one_byte_replies_must_be_exactly_one_byte() {
        let err = Reply::decode(ProtocolVersion::V2, &one(&hex("00 05 53 01 01"))).unwrap_err();
        assert_eq!(err.to_string(), "package 'S': payload is 2 bytes, expected 1");
        let err = Reply::decode(ProtocolVersion::V2, &one(&hex("00 03 56"))).unwrap_err();
        assert_eq!(err.to_string(), "package 'V': payload is 0 bytes, expected 1");
    }

    #[test]
    fn controller_version_vector() {
        assert_eq!(Request::GetUrcontrolVersion.encode(ProtocolVersion::V2).unwrap(), hex("00 03 76"));
        let bytes = hex("00 13 76 00 00 00 05 00 00 00 0f 00 00 00 00 00 00 00 00");
        let v = ControllerVersion { major: 5, minor: 15, bugfix: 0, build: 0 };
        assert_eq!(Reply::decode(ProtocolVersion::V2, &one(&bytes)).unwrap(), Reply::UrcontrolVersion(v));
        assert_eq!(Reply::UrcontrolVersion(v).encode(ProtocolVersion::V2).unwrap(), bytes);
        assert_eq!(v.to_string(), "5.15.0.0");
        let mut short = bytes[..18].to_vec();
        short[1] = 0x12;
        let err = Reply::decode(ProtocolVersion::V2, &one(&short)).unwrap_err();
        assert_eq!(err.to_string(), "package 'v': payload is 15 bytes, expected 16");
        // A truncated stream is not a package yet.
        let mut f = Framer::new();
        f.push(&bytes[..18]);
        assert_eq!(f.next_package().unwrap(), None);
    }

    #[test]
    fn setup_outputs_500_hz_vectors() {
        let req = Request::SetupOutputs {
            frequency: Some(500.0),
            names: vec!["timestamp".into(), "actual_TCP_force".into()],
        };
        let bytes = req.encode(ProtocolVersion::V2).unwrap();
        assert_eq!(&bytes[..11], hex("00 25 4f 40 7f 40 00 00 00 00 00").as_slice());
        assert_eq!(&bytes[11..], b"timestamp,actual_TCP_force");
        assert_eq!(bytes.len(), 0x25);
        let urcl = Request::SetupOutputs {
            frequency: Some(500.0),
            names: vec!["actual_q".into(), "actual_qd".into()],
        };
        let bytes = urcl.encode(ProtocolVersion::V2).unwrap();
        assert_eq!(
            &bytes[..20],
            hex("00 1d 4f 40 7f 40 00 00 00 00 00 61 63 74 75 61 6c 5f 71 2c").as_slice()
        );
        // v1: names only.
        let bytes = urcl.encode(ProtocolVersion::V1).unwrap();
        assert_eq!(&bytes[..4], hex("00 15 4f 61").as_slice());
        assert_eq!(
            Request::decode(ProtocolVersion::V1, &one(&bytes)).unwrap(),
            Request::SetupOutputs { frequency: None, names: vec!["actual_q".into(), "actual_qd".into()] }
        );
    }

    #[test]
    fn a_non_ascii_name_decodes_with_one_replacement_char_per_byte() {
        let mut p = 125.0f64.to_be_bytes().to_vec();
        p.extend_from_slice("timestamp,f\u{e9},".as_bytes());
        let raw = RawPackage { kind: b'O', payload: p };
        let names = vec!["timestamp".to_owned(), "f\u{fffd}\u{fffd}".to_owned()];
        assert_eq!(
            Request::decode(ProtocolVersion::V2, &raw).unwrap(),
            Request::SetupOutputs { frequency: Some(125.0), names: names.clone() }
        );
        let raw = RawPackage { kind: b'I', payload: "timestamp,f\u{e9}".as_bytes().to_vec() };
        assert_eq!(Request::decode(ProtocolVersion::V1, &raw).unwrap(), Request::SetupInputs { names });
        // A reply's types stay strict: a controller never sends non-ASCII there.
        let raw = RawPackage { kind: b'I', payload: b"\x01DOUBLE,\xff".to_vec() };
        assert!(matches!(Reply::decode(ProtocolVersion::V2, &raw), Err(CodecError::NotAscii { .. })));
    }

    #[test]
    fn trailing_comma_is_dropped() {
        let mut p = 125.0f64.to_be_bytes().to_vec();
        p.extend_from_slice(b"timestamp,actual_TCP_force,");
        let raw = RawPackage { kind: b'O', payload: p };
        let Request::SetupOutputs { names, frequency } = Request::decode(ProtocolVersion::V2, &raw).unwrap()
        else {
            panic!("not an 'O' request");
        };
        assert_eq!(frequency, Some(125.0));
        assert_eq!(names, ["timestamp", "actual_TCP_force"]);
    }

    #[test]
    fn setup_replies_with_not_found_and_in_use() {
        let mut bytes = hex("00 13 4f 01");
        bytes.extend_from_slice(b"DOUBLE,VECTOR6D");
        let reply = Reply::SetupOutputs {
            recipe_id: Some(1),
            types: vec![FieldType::Type(DataType::Double), FieldType::Type(DataType::Vector6d)],
        };
        assert_eq!(reply.encode(ProtocolVersion::V2).unwrap(), bytes);
        assert_eq!(Reply::decode(ProtocolVersion::V2, &one(&bytes)).unwrap(), reply);
        let nf = Reply::SetupOutputs {
            recipe_id: Some(0),
            types: vec![FieldType::NotFound, FieldType::Type(DataType::Vector6d)],
        };
        let enc = nf.encode(ProtocolVersion::V2).unwrap();
        assert_eq!(&enc[3..], b"\x00NOT_FOUND,VECTOR6D");
        let mut inp = hex("00 10 49 01");
        inp.extend_from_slice(b"INT32,DOUBLE");
        assert_eq!(
            Reply::decode(ProtocolVersion::V1, &one(&inp)).unwrap(),
            Reply::SetupInputs {
                recipe_id: 1,
                types: vec![FieldType::Type(DataType::Int32), FieldType::Type(DataType::Double)]
            }
        );
        let used = Reply::SetupInputs { recipe_id: 2, types: vec![FieldType::InUse] };
        assert_eq!(&used.encode(ProtocolVersion::V2).unwrap()[3..], b"\x02IN_USE");
        let err = Reply::decode(
            ProtocolVersion::V2,
            &RawPackage { kind: b'O', payload: b"\x01DOUBLE,STRINGY".to_vec() },
        )
        .unwrap_err();
        assert_eq!(err.to_string(), "unknown data type `STRINGY`");
    }

    #[test]
    fn start_and_pause_vectors() {
        assert_eq!(Request::Start.encode(ProtocolVersion::V2).unwrap(), hex("00 03 53"));
        assert_eq!(Request::Pause.encode(ProtocolVersion::V2).unwrap(), hex("00 03 50"));
        assert_eq!(Reply::Start { accepted: true }.encode(ProtocolVersion::V2).unwrap(), hex("00 04 53 01"));
        let err = Request::decode(ProtocolVersion::V2, &one(&hex("00 04 53 01"))).unwrap_err();
        assert_eq!(err.to_string(), "package 'S': payload is 1 bytes, expected 0");
    }

    #[test]
    fn input_data_vectors() {
        let recipe = Recipe {
            id: 1,
            fields: vec![
                ("input_int_register_24".into(), DataType::Int32),
                ("input_double_register_24".into(), DataType::Double),
            ],
        };
        let payload = recipe.encode(&[Value::Int32(7), Value::Double(0.5)]).unwrap();
        let pkg = Request::Data { recipe_id: 1, payload }.encode(ProtocolVersion::V2).unwrap();
        assert_eq!(pkg, hex("00 10 55 01 00 00 00 07 3f e0 00 00 00 00 00 00"));
        let Request::Data { recipe_id, payload } = Request::decode(ProtocolVersion::V2, &one(&pkg)).unwrap()
        else {
            panic!("not a data package");
        };
        assert_eq!(recipe_id, 1);
        assert_eq!(recipe.decode(&payload).unwrap(), [Value::Int32(7), Value::Double(0.5)]);
        let slider = Recipe { id: 1, fields: vec![("speed_slider_mask".into(), DataType::Uint32)] };
        let payload = slider.encode(&[Value::Uint32(1)]).unwrap();
        // Inputs carry the recipe id in v1 too.
        assert_eq!(
            Request::Data { recipe_id: 1, payload }.encode(ProtocolVersion::V1).unwrap(),
            hex("00 08 55 01 00 00 00 01")
        );
    }

    #[test]
    fn output_data_v1_has_no_recipe_id() {
        let recipe = Recipe {
            id: 1,
            fields: vec![
                ("timestamp".into(), DataType::Double),
                ("actual_TCP_force".into(), DataType::Vector6d),
            ],
        };
        let values = [Value::Double(16.5), Value::Vector6d([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])];
        let payload = recipe.encode(&values).unwrap();
        let v2 =
            Reply::Data { recipe_id: Some(1), payload: payload.clone() }.encode(ProtocolVersion::V2).unwrap();
        assert_eq!(v2.len(), 60);
        assert_eq!(&v2[..5], hex("00 3c 55 01 40").as_slice());
        assert_eq!(&v2[4..6], hex("40 30").as_slice());
        let v1 =
            Reply::Data { recipe_id: None, payload: payload.clone() }.encode(ProtocolVersion::V1).unwrap();
        assert_eq!(v1.len(), 59);
        assert_eq!(&v1[..5], hex("00 3b 55 40 30").as_slice());
        assert_eq!(&v1[3..], &v2[4..]);
        let Reply::Data { payload: p1, recipe_id: None } =
            Reply::decode(ProtocolVersion::V1, &one(&v1)).unwrap()
        else {
            panic!("v1 data package decoded wrongly");
        };
        assert_eq!(recipe.decode(&p1).unwrap(), values);
        let err = recipe.decode(&p1[1..]).unwrap_err();
        assert_eq!(err.to_string(), "data package for recipe 1: 55 payload bytes, recipe needs 56");
    }

    #[test]
    fn text_message_v1_and_v2() {
        let m = TextMessage { level: level::WARNING, message: "hello".into(), source: "faac".into() };
        let v2 = Reply::Text(m.clone()).encode(ProtocolVersion::V2).unwrap();
        assert_eq!(&v2[3..], b"\x05hello\x04faac\x02");
        assert_eq!(Reply::decode(ProtocolVersion::V2, &one(&v2)).unwrap(), Reply::Text(m.clone()));
        let v1 = Reply::Text(m).encode(ProtocolVersion::V1).unwrap();
        assert_eq!(&v1[3..], b"\x02hello");
        let Reply::Text(back) = Reply::decode(ProtocolVersion::V1, &one(&v1)).unwrap() else {
            panic!("not a text message");
        };
        assert_eq!((back.level, back.message.as_str(), back.source.as_str()), (2, "hello", ""));
    }

    #[test]
    fn value_type_mismatch_names_the_field() {
        let recipe = Recipe { id: 3, fields: vec![("input_int_register_24".into(), DataType::Int32)] };
        let err = recipe.encode(&[Value::Double(1.0)]).unwrap_err();
        assert_eq!(err.to_string(), "field `input_int_register_24` is INT32, value is DOUBLE");
        let err = recipe.encode(&[]).unwrap_err();
        assert_eq!(err.to_string(), "recipe 3 has 1 fields, got 0 values");
    }

    #[test]
    fn field_table() {
        assert_eq!(output_type("timestamp"), Some(DataType::Double));
        assert_eq!(output_type("actual_TCP_pose"), Some(DataType::Vector6d));
        assert_eq!(output_type("payload_cog"), Some(DataType::Vector3d));
        assert_eq!(output_type("runtime_state"), Some(DataType::Uint32));
        assert_eq!(output_type("robot_mode"), Some(DataType::Int32));
        assert_eq!(output_type("joint_mode"), Some(DataType::Vector6Int32));
        assert_eq!(output_type("actual_digital_input_bits"), Some(DataType::Uint64));
        assert_eq!(output_type("output_int_register_47"), Some(DataType::Int32));
        assert_eq!(output_type("output_int_register_48"), None);
        assert_eq!(output_type("output_int_register_07"), None);
        assert_eq!(output_type("output_double_register_0"), Some(DataType::Double));
        assert_eq!(output_type("output_bit_register_63"), None);
        assert_eq!(output_type("output_bit_register_127"), Some(DataType::Bool));
        assert_eq!(output_type("input_double_register_30"), Some(DataType::Double));
        assert_eq!(input_type("input_int_register_24"), Some(DataType::Int32));
        assert_eq!(input_type("input_bit_registers0_to_31"), Some(DataType::Uint32));
        assert_eq!(input_type("standard_digital_output"), Some(DataType::Uint8));
        assert_eq!(input_type("actual_TCP_pose"), None);
        assert_eq!(input_type("input_int_register_"), None);
        assert_eq!(output_type("no_such_field"), None);
    }

    #[test]
    fn framer_rejects_tiny_size_and_unknown_type() {
        let mut f = Framer::new();
        f.push(&hex("00 02 56"));
        assert_eq!(f.next_package().unwrap_err(), CodecError::SizeTooSmall { size: 2 });
        let err = Request::decode(ProtocolVersion::V2, &one(&hex("00 03 7a"))).unwrap_err();
        assert_eq!(err.to_string(), "unknown package type 0x7a");
    }

    #[test]
    fn framer_handles_byte_by_byte_and_coalesced_reads() {
        let mut stream = hex("00 05 56 00 02");
        stream.extend(hex("00 03 76"));
        stream.extend(hex("00 03 53"));
        let mut f = Framer::new();
        let mut got = Vec::new();
        for b in &stream {
            f.push(std::slice::from_ref(b));
            while let Some(p) = f.next_package().unwrap() {
                got.push(p.kind);
            }
        }
        assert_eq!(got, b"VvS");
    }

    fn name() -> impl Strategy<Value = String> {
        "[a-zA-Z_][a-zA-Z0-9_]{0,30}"
    }

    fn text() -> impl Strategy<Value = String> {
        "[ -~]{0,60}"
    }

    fn double() -> impl Strategy<Value = f64> {
        prop::num::f64::NORMAL | prop::num::f64::ZERO | prop::num::f64::SUBNORMAL | prop::num::f64::INFINITE
    }

    fn field_type() -> impl Strategy<Value = FieldType> {
        prop_oneof![
            Just(FieldType::NotFound),
            Just(FieldType::InUse),
            prop::sample::select(DataType::ALL.to_vec()).prop_map(FieldType::Type),
        ]
    }

    fn version() -> impl Strategy<Value = ProtocolVersion> {
        prop_oneof![Just(ProtocolVersion::V1), Just(ProtocolVersion::V2)]
    }

    fn request(v: ProtocolVersion) -> impl Strategy<Value = Request> {
        let v2 = v == ProtocolVersion::V2;
        prop_oneof![
            any::<u16>().prop_map(|version| Request::RequestProtocolVersion { version }),
            Just(Request::GetUrcontrolVersion),
            (double(), prop::collection::vec(name(), 0..20))
                .prop_map(move |(f, names)| Request::SetupOutputs { frequency: v2.then_some(f), names }),
            prop::collection::vec(name(), 0..20).prop_map(|names| Request::SetupInputs { names }),
            Just(Request::Start),
            Just(Request::Pause),
            (any::<u8>(), prop::collection::vec(any::<u8>(), 0..200))
                .prop_map(|(recipe_id, payload)| Request::Data { recipe_id, payload }),
            (any::<u8>(), text(), text()).prop_map(move |(level, message, source)| Request::Text(
                TextMessage { level, message, source: if v2 { source } else { String::new() } }
            )),
        ]
    }

    fn reply(v: ProtocolVersion) -> impl Strategy<Value = Reply> {
        let v2 = v == ProtocolVersion::V2;
        prop_oneof![
            any::<bool>().prop_map(|accepted| Reply::ProtocolVersion { accepted }),
            any::<[u32; 4]>().prop_map(|[major, minor, bugfix, build]| Reply::UrcontrolVersion(
                ControllerVersion { major, minor, bugfix, build }
            )),
            (any::<u8>(), prop::collection::vec(field_type(), 0..20))
                .prop_map(move |(id, types)| Reply::SetupOutputs { recipe_id: v2.then_some(id), types }),
            (any::<u8>(), prop::collection::vec(field_type(), 0..20))
                .prop_map(|(recipe_id, types)| Reply::SetupInputs { recipe_id, types }),
            any::<bool>().prop_map(|accepted| Reply::Start { accepted }),
            any::<bool>().prop_map(|accepted| Reply::Pause { accepted }),
            (any::<u8>(), prop::collection::vec(any::<u8>(), 0..200))
                .prop_map(move |(id, payload)| Reply::Data { recipe_id: v2.then_some(id), payload }),
            (any::<u8>(), text(), text()).prop_map(move |(level, message, source)| Reply::Text(
                TextMessage { level, message, source: if v2 { source } else { String::new() } }
            )),
        ]
    }

    fn value() -> impl Strategy<Value = Value> {
        prop_oneof![
            any::<bool>().prop_map(Value::Bool),
            any::<u8>().prop_map(Value::Uint8),
            any::<u32>().prop_map(Value::Uint32),
            any::<u64>().prop_map(Value::Uint64),
            any::<i32>().prop_map(Value::Int32),
            double().prop_map(Value::Double),
            [double(), double(), double()].prop_map(Value::Vector3d),
            [double(), double(), double(), double(), double(), double()].prop_map(Value::Vector6d),
            any::<[i32; 6]>().prop_map(Value::Vector6Int32),
            any::<[u32; 6]>().prop_map(Value::Vector6Uint32),
        ]
    }

    fn decode_one(bytes: &[u8]) -> RawPackage {
        one(bytes)
    }

    proptest! {
        #[test]
        fn request_roundtrip((v, req) in version().prop_flat_map(|v| (Just(v), request(v)))) {
            let bytes = req.encode(v).unwrap();
            prop_assert_eq!(Request::decode(v, &decode_one(&bytes)).unwrap(), req);
        }

        #[test]
        fn reply_roundtrip((v, rep) in version().prop_flat_map(|v| (Just(v), reply(v)))) {
            let bytes = rep.encode(v).unwrap();
            prop_assert_eq!(Reply::decode(v, &decode_one(&bytes)).unwrap(), rep);
        }

        #[test]
        fn recipe_roundtrip(id in any::<u8>(), values in prop::collection::vec(value(), 0..30)) {
            let recipe = Recipe {
                id,
                fields: values.iter().enumerate().map(|(i, v)| (format!("f{i}"), v.data_type())).collect(),
            };
            let payload = recipe.encode(&values).unwrap();
            prop_assert_eq!(payload.len(), recipe.payload_len());
            prop_assert_eq!(recipe.decode(&payload).unwrap(), values);
        }

        #[test]
        fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600), cuts in prop::collection::vec(any::<prop::sample::Index>(), 0..8)) {
            let mut points: Vec<usize> = cuts.iter().map(|c| c.index(bytes.len() + 1)).collect();
            points.push(bytes.len());
            points.sort_unstable();
            let mut f = Framer::new();
            let mut last = 0;
            let recipe = Recipe { id: 1, fields: vec![("a".into(), DataType::Double), ("b".into(), DataType::Vector6Int32)] };
            'feed: for p in points {
                f.push(&bytes[last..p]);
                last = p;
                loop {
                    match f.next_package() {
                        Ok(Some(raw)) => {
                            for v in [ProtocolVersion::V1, ProtocolVersion::V2] {
                                let _ = Request::decode(v, &raw);
                                if let Ok(Reply::Data { payload, .. }) = Reply::decode(v, &raw) {
                                    let _ = recipe.decode(&payload);
                                }
                            }
                        }
                        Ok(None) => break,
                        Err(_) => break 'feed,
                    }
                }
            }
        }

        #[test]
        fn split_stream_yields_the_same_packages(reqs in prop::collection::vec(request(ProtocolVersion::V2), 1..10), cut in any::<prop::sample::Index>()) {
            let stream: Vec<u8> = reqs.iter().flat_map(|r| r.encode(ProtocolVersion::V2).unwrap()).collect();
            let at = cut.index(stream.len() + 1);
            let mut f = Framer::new();
            let mut got = Vec::new();
            for part in [&stream[..at], &stream[at..]] {
                f.push(part);
                while let Some(raw) = f.next_package().unwrap() {
                    got.push(Request::decode(ProtocolVersion::V2, &raw).unwrap());
                }
            }
            prop_assert_eq!(got, reqs);
        }
    }
}
