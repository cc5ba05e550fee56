//! The run's log, streamed to disk in bounded memory.
//!
//! [`LogWriter::start`] allocates everything the log needs before the robot is connected: a
//! queue of [`QUEUE_SECONDS`] of records, a writer thread, a 64 KiB line buffer and the
//! fixed-size accumulators of [`LogStats`]. The control loop sends one [`Record`] per cycle
//! ([`LogQueue::push`], never allocating, never blocking for more than one period); the
//! writer drains the queue every few milliseconds, folds each record into the accumulators
//! (timing histograms, the profile's min/max envelope), and appends it to `trace.csv`
//! ([`trace::write_csv`]) through the buffer, which goes to the sink whenever it holds
//! 64 KiB. Nothing grows with the run's length; the end-of-run metrics read `trace.csv` back
//! ([`trace::TraceColumn`]).
//!
//! Besides `trace.csv`, the writer hands every batch of records to the [`RecordSink`]s of the
//! [`LogConfig`], in the writer thread, never in the control loop: the MCAP file and the live
//! status line of `faac run` are sinks. A sink that fails ends the writer as a failed CSV write
//! does (the run stops with the cause); a sink that must never stop the run (the terminal)
//! ignores its own errors.
//!
//! Records *written* are those whose line the sink has accepted (`write_all` returned); the
//! counter is shared, so it is known even when the writer never finishes. At the end of a run
//! [`LogWriter`]'s thread is waited for at most [`WRITER_WAIT`] and otherwise abandoned
//! (still blocked in a write, say): the run then reports records sent against written.

pub mod stats;
pub mod trace;

use std::io::Write;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{bounded, Receiver, SendTimeoutError, Sender, TryRecvError, TrySendError};

use super::task::{Record, TaskError};
pub use stats::LogStats;

/// Seconds of records the queue holds (2000 records, about 0.6 MB, at 500 Hz). Enough to
/// ride out a writer held up for a few seconds (a slow disk, a page-cache flush); a writer
/// stalled for longer stops the run rather than grow memory, and a bigger queue would only
/// delay that stop.
pub const QUEUE_SECONDS: f64 = 4.0;

/// How long the end of a run waits for the writer to drain the queue and flush, at most.
pub const WRITER_WAIT: Duration = Duration::from_millis(250);

/// The line buffer goes to the sink when it holds this many bytes.
const FLUSH_BYTES: usize = 64 * 1024;

/// Records the writer takes from the queue at a time.
const BATCH: usize = 256;

/// Where the log writer hands every batch of records besides `trace.csv` (in the writer
/// thread: a sink may allocate, block briefly or format text, the control loop never waits on
/// it except through a full queue).
pub trait RecordSink: Send {
    /// The next records, in cycle order. An error ends the writer (and so the run, which stops
    /// the robot) with this cause.
    fn records(&mut self, batch: &[Record]) -> std::io::Result<()>;
    /// After the last record: flush and close. An error is the writer's error.
    fn finish(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// How the log is written.
pub struct LogConfig {
    /// Where `trace.csv` goes, already opened (refuse a non-regular file before this);
    /// `None` writes no CSV (the accumulators are still kept).
    pub csv: Option<Box<dyn Write + Send>>,
    /// Queue capacity in records; `None` for [`QUEUE_SECONDS`] of records.
    pub capacity: Option<usize>,
    /// Phase names: the trace's `phase_name` column, and the per-phase accumulators (one per
    /// name; a record of a phase beyond them is folded into the run's totals only).
    pub phase_names: Vec<String>,
    /// The other consumers of the records (MCAP, status line), in order.
    pub sinks: Vec<Box<dyn RecordSink>>,
}

impl std::fmt::Debug for LogConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogConfig")
            .field("csv", &self.csv.is_some())
            .field("capacity", &self.capacity)
            .field("phase_names", &self.phase_names)
            .field("sinks", &self.sinks.len())
            .finish()
    }
}

/// What the writer thread and the loop share.
#[derive(Debug)]
struct Shared {
    /// Records whose line the sink accepted (or, with no CSV, that were folded).
    written: AtomicU64,
    /// The accumulators; the writer holds the lock only while folding, never during I/O.
    stats: Mutex<LogStats>,
}

/// What the log did, as known when [`run_task`](super::task::run_task) returns.
#[derive(Debug, Clone, PartialEq)]
pub struct LogSummary {
    /// Records written (see the module doc).
    pub written: u64,
    /// The accumulators (every record the writer received, written or not).
    pub stats: LogStats,
    /// The writer thread finished within [`WRITER_WAIT`] of the loop's end.
    pub finished: bool,
    /// Wall time the end of the run waited for the writer, at most [`WRITER_WAIT`] plus 1 ms.
    pub wait: Duration,
}

/// A started log writer: the queue's sending side and the thread. Start it before connecting
/// to the robot; [`run_task`](super::task::run_task) consumes it.
#[derive(Debug)]
pub struct LogWriter {
    tx: Sender<Record>,
    handle: JoinHandle<std::io::Result<()>>,
    shared: Arc<Shared>,
    capacity: usize,
}

impl LogWriter {
    /// Allocates the queue and the accumulators and starts the writer thread, for a robot of
    /// control period `period` (s).
    pub fn start(config: LogConfig, period: f64) -> std::io::Result<Self> {
        let period = if period.is_finite() && period > 0.0 { period } else { 0.002 };
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "clamped below")]
        let default = (QUEUE_SECONDS / period).ceil().min(1e6) as usize;
        let capacity = config.capacity.unwrap_or(default).max(1);
        let (tx, rx) = bounded(capacity);
        // The writer drains the queue at least four times while it could fill, and every 10 ms at most.
        #[allow(clippy::cast_precision_loss, reason = "a queue capacity")]
        let poll = Duration::from_secs_f64((capacity as f64 * period / 4.0).min(0.01));
        let shared = Arc::new(Shared {
            written: AtomicU64::new(0),
            stats: Mutex::new(LogStats::new(config.phase_names.len())),
        });
        let theirs = Arc::clone(&shared);
        let handle = std::thread::Builder::new()
            .name("faac-log".into())
            .spawn(move || writer(&rx, config, &theirs, poll))?;
        Ok(Self { tx, handle, shared, capacity })
    }

    /// Queue capacity, records.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The loop's side (the queue) and the rest, to finish with.
    pub(crate) fn split(self, wait: Duration) -> (LogQueue, PendingLog) {
        let queue = LogQueue { tx: self.tx, wait, sent: 0, error: None };
        (queue, PendingLog { handle: self.handle, shared: self.shared })
    }
}

/// The writer thread and the shared state, after the loop took the queue.
pub(crate) struct PendingLog {
    handle: JoinHandle<std::io::Result<()>>,
    shared: Arc<Shared>,
}

/// How the writer ended.
pub(crate) enum WriterEnd {
    /// Wrote everything it received and flushed.
    Done,
    /// A write failed (a full disk, a closed pipe): the cause.
    Failed(std::io::Error),
    /// The thread panicked.
    Panicked,
    /// Still running at the deadline (blocked in a write); abandoned.
    Stalled,
}

impl PendingLog {
    /// Waits for the writer until `deadline` at most (the queue's sender must be dropped
    /// first, so that the writer sees the end), and reads the shared state.
    pub(crate) fn finish(self, deadline: Instant) -> (LogSummary, WriterEnd) {
        let started = Instant::now();
        while !self.handle.is_finished() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(1));
        }
        let end = if self.handle.is_finished() {
            match self.handle.join() {
                Ok(Ok(())) => WriterEnd::Done,
                Ok(Err(e)) => WriterEnd::Failed(e),
                Err(_) => WriterEnd::Panicked,
            }
        } else {
            WriterEnd::Stalled
        };
        let stats = self.shared.stats.lock().unwrap_or_else(PoisonError::into_inner).clone();
        let written = self.shared.written.load(Ordering::SeqCst);
        let finished = !matches!(end, WriterEnd::Stalled);
        let summary = LogSummary { written, stats, finished, wait: started.elapsed() };
        (summary, end)
    }
}

/// The loop's side of the log queue.
pub(crate) struct LogQueue {
    tx: Sender<Record>,
    /// The longest wait for room in a full queue: one control period.
    wait: Duration,
    /// Records queued.
    pub(crate) sent: u64,
    /// Why the last record could not be queued.
    pub(crate) error: Option<TaskError>,
}

impl LogQueue {
    /// Closes the queue (the writer then drains what is left and ends): the records sent and
    /// why the last one could not be, if so.
    pub(crate) fn close(self) -> (u64, Option<TaskError>) {
        (self.sent, self.error)
    }

    /// Queues `record`; `false` (and the reason kept) when the queue stayed full for
    /// [`LogQueue::wait`] or the writer is gone.
    pub(crate) fn push(&mut self, record: Record) -> bool {
        let cycle = record.cycle;
        let queued = match self.tx.try_send(record) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(r)) => match self.tx.send_timeout(r, self.wait) {
                Ok(()) => Ok(()),
                Err(SendTimeoutError::Timeout(_)) => Err(TaskError::LogQueueFull { cycle }),
                Err(SendTimeoutError::Disconnected(_)) => Err(TaskError::LogWriterGone { cycle }),
            },
            Err(TrySendError::Disconnected(_)) => Err(TaskError::LogWriterGone { cycle }),
        };
        match queued {
            Ok(()) => {
                self.sent += 1;
                true
            }
            Err(e) => {
                self.error = Some(e);
                false
            }
        }
    }
}

/// Takes up to [`BATCH`] records; `true` when the queue's sender is gone and it is empty.
fn drain(rx: &Receiver<Record>, batch: &mut Vec<Record>) -> bool {
    batch.clear();
    while batch.len() < BATCH {
        match rx.try_recv() {
            Ok(r) => batch.push(r),
            Err(TryRecvError::Empty) => return false,
            Err(TryRecvError::Disconnected) => return batch.is_empty(),
        }
    }
    false
}

/// Drains the queue every `poll` (records are never waited for one by one, so the control
/// loop's `try_send` never has to wake this thread: no futex call in the loop, and one wake-up
/// here per `poll` instead of one per cycle).
fn writer(rx: &Receiver<Record>, config: LogConfig, shared: &Shared, poll: Duration) -> std::io::Result<()> {
    let LogConfig { csv: mut sink, phase_names, mut sinks, .. } = config;
    let mut batch = Vec::with_capacity(BATCH);
    let mut buf: Vec<u8> = Vec::with_capacity(FLUSH_BYTES + 4096);
    let mut pending = 0;
    writeln!(buf, "{}", trace::CSV_HEADER)?;
    let result = (|| -> std::io::Result<()> {
        loop {
            if drain(rx, &mut batch) {
                break;
            }
            if batch.is_empty() {
                std::thread::sleep(poll);
                continue;
            }
            {
                let mut stats = shared.stats.lock().unwrap_or_else(PoisonError::into_inner);
                batch.iter().for_each(|r| stats.fold(r));
            }
            for s in &mut sinks {
                s.records(&batch)?;
            }
            let Some(w) = sink.as_mut() else {
                shared.written.fetch_add(batch.len() as u64, Ordering::SeqCst);
                continue;
            };
            for r in &batch {
                trace::write_csv(&mut buf, r, &phase_names)?;
                pending += 1;
                if buf.len() >= FLUSH_BYTES {
                    w.write_all(&buf)?;
                    buf.clear();
                    shared.written.fetch_add(pending, Ordering::SeqCst);
                    pending = 0;
                }
            }
        }
        if let Some(w) = sink.as_mut() {
            w.write_all(&buf)?;
            w.flush()?;
            shared.written.fetch_add(pending, Ordering::SeqCst);
        }
        Ok(())
    })();
    // Every sink is finished, also after an error, so that each closes what it holds; the
    // first error is the writer's.
    let finished = sinks.iter_mut().map(|s| s.finish()).fold(Ok(()), Result::and);
    result.and(finished)
}
