//! The Net F/T client (`robot::netft`) against the virtual sensor (`rtde::netft_server`) on
//! loopback: scaling, rotation into the base frame, bias zeroing and its refusals, faults.

use std::io::ErrorKind;
use std::time::{Duration, Instant};

use faac_ur::robot::netft::{NetFt, NetFtConfig, NetFtFault};
use faac_ur::robot::task::ForceSensor;
use faac_ur::robot::RobotState;
use faac_ur::rtde::netft_server::{NetFtServerConfig, SensorFault, VirtualNetFt};

/// Wrench the environment exerts on the tool, base frame.
const WRENCH: [f64; 6] = [2.0, -1.0, 10.0, 0.1, 0.2, -0.3];
/// Tool pointing down (rx = π), as on the virtual robot.
const TCP: [f64; 6] = [0.5, 0.0, 0.2, std::f64::consts::PI, 0.0, 0.0];
/// Sensor turned 90° about the tool's z.
const SENSOR_ROT: [f64; 3] = [0.0, 0.0, std::f64::consts::FRAC_PI_2];

fn state() -> RobotState {
    RobotState::running(0.0, TCP, [0.0; 6])
}

fn server(config: NetFtServerConfig) -> VirtualNetFt {
    VirtualNetFt::start("127.0.0.1:0".parse().unwrap(), config, Box::new(|| (TCP, WRENCH))).unwrap()
}

/// A generous timeout: on a loaded two-core machine the sensor thread can be descheduled.
fn client_config(vs: &VirtualNetFt) -> NetFtConfig {
    NetFtConfig { timeout: Duration::from_millis(300), bias_samples: 20, ..NetFtConfig::new(vs.addr) }
}

/// Zeroes, waiting between steps (as the robot's cycles would), bounded.
fn zero(ft: &mut NetFt) -> Result<(), std::io::Error> {
    let deadline = Instant::now() + Duration::from_secs(5);
    while !ft.zero(&state())? {
        assert!(Instant::now() < deadline, "zeroing did not finish");
        std::thread::sleep(Duration::from_millis(2));
    }
    Ok(())
}

fn assert_close(a: &[f64; 6], b: &[f64; 6], tol: f64) {
    assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol), "{a:?} vs {b:?}");
}

#[test]
fn scaled_rotated_into_the_base_frame_and_zeroed() {
    let bias = [1.5, -0.5, 4.0, 0.02, 0.0, -0.01];
    let vs = server(NetFtServerConfig {
        counts_per_force: 2.0e6,
        counts_per_torque: 5.0e5,
        sensor_rotation: SENSOR_ROT,
        bias,
        noise: 0.05,
        ..Default::default()
    });
    let config = NetFtConfig {
        counts_per_force: 2.0e6,
        counts_per_torque: 5.0e5,
        sensor_rotation: SENSOR_ROT,
        ..client_config(&vs)
    };
    let mut ft = NetFt::open(config.clone()).unwrap();
    assert_eq!(ft.wrench(&state()).unwrap_err().kind(), ErrorKind::InvalidData, "read before zeroing");
    // The raw record is in the sensor frame: base +z (10 N) is sensor −z through the flipped
    // tool, and the bias is added there.
    let raw = ft.latest().unwrap().wrench(2.0e6, 5.0e5);
    assert!((raw[2] - (-10.0 + bias[2])).abs() < 0.06, "{raw:?}");
    // Zeroing at rest measures the bias plus what the tool feels: here the constant WRENCH, so
    // the zeroed reading is that wrench minus itself.
    zero(&mut ft).unwrap();
    let b = ft.bias().unwrap();
    assert_eq!(b.samples, 20);
    assert!(b.spread <= 0.1 && b.spread > 0.0, "noise seen: {}", b.spread);
    assert_close(&ft.wrench(&state()).unwrap(), &[0.0; 6], 0.12);
    // With a known bias (only the offset), the base-frame wrench comes back.
    ft.set_bias(faac_ur::robot::netft::Bias { wrench: bias, spread: 0.0, samples: 0 });
    assert_close(&ft.wrench(&state()).unwrap(), &WRENCH, 0.06);
    // The wrong sensor rotation gives the wrong base frame: the test can fail.
    let mut wrong = NetFt::open(NetFtConfig { sensor_rotation: [0.0; 3], ..config }).unwrap();
    wrong.set_bias(faac_ur::robot::netft::Bias { wrench: bias, spread: 0.0, samples: 0 });
    // Without the sensor's 90° turn the reading comes back turned by it: (fx, fy) = (2, −1)
    // reads as (1, 2), far beyond the noise (0.05 N) in y.
    let w = wrong.wrench(&state()).unwrap();
    assert!((w[1] - WRENCH[1]).abs() > 2.5, "{w:?}");
    assert_close(&w, &[1.0, 2.0, 10.0, -0.2, 0.1, -0.3], 0.06);
}

#[test]
fn zeroing_refuses_a_noisy_or_loaded_sensor() {
    let noisy = server(NetFtServerConfig { noise: 2.0, ..Default::default() });
    let mut ft = NetFt::open(NetFtConfig { bias_tolerance: 1.0, ..client_config(&noisy) }).unwrap();
    let err = zero(&mut ft).unwrap_err().to_string();
    assert!(err.contains("varied by") && err.contains("bias_tolerance = 1 N"), "{err}");
    assert!(err.starts_with(&format!("Net F/T sensor at {}", noisy.addr)), "{err}");

    let loaded = server(NetFtServerConfig { bias: [0.0, 0.0, 80.0, 0.0, 0.0, 0.0], ..Default::default() });
    let mut ft = NetFt::open(NetFtConfig { max_bias: 50.0, ..client_config(&loaded) }).unwrap();
    let err = zero(&mut ft).unwrap_err().to_string();
    assert!(err.contains("max_bias = 50 N") && err.contains("touches something"), "{err}");
}

#[test]
fn a_silent_sensor_is_a_timeout_within_the_bound() {
    let vs = server(NetFtServerConfig::default());
    let timeout = Duration::from_millis(50);
    let mut ft = NetFt::open(NetFtConfig { timeout, ..client_config(&vs) }).unwrap();
    ft.set_bias(faac_ur::robot::netft::Bias { wrench: [0.0; 6], spread: 0.0, samples: 0 });
    ft.wrench(&state()).unwrap();
    vs.set_fault(Some(SensorFault::Silent));
    let t0 = Instant::now();
    let err = loop {
        // Each read returns at once: it never waits for a packet.
        let t = Instant::now();
        let r = ft.wrench(&state());
        assert!(t.elapsed() < Duration::from_millis(20), "a read blocked for {:?}", t.elapsed());
        match r {
            Ok(_) => std::thread::sleep(Duration::from_millis(1)),
            Err(e) => break e,
        }
        assert!(t0.elapsed() < Duration::from_secs(5), "no timeout");
    };
    assert_eq!(err.kind(), ErrorKind::TimedOut);
    assert!(err.to_string().contains("timeout_ms = 50"), "{err}");
    assert!(t0.elapsed() >= timeout);
}

#[test]
fn nothing_listening_is_an_error_at_open() {
    // A bound socket that never answers.
    let quiet = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let config =
        NetFtConfig { timeout: Duration::from_millis(30), ..NetFtConfig::new(quiet.local_addr().unwrap()) };
    let t0 = Instant::now();
    let err = NetFt::open(config).unwrap_err();
    assert!(matches!(err.fault, NetFtFault::Timeout { .. }), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(1));
    let bad = NetFt::open(NetFtConfig { bias_samples: 1, ..NetFtConfig::new(quiet.local_addr().unwrap()) });
    assert!(bad.unwrap_err().to_string().contains("bias_samples = 1 must be in"));
}

#[test]
fn bad_status_and_a_repeated_sequence_are_errors() {
    for (fault, what) in [
        (SensorFault::Status(0x8000_0000), "status 0x80000000"),
        (SensorFault::RepeatSequence, "rdt_sequence went from"),
    ] {
        let vs = server(NetFtServerConfig::default());
        let mut ft = NetFt::open(client_config(&vs)).unwrap();
        ft.set_bias(faac_ur::robot::netft::Bias { wrench: [0.0; 6], spread: 0.0, samples: 0 });
        vs.set_fault(Some(fault));
        let t0 = Instant::now();
        let err = loop {
            if let Err(e) = ft.wrench(&state()) {
                break e;
            }
            assert!(t0.elapsed() < Duration::from_secs(5), "{what}: no error");
            std::thread::sleep(Duration::from_millis(2));
        };
        assert!(err.to_string().contains(what), "{err}");
    }
}

#[test]
fn dropping_the_client_stops_the_stream() {
    let vs = server(NetFtServerConfig::default());
    let ft = NetFt::open(client_config(&vs)).unwrap();
    assert!(vs.streaming());
    drop(ft);
    let t0 = Instant::now();
    while vs.streaming() {
        assert!(t0.elapsed() < Duration::from_secs(5), "still streaming");
        std::thread::sleep(Duration::from_millis(1));
    }
}

#[test]
fn streams_at_about_its_rate() {
    let vs = server(NetFtServerConfig { rate_hz: 1000.0, ..Default::default() });
    let ft = NetFt::open(client_config(&vs)).unwrap();
    let (n0, t0) = (vs.sent(), Instant::now());
    std::thread::sleep(Duration::from_millis(500));
    let rate = (vs.sent() - n0) as f64 / t0.elapsed().as_secs_f64();
    eprintln!("virtual Net F/T: {rate:.0} records/s (nominal 1000)");
    // A loaded shared machine may lag; far below the nominal rate is a bug.
    assert!(rate > 300.0, "{rate} records/s");
    drop(ft);
}
