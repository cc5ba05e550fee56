//! `faac virtual-robot`: serve a simulated UR (RTDE, script port, dashboard) until Ctrl+C.

use std::net::{IpAddr, SocketAddr};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use faac_control::plant::InnerLoopParams;
use faac_ur::rtde::plant::{PaperPlant, TrackingContactPlant, VirtualPlant};
use faac_ur::rtde::server::{Fault, Listen, Model, ServerConfig, VirtualRobot, HOME_POSE};

/// Arguments of `faac virtual-robot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Address to listen on (loopback unless --allow-remote).
    #[arg(long, default_value = "127.0.0.1")]
    listen: IpAddr,
    /// RTDE port.
    #[arg(long, default_value_t = 30004)]
    port: u16,
    /// Script port (the program upload).
    #[arg(long, default_value_t = 30002)]
    script_port: u16,
    /// Dashboard port.
    #[arg(long, default_value_t = 29999)]
    dashboard_port: u16,
    /// Robot model: ur10 (CB3, 3.15, 125 Hz) or ur10e (e-Series, 5.15, 500 Hz).
    #[arg(long, default_value = "ur10e", value_parser = parse_model)]
    model: Model,
    /// Faults to inject, KIND@SECONDS of controller time (drop, stall, protective-stop,
    /// nan-force, force-spike, frozen-timestamp).
    #[arg(long = "fault", value_name = "KIND@SECONDS", num_args = 1..)]
    faults: Vec<Fault>,
    /// One output package per input package instead of real time.
    #[arg(long)]
    lockstep: bool,
    /// Allow listening on a non-loopback address.
    #[arg(long)]
    allow_remote: bool,
    /// Motion model: `paper` (the study's inner loop, Eqs. 17–22, against the contact plane)
    /// or `simple` (20 Hz critically damped tracking against the plane).
    #[arg(long, default_value = "paper", value_parser = ["paper", "simple"])]
    plant: String,
    /// Height of the contact plane, m (default 5 mm below the home pose's z = 0.2 m, within
    /// reach of runtime/examples/polishing.toml's approach).
    #[arg(long, default_value_t = 0.195)]
    surface_z: f64,
    /// Contact stiffness, N/m.
    #[arg(long, default_value_t = 1.0e4)]
    stiffness: f64,
    /// Exit after this many seconds of wall time (default: run until Ctrl+C).
    #[arg(long)]
    seconds: Option<f64>,
}

fn parse_model(s: &str) -> Result<Model, String> {
    Model::from_name(s).ok_or_else(|| format!("unknown model `{s}` (known: ur10, ur10e)"))
}

/// The motion model named `name` at [`HOME_POSE`].
pub fn plant(name: &str, model: Model, surface_z: f64, stiffness: f64) -> Box<dyn VirtualPlant> {
    if name == "simple" {
        Box::new(TrackingContactPlant::new(HOME_POSE, 20.0, surface_z, stiffness))
    } else {
        Box::new(PaperPlant::new(
            HOME_POSE,
            1.0 / model.rate(),
            InnerLoopParams::paper(),
            surface_z,
            stiffness,
        ))
    }
}

/// The stiffest contact plane accepted, N/m: a steel-on-steel contact is about 10⁸ N/m; beyond
/// it the plant's explicit integration at 500 Hz is no model of anything.
const MAX_STIFFNESS: f64 = 1e8;

/// The farthest contact plane accepted, m: a UR10's reach is 1.3 m.
const MAX_SURFACE_Z: f64 = 2.0;

/// Runs `faac virtual-robot`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(0.0..=MAX_STIFFNESS).contains(&args.stiffness) {
        anyhow::bail!("--stiffness {:?}: expected a number in [0, {MAX_STIFFNESS:e}] N/m", args.stiffness);
    }
    if !(-MAX_SURFACE_Z..=MAX_SURFACE_Z).contains(&args.surface_z) {
        anyhow::bail!(
            "--surface-z {:?}: expected a number in [-{MAX_SURFACE_Z}, {MAX_SURFACE_Z}] m",
            args.surface_z
        );
    }
    let serve_for = match args.seconds {
        None => None,
        Some(s) => Some(Duration::try_from_secs_f64(s).map_err(|_| {
            anyhow::anyhow!("--seconds {s:?}: expected a finite number >= 0 (at most 1.8e19)")
        })?),
    };
    let mut config = ServerConfig::new(args.model);
    config.faults = args.faults;
    config.lockstep = args.lockstep;
    config.allow_remote = args.allow_remote;
    config.plant = plant(&args.plant, args.model, args.surface_z, args.stiffness);
    let listen = Listen {
        rtde: SocketAddr::new(args.listen, args.port),
        script: SocketAddr::new(args.listen, args.script_port),
        dashboard: SocketAddr::new(args.listen, args.dashboard_port),
    };
    let (tx, rx) = std::sync::mpsc::channel();
    ctrlc::set_handler(move || {
        let _ = tx.send(());
    })
    .context("cannot install the ctrl+c handler")?;
    let mut robot = VirtualRobot::start(config, listen)?;
    eprintln!(
        "virtual {:?} robot: rtde {}, script {}, dashboard {} (ctrl+c to stop)",
        args.model, robot.rtde_addr, robot.script_addr, robot.dashboard_addr
    );
    match serve_for {
        Some(d) => {
            let _ = rx.recv_timeout(d);
        }
        None => {
            let _ = rx.recv();
        }
    }
    robot.shutdown();
    Ok(ExitCode::SUCCESS)
}
