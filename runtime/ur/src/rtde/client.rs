//! A blocking RTDE client over `std::net::TcpStream`.
//!
//! Follows the official sequence: connect → 'V' (2, falling back to 1) → 'v' → 'O' → 'I' →
//! 'S' → { receive 'U'; send 'U' } → 'P' → close. Every wait is bounded by a timeout.
//! Text messages ('M') arriving while a reply is awaited are kept (see
//! [`Client::last_message`]) and skipped, as the official Python client does.
//!
//! Transport failures ([`ClientError::Io`], [`ClientError::Timeout`], [`ClientError::Closed`])
//! are kept apart from requests the controller rejects ([`ClientError::NotFound`],
//! [`ClientError::InUse`], [`ClientError::VersionRefused`], …).

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::{Duration, Instant};

use thiserror::Error;

use super::codec::{
    encode_input_data_into, input_type, kind, output_type, split_output_data, CodecError, ControllerVersion,
    DataType, FieldType, Framer, ProtocolVersion, RawPackage, Recipe, Reply, Request, TextMessage, Value,
};

/// Maximum output frequency of CB3 controllers (major version below 5).
pub const CB3_MAX_FREQUENCY: f64 = 125.0;
/// Maximum output frequency of e-Series controllers (major version 5 and up).
pub const E_SERIES_MAX_FREQUENCY: f64 = 500.0;

/// Errors of the RTDE client.
#[derive(Debug, Error)]
pub enum ClientError {
    /// No TCP connection could be made.
    #[error("cannot connect to {addr}")]
    Connect {
        /// Address tried.
        addr: String,
        /// Cause.
        source: std::io::Error,
    },
    /// A socket operation failed.
    #[error("i/o error while {during}")]
    Io {
        /// What the client was doing.
        during: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Nothing arrived in time.
    #[error("timed out after {timeout:?} waiting for {waiting_for}")]
    Timeout {
        /// What the client was waiting for.
        waiting_for: String,
        /// The timeout.
        timeout: Duration,
    },
    /// The controller closed the connection.
    #[error("connection closed by the controller while waiting for {waiting_for}")]
    Closed {
        /// What the client was waiting for.
        waiting_for: String,
    },
    /// Bytes that are not a valid package.
    #[error("malformed package from the controller")]
    Codec(#[from] CodecError),
    /// Neither protocol version 2 nor 1 was accepted.
    #[error("controller refused rtde protocol versions {tried:?}")]
    VersionRefused {
        /// Versions tried.
        tried: Vec<u16>,
    },
    /// The controller does not know some fields.
    #[error("controller does not know {direction} field(s) {fields:?}")]
    NotFound {
        /// `output` or `input`.
        direction: &'static str,
        /// The unknown names.
        fields: Vec<String>,
    },
    /// Some inputs are owned by another client or a fieldbus.
    #[error("input field(s) {fields:?} are in use by another rtde client or a fieldbus")]
    InUse {
        /// The names in use.
        fields: Vec<String>,
    },
    /// The controller reports a different type than the UR field table.
    #[error("field `{field}`: controller reports {got}, expected {expected}")]
    TypeMismatch {
        /// Field name.
        field: String,
        /// Type from the table.
        expected: &'static str,
        /// Type reported.
        got: &'static str,
    },
    /// The reply lists a different number of types than names were sent.
    #[error("setup reply lists {got} types for {expected} names")]
    TypeCount {
        /// Names sent.
        expected: usize,
        /// Types received.
        got: usize,
    },
    /// A name is neither in the field table nor usable.
    #[error("unknown {direction} field `{field}`")]
    UnknownField {
        /// `output` or `input`.
        direction: &'static str,
        /// The name.
        field: String,
    },
    /// A package of the wrong type arrived.
    #[error("unexpected package '{got}' while waiting for {waiting_for}")]
    Unexpected {
        /// Type character received.
        got: char,
        /// What the client was waiting for.
        waiting_for: String,
    },
    /// 'S' or 'P' answered with 0.
    #[error("controller refused to {0}")]
    Refused(&'static str),
    /// Frequency outside (0, max].
    #[error("invalid output frequency {frequency} Hz: must be in (0, {max}] for controller {version}")]
    Frequency {
        /// Requested frequency.
        frequency: f64,
        /// Maximum for the controller.
        max: f64,
        /// Controller version.
        version: ControllerVersion,
    },
    /// Operation needs a recipe that was not set up.
    #[error("no {0} recipe has been set up")]
    NoRecipe(&'static str),
    /// Input recipe id not set up on this connection.
    #[error("input recipe {0} was not set up on this connection")]
    UnknownRecipe(u8),
}

/// Timeouts and protocol choice.
#[derive(Debug, Clone)]
pub struct ClientConfig {
    /// TCP connect timeout.
    pub connect_timeout: Duration,
    /// Timeout for each setup reply.
    pub reply_timeout: Duration,
    /// Socket write timeout.
    pub write_timeout: Duration,
    /// Protocol versions to try, in order.
    pub protocols: Vec<ProtocolVersion>,
}

impl Default for ClientConfig {
    fn default() -> Self {
        Self {
            connect_timeout: Duration::from_secs(2),
            reply_timeout: Duration::from_secs(2),
            write_timeout: Duration::from_secs(1),
            protocols: vec![ProtocolVersion::V2, ProtocolVersion::V1],
        }
    }
}

/// An RTDE connection.
#[derive(Debug)]
pub struct Client {
    stream: TcpStream,
    framer: Framer,
    config: ClientConfig,
    protocol: ProtocolVersion,
    controller: ControllerVersion,
    outputs: Option<Recipe>,
    inputs: Vec<Recipe>,
    started: bool,
    last_message: Option<TextMessage>,
    /// Payload of the last package read (reused: the streaming path allocates nothing).
    rx: Vec<u8>,
    /// The input data package being sent (reused).
    tx: Vec<u8>,
}

impl Client {
    /// Connects, negotiates the protocol version and reads the controller version.
    pub fn connect(
        addr: impl ToSocketAddrs + std::fmt::Display,
        config: ClientConfig,
    ) -> Result<Self, ClientError> {
        let shown = addr.to_string();
        let addrs: Vec<SocketAddr> = addr
            .to_socket_addrs()
            .map_err(|source| ClientError::Connect { addr: shown.clone(), source })?
            .collect();
        let mut last = std::io::Error::new(ErrorKind::NotFound, "address resolved to nothing");
        let mut stream = None;
        for a in &addrs {
            match TcpStream::connect_timeout(a, config.connect_timeout) {
                Ok(s) => {
                    stream = Some(s);
                    break;
                }
                Err(e) => last = e,
            }
        }
        let stream = stream.ok_or(ClientError::Connect { addr: shown, source: last })?;
        let io = |during: &str| {
            let during = during.to_owned();
            move |source| ClientError::Io { during, source }
        };
        stream.set_nodelay(true).map_err(io("setting TCP_NODELAY"))?;
        stream.set_write_timeout(Some(config.write_timeout)).map_err(io("setting the write timeout"))?;
        let mut client = Self {
            stream,
            framer: Framer::new(),
            config,
            protocol: ProtocolVersion::V2,
            controller: ControllerVersion { major: 0, minor: 0, bugfix: 0, build: 0 },
            outputs: None,
            inputs: Vec::new(),
            started: false,
            last_message: None,
            rx: Vec::with_capacity(usize::from(u16::MAX)),
            tx: Vec::with_capacity(1024),
        };
        client.negotiate()?;
        client.controller = client.query_controller_version()?;
        Ok(client)
    }

    fn negotiate(&mut self) -> Result<(), ClientError> {
        let protocols = self.config.protocols.clone();
        for v in &protocols {
            let reply =
                self.request(&Request::RequestProtocolVersion { version: v.number() }, "'V' reply")?;
            if let Reply::ProtocolVersion { accepted: true } = reply {
                self.protocol = *v;
                return Ok(());
            }
        }
        Err(ClientError::VersionRefused { tried: protocols.iter().map(|v| v.number()).collect() })
    }

    /// Asks the controller version again ('v' may be sent any number of times).
    pub fn query_controller_version(&mut self) -> Result<ControllerVersion, ClientError> {
        match self.request(&Request::GetUrcontrolVersion, "'v' reply")? {
            Reply::UrcontrolVersion(v) => Ok(v),
            other => Err(unexpected(other.kind(), "'v' reply")),
        }
    }

    /// The negotiated protocol version.
    pub fn protocol(&self) -> ProtocolVersion {
        self.protocol
    }

    /// The controller version read at connect.
    pub fn controller_version(&self) -> ControllerVersion {
        self.controller
    }

    /// The highest output frequency of this controller: 125 Hz below major 5, 500 Hz from 5.
    pub fn max_frequency(&self) -> f64 {
        if self.controller.major < 5 {
            CB3_MAX_FREQUENCY
        } else {
            E_SERIES_MAX_FREQUENCY
        }
    }

    /// The last text message the controller sent, if any.
    pub fn last_message(&self) -> Option<&TextMessage> {
        self.last_message.as_ref()
    }

    /// The output recipe, once set up.
    pub fn output_recipe(&self) -> Option<&Recipe> {
        self.outputs.as_ref()
    }

    /// Subscribes to outputs at `frequency` (the controller's maximum if `None`).
    ///
    /// Fails naming every `NOT_FOUND` field, or the first field whose type differs from the
    /// UR field table.
    pub fn setup_outputs(&mut self, frequency: Option<f64>, names: &[&str]) -> Result<&Recipe, ClientError> {
        let max = self.max_frequency();
        let frequency = frequency.unwrap_or(max);
        if !(frequency > 0.0 && frequency <= max) {
            return Err(ClientError::Frequency { frequency, max, version: self.controller });
        }
        let req = Request::SetupOutputs {
            frequency: (self.protocol == ProtocolVersion::V2).then_some(frequency),
            names: names.iter().map(|n| (*n).to_owned()).collect(),
        };
        let Reply::SetupOutputs { recipe_id, types } = self.request(&req, "'O' reply")? else {
            return Err(unexpected(kind::SETUP_OUTPUTS, "'O' reply"));
        };
        let fields = check_types("output", names, &types, output_type)?;
        self.outputs = Some(Recipe { id: recipe_id.unwrap_or(0), fields });
        self.outputs.as_ref().ok_or(ClientError::NoRecipe("output"))
    }

    /// Registers an input recipe and returns it.
    pub fn setup_inputs(&mut self, names: &[&str]) -> Result<&Recipe, ClientError> {
        let req = Request::SetupInputs { names: names.iter().map(|n| (*n).to_owned()).collect() };
        let Reply::SetupInputs { recipe_id, types } = self.request(&req, "'I' reply")? else {
            return Err(unexpected(kind::SETUP_INPUTS, "'I' reply"));
        };
        let fields = check_types("input", names, &types, input_type)?;
        self.inputs.push(Recipe { id: recipe_id, fields });
        self.inputs.last().ok_or(ClientError::NoRecipe("input"))
    }

    /// Starts streaming.
    pub fn start(&mut self) -> Result<(), ClientError> {
        if self.outputs.is_none() {
            return Err(ClientError::NoRecipe("output"));
        }
        match self.request(&Request::Start, "'S' reply")? {
            Reply::Start { accepted: true } => {
                self.started = true;
                Ok(())
            }
            _ => Err(ClientError::Refused("start")),
        }
    }

    /// Pauses streaming; data packages still in flight are skipped.
    pub fn pause(&mut self) -> Result<(), ClientError> {
        match self.request(&Request::Pause, "'P' reply")? {
            Reply::Pause { accepted: true } => {
                self.started = false;
                Ok(())
            }
            _ => Err(ClientError::Refused("pause")),
        }
    }

    /// The next output data package, decoded with the output recipe, within `timeout`.
    pub fn receive(&mut self, timeout: Duration) -> Result<Vec<Value>, ClientError> {
        let mut values = Vec::new();
        self.receive_into(timeout, &mut values)?;
        Ok(values)
    }

    /// Like [`Client::receive`], into `values` (cleared first). Text messages on the way are
    /// kept as [`Client::last_message`]. Allocates nothing for a data package once `values` has
    /// the recipe's length as capacity: the payload is read into a buffer the client keeps.
    pub fn receive_into(&mut self, timeout: Duration, values: &mut Vec<Value>) -> Result<(), ClientError> {
        let deadline = Instant::now() + timeout;
        loop {
            let kind = self.read_package_into(deadline, timeout, "a data package")?;
            if self.take_package(kind, values)? {
                return Ok(());
            }
        }
    }

    /// The package in `self.rx`, of `kind`: a data package is decoded into `values` (true); a
    /// text message is kept as [`Client::last_message`] (false); anything else is an error.
    fn take_package(&mut self, kind: u8, values: &mut Vec<Value>) -> Result<bool, ClientError> {
        let id = self.outputs.as_ref().ok_or(ClientError::NoRecipe("output"))?.id;
        if kind == kind::DATA_PACKAGE {
            let (recipe_id, fields) = split_output_data(self.protocol, &self.rx)?;
            if let Some(got) = recipe_id {
                if got != id {
                    return Err(CodecError::RecipeMismatch { expected: id, got }.into());
                }
            }
            let recipe = self.outputs.as_ref().ok_or(ClientError::NoRecipe("output"))?;
            recipe.decode_into(fields, values)?;
            return Ok(true);
        }
        let raw = RawPackage { kind, payload: self.rx.clone() };
        match Reply::decode(self.protocol, &raw)? {
            Reply::Text(m) => {
                self.last_message = Some(m);
                Ok(false)
            }
            other => Err(unexpected(other.kind(), "a data package")),
        }
    }

    /// Like [`Client::receive_into`], then skips to the newest data package already received
    /// (framed, or waiting in the socket): after the client was descheduled, the packages the
    /// controller sent meanwhile are stale, and acting on each in turn would run the control
    /// law that many steps in a burst against a robot that did not move. Returns how many data
    /// packages were skipped (they show as a gap in `timestamp`). Never waits beyond the first
    /// package; allocates nothing once `values` has the recipe's length as capacity.
    pub fn receive_latest_into(
        &mut self,
        timeout: Duration,
        values: &mut Vec<Value>,
    ) -> Result<u32, ClientError> {
        self.receive_into(timeout, values)?;
        let mut skipped = 0;
        loop {
            match self.framer.next_package_into(&mut self.rx)? {
                Some(kind) => skipped += u32::from(self.take_package(kind, values)?),
                None if self.read_ready()? => {}
                None => return Ok(skipped),
            }
        }
    }

    /// Reads what the socket holds without waiting; whether anything arrived.
    fn read_ready(&mut self) -> Result<bool, ClientError> {
        let mut buf = [0u8; 4096];
        let io = |source| ClientError::Io { during: "reading without waiting".into(), source };
        self.stream.set_nonblocking(true).map_err(io)?;
        let got = self.stream.read(&mut buf);
        self.stream.set_nonblocking(false).map_err(io)?;
        match got {
            Ok(0) => Err(ClientError::Closed { waiting_for: "a data package".into() }),
            Ok(n) => {
                self.framer.push(&buf[..n]);
                Ok(true)
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::Interrupted) => Ok(false),
            Err(e) if matches!(e.kind(), ErrorKind::ConnectionReset | ErrorKind::ConnectionAborted) => {
                Err(ClientError::Closed { waiting_for: "a data package".into() })
            }
            Err(source) => Err(io(source)),
        }
    }

    /// Sends one input data package for input recipe `recipe_id`. Allocates nothing: the
    /// package is built in a buffer the client keeps.
    pub fn send(&mut self, recipe_id: u8, values: &[Value]) -> Result<(), ClientError> {
        let recipe =
            self.inputs.iter().find(|r| r.id == recipe_id).ok_or(ClientError::UnknownRecipe(recipe_id))?;
        self.tx.clear();
        encode_input_data_into(&mut self.tx, recipe_id, |out| recipe.encode_into(values, out))?;
        self.stream
            .write_all(&self.tx)
            .map_err(|source| ClientError::Io { during: "sending an input data package".into(), source })
    }

    /// Pauses (if streaming) and closes the connection, ignoring errors of a broken link.
    pub fn close(mut self) {
        if self.started {
            let _ = self.pause();
        }
        let _ = self.stream.shutdown(std::net::Shutdown::Both);
    }

    fn write_all(&mut self, bytes: &[u8], during: &str) -> Result<(), ClientError> {
        self.stream.write_all(bytes).map_err(|source| ClientError::Io { during: during.to_owned(), source })
    }

    /// Sends a request and returns the reply of the same type, skipping text messages (and
    /// data packages still in flight).
    fn request(&mut self, req: &Request, waiting_for: &str) -> Result<Reply, ClientError> {
        let bytes = req.encode(self.protocol)?;
        self.write_all(&bytes, &format!("sending '{}'", char::from(req.kind())))?;
        let timeout = self.config.reply_timeout;
        let deadline = Instant::now() + timeout;
        loop {
            let raw = self.read_package(deadline, timeout, waiting_for)?;
            if raw.kind == req.kind() {
                return Ok(Reply::decode(self.protocol, &raw)?);
            }
            match raw.kind {
                kind::TEXT_MESSAGE => {
                    if let Reply::Text(m) = Reply::decode(self.protocol, &raw)? {
                        self.last_message = Some(m);
                    }
                }
                kind::DATA_PACKAGE if self.started => {}
                other => return Err(unexpected(other, waiting_for)),
            }
        }
    }

    fn read_package(
        &mut self,
        deadline: Instant,
        timeout: Duration,
        waiting_for: &str,
    ) -> Result<RawPackage, ClientError> {
        let kind = self.read_package_into(deadline, timeout, waiting_for)?;
        Ok(RawPackage { kind, payload: self.rx.clone() })
    }

    /// Reads until a whole package is framed; its payload is left in `self.rx`.
    fn read_package_into(
        &mut self,
        deadline: Instant,
        timeout: Duration,
        waiting_for: &str,
    ) -> Result<u8, ClientError> {
        let mut buf = [0u8; 4096];
        loop {
            if let Some(kind) = self.framer.next_package_into(&mut self.rx)? {
                return Ok(kind);
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(ClientError::Timeout { waiting_for: waiting_for.to_owned(), timeout });
            }
            let left = (deadline - now).max(Duration::from_micros(100));
            self.stream
                .set_read_timeout(Some(left))
                .map_err(|source| ClientError::Io { during: "setting the read timeout".into(), source })?;
            match self.stream.read(&mut buf) {
                Ok(0) => return Err(ClientError::Closed { waiting_for: waiting_for.to_owned() }),
                Ok(n) => self.framer.push(&buf[..n]),
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                    ) => {}
                Err(e) if matches!(e.kind(), ErrorKind::ConnectionReset | ErrorKind::ConnectionAborted) => {
                    return Err(ClientError::Closed { waiting_for: waiting_for.to_owned() })
                }
                Err(source) => {
                    return Err(ClientError::Io { during: format!("waiting for {waiting_for}"), source })
                }
            }
        }
    }
}

fn unexpected(kind: u8, waiting_for: &str) -> ClientError {
    ClientError::Unexpected { got: char::from(kind), waiting_for: waiting_for.to_owned() }
}

/// Checks a setup reply against the names sent and the UR field table.
fn check_types(
    direction: &'static str,
    names: &[&str],
    types: &[FieldType],
    table: fn(&str) -> Option<DataType>,
) -> Result<Vec<(String, DataType)>, ClientError> {
    if types.len() != names.len() {
        return Err(ClientError::TypeCount { expected: names.len(), got: types.len() });
    }
    let pick = |want: FieldType| -> Vec<String> {
        names.iter().zip(types).filter(|(_, t)| **t == want).map(|(n, _)| (*n).to_owned()).collect()
    };
    let missing = pick(FieldType::NotFound);
    if !missing.is_empty() {
        return Err(ClientError::NotFound { direction, fields: missing });
    }
    let used = pick(FieldType::InUse);
    if !used.is_empty() {
        return Err(ClientError::InUse { fields: used });
    }
    names
        .iter()
        .zip(types)
        .map(|(name, t)| {
            let FieldType::Type(got) = *t else {
                return Err(ClientError::UnknownField { direction, field: (*name).to_owned() });
            };
            match table(name) {
                Some(expected) if expected != got => Err(ClientError::TypeMismatch {
                    field: (*name).to_owned(),
                    expected: expected.name(),
                    got: got.name(),
                }),
                _ => Ok(((*name).to_owned(), got)),
            }
        })
        .collect()
}
