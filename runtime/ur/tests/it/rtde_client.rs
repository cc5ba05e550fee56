//! The RTDE client against the virtual robot (and against hand-written misbehaving servers):
//! handshake, streaming, setup errors, protocol fallback, motion.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::time::Duration;

use crate::rtde_common::{lockstep, loopback, rtde_robot};
use faac_ur::robot::rtde_robot::{RtdeRobot, RtdeRobotConfig};
use faac_ur::robot::script::ServoParams;
use faac_ur::robot::{run_loop, Robot, RUNTIME_PLAYING};
use faac_ur::rtde::client::{Client, ClientConfig, ClientError};
use faac_ur::rtde::codec::{
    DataType, FieldType, Framer, ProtocolVersion, RawPackage, Recipe, Reply, Request, Value,
};
use faac_ur::rtde::server::{Model, ServerConfig, VirtualRobot};

const TIMEOUT: Duration = Duration::from_secs(5);

#[test]
fn handshake_and_stream_100_packages_at_500_hz() {
    let vr = VirtualRobot::start(ServerConfig::new(Model::Ur10e), loopback()).unwrap();
    let mut c = Client::connect(vr.rtde_addr, ClientConfig::default()).unwrap();
    assert_eq!(c.protocol(), ProtocolVersion::V2);
    assert_eq!(c.controller_version().to_string(), "5.15.0.0");
    assert_eq!(c.max_frequency(), 500.0);
    let recipe = c
        .setup_outputs(None, &["timestamp", "actual_TCP_pose", "actual_TCP_force", "runtime_state"])
        .unwrap();
    assert_eq!(recipe.id, 1);
    assert_eq!(recipe.fields[3].1, DataType::Uint32);
    c.start().unwrap();
    let mut last: Option<f64> = None;
    for _ in 0..100 {
        let v = c.receive(TIMEOUT).unwrap();
        let Value::Double(t) = v[0] else { panic!("timestamp is not a double: {v:?}") };
        if let Some(prev) = last {
            let ticks = (t - prev) * 500.0;
            assert!(
                ticks >= 1.0 - 1e-6 && (ticks - ticks.round()).abs() < 1e-6,
                "timestamp step {} s",
                t - prev
            );
        }
        last = Some(t);
        assert!(matches!(v[1], Value::Vector6d(p) if p[2] > 0.1));
    }
    c.pause().unwrap();
    c.close();
}

/// After the client sleeps through 25 packages, `receive_latest_into` returns the newest one
/// and counts the ones it skipped; `receive_into` would have returned the oldest.
///
/// On a loaded machine the virtual robot's ticker may be late and write fewer than 25 packages
/// in the 50 ms (it catches up tick by tick, one package each), so the count is checked against
/// the timestamps, which it must match exactly, and the sleep is repeated until one backlog of
/// 20 was seen (or 20 tries, of which at least one must have skipped something).
#[test]
fn receive_latest_skips_a_backlog_to_the_newest_package() {
    let vr = VirtualRobot::start(ServerConfig::new(Model::Ur10e), loopback()).unwrap();
    let mut c = Client::connect(vr.rtde_addr, ClientConfig::default()).unwrap();
    c.setup_outputs(None, &["timestamp"]).unwrap();
    c.start().unwrap();
    let mut values = Vec::new();
    let time = |v: &[Value]| match v[0] {
        Value::Double(t) => t,
        ref other => panic!("timestamp is not a double: {other:?}"),
    };
    c.receive_into(TIMEOUT, &mut values).unwrap();
    let mut before = time(&values);
    let mut most = 0;
    for _ in 0..20 {
        std::thread::sleep(Duration::from_millis(50));
        let skipped = c.receive_latest_into(TIMEOUT, &mut values).unwrap();
        let after = time(&values);
        // Every package between the last one taken and the newest was skipped: the timestamp
        // moved by one period per package.
        let ticks = ((after - before) * 500.0).round() as u32;
        assert_eq!(ticks, skipped + 1, "timestamps {before} -> {after}");
        before = after;
        most = most.max(skipped);
        if most >= 20 {
            break;
        }
    }
    assert!(most >= 1, "a client 50 ms behind never skipped a package (most {most})");
    c.pause().unwrap();
    c.close();
}

#[test]
fn ur10_is_cb3_at_125_hz_without_ft_raw_wrench() {
    let vr = VirtualRobot::start(ServerConfig::new(Model::Ur10), loopback()).unwrap();
    let mut c = Client::connect(vr.rtde_addr, ClientConfig::default()).unwrap();
    assert_eq!(c.controller_version().to_string(), "3.15.0.0");
    assert_eq!(c.max_frequency(), 125.0);
    let err = c.setup_outputs(Some(500.0), &["timestamp"]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid output frequency 500 Hz: must be in (0, 125] for controller 3.15.0.0"
    );
    let err = c.setup_outputs(None, &["timestamp", "ft_raw_wrench", "no_such_field"]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "controller does not know output field(s) [\"ft_raw_wrench\", \"no_such_field\"]"
    );
    c.setup_outputs(Some(62.5), &["timestamp"]).unwrap();
    c.start().unwrap();
    let Value::Double(a) = c.receive(TIMEOUT).unwrap()[0] else { panic!("not a double") };
    let Value::Double(b) = c.receive(TIMEOUT).unwrap()[0] else { panic!("not a double") };
    // 62.5 Hz on a 125 Hz controller: every second tick.
    assert!(((b - a) * 125.0 - 2.0).abs() < 1e-6 || (b - a) * 125.0 > 2.0, "step {}", b - a);
}

#[test]
fn inputs_get_sequential_ids_and_in_use_names_the_field() {
    let vr = VirtualRobot::start(ServerConfig::new(Model::Ur10e), loopback()).unwrap();
    let mut a = Client::connect(vr.rtde_addr, ClientConfig::default()).unwrap();
    assert_eq!(a.setup_inputs(&["input_int_register_24"]).unwrap().id, 1);
    assert_eq!(a.setup_inputs(&["input_double_register_24", "input_double_register_25"]).unwrap().id, 2);
    let mut b = Client::connect(vr.rtde_addr, ClientConfig::default()).unwrap();
    let err = b.setup_inputs(&["input_int_register_30", "input_double_register_25"]).unwrap_err();
    assert!(
        matches!(&err, ClientError::InUse { fields } if fields == &["input_double_register_25"]),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "input field(s) [\"input_double_register_25\"] are in use by another rtde client or a fieldbus"
    );
    let err = b.setup_inputs(&["input_int_register_48"]).unwrap_err();
    assert_eq!(err.to_string(), "controller does not know input field(s) [\"input_int_register_48\"]");
    // Once `a` is gone its inputs are free again.
    a.close();
    let mut freed = false;
    for _ in 0..200 {
        match b.setup_inputs(&["input_double_register_25"]) {
            Ok(r) => {
                assert_eq!(r.id, 1);
                freed = true;
                break;
            }
            Err(ClientError::InUse { .. }) => std::thread::yield_now(),
            Err(e) => panic!("{e}"),
        }
    }
    assert!(freed, "inputs of a closed connection were never released");
}

/// Raw packages, as ur_rtde sends them: trailing commas, 'v' twice, nothing before 'S'.
#[test]
fn server_speaks_what_ur_rtde_expects() {
    let vr = VirtualRobot::start(ServerConfig::new(Model::Ur10e), loopback()).unwrap();
    let mut s = TcpStream::connect(vr.rtde_addr).unwrap();
    s.set_read_timeout(Some(TIMEOUT)).unwrap();
    let mut framer = Framer::new();
    let mut next = |s: &mut TcpStream| -> RawPackage {
        let mut buf = [0u8; 1024];
        loop {
            if let Some(p) = framer.next_package().unwrap() {
                return p;
            }
            let n = s.read(&mut buf).unwrap();
            assert!(n > 0, "server closed the connection");
            framer.push(&buf[..n]);
        }
    };
    let v2 = ProtocolVersion::V2;
    s.write_all(&[0x00, 0x05, 0x56, 0x00, 0x02]).unwrap();
    assert_eq!(next(&mut s), RawPackage { kind: b'V', payload: vec![1] });
    for _ in 0..2 {
        s.write_all(&[0x00, 0x03, 0x76]).unwrap();
        let p = next(&mut s);
        assert_eq!(p.kind, b'v');
        assert_eq!(p.payload, [0, 0, 0, 5, 0, 0, 0, 15, 0, 0, 0, 0, 0, 0, 0, 0]);
    }
    let mut o = 500.0f64.to_be_bytes().to_vec();
    o.extend_from_slice(b"timestamp,actual_TCP_pose,actual_TCP_force,");
    s.write_all(&RawPackage { kind: b'O', payload: o }.to_bytes().unwrap()).unwrap();
    let reply = Reply::decode(v2, &next(&mut s)).unwrap();
    let vec6 = FieldType::Type(DataType::Vector6d);
    assert_eq!(
        reply,
        Reply::SetupOutputs {
            recipe_id: Some(1),
            types: vec![FieldType::Type(DataType::Double), vec6, vec6]
        }
    );
    let bad =
        Request::SetupOutputs { frequency: Some(500.0), names: vec!["timestamp".into(), "bogus".into()] };
    s.write_all(&bad.encode(v2).unwrap()).unwrap();
    assert_eq!(
        Reply::decode(v2, &next(&mut s)).unwrap(),
        Reply::SetupOutputs {
            recipe_id: Some(0),
            types: vec![FieldType::Type(DataType::Double), FieldType::NotFound]
        }
    );
    s.write_all(&RawPackage { kind: b'I', payload: b"input_int_register_24,".to_vec() }.to_bytes().unwrap())
        .unwrap();
    assert_eq!(
        Reply::decode(v2, &next(&mut s)).unwrap(),
        Reply::SetupInputs { recipe_id: 1, types: vec![FieldType::Type(DataType::Int32)] }
    );
    s.write_all(&Request::Start.encode(v2).unwrap()).unwrap();
    assert_eq!(next(&mut s), RawPackage { kind: b'S', payload: vec![1] });
    let data = next(&mut s);
    assert_eq!(data.kind, b'U');
    assert_eq!(data.payload.len(), 1 + 8 + 48 + 48);
    assert_eq!(data.payload[0], 1);
    let recipe = Recipe {
        id: 1,
        fields: vec![
            ("timestamp".into(), DataType::Double),
            ("actual_TCP_pose".into(), DataType::Vector6d),
            ("actual_TCP_force".into(), DataType::Vector6d),
        ],
    };
    assert!(recipe.decode(&data.payload[1..]).is_ok());
}

#[test]
fn client_falls_back_to_protocol_1() {
    let mut config = ServerConfig::new(Model::Ur10e);
    config.max_protocol = 1;
    let vr = VirtualRobot::start(config, loopback()).unwrap();
    let mut c = Client::connect(vr.rtde_addr, ClientConfig::default()).unwrap();
    assert_eq!(c.protocol(), ProtocolVersion::V1);
    assert_eq!(c.setup_outputs(None, &["timestamp", "robot_mode"]).unwrap().id, 0);
    c.start().unwrap();
    let v = c.receive(TIMEOUT).unwrap();
    assert!(matches!(v.as_slice(), [Value::Double(_), Value::Int32(7)]), "{v:?}");
    let only_v2 = ClientConfig { protocols: vec![ProtocolVersion::V2], ..ClientConfig::default() };
    let err = Client::connect(vr.rtde_addr, only_v2).unwrap_err();
    assert_eq!(err.to_string(), "controller refused rtde protocol versions [2]");
}

/// A server that answers 'V' with the wrong package, and one that says nothing.
#[test]
fn unexpected_package_and_silence_are_clear_errors() {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let server = std::thread::spawn(move || {
        let (mut a, _) = listener.accept().unwrap();
        let mut buf = [0u8; 5];
        a.read_exact(&mut buf).unwrap();
        a.write_all(&[0x00, 0x04, 0x53, 0x01]).unwrap();
        let (mut b, _) = listener.accept().unwrap();
        b.read_exact(&mut buf).unwrap();
        // Hold the connection open without replying until the client gives up.
        let mut rest = Vec::new();
        let _ = b.read_to_end(&mut rest);
    });
    let err = Client::connect(addr, ClientConfig::default()).unwrap_err();
    assert_eq!(err.to_string(), "unexpected package 'S' while waiting for 'V' reply");
    let quick = ClientConfig { reply_timeout: Duration::from_millis(100), ..ClientConfig::default() };
    let err = Client::connect(addr, quick).unwrap_err();
    assert_eq!(err.to_string(), "timed out after 100ms waiting for 'V' reply");
    server.join().unwrap();
}

#[test]
fn dashboard_answers_like_polyscope() {
    let vr = VirtualRobot::start(ServerConfig::new(Model::Ur10e), loopback()).unwrap();
    let s = TcpStream::connect(vr.dashboard_addr).unwrap();
    s.set_read_timeout(Some(TIMEOUT)).unwrap();
    let mut w = s.try_clone().unwrap();
    let mut r = BufReader::new(s);
    let mut line = String::new();
    let mut ask = |q: &str| -> String {
        if !q.is_empty() {
            w.write_all(format!("{q}\n").as_bytes()).unwrap();
        }
        line.clear();
        r.read_line(&mut line).unwrap();
        line.trim_end().to_owned()
    };
    assert_eq!(ask(""), "Connected: Universal Robots Dashboard Server");
    assert!(ask("PolyscopeVersion").starts_with("URSoftware 5.15.0.0"));
    assert!(ask("get serial number").bytes().all(|b| b.is_ascii_digit()));
    assert_eq!(ask("is in remote control"), "true");
    assert_eq!(ask("robotmode"), "Robotmode: RUNNING");
    assert_eq!(ask("programState"), "STOPPED <unnamed>");
    assert_eq!(ask("power on"), "Powering on");
    assert_eq!(ask("brake release"), "Brake releasing");
    assert_eq!(ask("stop"), "Stopped");
    assert_eq!(ask("fly"), "could not understand: 'fly'");
}

/// The servo program is uploaded, runs, follows targets, and stops on command.
#[test]
fn robot_uploads_program_and_follows_targets() {
    let vr = lockstep(Model::Ur10e, Vec::new(), 0.0);
    let mut robot = rtde_robot(&vr);
    assert_eq!(vr.runtime_state(), RUNTIME_PLAYING);
    let program = vr.program().unwrap();
    assert_eq!(
        (program.name.as_str(), program.target_reg, program.heartbeat_reg),
        ("faac_servo", 24, Some(25))
    );
    assert!(vr.program_text().unwrap().contains("servoj(get_inverse_kin("));
    let start = robot.read_state().unwrap();
    robot.send_hold().unwrap();
    // Move 5 cm along x at 0.5 mm per cycle, then hold.
    let mut cycle = 0;
    let report = run_loop(&mut robot, 400, |s| {
        cycle += 1;
        let mut target = start.tcp_pose;
        target[0] += (f64::from(cycle) * 0.0005).min(0.05);
        assert!(s.tcp_pose[0] <= target[0] + 1e-9, "overshoot");
        Some(target)
    })
    .unwrap();
    let end = report.last_state.unwrap();
    assert!(
        (end.tcp_pose[0] - start.tcp_pose[0] - 0.05).abs() < 1e-4,
        "x moved {}",
        end.tcp_pose[0] - start.tcp_pose[0]
    );
    assert!(end.tcp_speed[0].abs() < 0.01);
    // run_loop stopped the program.
    assert_eq!(vr.runtime_state(), 1);
}

/// In real time, the program's watchdog stops it once the heartbeat stops (10 Hz → 100 ms, the
/// slowest watchdog the program accepts, so that a descheduled test thread is unlikely to trip
/// it during connect).
#[test]
fn watchdog_stops_the_program_when_the_heartbeat_stops() {
    let vr = VirtualRobot::start(ServerConfig::new(Model::Ur10e), loopback()).unwrap();
    let mut config = RtdeRobotConfig::new(vr.rtde_addr, Some(vr.script_addr));
    config.stale_after = Some(crate::rtde_common::TEST_STALE_AFTER);
    config.servo = Some(ServoParams { watchdog_hz: 10.0, ..ServoParams::for_period(0.002) });
    let mut robot = RtdeRobot::connect(config).unwrap();
    assert!(vr.program_text().unwrap().contains("\"input_int_register_25\", 10, \"stop\")"));
    let s = robot.read_state().unwrap();
    robot.send_hold().unwrap();
    let t0 = s.timestamp;
    let mut stopped_at = None;
    for _ in 0..2000 {
        let s = robot.read_state().unwrap();
        if s.runtime_state != RUNTIME_PLAYING {
            stopped_at = Some(s.timestamp);
            break;
        }
    }
    let t1 = stopped_at.expect("the watchdog never stopped the program");
    assert!(t1 - t0 >= 0.1, "stopped {} s after the last heartbeat", t1 - t0);
    assert_eq!(vr.runtime_state(), 1);
}

/// ur_rtde's default receive recipe (docs/rtde.md §3): 58 names on 5.15, 57 on 3.15 (no
/// `ft_raw_wrench`), all with the UR types.
#[test]
fn ur_rtde_default_recipe_is_served_for_both_models() {
    let mut names: Vec<String> = "timestamp target_q target_qd target_qdd target_current target_moment actual_q actual_qd \
         actual_current joint_control_output actual_TCP_pose actual_TCP_speed actual_TCP_force target_TCP_pose \
         target_TCP_speed actual_digital_input_bits joint_temperatures actual_execution_time robot_mode joint_mode \
         safety_mode actual_tool_accelerometer speed_scaling target_speed_fraction actual_momentum actual_main_voltage \
         actual_robot_voltage actual_robot_current actual_joint_voltage actual_digital_output_bits runtime_state \
         standard_analog_input0 standard_analog_input1 standard_analog_output0 standard_analog_output1 \
         robot_status_bits safety_status_bits payload payload_cog payload_inertia output_int_register_2"
        .split_whitespace()
        .map(str::to_owned)
        .collect();
    for i in 12..20 {
        names.push(format!("output_int_register_{i}"));
        names.push(format!("output_double_register_{i}"));
    }
    for (model, extra, count) in [(Model::Ur10e, Some("ft_raw_wrench"), 58), (Model::Ur10, None, 57)] {
        let vr = VirtualRobot::start(ServerConfig::new(model), loopback()).unwrap();
        let mut c = Client::connect(vr.rtde_addr, ClientConfig::default()).unwrap();
        let mut all: Vec<&str> = names.iter().map(String::as_str).collect();
        all.extend(extra);
        assert_eq!(all.len(), count);
        let recipe = c.setup_outputs(None, &all).unwrap().clone();
        let ty = |n: &str| recipe.fields[recipe.index_of(n).unwrap()].1;
        assert_eq!(ty("payload_cog"), DataType::Vector3d);
        assert_eq!(ty("joint_mode"), DataType::Vector6Int32);
        assert_eq!(ty("actual_digital_input_bits"), DataType::Uint64);
        c.start().unwrap();
        let values = c.receive(TIMEOUT).unwrap();
        assert_eq!(values.len(), count);
    }
}

/// Garbage on one connection closes that connection only; the server keeps serving.
#[test]
fn server_survives_garbage_and_pause_restart() {
    let vr = VirtualRobot::start(ServerConfig::new(Model::Ur10e), loopback()).unwrap();
    let garbage: [&[u8]; 5] = [
        &[0x00, 0x01, 0x56],
        &[0x00, 0x03, 0x7a],
        &[0x00, 0x06, 0x56, 0x00, 0x02, 0x00],
        &[0xff, 0xff, 0x55, 0x01],
        &[0x00, 0x04, 0x4d, 0x09],
    ];
    for bytes in garbage {
        let mut s = TcpStream::connect(vr.rtde_addr).unwrap();
        s.set_read_timeout(Some(TIMEOUT)).unwrap();
        s.write_all(bytes).unwrap();
        // Either closed or silent: never a reply to garbage.
        let _ = s.shutdown(std::net::Shutdown::Write);
        let mut rest = Vec::new();
        let _ = s.read_to_end(&mut rest);
        assert!(rest.is_empty(), "reply to garbage {bytes:02x?}: {rest:02x?}");
    }
    let mut c = Client::connect(vr.rtde_addr, ClientConfig::default()).unwrap();
    c.setup_outputs(Some(250.0), &["timestamp"]).unwrap();
    c.start().unwrap();
    c.receive(TIMEOUT).unwrap();
    c.pause().unwrap();
    c.start().unwrap();
    let v = c.receive(TIMEOUT).unwrap();
    assert!(matches!(v[0], Value::Double(t) if t >= 0.0));
    c.close();
}

/// `faac virtual-robot --model` serves every model with its controller generation: the
/// version over RTDE and on the dashboard, the control rate, `ft_raw_wrench` on e-Series only.
#[test]
fn every_model_is_served_at_its_generation_and_rate() {
    for model in Model::ALL {
        let spec = model.spec();
        let vr = VirtualRobot::start(ServerConfig::new(model), loopback()).unwrap();
        let mut c = Client::connect(vr.rtde_addr, ClientConfig::default()).unwrap();
        let major = if spec.e_series { 5 } else { 3 };
        assert_eq!(c.controller_version().to_string(), format!("{major}.15.0.0"), "{model:?}");
        assert_eq!(c.max_frequency(), if spec.e_series { 500.0 } else { 125.0 }, "{model:?}");
        assert_eq!(
            c.setup_outputs(None, &["timestamp", "ft_raw_wrench"]).is_ok(),
            spec.e_series,
            "{model:?}"
        );
        c.close();
        let d = faac_ur::robot::dashboard::query(vr.dashboard_addr).unwrap();
        assert_eq!(d.major(), Some(major), "{model:?}: {d:?}");
        assert_eq!(d.remote_control.is_some(), spec.e_series, "{model:?}");
    }
}
