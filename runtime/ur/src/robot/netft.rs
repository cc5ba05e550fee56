//! An ATI Net F/T (or a sensor speaking the same protocol, such as the ATI Axia80 Ethernet)
//! over its Raw Data Transfer (RDT) UDP protocol, as a [`ForceSensor`].
//!
//! The protocol (ATI document 9620-05-NET FT, §9.1): the client sends an 8-byte request to UDP
//! port 49152 — big-endian `u16` header `0x1234`, `u16` command (`0x0002` start high-speed
//! real-time streaming, `0x0000` stop), `u32` sample count (0 = until stopped) — and the sensor
//! answers with 36-byte records: big-endian `u32` rdt_sequence, `u32` ft_sequence, `u32` status,
//! then `i32` Fx, Fy, Fz, Tx, Ty, Tz in counts. Forces are counts / `counts_per_force` (N),
//! torques counts / `counts_per_torque` (N·m), both from the sensor's calibration (its web page
//! shows them; 1 000 000 for the Net F/T's and Axia80's default N / N·m units).
//!
//! The codec ([`encode_request`], [`decode_request`], [`RdtRecord`]) is sans-IO. The client
//! ([`NetFt`]) never waits in a control cycle: each [`ForceSensor::wrench`] call drains what has
//! arrived (without blocking, at most [`MAX_DRAIN`] datagrams) and keeps the newest record. It is
//! an error ([`NetFtFault`]) when a datagram is not 36 bytes, a record's status is not 0, the
//! rdt_sequence does not advance, or the newest record is older than `timeout`. Only
//! [`NetFt::open`] waits, at most `timeout`, for the first record. Dropping the client sends the
//! stop command.
//!
//! Frames: the sensor measures in its own frame S, mounted on the tool flange with rotation
//! `sensor_rotation` (a rotation vector, S in the tool frame T). The wrench returned is in the
//! robot's base frame: `F_base = R_tcp · R_sensor · (F_S − bias)` and the same for the torque
//! (torques stay about the sensor's origin; the controller uses the force only). `R_tcp` is the
//! rotation of the state's `tcp_pose`.
//!
//! Bias zeroing ([`ForceSensor::zero`], one call per cycle while the robot holds still before
//! the task): the raw records of `bias_samples` packets are averaged in the sensor frame, and
//! the average (which includes the tool's weight in that orientation) is subtracted from every
//! later reading. Zeroing is refused ([`NetFtFault::Noisy`], [`NetFtFault::Loaded`]) when a
//! force component varies by more than `bias_tolerance` over the samples (noise, vibration, a
//! moving tool) or the mean force exceeds `max_bias` (the tool touches something, or the sensor
//! is overloaded).

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use nalgebra::{Matrix3, Vector3};

use super::task::{rotation_matrix, ForceSensor};
use super::{Pose, RobotState};

/// The sensor's RDT port.
pub const DEFAULT_PORT: u16 = 49152;
/// Header of every request.
pub const HEADER: u16 = 0x1234;
/// Command: stop streaming.
pub const CMD_STOP: u16 = 0x0000;
/// Command: start high-speed real-time streaming.
pub const CMD_START: u16 = 0x0002;
/// Length of a request, bytes.
pub const REQUEST_LEN: usize = 8;
/// Length of a record, bytes.
pub const RECORD_LEN: usize = 36;
/// The most datagrams one [`ForceSensor::wrench`] call reads (the socket's buffer holds a few
/// hundred; at 7 kHz a 500 Hz loop finds about 14).
pub const MAX_DRAIN: usize = 4096;

/// A request or record that is not what the protocol says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum RdtError {
    /// The wrong length.
    #[error("{len}-byte datagram (expected {expected})")]
    Length {
        /// Bytes received.
        len: usize,
        /// Bytes expected.
        expected: usize,
    },
    /// A request whose header is not 0x1234.
    #[error("request header 0x{0:04x} (expected 0x1234)")]
    Header(u16),
}

/// The request for `command` ([`CMD_START`], [`CMD_STOP`]) and `count` samples (0 = until
/// stopped).
pub fn encode_request(command: u16, count: u32) -> [u8; REQUEST_LEN] {
    let mut b = [0u8; REQUEST_LEN];
    b[0..2].copy_from_slice(&HEADER.to_be_bytes());
    b[2..4].copy_from_slice(&command.to_be_bytes());
    b[4..8].copy_from_slice(&count.to_be_bytes());
    b
}

/// A request's command and sample count.
pub fn decode_request(b: &[u8]) -> Result<(u16, u32), RdtError> {
    let b: &[u8; REQUEST_LEN] =
        b.try_into().map_err(|_| RdtError::Length { len: b.len(), expected: REQUEST_LEN })?;
    let header = u16::from_be_bytes([b[0], b[1]]);
    if header != HEADER {
        return Err(RdtError::Header(header));
    }
    Ok((u16::from_be_bytes([b[2], b[3]]), u32::from_be_bytes([b[4], b[5], b[6], b[7]])))
}

/// One RDT record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RdtRecord {
    /// Position in the RDT stream (advances by one per record sent).
    pub rdt_sequence: u32,
    /// The sensor's internal sample counter.
    pub ft_sequence: u32,
    /// Status word; 0 when healthy.
    pub status: u32,
    /// Fx, Fy, Fz, Tx, Ty, Tz in counts.
    pub counts: [i32; 6],
}

impl RdtRecord {
    /// The 36 bytes on the wire.
    pub fn encode(&self) -> [u8; RECORD_LEN] {
        let mut b = [0u8; RECORD_LEN];
        b[0..4].copy_from_slice(&self.rdt_sequence.to_be_bytes());
        b[4..8].copy_from_slice(&self.ft_sequence.to_be_bytes());
        b[8..12].copy_from_slice(&self.status.to_be_bytes());
        for (i, c) in self.counts.iter().enumerate() {
            b[12 + 4 * i..16 + 4 * i].copy_from_slice(&c.to_be_bytes());
        }
        b
    }

    /// A record from exactly 36 bytes.
    pub fn decode(b: &[u8]) -> Result<Self, RdtError> {
        let b: &[u8; RECORD_LEN] =
            b.try_into().map_err(|_| RdtError::Length { len: b.len(), expected: RECORD_LEN })?;
        let word = |i: usize| [b[i], b[i + 1], b[i + 2], b[i + 3]];
        let mut counts = [0i32; 6];
        for (i, c) in counts.iter_mut().enumerate() {
            *c = i32::from_be_bytes(word(12 + 4 * i));
        }
        Ok(Self {
            rdt_sequence: u32::from_be_bytes(word(0)),
            ft_sequence: u32::from_be_bytes(word(4)),
            status: u32::from_be_bytes(word(8)),
            counts,
        })
    }

    /// The wrench in the sensor frame, N and N·m.
    pub fn wrench(&self, counts_per_force: f64, counts_per_torque: f64) -> Pose {
        let c = self.counts.map(f64::from);
        [
            c[0] / counts_per_force,
            c[1] / counts_per_force,
            c[2] / counts_per_force,
            c[3] / counts_per_torque,
            c[4] / counts_per_torque,
            c[5] / counts_per_torque,
        ]
    }
}

/// Whether `new` follows `old` in a wrapping u32 sequence (ahead by 1 to 2³¹ − 1).
pub fn sequence_advances(old: u32, new: u32) -> bool {
    let d = new.wrapping_sub(old);
    d != 0 && d < 1 << 31
}

/// The accepted ranges of [`NetFtConfig`] (docs/deploy.md §5 lists them with the keys).
pub mod range {
    /// `counts_per_force` and `counts_per_torque`: counts per N or N·m.
    pub const COUNTS: (f64, f64) = (1.0, 1.0e9);
    /// `bias_samples`: records averaged.
    pub const BIAS_SAMPLES: (u32, u32) = (10, 10_000);
    /// `bias_tolerance`: N, in (0, max].
    pub const BIAS_TOLERANCE_MAX: f64 = 100.0;
    /// `max_bias`: N, in (0, max].
    pub const MAX_BIAS_MAX: f64 = 2000.0;
    /// `timeout_ms`: ms.
    pub const TIMEOUT_MS: (f64, f64) = (1.0, 1000.0);
    /// Largest `‖sensor_rotation‖`, rad.
    pub const ROTATION_MAX: f64 = 2.0 * std::f64::consts::PI;
}

/// How to reach and scale the sensor, and how to zero it.
#[derive(Debug, Clone, PartialEq)]
pub struct NetFtConfig {
    /// The sensor's address (port [`DEFAULT_PORT`]).
    pub addr: SocketAddr,
    /// Counts per N (the sensor's calibration).
    pub counts_per_force: f64,
    /// Counts per N·m.
    pub counts_per_torque: f64,
    /// Rotation vector of the sensor frame in the tool frame, rad.
    pub sensor_rotation: [f64; 3],
    /// Records averaged for the bias.
    pub bias_samples: u32,
    /// Largest peak-to-peak change of a force component during zeroing, N.
    pub bias_tolerance: f64,
    /// Largest magnitude of the measured force bias, N.
    pub max_bias: f64,
    /// Oldest record accepted; also the wait for the first record.
    pub timeout: Duration,
}

/// The longest bias zeroing accepted: one second plus 10 ms per sample (the sensor must stream
/// at 100 Hz or faster).
pub fn zeroing_time(bias_samples: u32) -> Duration {
    Duration::from_secs(1) + Duration::from_millis(10) * bias_samples
}

impl NetFtConfig {
    /// Defaults for a sensor at `addr`: 1e6 counts per N and N·m, no rotation, 100 samples,
    /// 1 N tolerance, 50 N largest bias, 10 ms timeout.
    pub fn new(addr: SocketAddr) -> Self {
        Self {
            addr,
            counts_per_force: 1.0e6,
            counts_per_torque: 1.0e6,
            sensor_rotation: [0.0; 3],
            bias_samples: 100,
            bias_tolerance: 1.0,
            max_bias: 50.0,
            timeout: Duration::from_millis(10),
        }
    }

    /// Checks every value against its range ([`range`]); the error names the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |key: &'static str, value: String, range: String| Err(ConfigError { key, value, range });
        if self.addr.port() == 0 {
            return bad("port", "0".into(), "[1, 65535]".into());
        }
        let (lo, hi) = range::COUNTS;
        for (key, v) in
            [("counts_per_force", self.counts_per_force), ("counts_per_torque", self.counts_per_torque)]
        {
            if !(lo..=hi).contains(&v) {
                return bad(key, v.to_string(), format!("[{lo}, {hi:e}]"));
            }
        }
        let r = self.sensor_rotation;
        let norm = Vector3::from(r).norm();
        if norm.is_nan() || norm > range::ROTATION_MAX {
            return bad("sensor_rotation", format!("{r:?}"), "finite, of norm at most 2π rad".into());
        }
        let (lo, hi) = range::BIAS_SAMPLES;
        if !(lo..=hi).contains(&self.bias_samples) {
            return bad("bias_samples", self.bias_samples.to_string(), format!("[{lo}, {hi}]"));
        }
        for (key, v, max) in [
            ("bias_tolerance", self.bias_tolerance, range::BIAS_TOLERANCE_MAX),
            ("max_bias", self.max_bias, range::MAX_BIAS_MAX),
        ] {
            if !(v > 0.0 && v <= max) {
                return bad(key, v.to_string(), format!("(0, {max}] N"));
            }
        }
        let ms = self.timeout.as_secs_f64() * 1e3;
        let (lo, hi) = range::TIMEOUT_MS;
        if !(lo..=hi).contains(&ms) {
            return bad("timeout_ms", ms.to_string(), format!("[{lo}, {hi}] ms"));
        }
        Ok(())
    }
}

/// A [`NetFtConfig`] value outside its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key} = {value} must be in {range}")]
pub struct ConfigError {
    /// The key.
    pub key: &'static str,
    /// Its value.
    pub value: String,
    /// The range.
    pub range: String,
}

/// The measured bias, sensor frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bias {
    /// Mean wrench over the samples (Fx, Fy, Fz in N; Tx, Ty, Tz in N·m).
    pub wrench: Pose,
    /// Largest peak-to-peak change of a force component over the samples, N.
    pub spread: f64,
    /// Records averaged.
    pub samples: u32,
}

impl std::fmt::Display for Bias {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let w = self.wrench;
        write!(
            f,
            "force [{:.3}, {:.3}, {:.3}] N, torque [{:.4}, {:.4}, {:.4}] N·m (sensor frame; {} samples, spread {:.3} N)",
            w[0], w[1], w[2], w[3], w[4], w[5], self.samples, self.spread
        )
    }
}

/// Mean and per-component range of wrenches, without storing them.
#[derive(Debug, Clone, Copy)]
pub struct BiasEstimator {
    sum: Pose,
    min: [f64; 3],
    max: [f64; 3],
    n: u32,
}

impl Default for BiasEstimator {
    fn default() -> Self {
        Self { sum: [0.0; 6], min: [f64::INFINITY; 3], max: [f64::NEG_INFINITY; 3], n: 0 }
    }
}

impl BiasEstimator {
    /// Adds one sensor-frame wrench.
    pub fn push(&mut self, w: &Pose) {
        for (s, x) in self.sum.iter_mut().zip(w) {
            *s += x;
        }
        for ((lo, hi), x) in self.min.iter_mut().zip(&mut self.max).zip(w) {
            *lo = lo.min(*x);
            *hi = hi.max(*x);
        }
        self.n += 1;
    }

    /// Wrenches added.
    pub fn count(&self) -> u32 {
        self.n
    }

    /// The bias, refused when a force component varied by more than `tolerance` N or the mean
    /// force is larger than `max_bias` N.
    pub fn finish(&self, tolerance: f64, max_bias: f64) -> Result<Bias, NetFtFault> {
        if self.n == 0 {
            return Err(NetFtFault::NoSamples);
        }
        let n = f64::from(self.n);
        let wrench = self.sum.map(|s| s / n);
        let spread = (0..3).map(|i| self.max[i] - self.min[i]).fold(0.0, f64::max);
        if spread.is_nan() || spread > tolerance {
            return Err(NetFtFault::Noisy { spread, tolerance, samples: self.n });
        }
        let force = Vector3::new(wrench[0], wrench[1], wrench[2]).norm();
        if force.is_nan() || force > max_bias {
            return Err(NetFtFault::Loaded { force, max_bias });
        }
        Ok(Bias { wrench, spread, samples: self.n })
    }
}

/// What went wrong with the sensor.
#[derive(Debug, thiserror::Error)]
pub enum NetFtFault {
    /// A configuration value out of range.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The socket failed (nothing listening, network down, ...).
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// No record at all, or the newest is too old.
    #[error("no record for {waited_ms:.1} ms (timeout_ms = {timeout_ms})")]
    Timeout {
        /// How long since the last record (or since the request), ms.
        waited_ms: f64,
        /// The configured timeout, ms.
        timeout_ms: f64,
    },
    /// A datagram that is not a record.
    #[error("malformed record: {0}")]
    Malformed(RdtError),
    /// The sensor reports a fault.
    #[error("status 0x{status:08x} in record {rdt_sequence} (the sensor reports a fault; see its web page)")]
    Status {
        /// The status word.
        status: u32,
        /// The record's rdt_sequence.
        rdt_sequence: u32,
    },
    /// The rdt_sequence did not advance (a repeated or replayed record, or a sensor restart).
    #[error("rdt_sequence went from {from} to {to}: it must advance")]
    Sequence {
        /// The previous record's.
        from: u32,
        /// This record's.
        to: u32,
    },
    /// Zeroing: the readings moved.
    #[error("cannot zero the bias: a force component varied by {spread:.3} N over {samples} samples (bias_tolerance = {tolerance} N): the sensor is noisy or the tool is moving or vibrating")]
    Noisy {
        /// Largest peak-to-peak change, N.
        spread: f64,
        /// `bias_tolerance`, N.
        tolerance: f64,
        /// Samples taken.
        samples: u32,
    },
    /// Zeroing: the sensor is loaded.
    #[error("cannot zero the bias: the sensor reads {force:.2} N at rest (max_bias = {max_bias} N): the tool touches something, or the sensor is overloaded or damaged")]
    Loaded {
        /// Magnitude of the mean force, N.
        force: f64,
        /// `max_bias`, N.
        max_bias: f64,
    },
    /// Zeroing finished without a sample.
    #[error("cannot zero the bias: no samples")]
    NoSamples,
    /// A wrench was asked for before the bias was zeroed.
    #[error("read before the bias was zeroed")]
    NotZeroed,
}

/// A sensor fault, with the sensor's address.
#[derive(Debug, thiserror::Error)]
#[error("Net F/T sensor at {addr}: {fault}")]
pub struct NetFtError {
    /// The sensor.
    pub addr: SocketAddr,
    /// What went wrong.
    pub fault: NetFtFault,
}

impl From<NetFtError> for std::io::Error {
    fn from(e: NetFtError) -> Self {
        let kind = match &e.fault {
            NetFtFault::Timeout { .. } => std::io::ErrorKind::TimedOut,
            NetFtFault::Io(io) => io.kind(),
            _ => std::io::ErrorKind::InvalidData,
        };
        std::io::Error::new(kind, e)
    }
}

/// The Net F/T client.
pub struct NetFt {
    config: NetFtConfig,
    socket: UdpSocket,
    r_sensor: Matrix3<f64>,
    /// The newest record and when it arrived.
    latest: Option<(RdtRecord, Instant)>,
    requested: Instant,
    zeroing: BiasEstimator,
    bias: Option<Bias>,
}

impl std::fmt::Debug for NetFt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NetFt").field("addr", &self.config.addr).field("bias", &self.bias).finish()
    }
}

impl NetFt {
    /// Checks the configuration, asks the sensor to stream and waits at most `timeout` for its
    /// first valid record.
    pub fn open(config: NetFtConfig) -> Result<Self, NetFtError> {
        let addr = config.addr;
        let err = |fault: NetFtFault| NetFtError { addr, fault };
        config.validate().map_err(|e| err(e.into()))?;
        let socket = Self::socket(addr).map_err(|e| err(e.into()))?;
        let mut ft = Self {
            r_sensor: rotation_matrix(config.sensor_rotation),
            config,
            socket,
            latest: None,
            requested: Instant::now(),
            zeroing: BiasEstimator::default(),
            bias: None,
        };
        ft.socket.send(&encode_request(CMD_START, 0)).map_err(|e| err(e.into()))?;
        ft.requested = Instant::now();
        let deadline = ft.requested + ft.config.timeout;
        loop {
            ft.drain(|_| {}).map_err(err)?;
            if ft.latest.is_some() {
                return Ok(ft);
            }
            if Instant::now() >= deadline {
                return Err(err(ft.timeout_fault(Instant::now())));
            }
            std::thread::sleep(Duration::from_micros(200));
        }
    }

    /// A non-blocking UDP socket connected to the sensor, so only its datagrams are received.
    fn socket(addr: SocketAddr) -> std::io::Result<UdpSocket> {
        let local: SocketAddr =
            if addr.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" }.parse().map_err(std::io::Error::other)?;
        let socket = UdpSocket::bind(local)?;
        socket.connect(addr)?;
        socket.set_nonblocking(true)?;
        Ok(socket)
    }

    /// The configuration.
    pub fn config(&self) -> &NetFtConfig {
        &self.config
    }

    /// The bias, once zeroed.
    pub fn bias(&self) -> Option<Bias> {
        self.bias
    }

    /// Sets the bias without measuring it (a known offset, or none: all zeros).
    pub fn set_bias(&mut self, bias: Bias) {
        self.bias = Some(bias);
    }

    /// The newest record, if one arrived.
    pub fn latest(&self) -> Option<RdtRecord> {
        self.latest.map(|(r, _)| r)
    }

    fn timeout_fault(&self, now: Instant) -> NetFtFault {
        let since = self.latest.map_or(self.requested, |(_, t)| t);
        NetFtFault::Timeout {
            waited_ms: now.duration_since(since).as_secs_f64() * 1e3,
            timeout_ms: self.config.timeout.as_secs_f64() * 1e3,
        }
    }

    /// Reads what has arrived, without waiting (at most [`MAX_DRAIN`] datagrams), checking
    /// each record and handing it to `each`; the newest is kept.
    fn drain(&mut self, mut each: impl FnMut(&RdtRecord)) -> Result<usize, NetFtFault> {
        let mut buf = [0u8; RECORD_LEN + 1];
        let mut n = 0;
        while n < MAX_DRAIN {
            let len = match self.socket.recv(&mut buf) {
                Ok(len) => len,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e.into()),
            };
            let record = RdtRecord::decode(&buf[..len]).map_err(NetFtFault::Malformed)?;
            if record.status != 0 {
                return Err(NetFtFault::Status { status: record.status, rdt_sequence: record.rdt_sequence });
            }
            if let Some((last, _)) = self.latest {
                if !sequence_advances(last.rdt_sequence, record.rdt_sequence) {
                    return Err(NetFtFault::Sequence { from: last.rdt_sequence, to: record.rdt_sequence });
                }
            }
            each(&record);
            self.latest = Some((record, Instant::now()));
            n += 1;
        }
        Ok(n)
    }

    /// The newest record after a drain, refused when older than the timeout.
    fn fresh(&mut self, each: impl FnMut(&RdtRecord)) -> Result<RdtRecord, NetFtFault> {
        self.drain(each)?;
        let now = Instant::now();
        match self.latest {
            Some((r, t)) if now.duration_since(t) <= self.config.timeout => Ok(r),
            _ => Err(self.timeout_fault(now)),
        }
    }

    /// The sensor-frame wrench minus the bias, N and N·m.
    pub fn read_sensor_frame(&mut self) -> Result<Pose, NetFtError> {
        let addr = self.config.addr;
        let err = |fault: NetFtFault| NetFtError { addr, fault };
        let bias = self.bias.ok_or_else(|| err(NetFtFault::NotZeroed))?;
        let r = self.fresh(|_| {}).map_err(err)?;
        let w = r.wrench(self.config.counts_per_force, self.config.counts_per_torque);
        Ok(std::array::from_fn(|i| w[i] - bias.wrench[i]))
    }

    /// One zeroing step: every record that arrived is a sample; `true` once `bias_samples` were
    /// taken and the bias is accepted.
    pub fn zero_step(&mut self) -> Result<bool, NetFtError> {
        let addr = self.config.addr;
        let err = |fault: NetFtFault| NetFtError { addr, fault };
        if self.bias.is_some() {
            return Ok(true);
        }
        let (cpf, cpt, want) =
            (self.config.counts_per_force, self.config.counts_per_torque, self.config.bias_samples);
        let mut acc = self.zeroing;
        self.fresh(|r| {
            if acc.count() < want {
                acc.push(&r.wrench(cpf, cpt));
            }
        })
        .map_err(err)?;
        self.zeroing = acc;
        if acc.count() < want {
            return Ok(false);
        }
        let bias = acc.finish(self.config.bias_tolerance, self.config.max_bias).map_err(err)?;
        self.bias = Some(bias);
        Ok(true)
    }

    /// Rotation from the sensor frame to the base frame at TCP orientation `tcp_rotation`.
    pub fn to_base(&self, tcp_rotation: [f64; 3]) -> Matrix3<f64> {
        rotation_matrix(tcp_rotation) * self.r_sensor
    }
}

/// `R · (f, t)`: a wrench rotated by `r`.
pub fn rotate_wrench(r: &Matrix3<f64>, w: &Pose) -> Pose {
    let f = r * Vector3::new(w[0], w[1], w[2]);
    let t = r * Vector3::new(w[3], w[4], w[5]);
    [f.x, f.y, f.z, t.x, t.y, t.z]
}

impl ForceSensor for NetFt {
    fn wrench(&mut self, state: &RobotState) -> std::io::Result<Pose> {
        let w = self.read_sensor_frame()?;
        let p = state.tcp_pose;
        Ok(rotate_wrench(&self.to_base([p[3], p[4], p[5]]), &w))
    }

    fn zero(&mut self, _state: &RobotState) -> std::io::Result<bool> {
        Ok(self.zero_step()?)
    }

    fn bias(&self) -> Option<Pose> {
        self.bias.map(|b| b.wrench)
    }
}

impl Drop for NetFt {
    fn drop(&mut self) {
        let _ = self.socket.send(&encode_request(CMD_STOP, 0));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn requests_round_trip_and_bad_ones_are_refused() {
        let b = encode_request(CMD_START, 0);
        assert_eq!(b, [0x12, 0x34, 0x00, 0x02, 0, 0, 0, 0]);
        assert_eq!(decode_request(&b), Ok((CMD_START, 0)));
        assert_eq!(decode_request(&encode_request(CMD_STOP, 7)), Ok((CMD_STOP, 7)));
        assert_eq!(decode_request(&b[..7]), Err(RdtError::Length { len: 7, expected: 8 }));
        assert_eq!(decode_request(&[0x43, 0x21, 0, 2, 0, 0, 0, 0]), Err(RdtError::Header(0x4321)));
    }

    #[test]
    fn records_round_trip_big_endian_and_scale() {
        let r = RdtRecord {
            rdt_sequence: 1,
            ft_sequence: 0x0102_0304,
            status: 0,
            counts: [1_000_000, -2_500_000, 10_000_000, 500_000, -1, i32::MIN],
        };
        let b = r.encode();
        assert_eq!(&b[4..8], &[1, 2, 3, 4]);
        assert_eq!(&b[16..20], &(-2_500_000i32).to_be_bytes());
        assert_eq!(RdtRecord::decode(&b), Ok(r));
        let w = r.wrench(1.0e6, 2.0e6);
        assert_eq!(&w[..4], &[1.0, -2.5, 10.0, 0.25]);
        assert_eq!(w[5], f64::from(i32::MIN) / 2.0e6);
    }

    #[test]
    fn short_and_long_records_are_refused() {
        let b = RdtRecord { rdt_sequence: 1, ft_sequence: 1, status: 0, counts: [0; 6] }.encode();
        assert_eq!(RdtRecord::decode(&b[..35]), Err(RdtError::Length { len: 35, expected: 36 }));
        let mut long = b.to_vec();
        long.push(0);
        assert_eq!(RdtRecord::decode(&long), Err(RdtError::Length { len: 37, expected: 36 }));
        assert_eq!(RdtRecord::decode(&[]), Err(RdtError::Length { len: 0, expected: 36 }));
    }

    #[test]
    fn sequences_advance_with_wrap_around() {
        assert!(sequence_advances(1, 2));
        assert!(sequence_advances(1, 50), "lost records are not an error");
        assert!(sequence_advances(u32::MAX, 0));
        assert!(!sequence_advances(5, 5));
        assert!(!sequence_advances(5, 4));
    }

    #[test]
    fn bias_is_the_mean_and_refuses_noise_and_load() {
        let mut e = BiasEstimator::default();
        assert!(matches!(e.finish(1.0, 50.0), Err(NetFtFault::NoSamples)));
        e.push(&[1.0, 2.0, 3.0, 0.1, 0.0, 0.0]);
        e.push(&[1.2, 2.0, 3.0, 0.3, 0.0, 0.0]);
        let b = e.finish(0.5, 50.0).unwrap();
        assert!((b.wrench[0] - 1.1).abs() < 1e-12 && (b.wrench[3] - 0.2).abs() < 1e-12);
        assert!((b.spread - 0.2).abs() < 1e-12);
        assert!(matches!(e.finish(0.1, 50.0), Err(NetFtFault::Noisy { .. })));
        assert!(matches!(e.finish(0.5, 3.0), Err(NetFtFault::Loaded { .. })));
        let mut nan = BiasEstimator::default();
        nan.push(&[f64::NAN; 6]);
        assert!(nan.finish(0.5, 50.0).is_err(), "a NaN bias is refused");
    }

    #[test]
    fn every_config_value_is_range_checked_with_its_key() {
        let ok = NetFtConfig::new("127.0.0.1:49152".parse().unwrap());
        assert_eq!(ok.validate(), Ok(()));
        let key = |c: NetFtConfig| c.validate().unwrap_err().key;
        assert_eq!(key(NetFtConfig { addr: "127.0.0.1:0".parse().unwrap(), ..ok.clone() }), "port");
        for v in [0.0, 0.5, f64::NAN, f64::INFINITY, 2e9] {
            assert_eq!(key(NetFtConfig { counts_per_force: v, ..ok.clone() }), "counts_per_force");
            assert_eq!(key(NetFtConfig { counts_per_torque: v, ..ok.clone() }), "counts_per_torque");
        }
        for r in [[7.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]] {
            assert_eq!(key(NetFtConfig { sensor_rotation: r, ..ok.clone() }), "sensor_rotation");
        }
        for n in [0, 9, 10_001] {
            assert_eq!(key(NetFtConfig { bias_samples: n, ..ok.clone() }), "bias_samples");
        }
        for v in [0.0, -1.0, f64::NAN, 101.0] {
            assert_eq!(key(NetFtConfig { bias_tolerance: v, ..ok.clone() }), "bias_tolerance");
        }
        for v in [0.0, f64::NAN, 2001.0] {
            assert_eq!(key(NetFtConfig { max_bias: v, ..ok.clone() }), "max_bias");
        }
        for ms in [0, 1001] {
            assert_eq!(key(NetFtConfig { timeout: Duration::from_millis(ms), ..ok.clone() }), "timeout_ms");
        }
        let e = NetFtConfig { bias_samples: 5, ..ok }.validate().unwrap_err();
        assert_eq!(e.to_string(), "bias_samples = 5 must be in [10, 10000]");
    }

    #[test]
    fn a_rotated_wrench_keeps_its_magnitude() {
        let r = rotation_matrix([0.0, std::f64::consts::PI, 0.0]);
        let w = rotate_wrench(&r, &[1.0, 2.0, 3.0, 0.0, 0.0, 1.0]);
        let want = [-1.0, 2.0, -3.0, 0.0, 0.0, -1.0];
        assert!(w.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12), "{w:?}");
    }

    proptest! {
        /// No byte string panics the decoders; only 36 (8) bytes decode.
        #[test]
        fn decoders_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..80)) {
            let r = RdtRecord::decode(&bytes);
            prop_assert_eq!(r.is_ok(), bytes.len() == RECORD_LEN);
            if let Ok(r) = r {
                prop_assert_eq!(&r.encode()[..], &bytes[..]);
            }
            let q = decode_request(&bytes);
            prop_assert!(q.is_err() || (bytes.len() == REQUEST_LEN && bytes[..2] == [0x12, 0x34]));
        }
    }
}
