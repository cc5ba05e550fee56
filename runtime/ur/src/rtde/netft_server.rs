//! A virtual ATI Net F/T: an RDT UDP server on loopback (std only) for tests and the
//! quickstart (`faac virtual-robot --netft-port 49152`).
//!
//! Two layers, as for the virtual robot. [`RdtStream`] is pure: requests in
//! ([`RdtStream::request`]), records out ([`RdtStream::record`]) from a base-frame wrench and
//! the TCP pose, rotated into the sensor frame (`F_S = (R_tcp · R_sensor)ᵀ · F_base`), plus a
//! bias and uniform noise, scaled to counts, with faults injected by time or by hand.
//! [`VirtualNetFt`] is the socket layer: one thread that answers requests and sends a record
//! every `1 / rate_hz` seconds of wall time while a client streams, reading the wrench from a
//! [`WrenchSource`] (for the virtual robot: [`super::server::VirtualRobot::contact`]).

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use nalgebra::{Matrix3, Vector3};

use crate::robot::netft::{decode_request, RdtRecord, CMD_START, CMD_STOP};
use crate::robot::task::rotation_matrix;
use crate::robot::Pose;

/// A fault of the virtual sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorFault {
    /// Stop sending records (a cable pulled, a sensor hung).
    Silent,
    /// Send records with this non-zero status word.
    Status(u32),
    /// Send the same rdt_sequence again and again.
    RepeatSequence,
}

impl SensorFault {
    /// Parses `silent`, `status` (status 0x8000_0000) or `repeat`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "silent" => Some(Self::Silent),
            "status" => Some(Self::Status(0x8000_0000)),
            "repeat" => Some(Self::RepeatSequence),
            _ => None,
        }
    }
}

/// How the virtual sensor behaves.
#[derive(Debug, Clone, PartialEq)]
pub struct NetFtServerConfig {
    /// Records per second while streaming, (0, 10 000].
    pub rate_hz: f64,
    /// Counts per N.
    pub counts_per_force: f64,
    /// Counts per N·m.
    pub counts_per_torque: f64,
    /// Rotation vector of the sensor frame in the tool frame, rad.
    pub sensor_rotation: [f64; 3],
    /// Offset added in the sensor frame (N, N·m): what zeroing must remove.
    pub bias: Pose,
    /// Uniform noise amplitude on each force component, N (a tenth of it on the torques, N·m).
    pub noise: f64,
    /// Seed of the noise.
    pub seed: u64,
    /// Faults and when they begin: seconds after the first start request.
    pub faults: Vec<(f64, SensorFault)>,
}

impl Default for NetFtServerConfig {
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            counts_per_force: 1.0e6,
            counts_per_torque: 1.0e6,
            sensor_rotation: [0.0; 3],
            bias: [0.0; 6],
            noise: 0.0,
            seed: 1,
            faults: Vec::new(),
        }
    }
}

/// The pure RDT stream: request handling, record generation, faults.
#[derive(Debug, Clone)]
pub struct RdtStream {
    config: NetFtServerConfig,
    r_sensor: Matrix3<f64>,
    /// The client streaming, and how many records are left (`None`: until stopped).
    client: Option<(SocketAddr, Option<u32>)>,
    started: Option<f64>,
    sequence: u32,
    ft_sequence: u32,
    rng: u64,
    fault: Option<SensorFault>,
}

impl RdtStream {
    /// A stream that waits for a start request.
    pub fn new(config: NetFtServerConfig) -> Self {
        Self {
            r_sensor: rotation_matrix(config.sensor_rotation),
            rng: config.seed | 1,
            config,
            client: None,
            started: None,
            sequence: 0,
            ft_sequence: 0,
            fault: None,
        }
    }

    /// Handles a request datagram from `from` at time `t` (s): start or stop streaming.
    /// Anything else is ignored, as the sensor does.
    pub fn request(&mut self, bytes: &[u8], from: SocketAddr, t: f64) {
        match decode_request(bytes) {
            Ok((CMD_START, count)) => {
                self.client = Some((from, (count > 0).then_some(count)));
                self.started.get_or_insert(t);
            }
            Ok((CMD_STOP, _)) => self.client = None,
            _ => {}
        }
    }

    /// Where records go, if a client streams.
    pub fn client(&self) -> Option<SocketAddr> {
        self.client.map(|(a, _)| a)
    }

    /// Injects `fault` now (`None` clears it).
    pub fn set_fault(&mut self, fault: Option<SensorFault>) {
        self.fault = fault;
    }

    /// The fault in force at time `t`: the one set by hand, else the latest scheduled.
    fn fault_at(&self, t: f64) -> Option<SensorFault> {
        let since = t - self.started?;
        self.fault
            .or_else(|| self.config.faults.iter().filter(|(at, _)| since >= *at).map(|(_, f)| *f).next_back())
    }

    /// Uniform in [-1, 1] (xorshift64*).
    fn uniform(&mut self) -> f64 {
        self.rng ^= self.rng >> 12;
        self.rng ^= self.rng << 25;
        self.rng ^= self.rng >> 27;
        let x = self.rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        #[allow(clippy::cast_precision_loss, reason = "53 bits")]
        let u = x as f64 / (1u64 << 53) as f64;
        2.0 * u - 1.0
    }

    /// The record to send at time `t` for the base-frame wrench `wrench` at TCP pose `tcp`, or
    /// `None` when not streaming or silent.
    pub fn record(&mut self, t: f64, tcp: &Pose, wrench: &Pose) -> Option<[u8; 36]> {
        self.client?;
        let fault = self.fault_at(t);
        if fault == Some(SensorFault::Silent) {
            return None;
        }
        if fault != Some(SensorFault::RepeatSequence) || self.sequence == 0 {
            self.sequence = self.sequence.wrapping_add(1);
        }
        self.ft_sequence = self.ft_sequence.wrapping_add(7);
        let to_sensor = (rotation_matrix([tcp[3], tcp[4], tcp[5]]) * self.r_sensor).transpose();
        let f = to_sensor * Vector3::new(wrench[0], wrench[1], wrench[2]);
        let m = to_sensor * Vector3::new(wrench[3], wrench[4], wrench[5]);
        let mut counts = [0i32; 6];
        for (i, c) in counts.iter_mut().enumerate() {
            let (value, per, noise) = if i < 3 {
                (f[i], self.config.counts_per_force, self.config.noise)
            } else {
                (m[i - 3], self.config.counts_per_torque, self.config.noise / 10.0)
            };
            let v = value + self.config.bias[i] + noise * self.uniform();
            #[allow(clippy::cast_possible_truncation, reason = "saturating, as a sensor's ADC")]
            let n = (v * per).round() as i32;
            *c = n;
        }
        let status = match fault {
            Some(SensorFault::Status(s)) => s,
            _ => 0,
        };
        if let Some((addr, Some(n))) = self.client {
            self.client = (n > 1).then_some((addr, Some(n - 1)));
        }
        Some(
            RdtRecord { rdt_sequence: self.sequence, ft_sequence: self.ft_sequence, status, counts }.encode(),
        )
    }
}

/// Where the virtual sensor's wrench comes from: the TCP pose and the base-frame wrench the
/// environment exerts on the tool, read from the sensor's thread.
pub type WrenchSource = Box<dyn FnMut() -> (Pose, Pose) + Send>;

/// A running virtual Net F/T. Dropping it stops it.
pub struct VirtualNetFt {
    /// The UDP address it answers on.
    pub addr: SocketAddr,
    stream: Arc<Mutex<RdtStream>>,
    sent: Arc<AtomicU64>,
    shutdown: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

/// Errors starting the virtual sensor.
#[derive(Debug, thiserror::Error)]
pub enum NetFtServerError {
    /// A non-loopback address.
    #[error("the virtual Net F/T listens on loopback only, not {0}")]
    Remote(SocketAddr),
    /// A rate outside (0, 10 000] Hz.
    #[error("virtual Net F/T rate {0} Hz must be in (0, 10000]")]
    Rate(f64),
    /// Binding or configuring the socket, or starting the thread.
    #[error("virtual Net F/T on {addr}: {source}")]
    Io {
        /// The address.
        addr: SocketAddr,
        /// The error.
        source: std::io::Error,
    },
}

impl VirtualNetFt {
    /// Binds `addr` (loopback; port 0 for a free one) and serves.
    pub fn start(
        addr: SocketAddr,
        config: NetFtServerConfig,
        mut source: WrenchSource,
    ) -> Result<Self, NetFtServerError> {
        if !addr.ip().is_loopback() {
            return Err(NetFtServerError::Remote(addr));
        }
        if !(config.rate_hz > 0.0 && config.rate_hz <= 10_000.0) {
            return Err(NetFtServerError::Rate(config.rate_hz));
        }
        let io = |source| NetFtServerError::Io { addr, source };
        let socket = UdpSocket::bind(addr).map_err(io)?;
        let local = socket.local_addr().map_err(io)?;
        let period = Duration::from_secs_f64(1.0 / config.rate_hz);
        // Non-blocking, paced by sleeps: a socket read timeout is as coarse as the kernel's
        // tick (4–8 ms), which would cap the rate near 125 Hz.
        socket.set_nonblocking(true).map_err(io)?;
        let stream = Arc::new(Mutex::new(RdtStream::new(config)));
        let sent = Arc::new(AtomicU64::new(0));
        let shutdown = Arc::new(AtomicBool::new(false));
        let (st, se, sh) = (Arc::clone(&stream), Arc::clone(&sent), Arc::clone(&shutdown));
        let thread = std::thread::Builder::new()
            .name("virtual-netft".into())
            .spawn(move || serve(&socket, &st, &se, &sh, period, &mut source))
            .map_err(io)?;
        Ok(Self { addr: local, stream, sent, shutdown, thread: Some(thread) })
    }

    /// Injects `fault` now (`None` clears it).
    pub fn set_fault(&self, fault: Option<SensorFault>) {
        lock(&self.stream).set_fault(fault);
    }

    /// Records sent so far.
    pub fn sent(&self) -> u64 {
        self.sent.load(Ordering::SeqCst)
    }

    /// Whether a client is streaming.
    pub fn streaming(&self) -> bool {
        lock(&self.stream).client().is_some()
    }
}

impl Drop for VirtualNetFt {
    fn drop(&mut self) {
        self.shutdown.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

fn lock(m: &Mutex<RdtStream>) -> std::sync::MutexGuard<'_, RdtStream> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The socket thread: read the requests that arrived, send the record due, sleep until the
/// next one (at most 1 ms, so requests and shutdown are seen promptly).
fn serve(
    socket: &UdpSocket,
    stream: &Mutex<RdtStream>,
    sent: &AtomicU64,
    shutdown: &AtomicBool,
    period: Duration,
    source: &mut WrenchSource,
) {
    let t0 = Instant::now();
    let mut next = t0;
    let mut buf = [0u8; 64];
    while !shutdown.load(Ordering::SeqCst) {
        while let Ok((n, from)) = socket.recv_from(&mut buf) {
            lock(stream).request(&buf[..n], from, t0.elapsed().as_secs_f64());
        }
        let now = Instant::now();
        if now < next {
            std::thread::sleep((next - now).min(Duration::from_millis(1)));
            continue;
        }
        // A late thread sends one record and starts over rather than a burst.
        next = if now.duration_since(next) > period * 10 { now + period } else { next + period };
        let Some(to) = lock(stream).client() else { continue };
        let (tcp, wrench) = source();
        let mut s = lock(stream);
        if let Some(bytes) = s.record(t0.elapsed().as_secs_f64(), &tcp, &wrench) {
            drop(s);
            if socket.send_to(&bytes, to).is_ok() {
                sent.fetch_add(1, Ordering::SeqCst);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn client() -> SocketAddr {
        "127.0.0.1:5000".parse().unwrap()
    }

    #[test]
    fn streams_after_start_until_stop_or_count() {
        let mut s = RdtStream::new(NetFtServerConfig::default());
        assert_eq!(s.record(0.0, &[0.0; 6], &[0.0; 6]), None, "silent before a request");
        s.request(&crate::robot::netft::encode_request(CMD_START, 2), client(), 0.0);
        let a =
            RdtRecord::decode(&s.record(0.0, &[0.0; 6], &[1.0, 0.0, 0.0, 0.0, 0.0, 0.5]).unwrap()).unwrap();
        assert_eq!((a.rdt_sequence, a.status, a.counts[0], a.counts[5]), (1, 0, 1_000_000, 500_000));
        assert!(s.record(0.0, &[0.0; 6], &[0.0; 6]).is_some());
        assert_eq!(s.record(0.0, &[0.0; 6], &[0.0; 6]), None, "two samples asked");
        s.request(&crate::robot::netft::encode_request(CMD_START, 0), client(), 1.0);
        s.request(&crate::robot::netft::encode_request(CMD_STOP, 0), client(), 1.0);
        assert_eq!(s.record(1.0, &[0.0; 6], &[0.0; 6]), None);
        s.request(b"garbage", client(), 1.0);
        assert_eq!(s.client(), None);
    }

    #[test]
    fn rotates_into_the_sensor_frame_and_adds_the_bias() {
        let config = NetFtServerConfig {
            sensor_rotation: [0.0, 0.0, std::f64::consts::FRAC_PI_2],
            bias: [0.5, 0.0, 0.0, 0.0, 0.0, 0.0],
            ..Default::default()
        };
        let mut s = RdtStream::new(config);
        s.request(&crate::robot::netft::encode_request(CMD_START, 0), client(), 0.0);
        // Tool flipped (rx = π), sensor turned 90° about the tool's z: base +z is sensor −z,
        // base +x is sensor −y.
        let tcp = [0.0, 0.0, 0.0, std::f64::consts::PI, 0.0, 0.0];
        let r = RdtRecord::decode(&s.record(0.0, &tcp, &[2.0, 0.0, 10.0, 0.0, 0.0, 0.0]).unwrap()).unwrap();
        assert_eq!(r.counts[..3], [500_000, -2_000_000, -10_000_000]);
    }

    #[test]
    fn faults_by_time_and_by_hand() {
        let config = NetFtServerConfig { faults: vec![(1.0, SensorFault::Silent)], ..Default::default() };
        let mut s = RdtStream::new(config);
        s.request(&crate::robot::netft::encode_request(CMD_START, 0), client(), 10.0);
        assert!(s.record(10.5, &[0.0; 6], &[0.0; 6]).is_some());
        assert_eq!(s.record(11.0, &[0.0; 6], &[0.0; 6]), None);
        s.set_fault(Some(SensorFault::Status(4)));
        assert_eq!(RdtRecord::decode(&s.record(11.0, &[0.0; 6], &[0.0; 6]).unwrap()).unwrap().status, 4);
        s.set_fault(Some(SensorFault::RepeatSequence));
        let a = RdtRecord::decode(&s.record(11.0, &[0.0; 6], &[0.0; 6]).unwrap()).unwrap();
        let b = RdtRecord::decode(&s.record(11.0, &[0.0; 6], &[0.0; 6]).unwrap()).unwrap();
        assert_eq!(a.rdt_sequence, b.rdt_sequence);
    }

    #[test]
    fn only_loopback_and_a_valid_rate() {
        let src = || -> WrenchSource { Box::new(|| ([0.0; 6], [0.0; 6])) };
        let remote = VirtualNetFt::start("0.0.0.0:0".parse().unwrap(), NetFtServerConfig::default(), src());
        assert!(matches!(remote, Err(NetFtServerError::Remote(_))));
        let c = NetFtServerConfig { rate_hz: 0.0, ..Default::default() };
        assert!(matches!(
            VirtualNetFt::start("127.0.0.1:0".parse().unwrap(), c, src()),
            Err(NetFtServerError::Rate(_))
        ));
    }
}
