//! The virtual robot's replies over its sockets to what a real controller refuses (docs/rtde.md
//! §§2, 4, 5): a failed setup gets a reply and the connection goes on, a refused setup reserves
//! nothing, a foreign program does not run, and I/O inputs show in the outputs.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::time::Duration;

use crate::rtde_common::{loopback, SharedLog};
use faac_ur::rtde::codec::{
    input_type, output_type, DataType, FieldType, Framer, ProtocolVersion, RawPackage, Recipe, Reply,
    Request, Value,
};
use faac_ur::rtde::server::{runtime_state, Model, ServerConfig, VirtualRobot};

const TIMEOUT: Duration = Duration::from_secs(5);
const V2: ProtocolVersion = ProtocolVersion::V2;

/// A raw RTDE connection: one package out, the reply back.
struct Raw {
    stream: TcpStream,
    framer: Framer,
}

impl Raw {
    fn connect(vr: &VirtualRobot) -> Self {
        let stream = TcpStream::connect(vr.rtde_addr).unwrap();
        stream.set_read_timeout(Some(TIMEOUT)).unwrap();
        Self { stream, framer: Framer::new() }
    }

    fn next(&mut self) -> Reply {
        let mut buf = [0u8; 4096];
        loop {
            if let Some(raw) = self.framer.next_package().unwrap() {
                return Reply::decode(V2, &raw).unwrap();
            }
            let n = self.stream.read(&mut buf).expect("no reply");
            assert!(n > 0, "the virtual robot closed the connection");
            self.framer.push(&buf[..n]);
        }
    }

    fn raw(&mut self, kind: u8, payload: Vec<u8>) -> Reply {
        self.stream.write_all(&RawPackage { kind, payload }.to_bytes().unwrap()).unwrap();
        self.next()
    }

    fn ask(&mut self, request: &Request) -> Reply {
        self.stream.write_all(&request.encode(V2).unwrap()).unwrap();
        self.next()
    }

    fn outputs(&mut self, frequency: f64, names: &[&str]) -> Reply {
        let names = names.iter().map(|n| (*n).to_owned()).collect();
        self.ask(&Request::SetupOutputs { frequency: Some(frequency), names })
    }

    fn inputs(&mut self, names: &[&str]) -> Reply {
        self.ask(&Request::SetupInputs { names: names.iter().map(|n| (*n).to_owned()).collect() })
    }
}

fn robot(model: Model, lockstep: bool) -> (VirtualRobot, SharedLog) {
    let log = SharedLog::default();
    let mut config = ServerConfig::new(model);
    config.lockstep = lockstep;
    config.log = Box::new(log.clone());
    (VirtualRobot::start(config, loopback()).unwrap(), log)
}

const REFUSED_O: Reply = Reply::SetupOutputs { recipe_id: Some(0), types: Vec::new() };
const REFUSED_I: Reply = Reply::SetupInputs { recipe_id: 0, types: Vec::new() };

#[test]
fn a_refused_input_setup_leaves_its_fields_to_other_clients() {
    let (vr, log) = robot(Model::Ur10e, false);
    let mut a = Raw::connect(&vr);
    for id in 1..=255u8 {
        let reply = a.inputs(&["input_int_register_24"]);
        assert_eq!(
            reply,
            Reply::SetupInputs { recipe_id: id, types: vec![FieldType::Type(DataType::Int32)] }
        );
    }
    assert_eq!(a.inputs(&["input_double_register_30"]), REFUSED_I);
    let mut b = Raw::connect(&vr);
    assert_eq!(
        b.inputs(&["input_double_register_30"]),
        Reply::SetupInputs { recipe_id: 1, types: vec![FieldType::Type(DataType::Double)] }
    );
    assert!(log
        .text()
        .contains("refused an input setup: 'I' setup: this connection already has 255 input recipes"));
}

#[test]
fn an_oversized_or_non_ascii_setup_gets_a_reply_and_the_connection_goes_on() {
    let (vr, log) = robot(Model::Ur10e, false);
    let mut c = Raw::connect(&vr);
    // A 67 kB data package, a 300 kB reply: over 2048 bytes of names, refused.
    assert_eq!(c.outputs(500.0, &["actual_q"; 1400]), REFUSED_O);
    assert_eq!(c.outputs(500.0, &["a"; 30000]), REFUSED_O);
    assert_eq!(c.inputs(&["input_double_register_24"; 1000]), REFUSED_I);
    assert!(log.text().contains("its field names take 12599 bytes, more than the 2048 a controller takes"));
    let mut payload = 500.0f64.to_be_bytes().to_vec();
    payload.extend_from_slice("timestamp,actual_TCP_f\u{f6}rce,".as_bytes());
    assert_eq!(
        c.raw(b'O', payload),
        Reply::SetupOutputs {
            recipe_id: Some(0),
            types: vec![FieldType::Type(DataType::Double), FieldType::NotFound]
        }
    );
    assert_eq!(
        c.raw(b'I', b"input_int_register_\xb2".to_vec()),
        Reply::SetupInputs { recipe_id: 0, types: vec![FieldType::NotFound] }
    );
    // Still the same connection: a good setup, then data.
    let good = c.outputs(500.0, &["timestamp", "actual_TCP_force"]);
    assert!(matches!(good, Reply::SetupOutputs { recipe_id: Some(1), .. }), "{good:?}");
    assert_eq!(c.ask(&Request::Start), Reply::Start { accepted: true });
    assert!(matches!(c.next(), Reply::Data { recipe_id: Some(1), payload } if payload.len() == 8 + 48));
}

#[test]
fn an_output_setup_outside_the_controllers_range_or_naming_nothing_is_refused() {
    for (model, too_fast) in [(Model::Ur10e, 500.5), (Model::Ur10, 126.0)] {
        let (vr, log) = robot(model, false);
        let mut c = Raw::connect(&vr);
        for f in [1e-300, 0.0, -1.0, f64::NAN, too_fast] {
            assert_eq!(c.outputs(f, &["timestamp"]), REFUSED_O, "{f} Hz on {model:?}");
        }
        assert_eq!(c.outputs(model.rate(), &[]), REFUSED_O);
        assert_eq!(c.ask(&Request::Start), Reply::Start { accepted: false });
        let text = log.text();
        assert!(
            text.contains(&format!("output frequency {too_fast} Hz is outside (0, {}] Hz", model.rate())),
            "{text}"
        );
        assert!(text.contains("'O' setup names no field"), "{text}");
        assert!(matches!(
            c.outputs(model.rate(), &["timestamp"]),
            Reply::SetupOutputs { recipe_id: Some(1), .. }
        ));
    }
}

/// ur_rtde's RTDEControlInterface uploads its own `rtde_control` program to the script port.
#[test]
fn a_foreign_program_is_refused_visibly() {
    let (vr, log) = robot(Model::Ur10e, false);
    let mut script = TcpStream::connect(vr.script_addr).unwrap();
    script.write_all(b"def rtde_control():\n  textmsg(\"ur_rtde\")\n  sync()\nend\n").unwrap();
    drop(script);
    let want = "virtual robot: refused program `rtde_control` from the script port: only this project's servo program (`faac_servo`, runtime/ur/script/faac_servo.script) runs on the virtual robot\n";
    let deadline = std::time::Instant::now() + TIMEOUT;
    while !log.text().contains("refused program") && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
    }
    // The connection is logged first (one line each, docs/deploy.md), then the refusal.
    let text = log.text();
    assert!(text.starts_with("virtual robot: script connection from 127.0.0.1:"), "{text}");
    assert_eq!(text.lines().nth(1).map(|l| format!("{l}\n")).as_deref(), Some(want), "{text}");
    assert_eq!(vr.runtime_state(), runtime_state::STOPPED);
    let mut c = Raw::connect(&vr);
    c.outputs(500.0, &["runtime_state", "robot_status_bits"]);
    c.ask(&Request::Start);
    let Reply::Data { payload, .. } = c.next() else { panic!("no data package") };
    // runtime_state STOPPED (1), robot_status_bits: powered on, no program running.
    assert_eq!(payload, [0, 0, 0, 1, 0, 0, 0, 1]);
    let dashboard = TcpStream::connect(vr.dashboard_addr).unwrap();
    dashboard.set_read_timeout(Some(TIMEOUT)).unwrap();
    let mut w = dashboard.try_clone().unwrap();
    let mut r = BufReader::new(dashboard);
    let mut line = String::new();
    r.read_line(&mut line).unwrap();
    w.write_all(b"programState\n").unwrap();
    line.clear();
    r.read_line(&mut line).unwrap();
    assert_eq!(line, "STOPPED rtde_control (refused: the virtual robot runs only faac_servo)\n");
}

/// What ur_rtde's RTDEIOInterface sends for setStandardDigitalOut(7, true) and
/// setSpeedSlider(0.5), read back as its receive interface would.
#[test]
fn io_inputs_show_in_the_outputs() {
    let (vr, log) = robot(Model::Ur10e, true);
    let mut c = Raw::connect(&vr);
    let outputs = ["actual_digital_output_bits", "target_speed_fraction"];
    assert!(matches!(c.outputs(500.0, &outputs), Reply::SetupOutputs { recipe_id: Some(1), .. }));
    let recipes: [&[&str]; 2] = [
        &["input_int_register_23", "standard_digital_output_mask", "standard_digital_output"],
        &["input_int_register_23", "speed_slider_mask", "speed_slider_fraction"],
    ];
    for (id, names) in (1..).zip(recipes) {
        let types = names.iter().map(|n| FieldType::Type(input_type(n).unwrap())).collect();
        assert_eq!(c.inputs(names), Reply::SetupInputs { recipe_id: id, types });
    }
    let out = Recipe {
        id: 1,
        fields: outputs.iter().map(|n| ((*n).to_owned(), output_type(n).unwrap())).collect(),
    };
    let read = |reply: Reply| {
        let Reply::Data { payload, .. } = reply else { panic!("{reply:?}") };
        out.decode(&payload).unwrap()
    };
    assert_eq!(c.ask(&Request::Start), Reply::Start { accepted: true });
    assert_eq!(read(c.next()), [Value::Uint64(0), Value::Double(1.0)]);
    let digital = [0x00, 0x00, 0x00, 0x00, 0x80, 0x80];
    assert_eq!(
        read(c.ask(&Request::Data { recipe_id: 1, payload: digital.to_vec() })),
        [Value::Uint64(0x80), Value::Double(1.0)]
    );
    let mut slider = vec![0, 0, 0, 0, 0, 0, 0, 1];
    slider.extend_from_slice(&0.5f64.to_be_bytes());
    assert_eq!(
        read(c.ask(&Request::Data { recipe_id: 2, payload: slider })),
        [Value::Uint64(0x80), Value::Double(0.5)]
    );
    // external_force_torque would have no effect: refused at setup.
    assert_eq!(
        c.inputs(&["external_force_torque"]),
        Reply::SetupInputs { recipe_id: 0, types: vec![FieldType::NotFound] }
    );
    // Nothing but the connection is logged: every input was applied.
    let text = log.text();
    assert!(text.lines().all(|l| l.starts_with("virtual robot: rtde connection 1 from ")), "{text}");
}
