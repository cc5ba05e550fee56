//! `trace.mcap`: the run's log as an MCAP file, the container Foxglove and PlotJuggler open.
//!
//! One channel per signal group ([`CHANNELS`]: force, pose and command, adaptation, tank and
//! gates, timing, events), each with a `jsonschema` schema and `json` messages: one message
//! per channel per cycle (the events channel only when something happens: a phase starts,
//! contact is made or lost, cycles are missed, the run ends). Every message carries `cycle`
//! and `t`; its log and publish times are the cycle clock's, `t = cycle · T_s` in
//! nanoseconds (the file starts at time 0, not at the wall-clock time of the run).
//!
//! Every column of `trace.csv` is a field of one of the channels under the same name
//! (`in_contact` as a boolean), and numbers are written in Rust's shortest round-trip form,
//! so a reader that parses them correctly (Python's `json`, serde_json with
//! `float_roundtrip`) gets the very `f64` of the trace. A non-finite number (only in the record
//! that stops a run) is written as `null`.
//!
//! [`McapSink`] is a [`RecordSink`] of the log writer: it runs in the writer's thread, never
//! in the control loop. Memory is bounded: one message buffer, the chunk being filled
//! ([`CHUNK_BYTES`], compressed with LZ4 when it closes), and the summary's index, which
//! grows by one entry (about 200 bytes) per closed chunk: 1–2 MB for a 10 h run. A failure
//! to write the MCAP never stops the run and never touches `trace.csv`: the sink says so on
//! stderr once, drops the file, and the run goes on ([`McapSink::records`] never returns an
//! error).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::sync::{Arc, Mutex, PoisonError};

use faac_ur::robot::task::{phase_label, Record, RecordSink};

/// The file name in the run folder.
pub const MCAP_FILE: &str = "trace.mcap";

/// The uncompressed size at which a chunk is closed, compressed and written.
pub const CHUNK_BYTES: u64 = 4 << 20;

/// A field's JSON type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A number (`null` when not finite).
    Number,
    /// A non-negative integer.
    Integer,
    /// A boolean.
    Boolean,
    /// A string.
    String,
}

impl Kind {
    /// The JSON Schema type name.
    pub fn json_type(self) -> &'static str {
        match self {
            Kind::Number => "number",
            Kind::Integer => "integer",
            Kind::Boolean => "boolean",
            Kind::String => "string",
        }
    }
}

/// One field's value in a message.
#[derive(Debug, Clone, Copy)]
enum Value<'a> {
    N(f64),
    I(u64),
    B(bool),
    S(&'a str),
}

/// A field: name, type, description, and its value in a record (given the record's phase name).
type Getter = for<'a> fn(&'a Record, &'a str) -> Value<'a>;

/// A signal group: a topic, its schema's title and its fields.
#[derive(Debug)]
pub struct Channel {
    /// The MCAP topic.
    pub topic: &'static str,
    /// The schema's name (and JSON Schema title).
    pub schema: &'static str,
    fields: &'static [(&'static str, Kind, Getter)],
}

impl Channel {
    /// The fields' names and types, in order.
    pub fn fields(&self) -> impl Iterator<Item = (&'static str, Kind)> + '_ {
        self.fields.iter().map(|(n, k, _)| (*n, *k))
    }

    /// The channel's JSON Schema: an object with every field required.
    pub fn json_schema(&self) -> String {
        let props: serde_json::Map<String, serde_json::Value> = self
            .fields()
            .map(|(n, k)| {
                // A number is `null` when it is not finite (JSON has no NaN): the schema says so.
                let ty = match k {
                    Kind::Number => serde_json::json!(["number", "null"]),
                    _ => serde_json::json!(k.json_type()),
                };
                (n.to_string(), serde_json::json!({ "type": ty }))
            })
            .collect();
        let required: Vec<&str> = self.fields().map(|(n, _)| n).collect();
        let schema = serde_json::json!({
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": self.schema,
            "type": "object",
            "properties": props,
            "required": required,
        });
        schema.to_string()
    }

    /// Appends the message of `r` to `buf` (one JSON object).
    fn message(&self, r: &Record, phase: &str, buf: &mut Vec<u8>) -> std::io::Result<()> {
        buf.push(b'{');
        for (i, (name, _, get)) in self.fields.iter().enumerate() {
            if i > 0 {
                buf.push(b',');
            }
            write!(buf, "\"{name}\":")?;
            write_value(buf, get(r, phase))?;
        }
        buf.push(b'}');
        Ok(())
    }
}

fn write_value(buf: &mut Vec<u8>, v: Value<'_>) -> std::io::Result<()> {
    match v {
        Value::N(x) if x.is_finite() => write!(buf, "{x:?}"),
        Value::N(_) => buf.write_all(b"null"),
        Value::I(n) => write!(buf, "{n}"),
        Value::B(b) => write!(buf, "{b}"),
        Value::S(s) => serde_json::to_writer(buf, s).map_err(std::io::Error::other),
    }
}

macro_rules! num {
    ($name:literal, $r:ident => $e:expr) => {
        ($name, Kind::Number, |$r: &Record, _: &str| Value::N($e))
    };
}

/// `cycle` and `t`, the first fields of every channel.
macro_rules! clock {
    () => {
        ("cycle", Kind::Integer, |r: &Record, _: &str| Value::I(r.cycle))
    };
}

/// The signal groups, one channel each; `/events` last ([`EVENTS`]).
pub static CHANNELS: [Channel; 6] = [
    Channel {
        topic: "/force",
        schema: "faac.Force",
        fields: &[
            clock!(),
            num!("t", r => r.t),
            num!("f_d", r => r.f_d),
            num!("f_d_x", r => r.f_d_vector[0]),
            num!("f_d_y", r => r.f_d_vector[1]),
            num!("f_d_z", r => r.f_d_vector[2]),
            num!("f", r => r.f),
            num!("f_x", r => r.f_ext[0]),
            num!("f_y", r => r.f_ext[1]),
            num!("f_z", r => r.f_ext[2]),
            ("in_contact", Kind::Boolean, |r: &Record, _: &str| Value::B(r.out.in_contact)),
        ],
    },
    Channel {
        topic: "/pose",
        schema: "faac.Pose",
        fields: &[
            clock!(),
            num!("t", r => r.t),
            num!("x", r => r.x[0]),
            num!("y", r => r.x[1]),
            num!("z", r => r.x[2]),
            num!("x_r", r => r.x_r[0]),
            num!("y_r", r => r.x_r[1]),
            num!("z_r", r => r.x_r[2]),
            num!("x_c", r => r.out.x_c.x),
            num!("y_c", r => r.out.x_c.y),
            num!("z_c", r => r.out.x_c.z),
        ],
    },
    Channel {
        topic: "/adaptation",
        schema: "faac.Adaptation",
        fields: &[
            clock!(),
            num!("t", r => r.t),
            num!("lambda_m3", r => r.out.lambda_m3),
            num!("lambda_d3", r => r.out.lambda_d3),
            num!("lambda_k3", r => r.out.lambda_k3),
            num!("r_md", r => r.out.r_md),
            num!("lambda_s", r => r.out.lambda_s),
            num!("d_lambda_m3", r => r.out.d_lambda_m3),
            num!("d_r_md", r => r.out.d_r_md),
            num!("d_lambda_s", r => r.out.d_lambda_s),
            num!("f_e", r => r.out.f_e),
            num!("dfe", r => r.out.dfe),
            num!("eps", r => r.out.eps),
            num!("std", r => r.out.std),
            ("maps_ran", Kind::Boolean, |r: &Record, _: &str| Value::B(r.out.maps_ran)),
            ("recovering", Kind::Boolean, |r: &Record, _: &str| Value::B(r.out.recovering)),
        ],
    },
    Channel {
        topic: "/tank",
        schema: "faac.Tank",
        fields: &[
            clock!(),
            num!("t", r => r.t),
            num!("tank", r => r.out.tank),
            num!("eta_t", r => r.out.eta_t),
            num!("beta_r", r => r.out.beta_r),
            num!("beta_f", r => r.out.beta_f),
            num!("beta_m", r => r.out.beta_m),
            ("valid", Kind::Boolean, |r: &Record, _: &str| Value::B(r.out.valid)),
        ],
    },
    Channel {
        topic: "/timing",
        schema: "faac.Timing",
        fields: &[
            clock!(),
            num!("t", r => r.t),
            num!("timestamp", r => r.timestamp),
            ("phase", Kind::Integer, |r: &Record, _: &str| Value::I(r.phase as u64)),
            ("phase_name", Kind::String, |_: &Record, p: &str| Value::S(p)),
            ("missed", Kind::Integer, |r: &Record, _: &str| Value::I(r.missed)),
            num!("period_s", r => r.period),
            num!("compute_s", r => r.compute),
        ],
    },
    Channel {
        topic: "/events",
        schema: "faac.Event",
        // The event's own fields are filled in by `McapSink::event`; these getters give the
        // record's clock and phase.
        fields: &[
            clock!(),
            num!("t", r => r.t),
            ("event", Kind::String, |_: &Record, _: &str| Value::S("")),
            ("phase", Kind::Integer, |r: &Record, _: &str| Value::I(r.phase as u64)),
            ("phase_name", Kind::String, |_: &Record, p: &str| Value::S(p)),
            ("detail", Kind::String, |_: &Record, _: &str| Value::S("")),
        ],
    },
];

/// The index of the events channel in [`CHANNELS`].
pub const EVENTS: usize = 5;

/// What the sink hands back when the writer thread is done with it: the open MCAP writer (for
/// the run's last event), or why there is none.
#[derive(Default)]
pub struct McapHandoff {
    state: Option<Open>,
    /// The first error, as said on stderr.
    pub error: Option<String>,
}

impl std::fmt::Debug for McapHandoff {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapHandoff")
            .field("open", &self.state.is_some())
            .field("error", &self.error)
            .finish()
    }
}

/// An open MCAP writer and its channels' ids and sequence numbers.
struct Open {
    writer: mcap::Writer<BufWriter<File>>,
    ids: [u16; 6],
    sequence: [u32; 6],
    buf: Vec<u8>,
    last: Option<Record>,
    phases: Vec<String>,
}

impl Open {
    fn new(file: File, phases: Vec<String>) -> mcap::McapResult<Self> {
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Lz4))
            .chunk_size(Some(CHUNK_BYTES))
            .library(concat!("faac ", env!("CARGO_PKG_VERSION")));
        let mut writer = options.create(BufWriter::with_capacity(1 << 16, file))?;
        let mut ids = [0; 6];
        for (id, ch) in ids.iter_mut().zip(&CHANNELS) {
            let schema = writer.add_schema(ch.schema, "jsonschema", ch.json_schema().as_bytes())?;
            *id = writer.add_channel(schema, ch.topic, "json", &BTreeMap::new())?;
        }
        Ok(Self { writer, ids, sequence: [0; 6], buf: Vec::with_capacity(4096), last: None, phases })
    }

    /// Writes the message in `self.buf` on channel `i` at the clock of `r`.
    fn put(&mut self, i: usize, r: &Record) -> mcap::McapResult<()> {
        self.sequence[i] = self.sequence[i].wrapping_add(1);
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "t >= 0, far below 584 years"
        )]
        let time = (r.t * 1e9).round().max(0.0) as u64;
        let header = mcap::records::MessageHeader {
            channel_id: self.ids[i],
            sequence: self.sequence[i],
            log_time: time,
            publish_time: time,
        };
        self.writer.write_to_known_channel(&header, &self.buf)
    }

    /// The six groups' messages of `r`, and its events.
    fn record(&mut self, r: &Record) -> mcap::McapResult<()> {
        let name = self.name(r.phase);
        for (i, ch) in CHANNELS[..EVENTS].iter().enumerate() {
            self.buf.clear();
            ch.message(r, &name, &mut self.buf)?;
            self.put(i, r)?;
        }
        let last = self.last.replace(*r);
        if last.is_none_or(|l| l.phase != r.phase) {
            self.event(r, &name, "phase_start", "")?;
        }
        if let Some(l) = last {
            if l.out.in_contact != r.out.in_contact {
                self.event(r, &name, if r.out.in_contact { "contact" } else { "contact_lost" }, "")?;
            }
            if r.missed > l.missed {
                self.event(r, &name, "missed", &format!("{} cycles missed", r.missed - l.missed))?;
            }
        }
        Ok(())
    }

    /// Phase `i`'s name as the trace writes it (empty beyond the phases).
    fn name(&self, i: usize) -> String {
        self.phases.get(i).map_or_else(String::new, |n| phase_label(n).into_owned())
    }

    /// An event on `/events` at the clock of `r`.
    fn event(&mut self, r: &Record, phase: &str, event: &str, detail: &str) -> mcap::McapResult<()> {
        self.buf.clear();
        write!(self.buf, "{{\"cycle\":{},\"t\":", r.cycle)?;
        write_value(&mut self.buf, Value::N(r.t))?;
        write!(self.buf, ",\"event\":")?;
        write_value(&mut self.buf, Value::S(event))?;
        write!(self.buf, ",\"phase\":{},\"phase_name\":", r.phase)?;
        write_value(&mut self.buf, Value::S(phase))?;
        write!(self.buf, ",\"detail\":")?;
        write_value(&mut self.buf, Value::S(detail))?;
        self.buf.push(b'}');
        self.put(EVENTS, r)
    }
}

/// The MCAP writer of a run, as a sink of the log writer (module doc).
pub struct McapSink {
    state: Option<Open>,
    handoff: Arc<Mutex<McapHandoff>>,
    error: Option<String>,
}

impl std::fmt::Debug for McapSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapSink").field("open", &self.state.is_some()).field("error", &self.error).finish()
    }
}

impl McapSink {
    /// A sink writing to `file` (the streamed `trace.mcap`), with the run's phase names; the
    /// handoff is where the writer goes when the log writer is done ([`McapSink::finish`]).
    /// A file that cannot be started is reported on stderr and the sink writes nothing.
    pub fn new(file: File, phases: Vec<String>) -> (Self, Arc<Mutex<McapHandoff>>) {
        let handoff = Arc::new(Mutex::new(McapHandoff::default()));
        let mut sink = Self { state: None, handoff: Arc::clone(&handoff), error: None };
        match Open::new(file, phases) {
            Ok(open) => sink.state = Some(open),
            Err(e) => sink.fail(&e),
        }
        (sink, handoff)
    }

    fn fail(&mut self, e: &mcap::McapError) {
        let message = format!("{MCAP_FILE} not written: {e}; the run goes on and trace.csv is whole");
        let _ = crate::stderrln!("{message}");
        self.error = Some(message);
        self.state = None;
    }
}

impl RecordSink for McapSink {
    fn records(&mut self, batch: &[Record]) -> std::io::Result<()> {
        let Some(open) = self.state.as_mut() else { return Ok(()) };
        let result = batch.iter().try_for_each(|r| open.record(r));
        if let Err(e) = result {
            self.fail(&e);
        }
        Ok(())
    }

    /// Hands the writer over for the run's last event ([`close`]); never an error.
    fn finish(&mut self) -> std::io::Result<()> {
        let mut h = self.handoff.lock().unwrap_or_else(PoisonError::into_inner);
        h.state = self.state.take();
        h.error = self.error.take();
        Ok(())
    }
}

/// After the run: writes the `end` event (`outcome`: "completed" or why the run stopped) and
/// the MCAP's summary, flushed to the file. `Err` says why there is no whole MCAP (the sink
/// failed or the writer never handed it over: abandoned, still blocked): the caller drops the
/// file and says so; `trace.csv` is not touched either way.
pub fn close(handoff: &Mutex<McapHandoff>, outcome: &str) -> Result<(), String> {
    let mut h = handoff.try_lock().map_err(|_| "the log writer still holds it".to_string())?;
    if let Some(e) = h.error.take() {
        return Err(e);
    }
    let mut open = h.state.take().ok_or_else(|| "the log writer did not finish it".to_string())?;
    let written = (|| -> mcap::McapResult<()> {
        if let Some(last) = open.last {
            let name = open.name(last.phase);
            open.event(&last, &name, "end", outcome)?;
        }
        open.writer.finish().map(drop)
    })();
    written.map_err(|e| format!("{MCAP_FILE} not written: {e}"))?;
    let mut inner = open.writer.into_inner();
    inner
        .flush()
        .and_then(|()| inner.get_ref().sync_data())
        .map_err(|e| format!("{MCAP_FILE} not written: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faac_control::controller::{Controller, StepInput};
    use nalgebra::{Matrix3, Vector3};

    /// `n` records of a controller stepped over a wavy force, two phases of 100 cycles
    /// alternating, a missed cycle every 1000.
    fn records(n: u64) -> Vec<Record> {
        let cfg = faac_control::variants::config("faac").unwrap();
        let x0 = Vector3::new(0.5, 0.0, 0.2);
        let mut ctl = Controller::new(cfg, x0, Matrix3::identity());
        (0..n)
            .map(|k| {
                let t = k as f64 * 0.002;
                let f_ext = Vector3::new(0.0, 0.0, 10.0 + (t * 7.0).sin());
                let f_d = Vector3::new(0.0, 0.0, 10.0);
                let out = ctl.step(&StepInput { f_ext, x: x0, r_ee: Matrix3::identity(), f_d, x_r: x0 });
                Record {
                    cycle: k,
                    t,
                    timestamp: t + 1.0,
                    phase: (k / 100 % 2) as usize,
                    f_d: 10.0,
                    f_d_vector: f_d.into(),
                    f: f_ext.z,
                    f_ext: f_ext.into(),
                    x: x0.into(),
                    x_r: x0.into(),
                    out,
                    missed: k / 1000,
                    period: 0.002,
                    compute: 1e-6,
                }
            })
            .collect()
    }

    #[test]
    fn every_channel_has_an_object_schema_with_its_fields() {
        for ch in &CHANNELS {
            let s: serde_json::Value = serde_json::from_str(&ch.json_schema()).unwrap();
            assert_eq!(s["type"], "object");
            assert_eq!(s["properties"].as_object().unwrap().len(), ch.fields().count(), "{}", ch.topic);
            assert_eq!(ch.fields().take(2).map(|(n, _)| n).collect::<Vec<_>>(), ["cycle", "t"]);
        }
    }

    #[test]
    fn the_sink_writes_a_file_the_mcap_crate_reads() {
        let file = tempfile::NamedTempFile::new().unwrap();
        let (mut sink, handoff) = McapSink::new(file.reopen().unwrap(), vec!["a".into(), "b, \"c\"".into()]);
        let all = records(2500);
        for batch in all.chunks(256) {
            sink.records(batch).unwrap();
        }
        sink.finish().unwrap();
        close(&handoff, "completed").unwrap();
        let bytes = std::fs::read(file.path()).unwrap();
        let mut per_topic = BTreeMap::<String, u64>::new();
        let mut names = Vec::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            *per_topic.entry(m.channel.topic.clone()).or_default() += 1;
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            if m.channel.topic == "/events" && v["event"] == "phase_start" {
                names.push(v["phase_name"].as_str().unwrap().to_string());
            }
        }
        for ch in &CHANNELS[..EVENTS] {
            assert_eq!(per_topic[ch.topic], 2500, "{}", ch.topic);
        }
        // 25 phase starts, two "missed" events, contact events, the end.
        assert_eq!(names.len(), 25);
        assert_eq!(names[1], "b_ _c_", "the trace's label of the name");
    }

    #[test]
    fn a_file_that_cannot_be_written_never_fails_the_sink() {
        let file = tempfile::NamedTempFile::new().unwrap();
        // Opened read-only: every write to it fails.
        let (mut sink, handoff) = McapSink::new(File::open(file.path()).unwrap(), vec!["a".into()]);
        for batch in records(5000).chunks(256) {
            sink.records(batch).expect("a sink error would stop the run");
        }
        sink.finish().unwrap();
        let err = close(&handoff, "completed").unwrap_err();
        assert!(err.contains("trace.mcap not written") && err.contains("trace.csv is whole"), "{err}");
    }
}
