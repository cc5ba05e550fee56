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
                session.setup_outputs(world.model, frequency, &names)
            }
            Request::SetupInputs { names } => session.setup_inputs(&mut self.owners, &names),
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
                session.apply_inputs(world, recipe_id, &payload);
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

    /// The dashboard's answer line to `command`.
    pub(super) fn dashboard(&mut self, command: &str) -> String {
        dashboard::answer(&mut self.world, command)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rtde::codec::{DataType, FieldType, ProtocolVersion, Recipe, Reply, Value};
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
        c.world.upload("def prog():\n  sync()\nend\n".into());
        assert_eq!(c.dashboard("programState"), "PLAYING prog");
        assert_eq!(c.dashboard("stop"), "Stopped");
        assert_eq!(c.dashboard("programState"), "STOPPED prog");
        assert_eq!(c.dashboard("dance"), "could not understand: 'dance'");
    }
}
