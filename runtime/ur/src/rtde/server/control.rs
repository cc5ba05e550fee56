//! The virtual robot without its sockets: the world and the RTDE sessions on it. Requests in,
//! replies and state changes out; a tick in, the data packages due and the connections to
//! close out. No sockets, threads or locks: the socket layer ([`super`]) holds this behind one
//! lock and only moves bytes.

use std::collections::HashMap;

use super::dashboard;
use super::session::{Outbound, Session};
use super::world::World;
use super::ServerConfig;
use crate::rtde::codec::{RawPackage, Request};

/// What answering one request asks of the socket layer.
#[derive(Debug, Default)]
pub(super) struct Answer {
    /// Replies to write to the requesting connection, in order (lockstep mode: the data
    /// package after an input package or 'S').
    pub(super) replies: Vec<Outbound>,
    /// The world's cycle fired a drop: close every RTDE connection first.
    pub(super) drop_connections: bool,
    /// A line for the virtual robot's log (stderr): why a setup was refused or an input not
    /// applied. The protocol has no room for it (one reply per request, none to an input
    /// package).
    pub(super) log: Option<String>,
}

/// What one controller tick (real-time mode) asks of the socket layer.
#[derive(Debug)]
pub(super) struct Tick {
    /// The data package of every connection due at this tick, by connection id.
    pub(super) packages: Vec<(u64, Outbound)>,
    /// A drop fired at this tick: close every RTDE connection first.
    pub(super) drop_connections: bool,
}

/// The world and the RTDE sessions open on it.
pub(super) struct UrControl {
    /// The robot.
    pub(super) world: World,
    sessions: Vec<Session>,
    /// Which connection holds each input field.
    owners: HashMap<String, u64>,
    /// One output package per input package, no ticker.
    pub(super) lockstep: bool,
    max_protocol: u16,
}

impl UrControl {
    /// The controller of `config`, with no connection yet.
    pub(super) fn new(config: ServerConfig) -> Self {
        Self {
            world: World::new(config.model, &config.faults, config.plant),
            sessions: Vec::new(),
            owners: HashMap::new(),
            lockstep: config.lockstep,
            max_protocol: config.max_protocol,
        }
    }

    /// A new RTDE connection `id`.
    pub(super) fn open(&mut self, id: u64) {
        self.sessions.push(Session::new(id));
    }

    /// Connection `id` ended: its session goes, its input fields are free again.
    pub(super) fn close(&mut self, id: u64) {
        self.sessions.retain(|s| s.id != id);
        self.owners.retain(|_, owner| *owner != id);
    }

    /// Connection `id` does not take its packages any more: it gets none from now on.
    pub(super) fn cut_off(&mut self, id: u64) {
        if let Some(s) = self.sessions.iter_mut().find(|s| s.id == id) {
            s.cut_off();
        }
    }

    /// A package received on connection `id`, decoded in the connection's protocol version;
    /// `None` when it does not decode (or the connection is unknown): the connection closes.
    pub(super) fn receive(&mut self, id: u64, raw: &RawPackage) -> Option<Answer> {
        let protocol = self.sessions.iter().find(|s| s.id == id)?.protocol;
        let request = Request::decode(protocol, raw).ok()?;
        Some(self.request(id, request))
    }

    /// Answers one request of connection `id`: exactly one reply of the request's type, none to
    /// an input package or a text message, and in lockstep mode the data package after an
    /// input package or an accepted 'S' (docs/rtde.md §3).
    pub(super) fn request(&mut self, id: u64, request: Request) -> Answer {
        let mut answer = Answer::default();
        let Some(session) = self.sessions.iter_mut().find(|s| s.id == id) else { return answer };
        let world = &mut self.world;
        let reply = match request {
            Request::RequestProtocolVersion { version } => {
                session.request_protocol(version, self.max_protocol)
            }
            Request::GetUrcontrolVersion => session.controller_version(world.model),
            Request::SetupOutputs { frequency, names } => {
                let (reply, refusal) = session.setup_outputs(world.model, frequency, &names);
                answer.log = refusal.map(|r| format!("refused an output setup: {r}"));
                reply
            }
            Request::SetupInputs { names } => {
                let (reply, refusal) = session.setup_inputs(&mut self.owners, &names);
                answer.log = refusal.map(|r| format!("refused an input setup: {r}"));
                reply
            }
            Request::Start => {
                let reply = session.start();
                answer.replies.push(reply);
                if self.lockstep && session.started {
                    answer.replies.extend(session.data_package(world));
                }
                return answer;
            }
            Request::Pause => session.pause(),
            Request::Data { recipe_id, payload } => {
                answer.log = session.note(session.apply_inputs(world, recipe_id, &payload));
                if self.lockstep && session.started {
                    answer.drop_connections = world.advance();
                    answer.replies.extend(session.data_package(world));
                }
                return answer;
            }
            Request::Text(_) => return answer,
        };
        answer.replies.push(reply);
        answer
    }

    /// One controller cycle (real-time mode): the world advances, then every connection due
    /// at the new tick gets its data package.
    pub(super) fn tick(&mut self) -> Tick {
        let drop_connections = self.world.advance();
        let tick = self.world.tick;
        let packages = self
            .sessions
            .iter()
            .filter(|s| s.due(tick))
            .filter_map(|s| Some((s.id, s.data_package(&self.world)?)))
            .collect();
        Tick { packages, drop_connections }
    }

    /// A complete upload on the script port; the answer is a line for the log when the program
    /// was refused.
    pub(super) fn upload(&mut self, text: String) -> Option<String> {
        self.world.upload(text)
    }

    /// The dashboard's answer line to `command`.
    pub(super) fn dashboard(&mut self, command: &str) -> String {
        dashboard::answer(&mut self.world, command)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rtde::codec::{DataType, FieldType, ProtocolVersion, Recipe, Reply, Value};
    use crate::rtde::modes::runtime_state;
    use crate::rtde::server::{Fault, FaultKind, Model};

    fn control(model: Model, lockstep: bool, faults: Vec<Fault>) -> UrControl {
        let mut config = ServerConfig::new(model);
        config.lockstep = lockstep;
        config.faults = faults;
        UrControl::new(config)
    }

    fn names(names: &[&str]) -> Vec<String> {
        names.iter().map(|n| (*n).to_owned()).collect()
    }

    /// The replies of an answer, all in protocol version 2.
    fn replies(answer: Answer) -> Vec<Reply> {
        assert!(!answer.drop_connections);
        answer
            .replies
            .into_iter()
            .map(|o| {
                assert_eq!(o.protocol, ProtocolVersion::V2);
                o.reply
            })
            .collect()
    }

    fn subscribe(c: &mut UrControl, id: u64, frequency: f64, fields: &[&str]) -> Vec<Reply> {
        replies(c.request(id, Request::SetupOutputs { frequency: Some(frequency), names: names(fields) }))
    }

    fn timestamp(reply: &Reply) -> f64 {
        let Reply::Data { recipe_id: Some(1), payload } = reply else {
            panic!("not a data package: {reply:?}")
        };
        let recipe = Recipe { id: 1, fields: vec![("timestamp".into(), DataType::Double)] };
        match recipe.decode(payload).unwrap()[..] {
            [Value::Double(t)] => t,
            ref v => panic!("{v:?}"),
        }
    }

    #[test]
    fn a_setup_request_gets_its_reply() {
        let mut c = control(Model::Ur10e, false, Vec::new());
        c.open(1);
        let version = replies(c.request(1, Request::RequestProtocolVersion { version: 2 }));
        assert_eq!(version, [Reply::ProtocolVersion { accepted: true }]);
        let v = replies(c.request(1, Request::GetUrcontrolVersion));
        assert_eq!(v, [Reply::UrcontrolVersion(Model::Ur10e.version())]);
        assert_eq!(
            subscribe(&mut c, 1, 500.0, &["timestamp", "actual_TCP_pose"]),
            [Reply::SetupOutputs {
                recipe_id: Some(1),
                types: vec![FieldType::Type(DataType::Double), FieldType::Type(DataType::Vector6d)]
            }]
        );
        // Real-time mode: the 'S' reply alone; packages come with the ticks.
        assert_eq!(replies(c.request(1, Request::Start)), [Reply::Start { accepted: true }]);
        assert_eq!(replies(c.request(1, Request::Pause)), [Reply::Pause { accepted: true }]);
    }

    #[test]
    fn an_unknown_name_is_not_found_with_recipe_id_0() {
        let mut c = control(Model::Ur10, false, Vec::new());
        c.open(1);
        // The CB3 UR10 has no ft_raw_wrench.
        assert_eq!(
            subscribe(&mut c, 1, 125.0, &["timestamp", "no_such_field", "ft_raw_wrench"]),
            [Reply::SetupOutputs {
                recipe_id: Some(0),
                types: vec![FieldType::Type(DataType::Double), FieldType::NotFound, FieldType::NotFound]
            }]
        );
        let inputs = c.request(1, Request::SetupInputs { names: names(&["input_int_register_24", "nope"]) });
        assert_eq!(
            replies(inputs),
            [Reply::SetupInputs {
                recipe_id: 0,
                types: vec![FieldType::Type(DataType::Int32), FieldType::NotFound]
            }]
        );
        // Nothing subscribed: 'S' is refused.
        assert_eq!(replies(c.request(1, Request::Start)), [Reply::Start { accepted: false }]);
    }

    #[test]
    fn an_input_owned_by_another_session_is_in_use() {
        let mut c = control(Model::Ur10e, false, Vec::new());
        c.open(1);
        c.open(2);
        let setup = |c: &mut UrControl, id, name: &str| {
            replies(c.request(id, Request::SetupInputs { names: names(&[name]) }))
        };
        let int = FieldType::Type(DataType::Int32);
        assert_eq!(
            setup(&mut c, 1, "input_int_register_24"),
            [Reply::SetupInputs { recipe_id: 1, types: vec![int] }]
        );
        // Input recipe ids are sequential per connection.
        assert_eq!(
            setup(&mut c, 1, "input_double_register_24"),
            [Reply::SetupInputs { recipe_id: 2, types: vec![FieldType::Type(DataType::Double)] }]
        );
        assert_eq!(
            setup(&mut c, 2, "input_int_register_24"),
            [Reply::SetupInputs { recipe_id: 0, types: vec![FieldType::InUse] }]
        );
        // Closing the owner frees its fields.
        c.close(1);
        assert_eq!(
            setup(&mut c, 2, "input_int_register_24"),
            [Reply::SetupInputs { recipe_id: 1, types: vec![int] }]
        );
    }

    #[test]
    fn a_data_package_is_due_every_rate_over_frequency_ticks() {
        let mut c = control(Model::Ur10e, false, Vec::new());
        c.open(1);
        c.open(2);
        subscribe(&mut c, 1, 125.0, &["timestamp"]);
        subscribe(&mut c, 2, 500.0, &["timestamp"]);
        c.request(1, Request::Start);
        let mut due = Vec::new();
        for _ in 0..12 {
            let tick = c.tick();
            assert!(!tick.drop_connections);
            for (id, package) in tick.packages {
                due.push((c.world.tick, id, timestamp(&package.reply)));
            }
        }
        // 500 Hz / 125 Hz: every fourth tick; connection 2 never started.
        assert_eq!(due, [(4, 1, 0.008), (8, 1, 0.016), (12, 1, 0.024)]);
        c.cut_off(1);
        assert!((0..8).all(|_| c.tick().packages.is_empty()));
    }

    #[test]
    fn lockstep_answers_each_input_package_with_one_data_package() {
        let mut c = control(Model::Ur10e, true, Vec::new());
        c.open(1);
        subscribe(&mut c, 1, 500.0, &["timestamp"]);
        c.request(1, Request::SetupInputs { names: names(&["input_int_register_25"]) });
        let start = replies(c.request(1, Request::Start));
        assert_eq!(start[0], Reply::Start { accepted: true });
        assert_eq!((start.len(), timestamp(&start[1])), (2, 0.0));
        let inputs = Recipe { id: 1, fields: vec![("input_int_register_25".into(), DataType::Int32)] };
        let payload = inputs.encode(&[Value::Int32(7)]).unwrap();
        let data = replies(c.request(1, Request::Data { recipe_id: 1, payload }));
        assert_eq!((data.len(), timestamp(&data[0])), (1, 0.002));
    }

    #[test]
    fn a_drop_fault_closes_every_connection() {
        let mut c = control(Model::Ur10e, false, vec![Fault { kind: FaultKind::Drop, at: 0.004 }]);
        assert!(!c.tick().drop_connections);
        assert!(c.tick().drop_connections);
        assert!(!c.tick().drop_connections);
        assert_eq!(c.world.fault_fired_at(FaultKind::Drop), Some(0.004));
    }

    #[test]
    fn a_dashboard_command_gets_its_answer() {
        let mut c = control(Model::Ur10e, false, Vec::new());
        assert_eq!(c.dashboard("PolyscopeVersion"), "URSoftware 5.15.0.0 (faac virtual robot)");
        assert_eq!(c.dashboard("robotmode"), "Robotmode: RUNNING");
        assert_eq!(c.dashboard("power on"), "Powering on");
        assert_eq!(c.dashboard("robotmode"), "Robotmode: IDLE");
        assert_eq!(c.dashboard("programState"), "STOPPED <unnamed>");
        assert_eq!(c.upload(SERVO.into()), None);
        assert_eq!(c.dashboard("programState"), "PLAYING faac_servo");
        assert_eq!(c.dashboard("stop"), "Stopped");
        assert_eq!(c.dashboard("programState"), "STOPPED faac_servo");
        assert_eq!(c.dashboard("dance"), "could not understand: 'dance'");
    }

    /// A minimal program with the servo program's name.
    const SERVO: &str = "def faac_servo():\n  sync()\nend\n";

    /// One reply and the log line of a request.
    fn reply_and_log(c: &mut UrControl, id: u64, request: Request) -> (Reply, Option<String>) {
        let answer = c.request(id, request);
        let log = answer.log.clone();
        let [reply] = &replies(answer)[..] else { panic!("not one reply") };
        (reply.clone(), log)
    }

    fn inputs(c: &mut UrControl, id: u64, fields: &[&str]) -> (Reply, Option<String>) {
        reply_and_log(c, id, Request::SetupInputs { names: names(fields) })
    }

    fn outputs(c: &mut UrControl, id: u64, frequency: f64, fields: &[&str]) -> (Reply, Option<String>) {
        reply_and_log(c, id, Request::SetupOutputs { frequency: Some(frequency), names: names(fields) })
    }

    const REFUSED_O: Reply = Reply::SetupOutputs { recipe_id: Some(0), types: Vec::new() };
    const REFUSED_I: Reply = Reply::SetupInputs { recipe_id: 0, types: Vec::new() };

    #[test]
    fn a_refused_input_setup_reserves_nothing() {
        let mut c = control(Model::Ur10e, false, Vec::new());
        c.open(1);
        c.open(2);
        for i in 1..=255u8 {
            let (reply, _) = inputs(&mut c, 1, &["input_int_register_24"]);
            assert_eq!(
                reply,
                Reply::SetupInputs { recipe_id: i, types: vec![FieldType::Type(DataType::Int32)] }
            );
        }
        // The 256th recipe has no id left: refused, and its field stays free.
        let (reply, log) = inputs(&mut c, 1, &["input_double_register_30"]);
        assert_eq!(reply, REFUSED_I);
        assert_eq!(
            log.as_deref(),
            Some("refused an input setup: 'I' setup: this connection already has 255 input recipes, the most a one-byte recipe id can number")
        );
        let (reply, _) = inputs(&mut c, 2, &["input_double_register_30"]);
        assert_eq!(
            reply,
            Reply::SetupInputs { recipe_id: 1, types: vec![FieldType::Type(DataType::Double)] }
        );
        // A recipe refused for one field reserves none of the others either.
        let (reply, log) = inputs(&mut c, 2, &["input_int_register_30", "input_int_register_24"]);
        assert_eq!(log, None);
        assert_eq!(
            reply,
            Reply::SetupInputs {
                recipe_id: 0,
                types: vec![FieldType::Type(DataType::Int32), FieldType::InUse]
            }
        );
        c.open(3);
        let (reply, _) = inputs(&mut c, 3, &["input_int_register_30"]);
        assert_eq!(reply, Reply::SetupInputs { recipe_id: 1, types: vec![FieldType::Type(DataType::Int32)] });
    }

    #[test]
    fn a_setup_over_the_name_limit_gets_a_refusal_and_the_connection_goes_on() {
        let mut c = control(Model::Ur10e, false, Vec::new());
        c.open(1);
        // 1400 actual_q would make a 67 kB data package; 30000 one-letter names a 300 kB reply.
        let big = vec!["actual_q"; 1400];
        let (reply, log) = outputs(&mut c, 1, 500.0, &big);
        assert_eq!(reply, REFUSED_O);
        assert_eq!(
            log.as_deref(),
            Some("refused an output setup: 'O' setup: its field names take 12599 bytes, more than the 2048 a controller takes")
        );
        let many = vec!["a"; 30000];
        assert_eq!(outputs(&mut c, 1, 500.0, &many).0, REFUSED_O);
        assert_eq!(inputs(&mut c, 1, &many).0, REFUSED_I);
        // At the limit, the largest data package and the largest reply fit their size field.
        let widest = vec!["actual_q"; 227];
        assert_eq!(widest.join(",").len(), 2042);
        assert!(matches!(
            outputs(&mut c, 1, 500.0, &widest).0,
            Reply::SetupOutputs { recipe_id: Some(1), .. }
        ));
        let package = c.sessions[0].data_package(&c.world).unwrap();
        assert!(package.reply.encode(ProtocolVersion::V2).is_ok_and(|b| b.len() == 3 + 1 + 227 * 48));
        let longest = vec!["a"; 1024];
        let (reply, log) = outputs(&mut c, 1, 500.0, &longest);
        assert_eq!(
            (reply.encode(ProtocolVersion::V2).map(|b| b.len()), log),
            (Ok(3 + 1 + 1024 * 10 - 1), None)
        );
        // The connection goes on, its last accepted recipe in force.
        assert_eq!(replies(c.request(1, Request::Start)), [Reply::Start { accepted: true }]);
    }

    #[test]
    fn a_non_ascii_name_is_not_found() {
        let mut c = control(Model::Ur10e, false, Vec::new());
        c.open(1);
        let mut payload = 500.0f64.to_be_bytes().to_vec();
        payload.extend_from_slice("timestamp,actual_\u{3c4},".as_bytes());
        let answer = c.receive(1, &RawPackage { kind: b'O', payload }).expect("the connection stays open");
        assert_eq!(
            replies(answer),
            [Reply::SetupOutputs {
                recipe_id: Some(0),
                types: vec![FieldType::Type(DataType::Double), FieldType::NotFound]
            }]
        );
        let answer = c.receive(1, &RawPackage { kind: b'I', payload: b"\xff".to_vec() }).unwrap();
        assert_eq!(replies(answer), [Reply::SetupInputs { recipe_id: 0, types: vec![FieldType::NotFound] }]);
    }

    #[test]
    fn an_output_frequency_outside_the_controllers_range_is_refused() {
        for (model, good, bad) in [
            (Model::Ur10e, [500.0, 125.0, 0.5], [0.0, -1.0, f64::NAN, f64::INFINITY, 500.5]),
            (Model::Ur10, [125.0, 62.5, 1e-9], [0.0, -125.0, f64::NAN, 125.01, 500.0]),
        ] {
            let mut c = control(model, false, Vec::new());
            c.open(1);
            for f in bad {
                let (reply, log) = outputs(&mut c, 1, f, &["timestamp"]);
                assert_eq!(reply, REFUSED_O, "{f} Hz on {model:?}");
                let max = model.rate();
                assert_eq!(
                    log,
                    Some(format!("refused an output setup: 'O' setup: output frequency {f} Hz is outside (0, {max}] Hz, the range of this controller"))
                );
            }
            // A period too long to count in controller cycles.
            let (reply, log) = outputs(&mut c, 1, 1e-300, &["timestamp"]);
            assert_eq!(reply, REFUSED_O);
            let cycles = model.rate() / 1e-300;
            assert_eq!(
                log,
                Some(format!("refused an output setup: 'O' setup: output frequency 1e-300 Hz has a period of {cycles:e} controller cycles, more than the virtual robot counts (2^64)"))
            );
            // Nothing subscribed yet: 'S' is refused.
            assert_eq!(replies(c.request(1, Request::Start)), [Reply::Start { accepted: false }]);
            for f in good {
                let (reply, log) = outputs(&mut c, 1, f, &["timestamp"]);
                assert!(
                    matches!(reply, Reply::SetupOutputs { recipe_id: Some(1), .. }) && log.is_none(),
                    "{f} Hz"
                );
            }
        }
    }

    #[test]
    fn a_setup_naming_no_field_is_refused() {
        let mut c = control(Model::Ur10e, false, Vec::new());
        c.open(1);
        let (reply, log) = outputs(&mut c, 1, 500.0, &[]);
        assert_eq!(
            (reply, log.as_deref()),
            (REFUSED_O, Some("refused an output setup: 'O' setup names no field"))
        );
        // What ur_rtde would send for an empty list: a lone comma.
        let mut payload = 500.0f64.to_be_bytes().to_vec();
        payload.push(b',');
        assert_eq!(replies(c.receive(1, &RawPackage { kind: b'O', payload }).unwrap()), [REFUSED_O]);
        let (reply, log) = inputs(&mut c, 1, &[]);
        assert_eq!(
            (reply, log.as_deref()),
            (REFUSED_I, Some("refused an input setup: 'I' setup names no field"))
        );
        assert_eq!(replies(c.request(1, Request::Start)), [Reply::Start { accepted: false }]);
    }

    #[test]
    fn a_foreign_program_is_refused_and_stops_the_running_one() {
        let mut c = control(Model::Ur10e, false, Vec::new());
        assert_eq!(c.upload(SERVO.into()), None);
        assert_eq!(c.world.runtime_state, runtime_state::PLAYING);
        let log = c.upload("def rtde_control():\n  textmsg(\"hi\")\nend\n".into());
        assert_eq!(
            log.as_deref(),
            Some("refused program `rtde_control` from the script port: only this project's servo program (`faac_servo`, runtime/ur/script/faac_servo.script) runs on the virtual robot")
        );
        assert_eq!(c.world.runtime_state, runtime_state::STOPPED);
        assert_eq!(
            c.dashboard("programState"),
            "STOPPED rtde_control (refused: the virtual robot runs only faac_servo)"
        );
        // The servo program runs again, and the dashboard forgets the refusal.
        assert_eq!(c.upload(SERVO.into()), None);
        assert_eq!(c.dashboard("programState"), "PLAYING faac_servo");
        // Text that is no program is not a refusal.
        assert_eq!(c.upload("textmsg(1)\n".into()), None);
    }

    /// Uploads, starts, stops and faults each queue one log line, taken once.
    #[test]
    fn the_world_logs_uploads_starts_stops_and_faults() {
        let fault = Fault { kind: FaultKind::ProtectiveStop, at: 0.01 };
        let mut c = control(Model::Ur10e, false, vec![fault]);
        assert_eq!(c.upload(SERVO.into()), None);
        for _ in 0..10 {
            let _ = c.tick();
        }
        assert_eq!(
            c.world.take_events(),
            [
                "program `faac_servo` uploaded (31 bytes)",
                "program `faac_servo` started at t = 0.000 s",
                "fault `protective-stop` injected at t = 0.010 s",
                "program `faac_servo` stopped at t = 0.010 s (safety stop)",
            ]
        );
        assert!(c.world.take_events().is_empty(), "taken once");
        assert_eq!(c.dashboard("stop"), "Stopped");
        assert!(c.world.take_events().is_empty(), "no program was playing");
    }

    #[test]
    fn io_inputs_are_reflected_in_the_outputs() {
        let mut c = control(Model::Ur10e, true, Vec::new());
        c.open(1);
        let fields = ["actual_digital_output_bits", "target_speed_fraction", "input_bit_register_70"];
        outputs(&mut c, 1, 500.0, &fields);
        let io = [
            "standard_digital_output_mask",
            "standard_digital_output",
            "speed_slider_mask",
            "speed_slider_fraction",
            "input_bit_register_70",
        ];
        let (reply, _) = inputs(&mut c, 1, &io);
        assert!(matches!(reply, Reply::SetupInputs { recipe_id: 1, .. }));
        let recipe = Recipe {
            id: 1,
            fields: io
                .iter()
                .map(|n| ((*n).to_owned(), crate::rtde::codec::input_type(n).unwrap()))
                .collect(),
        };
        let out = Recipe {
            id: 1,
            fields: fields
                .iter()
                .map(|n| ((*n).to_owned(), crate::rtde::codec::output_type(n).unwrap()))
                .collect(),
        };
        let read = |reply: &Reply| {
            let Reply::Data { payload, .. } = reply else { panic!("{reply:?}") };
            out.decode(payload).unwrap()
        };
        let start = replies(c.request(1, Request::Start));
        assert_eq!(read(&start[1]), [Value::Uint64(0), Value::Double(1.0), Value::Bool(false)]);
        let values =
            [Value::Uint8(0x84), Value::Uint8(0x80), Value::Uint32(1), Value::Double(0.4), Value::Bool(true)];
        let data = c.request(1, Request::Data { recipe_id: 1, payload: recipe.encode(&values).unwrap() });
        assert_eq!(data.log, None);
        assert_eq!(read(&replies(data)[0]), [Value::Uint64(0x80), Value::Double(0.4), Value::Bool(true)]);
        // A fraction out of range is not applied, and logged once however often it comes.
        let values =
            [Value::Uint8(0), Value::Uint8(0), Value::Uint32(1), Value::Double(2.0), Value::Bool(true)];
        let payload = recipe.encode(&values).unwrap();
        let data = c.request(1, Request::Data { recipe_id: 1, payload: payload.clone() });
        assert_eq!(
            data.log.as_deref(),
            Some("speed_slider_fraction 2 is outside [0, 1]: the speed slider stays at 0.4")
        );
        assert_eq!(read(&replies(data)[0]), [Value::Uint64(0x80), Value::Double(0.4), Value::Bool(true)]);
        assert_eq!(c.request(1, Request::Data { recipe_id: 1, payload }).log, None);
        // external_force_torque would have no effect (no ft_rtde_input_enable): refused.
        let (reply, _) = inputs(&mut c, 1, &["input_int_register_0", "external_force_torque"]);
        assert_eq!(
            reply,
            Reply::SetupInputs {
                recipe_id: 0,
                types: vec![FieldType::Type(DataType::Int32), FieldType::NotFound]
            }
        );
        // A package for a recipe this connection never set up is logged.
        let log = c.request(1, Request::Data { recipe_id: 9, payload: Vec::new() }).log;
        assert_eq!(
            log.as_deref(),
            Some("ignored a data package for input recipe 9, which this connection did not set up")
        );
    }
}
