//! One RTDE connection's state and its answers to the setup requests, without the socket: what
//! it subscribed to, at which decimation, its input recipes, whether it streams
//! (docs/rtde.md §§2–3).

use std::collections::HashMap;

use super::world::{Model, World};
use crate::rtde::codec::{input_type, output_type, DataType, FieldType, ProtocolVersion, Recipe, Reply};

/// A reply to send and the protocol version to encode it in.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Outbound {
    /// The reply.
    pub(super) reply: Reply,
    /// The version it is encoded in.
    pub(super) protocol: ProtocolVersion,
}

/// Per-connection RTDE state.
#[derive(Debug)]
pub(super) struct Session {
    /// The connection's id (owner of its input fields).
    pub(super) id: u64,
    /// The protocol version in force.
    pub(super) protocol: ProtocolVersion,
    outputs: Option<Recipe>,
    decimation: u64,
    inputs: Vec<Recipe>,
    /// Data packages are streamed ('S' accepted, no 'P' since).
    pub(super) started: bool,
    closed: bool,
}

impl Session {
    /// A new connection: protocol 2 until it asks for another, nothing subscribed.
    pub(super) fn new(id: u64) -> Self {
        Self {
            id,
            protocol: ProtocolVersion::V2,
            outputs: None,
            decimation: 1,
            inputs: Vec::new(),
            started: false,
            closed: false,
        }
    }

    fn reply(&self, reply: Reply) -> Outbound {
        Outbound { reply, protocol: self.protocol }
    }

    /// 'V': accepts versions 1 to `max_protocol`. The reply goes out in the version that was in
    /// force when asked.
    pub(super) fn request_protocol(&mut self, version: u16, max_protocol: u16) -> Outbound {
        let accepted = (1..=max_protocol).contains(&version);
        let answer = self.reply(Reply::ProtocolVersion { accepted });
        if accepted {
            if let Some(v) = ProtocolVersion::from_number(version) {
                self.protocol = v;
            }
        }
        answer
    }

    /// 'v': the version of `model`'s controller, any number of times.
    pub(super) fn controller_version(&self, model: Model) -> Outbound {
        self.reply(Reply::UrcontrolVersion(model.version()))
    }

    /// 'O': subscribes to `names` at `frequency` (the controller's rate when absent, above it or
    /// not a positive number); `NOT_FOUND` for a name `model` lacks, and then recipe id 0.
    pub(super) fn setup_outputs(
        &mut self,
        model: Model,
        frequency: Option<f64>,
        names: &[String],
    ) -> Outbound {
        let types: Vec<FieldType> = names
            .iter()
            .map(|n| match output_type(n) {
                Some(t) if model.has_output(n) => FieldType::Type(t),
                _ => FieldType::NotFound,
            })
            .collect();
        let ok = types.iter().all(|t| matches!(t, FieldType::Type(_)));
        if ok {
            let frequency =
                frequency.filter(|f| *f > 0.0 && f.is_finite()).unwrap_or(model.rate()).min(model.rate());
            self.decimation = ((model.rate() / frequency).round() as u64).max(1);
            self.outputs = Some(Recipe { id: 1, fields: typed_fields(names, &types) });
        }
        self.reply(Reply::SetupOutputs { recipe_id: Some(if ok { 1 } else { 0 }), types })
    }

    /// 'I': registers an input recipe, ids from 1; `NOT_FOUND` for an unknown name, `IN_USE`
    /// for a field another connection in `owners` holds, and then recipe id 0.
    pub(super) fn setup_inputs(&mut self, owners: &mut HashMap<String, u64>, names: &[String]) -> Outbound {
        let types: Vec<FieldType> = names
            .iter()
            .map(|n| match input_type(n) {
                None => FieldType::NotFound,
                Some(_) if owners.get(n).is_some_and(|o| *o != self.id) => FieldType::InUse,
                Some(t) => FieldType::Type(t),
            })
            .collect();
        let ok = !names.is_empty() && types.iter().all(|t| matches!(t, FieldType::Type(_)));
        let mut recipe_id = 0;
        if ok {
            recipe_id = u8::try_from(self.inputs.len() + 1).unwrap_or(0);
            for n in names {
                owners.insert(n.clone(), self.id);
            }
            self.inputs.push(Recipe { id: recipe_id, fields: typed_fields(names, &types) });
        }
        self.reply(Reply::SetupInputs { recipe_id, types })
    }

    /// 'S': streams from now on if outputs were set up.
    pub(super) fn start(&mut self) -> Outbound {
        let accepted = self.outputs.is_some();
        if accepted {
            self.started = true;
        }
        self.reply(Reply::Start { accepted })
    }

    /// 'P': stops streaming.
    pub(super) fn pause(&mut self) -> Outbound {
        self.started = false;
        self.reply(Reply::Pause { accepted: true })
    }

    /// 'U': writes the fields of input recipe `recipe_id` into the world; a package of no
    /// recipe of this connection, or one that does not decode, is ignored.
    pub(super) fn apply_inputs(&self, world: &mut World, recipe_id: u8, payload: &[u8]) {
        let Some(recipe) = self.inputs.iter().find(|r| r.id == recipe_id) else { return };
        let Ok(values) = recipe.decode(payload) else { return };
        for ((name, _), v) in recipe.fields.iter().zip(values) {
            world.write_input(name, v);
        }
    }

    /// Whether this connection gets a data package at `tick`: it streams, it has not been cut
    /// off, and `tick` is a multiple of `rate / frequency`.
    pub(super) fn due(&self, tick: u64) -> bool {
        self.started && !self.closed && tick % self.decimation == 0
    }

    /// No more data packages: the client stopped taking them.
    pub(super) fn cut_off(&mut self) {
        self.closed = true;
    }

    /// The data package of this connection at the world's current tick; `None` when the
    /// world is stalled or nothing was subscribed.
    pub(super) fn data_package(&self, world: &World) -> Option<Outbound> {
        if world.stalled {
            return None;
        }
        let recipe = self.outputs.as_ref()?;
        let values: Vec<_> = recipe.fields.iter().map(|(n, t)| world.output(n, *t)).collect();
        let payload = recipe.encode(&values).ok()?;
        let recipe_id = (self.protocol == ProtocolVersion::V2).then_some(recipe.id);
        Some(self.reply(Reply::Data { recipe_id, payload }))
    }
}

/// The fields of a recipe: the names whose type is known, with it.
fn typed_fields(names: &[String], types: &[FieldType]) -> Vec<(String, DataType)> {
    names
        .iter()
        .zip(types)
        .filter_map(|(n, t)| match t {
            FieldType::Type(t) => Some((n.clone(), *t)),
            _ => None,
        })
        .collect()
}
