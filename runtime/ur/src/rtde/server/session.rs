//! One RTDE connection's state and its answers to the setup requests, without the socket: what
//! it subscribed to, at which decimation, its input recipes, whether it streams
//! (docs/rtde.md §§2–3).

use std::collections::HashMap;

use thiserror::Error;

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
    /// The last line logged about this connection's input packages, so that a client sending
    /// the same bad package every cycle is logged once.
    last_note: Option<String>,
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
            last_note: None,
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

    /// 'O': subscribes to `names` at `frequency` (v1 sends none: the controller's rate).
    /// `NOT_FOUND` for a name `model` lacks, and then recipe id 0. A request refused as a whole
    /// ([`Refusal`]: no name, names over [`MAX_NAMES`] bytes, a frequency outside (0, rate] or
    /// with a period past the cycle counter) is answered with recipe id 0 and no types, and the
    /// previous recipe stays.
    pub(super) fn setup_outputs(
        &mut self,
        model: Model,
        frequency: Option<f64>,
        names: &[String],
    ) -> (Outbound, Option<Refusal>) {
        let frequency = frequency.unwrap_or(model.rate());
        let cycles = (model.rate() / frequency).round();
        let checked = check_names('O', names).and_then(|()| {
            if !(frequency > 0.0 && frequency <= model.rate()) {
                Err(Refusal::Frequency { frequency, max: model.rate() })
            } else if cycles >= u64::MAX as f64 {
                Err(Refusal::Period { frequency, cycles })
            } else {
                Ok(())
            }
        });
        if let Err(refusal) = checked {
            return (
                self.reply(Reply::SetupOutputs { recipe_id: Some(0), types: Vec::new() }),
                Some(refusal),
            );
        }
        let types: Vec<FieldType> = names
            .iter()
            .map(|n| match output_type(n) {
                Some(t) if model.has_output(n) => FieldType::Type(t),
                _ => FieldType::NotFound,
            })
            .collect();
        let ok = types.iter().all(|t| matches!(t, FieldType::Type(_)));
        if ok {
            self.decimation = (cycles as u64).max(1);
            self.outputs = Some(Recipe { id: 1, fields: typed_fields(names, &types) });
        }
        (self.reply(Reply::SetupOutputs { recipe_id: Some(if ok { 1 } else { 0 }), types }), None)
    }

    /// 'I': registers an input recipe, ids from 1; `NOT_FOUND` for a name the virtual robot
    /// does not take ([`World::takes_input`]), `IN_USE` for a field another connection in
    /// `owners` holds, and then recipe id 0. A request refused as a whole ([`Refusal`]: no
    /// name, names over [`MAX_NAMES`] bytes, no recipe id left) is answered with recipe id 0
    /// and no types. A refused setup reserves nothing.
    pub(super) fn setup_inputs(
        &mut self,
        owners: &mut HashMap<String, u64>,
        names: &[String],
    ) -> (Outbound, Option<Refusal>) {
        let refuse = |s: &Self, refusal| {
            (s.reply(Reply::SetupInputs { recipe_id: 0, types: Vec::new() }), Some(refusal))
        };
        if let Err(refusal) = check_names('I', names) {
            return refuse(self, refusal);
        }
        let types: Vec<FieldType> = names
            .iter()
            .map(|n| match input_type(n) {
                Some(_) if !World::takes_input(n) => FieldType::NotFound,
                None => FieldType::NotFound,
                Some(_) if owners.get(n).is_some_and(|o| *o != self.id) => FieldType::InUse,
                Some(t) => FieldType::Type(t),
            })
            .collect();
        if !types.iter().all(|t| matches!(t, FieldType::Type(_))) {
            return (self.reply(Reply::SetupInputs { recipe_id: 0, types }), None);
        }
        let Ok(recipe_id) = u8::try_from(self.inputs.len() + 1) else {
            return refuse(self, Refusal::NoRecipeId);
        };
        for n in names {
            owners.insert(n.clone(), self.id);
        }
        self.inputs.push(Recipe { id: recipe_id, fields: typed_fields(names, &types) });
        (self.reply(Reply::SetupInputs { recipe_id, types }), None)
    }

    /// `note` unless it repeats the last one logged for this connection.
    pub(super) fn note(&mut self, note: Option<String>) -> Option<String> {
        if note.is_none() || note == self.last_note {
            return None;
        }
        self.last_note.clone_from(&note);
        note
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

    /// 'U': writes the fields of input recipe `recipe_id` into the world. A package of no
    /// recipe of this connection, one that does not decode, or a value the world does not
    /// apply is not written; the answer is then the line saying why (there is no reply to an
    /// input package).
    pub(super) fn apply_inputs(&self, world: &mut World, recipe_id: u8, payload: &[u8]) -> Option<String> {
        let Some(recipe) = self.inputs.iter().find(|r| r.id == recipe_id) else {
            return Some(format!(
                "ignored a data package for input recipe {recipe_id}, which this connection did not set up"
            ));
        };
        let values = match recipe.decode(payload) {
            Ok(values) => values,
            Err(e) => return Some(format!("ignored an input data package: {e}")),
        };
        world.write_inputs(recipe.fields.iter().map(|(n, _)| n.as_str()).zip(values))
    }

    /// Whether this connection gets a data package at `tick`: it streams, it has not been cut
    /// off, and `tick` is a multiple of `rate / frequency`.
    pub(super) fn due(&self, tick: u64) -> bool {
        self.started && !self.closed && tick.is_multiple_of(self.decimation)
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

/// The most bytes of field names one setup request may carry, commas included: "There is a
/// maximum limit of 2048 bytes to represent the list of inputs/outputs field names" (UR's RTDE
/// guide). Within it neither a setup reply nor a data package can outgrow the 16-bit package
/// size (docs/rtde.md §2).
pub(super) const MAX_NAMES: usize = 2048;

/// Why a setup request was refused as a whole (its reply: recipe id 0 and no types).
#[derive(Debug, Clone, PartialEq, Error)]
pub(super) enum Refusal {
    /// The request names no field.
    #[error("'{package}' setup names no field")]
    NoNames {
        /// 'O' or 'I'.
        package: char,
    },
    /// The names are longer than [`MAX_NAMES`].
    #[error(
        "'{package}' setup: its field names take {bytes} bytes, more than the {MAX_NAMES} a controller takes"
    )]
    NamesTooLong {
        /// 'O' or 'I'.
        package: char,
        /// Bytes of the names, commas included.
        bytes: usize,
    },
    /// The output frequency is not in (0, rate].
    #[error(
        "'O' setup: output frequency {frequency} Hz is outside (0, {max}] Hz, the range of this controller"
    )]
    Frequency {
        /// As requested.
        frequency: f64,
        /// The controller's rate.
        max: f64,
    },
    /// The output period, in controller cycles, does not fit the cycle counter.
    #[error("'O' setup: output frequency {frequency:e} Hz has a period of {cycles:e} controller cycles, more than the virtual robot counts (2^64)")]
    Period {
        /// As requested.
        frequency: f64,
        /// `rate / frequency`, rounded.
        cycles: f64,
    },
    /// The connection has used every input recipe id (1 to 255).
    #[error(
        "'I' setup: this connection already has 255 input recipes, the most a one-byte recipe id can number"
    )]
    NoRecipeId,
}

/// The refusals common to both setups: no name, or names over [`MAX_NAMES`] bytes (as sent:
/// one byte per char, see the codec's request names).
fn check_names(package: char, names: &[String]) -> Result<(), Refusal> {
    let bytes = names.iter().map(|n| n.chars().count()).sum::<usize>() + names.len().saturating_sub(1);
    if names.is_empty() {
        Err(Refusal::NoNames { package })
    } else if bytes > MAX_NAMES {
        Err(Refusal::NamesTooLong { package, bytes })
    } else {
        Ok(())
    }
}
