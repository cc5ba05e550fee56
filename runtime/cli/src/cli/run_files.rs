//! The files `faac run` writes besides the trace, the metrics and the figures: `trace.mcap`
//! ([`faac_cli::run_mcap`]) and the replay record ([`faac_cli::run_record`]: `replay.json`,
//! `run.toml`, the rules file). Kept apart from `run.rs` so that the run's control path stays
//! as it is.

use std::sync::{Arc, Mutex};

use faac_cli::engine::Engine;
use faac_cli::out_dir::{OutDir, Streaming};
use faac_cli::run_config::RunConfig;
use faac_cli::run_mcap::{McapHandoff, McapSink, MCAP_FILE};
use faac_cli::run_record::{rules_file_name, PhaseRecord, RunRecord, CONFIG_FILE, FORMAT, RECORD_FILE};
use faac_cli::stderrln;
use faac_control::config::ControllerConfig;
use faac_ur::robot::task::{RecordSink, TaskRun};

/// The names besides `OUTPUTS` that a run writes (refused up front unless absent or a regular
/// file). The rules copy is checked when it is written (its extension is the file's).
pub const RECORD_OUTPUTS: [&str; 3] = [MCAP_FILE, RECORD_FILE, CONFIG_FILE];

/// The sources a replay needs: the configuration's text and, with `--rules`, the rules file
/// (its name as given and its text).
#[derive(Debug, Clone, Default)]
pub struct RunSources {
    config: String,
    rules: Option<(String, String)>,
    /// [`RunRecord::command_line`].
    pub command_line: Vec<String>,
}

impl RunSources {
    /// The sources of a run of `config_text` on `engine`.
    pub fn new(config_text: String, engine: &Engine) -> Self {
        let rules = match engine {
            Engine::Compiled => None,
            Engine::Reference(r) => Some((r.name.clone(), r.text.clone())),
        };
        Self { config: config_text, rules, command_line: Vec::new() }
    }
}

/// The streamed `trace.mcap` and where its writer comes back at the end.
#[derive(Debug)]
pub struct RunMcap {
    file: Streaming,
    handoff: Arc<Mutex<McapHandoff>>,
}

impl RunMcap {
    /// Opens `trace.mcap` (a temporary file beside its name) and adds its sink to `sinks`; a
    /// file that cannot be opened is said on stderr and the run goes on without it.
    pub fn start(
        dir: &mut OutDir,
        phases: Vec<String>,
        sinks: &mut Vec<Box<dyn RecordSink>>,
    ) -> Option<Self> {
        let opened = dir.stream(MCAP_FILE).and_then(|s| s.file().map(|f| (s, f)));
        match opened {
            Ok((file, handle)) => {
                let (sink, handoff) = McapSink::new(handle, phases);
                sinks.push(Box::new(sink));
                Some(Self { file, handoff })
            }
            Err(e) => {
                let _ = stderrln!("{MCAP_FILE} not written: {e}; the run goes on and trace.csv is whole");
                None
            }
        }
    }

    /// Ends the MCAP with the run's `outcome` and names it `trace.mcap`; a failure is said on
    /// stderr and the file dropped, never an error of the run (trace.csv is already named).
    pub fn commit(self, dir: &mut OutDir, outcome: &str) {
        let result = faac_cli::run_mcap::close(&self.handoff, outcome).and_then(|()| {
            self.file.commit(dir).map(drop).map_err(|e| format!("{MCAP_FILE} not written: {e}"))
        });
        if let Err(e) = result {
            let _ = stderrln!("{e}; trace.csv is whole");
        }
    }
}

/// Writes the replay record of `run`: `replay.json`, `run.toml` and the rules copy (with
/// `--rules`). Nothing when no cycle ran (there is nothing to replay).
pub fn record_run(
    dir: &mut OutDir,
    sources: &RunSources,
    config: &RunConfig,
    cfg: &ControllerConfig,
    run: &TaskRun,
) -> anyhow::Result<()> {
    let Some(start) = run.start else { return Ok(()) };
    let task = config.task(cfg.params.sample_time);
    let phases = task
        .boundaries()
        .into_iter()
        .zip(&task.phases)
        .map(|((start, cycles), p)| PhaseRecord { name: p.name.clone(), start, cycles, contact: p.contact })
        .collect();
    let rules = sources.rules.as_ref().map(|(name, _)| rules_file_name(std::path::Path::new(name)));
    let record = RunRecord {
        format: FORMAT,
        controller: config.controller.clone(),
        rules: rules.clone(),
        faac_version: env!("CARGO_PKG_VERSION").into(),
        sample_time: cfg.params.sample_time,
        x0: start.x0,
        rotation: start.rotation,
        r_ee: start.r_ee,
        records: run.log.written,
        phases,
        command_line: sources.command_line.clone(),
    };
    dir.write_bytes(RECORD_FILE, serde_json::to_string_pretty(&record)?.as_bytes())?;
    if !sources.config.is_empty() {
        dir.write_bytes(CONFIG_FILE, sources.config.as_bytes())?;
    }
    if let (Some(name), Some((_, text))) = (rules, &sources.rules) {
        dir.write_bytes(&name, text.as_bytes())?;
    }
    Ok(())
}
