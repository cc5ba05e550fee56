//! `faac virtual-robot`: serve a simulated UR (RTDE, script port, dashboard) until Ctrl+C,
//! SIGTERM or SIGHUP (each shuts the servers down in order).

use std::net::{IpAddr, SocketAddr};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context;
use faac_cli::virtual_world::{parse_band, Band, SurfaceKind, World, WorldOptions, MAX_NOISE};
use faac_ur::rtde::netft_server::{NetFtServerConfig, SensorFault, VirtualNetFt};
use faac_ur::rtde::plant::{PaperPlant, SensedPlant, TrackingContactPlant, VirtualPlant};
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
    /// Robot model: ur3, ur5, ur10 (CB3, software 3.15, 125 Hz), ur3e, ur5e, ur10e, ur16e, ur20,
    /// ur30 (e-Series, software 5.15, 500 Hz); docs/deploy.md tables their reach and payload.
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
    /// Contact surface: `polish` (the study's polishing pass, Table 9: a 15 mm crown over 0.6 m
    /// and a 4 mm wheel-arch lip at 0.42 m, 4× stiffer), `flat`, `crown[:SAGITTA]`,
    /// `lip[:HEIGHT]` or `step[:DEPTH]` (the mechanisms experiment's 3 mm step), sizes in m;
    /// the profile runs along +y from --surface-start (docs/deploy.md). Default: polish with the
    /// paper plant, flat with `--plant simple`.
    #[arg(long, value_parser = SurfaceKind::parse)]
    surface: Option<SurfaceKind>,
    /// Height of the surface at its start, m (default 2 mm, the study's approach gap, below the
    /// home pose's z = 0.2 m).
    #[arg(long, default_value_t = 0.198)]
    surface_z: f64,
    /// The y at which the surface's profile starts (s = 0), m: the home pose's y by default.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    surface_start: f64,
    /// Contact stiffness, N/m (default: the scenario's, 3·10⁴ N/m for polish, crown, lip and
    /// flat, 10⁴ N/m for step).
    #[arg(long)]
    stiffness: Option<f64>,
    /// White Gaussian noise σ per force axis, N, [0, 40]: the study's measured sensor instead of
    /// the polishing pass's Case C (uniform ±2 N per axis, 50 Hz low-pass).
    #[arg(long, value_name = "SIGMA", value_parser = parse_sigma)]
    sensor_noise: Option<f64>,
    /// Band-limited noise of the measured sensor, SIGMA@HZ (N, Hz; hardware-like: 0.3@10).
    #[arg(long, value_name = "SIGMA@HZ", value_parser = parse_band)]
    sensor_band: Option<Band>,
    /// First-order low-pass of the measured sensor, Hz (none by default).
    #[arg(long, value_name = "HZ", value_parser = parse_hz)]
    sensor_lowpass: Option<f64>,
    /// Command latency of servoj, samples (0, the paper's plant; a UR10e's servoj lags by about
    /// 17, hardware.md §2).
    #[arg(long, default_value_t = 0, value_name = "N", value_parser = parse_latency)]
    latency: usize,
    /// Noise seed of the sensor (the study's first seed by default).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Exit after this many seconds of wall time (default: run until Ctrl+C).
    #[arg(long)]
    seconds: Option<f64>,
    /// Also serve a virtual ATI Net F/T (RDT over UDP) on this port (49152 on a real sensor),
    /// streaming the plant's contact wrench in the sensor frame at 1 kHz.
    #[arg(long)]
    netft_port: Option<u16>,
    /// The virtual Net F/T's bias, added in the sensor frame (Fx, Fy, Fz in N), which zeroing
    /// must remove: three numbers separated by commas or spaces.
    #[arg(long, value_name = "FX,FY,FZ", default_value = "0,0,0", value_parser = parse_triple, allow_hyphen_values = true)]
    netft_bias: [f64; 3],
    /// The virtual Net F/T's uniform noise amplitude per force component, N, [0, 100].
    #[arg(long, default_value_t = 0.0)]
    netft_noise: f64,
    /// The sensor frame's rotation vector in the tool frame (rx, ry, rz), rad, three numbers
    /// separated by commas or spaces; the run config's `[force] sensor_rotation` must say the
    /// same.
    #[arg(long, value_name = "RX,RY,RZ", default_value = "0,0,0", value_parser = parse_triple, allow_hyphen_values = true)]
    netft_rotation: [f64; 3],
    /// A fault of the virtual Net F/T, KIND@SECONDS after the first start request (silent,
    /// status, repeat).
    #[arg(long, value_name = "KIND@SECONDS", value_parser = parse_sensor_fault)]
    netft_fault: Vec<(f64, SensorFault)>,
}

/// `--sensor-noise`: σ in [0, MAX_NOISE] N.
fn parse_sigma(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}`: expected σ in N"))?;
    if v.is_finite() && (0.0..=MAX_NOISE).contains(&v) {
        Ok(v)
    } else {
        Err(format!("`{s}`: σ must be in [0, {MAX_NOISE}] N"))
    }
}

/// `--sensor-lowpass`: a positive finite corner, Hz.
fn parse_hz(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}`: expected a frequency in Hz"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("`{s}`: the corner must be a positive number of Hz"))
    }
}

/// `--latency`: at most [`MAX_LATENCY`] samples.
fn parse_latency(s: &str) -> Result<usize, String> {
    let v: usize = s.parse().map_err(|_| format!("`{s}`: expected a whole number of samples"))?;
    if v <= MAX_LATENCY {
        Ok(v)
    } else {
        Err(format!("`{s}`: at most {MAX_LATENCY} samples (2 s at 500 Hz)"))
    }
}

/// The longest servoj latency accepted, samples: 2 s at 500 Hz, far beyond the ≈ 60 samples of
/// servoj with a 0.1 s lookahead (hardware.md §2).
const MAX_LATENCY: usize = 1000;

/// Three finite numbers separated by commas, spaces or both (`0,0,0`, `0 0 0`, `1, -2, 3`).
fn parse_triple(s: &str) -> Result<[f64; 3], String> {
    let bad = || format!("`{s}`: expected three finite numbers, X,Y,Z (or X Y Z)");
    let parts: Vec<&str> =
        s.split(|c: char| c == ',' || c.is_whitespace()).filter(|p| !p.is_empty()).collect();
    let [x, y, z] = parts.as_slice() else { return Err(bad()) };
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip([x, y, z]) {
        *o = p.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(bad)?;
    }
    Ok(out)
}

fn parse_sensor_fault(s: &str) -> Result<(f64, SensorFault), String> {
    let (kind, at) = s.split_once('@').ok_or_else(|| format!("`{s}`: expected KIND@SECONDS"))?;
    let fault = SensorFault::from_name(kind)
        .ok_or_else(|| format!("unknown Net F/T fault `{kind}` (known: silent, status, repeat)"))?;
    let at: f64 = at.parse().map_err(|_| format!("`{at}`: expected seconds"))?;
    if !(at.is_finite() && at >= 0.0) {
        return Err(format!("`{at}`: expected seconds >= 0"));
    }
    Ok((at, fault))
}

/// The virtual Net F/T of `args`, fed by `robot`'s plant, if `--netft-port` is given.
fn netft(args: &Args, robot: &VirtualRobot) -> anyhow::Result<Option<VirtualNetFt>> {
    let Some(port) = args.netft_port else {
        return Ok(None);
    };
    if !(0.0..=100.0).contains(&args.netft_noise) {
        anyhow::bail!("--netft-noise {} must be in [0, 100] N", args.netft_noise);
    }
    let b = &args.netft_bias;
    let r = &args.netft_rotation;
    let config = NetFtServerConfig {
        bias: [b[0], b[1], b[2], 0.0, 0.0, 0.0],
        noise: args.netft_noise,
        sensor_rotation: [r[0], r[1], r[2]],
        faults: args.netft_fault.clone(),
        ..NetFtServerConfig::default()
    };
    let vs = VirtualNetFt::start(SocketAddr::new(args.listen, port), config, Box::new(robot.contact()))?;
    Ok(Some(vs))
}

fn parse_model(s: &str) -> Result<Model, String> {
    Model::from_name(s).ok_or_else(|| format!("unknown model `{s}` (known: {})", Model::names()))
}

/// The world options of `args`.
fn world_options(args: &Args) -> WorldOptions {
    let simple = args.plant == "simple";
    WorldOptions {
        surface: args.surface.unwrap_or(if simple { SurfaceKind::Flat } else { SurfaceKind::Polish }),
        surface_z: args.surface_z,
        start_y: args.surface_start,
        stiffness: args.stiffness,
        sensor_noise: args.sensor_noise,
        sensor_band: args.sensor_band,
        sensor_lowpass: args.sensor_lowpass,
        latency: args.latency,
        seed: args.seed,
    }
}

/// The motion model named `name` at [`HOME_POSE`] in `world`, read through its sensor.
pub fn plant(name: &str, model: Model, world: &World) -> Box<dyn VirtualPlant> {
    let ts = 1.0 / model.rate();
    let inner: Box<dyn VirtualPlant> = if name == "simple" {
        let (z, k) = (world.surface.point.z, world.surface.stiffness);
        Box::new(TrackingContactPlant::new(HOME_POSE, 20.0, z, k))
    } else {
        Box::new(PaperPlant::on_surface(HOME_POSE, ts, world.plant, world.surface.clone()))
    };
    Box::new(SensedPlant::new(inner, world.sensor(ts)))
}

/// The stiffest contact accepted, N/m: a steel-on-steel contact is about 10⁸ N/m; beyond
/// it the plant's explicit integration at 500 Hz is no model of anything.
const MAX_STIFFNESS: f64 = 1e8;

/// The farthest contact plane accepted, m: a UR10's reach is 1.3 m.
const MAX_SURFACE_Z: f64 = 2.0;

/// Checks the world options of `args` and builds the world; the message names the option.
fn world(args: &Args) -> anyhow::Result<World> {
    if let Some(k) = args.stiffness {
        if !(0.0..=MAX_STIFFNESS).contains(&k) {
            anyhow::bail!("--stiffness {k:?}: expected a number in [0, {MAX_STIFFNESS:e}] N/m");
        }
    }
    for (name, v) in [("--surface-z", args.surface_z), ("--surface-start", args.surface_start)] {
        if !(-MAX_SURFACE_Z..=MAX_SURFACE_Z).contains(&v) {
            anyhow::bail!("{name} {v:?}: expected a number in [-{MAX_SURFACE_Z}, {MAX_SURFACE_Z}] m");
        }
    }
    let o = world_options(args);
    if args.plant == "simple" && (o.surface != SurfaceKind::Flat || o.latency > 0) {
        anyhow::bail!("--plant simple has a flat surface and no latency: use the paper plant for --surface and --latency");
    }
    World::new(&o, 1.0 / args.model.rate()).map_err(|e| anyhow::anyhow!(e))
}

/// One line naming the world the robot serves.
fn describe(args: &Args, w: &World) -> String {
    let o = world_options(args);
    let sensor = match w.sensing {
        faac_control::plant::SensingCase::Measured => format!(
            "measured sensor σ {} N{}{}",
            w.sensor.sigma,
            o.sensor_band
                .map_or(String::new(), |b| format!(" + band-limited σ {} N at {} Hz", b.sigma, b.hz)),
            o.sensor_lowpass.map_or(String::new(), |hz| format!(", {hz} Hz low-pass"))
        ),
        c => format!(
            "Case {} ({})",
            faac_cli::study::setup::scenarios::case_letter(c),
            faac_cli::study::setup::scenarios::case_description(c)
        ),
    };
    format!(
        "{} plant, surface {:?} from y = {} m at z = {} m, k_e {:.3e} N/m, {}, latency {} samples, seed {}",
        args.plant, o.surface, o.start_y, o.surface_z, w.surface.stiffness, sensor, o.latency, o.seed
    )
}

/// Runs `faac virtual-robot`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let world = world(&args)?;
    let serve_for = match args.seconds {
        None => None,
        Some(s) => Some(Duration::try_from_secs_f64(s).map_err(|_| {
            anyhow::anyhow!("--seconds {s:?}: expected a finite number >= 0 (at most 1.8e19)")
        })?),
    };
    let mut config = ServerConfig::new(args.model);
    config.faults = args.faults.clone();
    config.lockstep = args.lockstep;
    config.allow_remote = args.allow_remote;
    config.plant = plant(&args.plant, args.model, &world);
    let listen = Listen {
        rtde: SocketAddr::new(args.listen, args.port),
        script: SocketAddr::new(args.listen, args.script_port),
        dashboard: SocketAddr::new(args.listen, args.dashboard_port),
    };
    let (tx, rx) = std::sync::mpsc::channel();
    let mut signals = signal_hook::iterator::Signals::new([
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
    ])
    .context("cannot install the handlers of SIGINT, SIGTERM and SIGHUP")?;
    std::thread::spawn(move || {
        if signals.forever().next().is_some() {
            let _ = tx.send(());
        }
    });
    let mut robot = VirtualRobot::start(config, listen)?;
    let sensor = netft(&args, &robot)?;
    faac_cli::stderrln!(
        "virtual {:?} robot: rtde {}, script {}, dashboard {}{} (ctrl+c, SIGTERM or SIGHUP to stop)",
        args.model,
        robot.rtde_addr,
        robot.script_addr,
        robot.dashboard_addr,
        sensor.as_ref().map_or(String::new(), |s| format!(", Net F/T {}", s.addr))
    )?;
    faac_cli::stderrln!("virtual robot: world: {}", describe(&args, &world))?;
    match serve_for {
        Some(d) => {
            let _ = rx.recv_timeout(d);
        }
        None => {
            let _ = rx.recv();
        }
    }
    drop(sensor);
    robot.shutdown();
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::parse_triple;

    /// The help's own default (`0,0,0`), the form clap used to print (`0 0 0`), and mixed
    /// separators are accepted; anything but three finite numbers is refused.
    #[test]
    fn a_triple_takes_commas_or_spaces() {
        for ok in ["0,0,0", "0 0 0", "1, -2, 3.5", " -1e-3 2 3 "] {
            assert!(parse_triple(ok).is_ok(), "{ok}");
        }
        assert_eq!(parse_triple("1, -2, 3.5"), Ok([1.0, -2.0, 3.5]));
        for bad in ["", "0,0", "0,0,0,0", "a,b,c", "1,NaN,2", "1,inf,2"] {
            assert!(parse_triple(bad).unwrap_err().contains("three finite numbers"), "{bad}");
        }
    }
}
