//! The controlled stop is safe by construction (issue #12, item 1), as a property: for random
//! valid limits, random laws (the FAAC controller's task loop, or an adversarial law that
//! jumps, turns, leaves the box or sends NaN), every fault kind of the virtual robot, an
//! external stop (Ctrl+C) or none, at random times, against the lockstep virtual robot over
//! RTDE on loopback:
//!
//! 1. every target that reaches the robot is finite and inside the workspace box;
//! 2. every target is within `max_step` and `max_rotation_step` of the one before it (of the
//!    robot's pose, for the first);
//! 3. after a safety stop the targets are the ramp: at most `ramp_cycles` of them, the k-th
//!    step at most (1 − k/(n+1)) times the last accepted step, the orientation held; never
//!    the pre-stop velocity, never a jump;
//! 4. the robot program is stopped exactly after the last target (nothing is sent after the
//!    stop command), and the loop returns within a second of the last law target (plus one
//!    stale-data wait when the fault is a stalled link);
//! 5. a stop names its limit and reaches the log; nothing panics.
//!
//! `FAAC_STOP_CASES` sets the number of cases (default 1000).

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::rtde_common::SharedLog;
use faac_ur::robot::rtde_robot::{RtdeRobot, RtdeRobotConfig};
use faac_ur::robot::safety::{rotation_angle, Limits, SafeRobot, StopCause, StopRequest};
use faac_ur::robot::task::{run_task, ForceSource, LogConfig, LogWriter, Phase, Task};
use faac_ur::robot::{run_loop, Pose, Robot, RobotError, RobotState, RUNTIME_PLAYING};
use faac_ur::rtde::plant::TrackingContactPlant;
use faac_ur::rtde::server::{Fault, FaultKind, Model, ServerConfig, VirtualRobot, HOME_POSE};
use nalgebra::Vector3;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What reached the robot, in order.
#[derive(Debug, Clone, Copy)]
enum Event {
    Target(Pose, Instant),
    Hold,
    Stop,
}

/// Records every call that reaches the real robot (below the safety layer), and raises the
/// Ctrl+C flag once `external_at` targets have gone out.
struct Recorder {
    inner: RtdeRobot,
    events: Arc<Mutex<Vec<Event>>>,
    first_pose: Option<Pose>,
    targets: u64,
    external_at: u64,
    flag: Arc<StopRequest>,
}

impl Robot for Recorder {
    fn read_state(&mut self) -> Result<RobotState, RobotError> {
        let s = self.inner.read_state()?;
        self.first_pose.get_or_insert(s.tcp_pose);
        Ok(s)
    }

    fn send_target(&mut self, pose: &Pose) -> Result<(), RobotError> {
        self.events.lock().unwrap().push(Event::Target(*pose, Instant::now()));
        self.targets += 1;
        if self.targets == self.external_at {
            self.flag.request(StopCause::Interrupt);
        }
        self.inner.send_target(pose)
    }

    fn send_hold(&mut self) -> Result<(), RobotError> {
        self.events.lock().unwrap().push(Event::Hold);
        self.inner.send_hold()
    }

    fn stop(&mut self) -> Result<(), RobotError> {
        self.events.lock().unwrap().push(Event::Stop);
        self.inner.stop()
    }

    fn period(&self) -> f64 {
        self.inner.period()
    }
}

/// How the stop is provoked.
#[derive(Debug, Clone, Copy)]
enum Trigger {
    /// A fault of the virtual robot at this controller time, s.
    Fault(FaultKind, f64),
    /// The Ctrl+C flag, set at this cycle.
    External(u64),
    /// None: the run ends on its own (or on a limit the law or the plant reaches).
    Nothing,
}

/// Who commands the targets.
#[derive(Debug, Clone, Copy)]
enum Law {
    /// `run_task` with the shipped variant for the model, F_d along z, against a plane.
    Faac { f_d: f64, surface_below: f64 },
    /// A random walk with one violation (a jump, a turn, a target outside the box, or NaN)
    /// at `at`, seeded.
    Adversarial { seed: u64, at: u64 },
}

#[derive(Debug, Clone)]
struct Case {
    model: Model,
    limits: Limits,
    trigger: Trigger,
    law: Law,
    cycles: u64,
}

fn limits() -> impl Strategy<Value = Limits> {
    (
        prop::array::uniform3(0.01f64..0.4),
        prop::array::uniform3(0.01f64..0.4),
        0.05f64..1.0,
        2e-4f64..5e-3,
        1e-3f64..0.05,
        20.0f64..500.0,
        1u32..=10,
        0u32..=25,
    )
        .prop_map(|(below, above, speed, step, turn, force, frozen, ramp)| Limits {
            workspace_min: [HOME_POSE[0] - below[0], HOME_POSE[1] - below[1], HOME_POSE[2] - below[2]],
            workspace_max: [HOME_POSE[0] + above[0], HOME_POSE[1] + above[1], HOME_POSE[2] + above[2]],
            max_tcp_speed: speed,
            max_step: step,
            max_rotation_step: turn,
            max_force: force,
            frozen_cycles: frozen,
            ramp_cycles: ramp,
            require_program: true,
        })
}

fn case() -> impl Strategy<Value = Case> {
    let trigger = prop_oneof![
        6 => (0..FaultKind::ALL.len(), 0.0f64..0.6).prop_map(|(k, at)| Trigger::Fault(FaultKind::ALL[k], at)),
        1 => (0u64..250).prop_map(Trigger::External),
        1 => Just(Trigger::Nothing),
    ];
    let law = prop_oneof![
        (2.0f64..40.0, 0.0f64..4e-3).prop_map(|(f_d, surface_below)| Law::Faac { f_d, surface_below }),
        (any::<u64>(), 0u64..300).prop_map(|(seed, at)| Law::Adversarial { seed, at }),
    ];
    (prop_oneof![3 => Just(Model::Ur10e), 1 => Just(Model::Ur10)], limits(), trigger, law, 50u64..400)
        .prop_map(|(model, limits, trigger, law, cycles)| Case { model, limits, trigger, law, cycles })
}

/// The adversarial law: small random steps within the limits, and at cycle `at` one
/// violation of a kind drawn from the seed.
fn adversarial(seed: u64, at: u64, limits: &Limits) -> impl FnMut(&RobotState) -> Option<Pose> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let kind = rng.gen_range(0..5u8);
    let (step, turn) = (limits.max_step, limits.max_rotation_step);
    let (lo, hi) = (limits.workspace_min, limits.workspace_max);
    let mut k = 0u64;
    let mut last: Option<Pose> = None;
    move |s: &RobotState| {
        let mut p = last.unwrap_or(s.tcp_pose);
        if k == at {
            match kind {
                0 => p[0] += 10.0 * step, // a jump
                1 => p[4] += 20.0 * turn, // a turn
                2 => p[2] = lo[2] - 0.01, // below the box
                3 => p[1] = f64::NAN,     // NaN
                _ => p[0] = hi[0] + 1.0,  // far outside
            }
        } else {
            for x in &mut p[..3] {
                *x += rng.gen_range(-0.9..0.9) * step / 3f64.sqrt();
            }
            for (x, (l, h)) in p[..3].iter_mut().zip(lo.iter().zip(&hi)) {
                *x = x.clamp(*l, *h);
            }
        }
        k += 1;
        last = Some(p);
        Some(p)
    }
}

const STALE_AFTER: Duration = Duration::from_millis(100);

/// Runs one case; returns the events, the first pose, the safety stop (if any), the log,
/// whether the link could still carry a stop command, and the wall time of the run.
fn run_case(c: &Case) -> (Vec<Event>, Pose, Option<faac_ur::robot::safety::StopReport>, String, Instant) {
    let mut sc = ServerConfig::new(c.model);
    sc.lockstep = true;
    let surface_z = match c.law {
        Law::Faac { surface_below, .. } => HOME_POSE[2] - surface_below,
        Law::Adversarial { .. } => HOME_POSE[2] - 0.05,
    };
    sc.plant = Box::new(TrackingContactPlant::new(HOME_POSE, 20.0, surface_z, 1.0e4));
    let vr = VirtualRobot::start(sc, crate::rtde_common::loopback()).unwrap();
    let mut rc = RtdeRobotConfig::new(vr.rtde_addr, Some(vr.script_addr));
    rc.stale_after = Some(STALE_AFTER);
    rc.start_cycles = 800;
    let inner = RtdeRobot::connect(rc).expect("connect");
    // The pose before the run: what the first target is checked against when no state came
    // (a fault at the first cycle).
    let at_connect = vr.pose();
    // Faults come after the connect: their time counts from the first cycle of the run.
    if let Trigger::Fault(kind, at) = c.trigger {
        vr.inject(Fault { kind, at: vr.time() + at });
    }
    let events = Arc::new(Mutex::new(Vec::new()));
    let flag = Arc::new(StopRequest::new());
    let external_at = match c.trigger {
        Trigger::External(k) => k + 1,
        _ => u64::MAX,
    };
    let recorder = Recorder {
        inner,
        events: Arc::clone(&events),
        first_pose: None,
        targets: 0,
        external_at,
        flag: Arc::clone(&flag),
    };
    let log = SharedLog::default();
    let mut robot =
        SafeRobot::try_new(recorder, c.limits.clone(), flag, Box::new(log.clone())).expect("limits");
    let period = robot.period();
    match c.law {
        Law::Faac { f_d, .. } => {
            let variant = if c.model == Model::Ur10 { "faac_cb3" } else { "faac" };
            let cfg = faac_control::variants::config(variant).unwrap();
            assert_eq!(cfg.params.sample_time, period);
            let task = Task {
                phases: vec![Phase {
                    name: "press".into(),
                    cycles: c.cycles,
                    contact: true,
                    from: None,
                    to: None,
                }],
                f_d: Vector3::new(0.0, 0.0, f_d),
                rotation: None,
            };
            let log_config = LogConfig {
                csv: None,
                capacity: Some(1024),
                phase_names: vec!["press".into()],
                sinks: Vec::new(),
            };
            let writer = LogWriter::start(log_config, period).expect("log writer");
            let _ = run_task(&mut robot, &cfg, &task, ForceSource::TcpForce, writer);
        }
        Law::Adversarial { seed, at } => {
            let _ = run_loop(&mut robot, c.cycles, adversarial(seed, at, &c.limits));
        }
    }
    let returned = Instant::now();
    let report = robot.stop_report().cloned();
    let first = robot.inner().first_pose.unwrap_or(at_connect);
    // The program: stopped, unless the link broke (a drop or a stall that fired, also during
    // the stop) before the stop command could go out. Then the program's own watchdog stops
    // it once the heartbeat ends (in real time; the lockstep robot's clock stands still
    // without a client), so check that it runs one at 10 Hz or faster.
    let link_broke = matches!(c.trigger, Trigger::Fault(kind @ (FaultKind::Drop | FaultKind::Stall), _)
        if vr.fault_fired_at(kind).is_some());
    if link_broke {
        let program = vr.program().expect("a program ran");
        assert!(program.watchdog_hz >= 10.0, "watchdog {} Hz", program.watchdog_hz);
    } else {
        assert_ne!(vr.runtime_state(), RUNTIME_PLAYING, "the program still runs after the stop: {report:?}");
    }
    let events = events.lock().unwrap().clone();
    (events, first, report, log.text(), returned)
}

/// What one case ended in, for the coverage summary.
#[derive(Debug, Clone)]
struct Outcome {
    /// The limit that stopped the run, or "none".
    limit: String,
    /// Ramp targets sent after the stop.
    ramp: usize,
    /// Wall time from the last law target to the return.
    stop_time: Duration,
}

fn check(c: &Case) -> Result<Outcome, TestCaseError> {
    let (events, first, report, log, returned) = run_case(c);
    let mut outcome = Outcome { limit: "none".into(), ramp: 0, stop_time: Duration::ZERO };
    let l = &c.limits;
    let targets: Vec<(Pose, Instant)> = events
        .iter()
        .filter_map(|e| match e {
            Event::Target(p, t) => Some((*p, *t)),
            _ => None,
        })
        .collect();
    // 1 and 2: finite, in the box, within the per-cycle limits of the one before.
    let mut from = first;
    for (i, (p, _)) in targets.iter().enumerate() {
        prop_assert!(p.iter().all(|x| x.is_finite()), "target {i} not finite: {p:?}");
        prop_assert!(l.in_workspace(p), "target {i} {p:?} outside the box");
        let step = ((p[0] - from[0]).powi(2) + (p[1] - from[1]).powi(2) + (p[2] - from[2]).powi(2)).sqrt();
        prop_assert!(step <= l.max_step * (1.0 + 1e-9), "target {i}: step {step} > {}", l.max_step);
        let turn = rotation_angle(&from, p);
        prop_assert!(turn <= l.max_rotation_step + 1e-9, "target {i}: turn {turn} > {}", l.max_rotation_step);
        from = *p;
    }
    // 4: the stop command is the last thing sent, and it was sent.
    let stop_index = events.iter().position(|e| matches!(e, Event::Stop));
    prop_assert!(stop_index.is_some(), "the robot was never stopped");
    let stop_index = stop_index.unwrap();
    prop_assert!(
        events[stop_index..].iter().all(|e| matches!(e, Event::Stop)),
        "something was sent after the stop command: {:?}",
        &events[stop_index..]
    );
    if let Some(r) = &report {
        outcome.limit = format!("{:?}", r.limit);
        // 5: named and logged.
        prop_assert!(log.contains(&r.to_string()), "the stop report is not in the log: {log}");
        // 3: the ramp.
        let law_targets = usize::try_from(r.cycle).unwrap();
        prop_assert!(law_targets <= targets.len(), "report cycle {} but {} targets", r.cycle, targets.len());
        let ramp = &targets[law_targets..];
        outcome.ramp = ramp.len();
        prop_assert!(ramp.len() <= l.ramp_cycles as usize, "{} ramp targets > {}", ramp.len(), l.ramp_cycles);
        if !ramp.is_empty() {
            prop_assert!(law_targets >= 1, "a ramp without a command before it");
            let last = targets[law_targets - 1].0;
            let before = if law_targets >= 2 { targets[law_targets - 2].0 } else { first };
            let v = ((last[0] - before[0]).powi(2)
                + (last[1] - before[1]).powi(2)
                + (last[2] - before[2]).powi(2))
            .sqrt();
            let n = f64::from(l.ramp_cycles);
            let mut prev = last;
            for (k, (p, _)) in ramp.iter().enumerate() {
                let bound = v * (1.0 - (k as f64 + 1.0) / (n + 1.0));
                let step =
                    ((p[0] - prev[0]).powi(2) + (p[1] - prev[1]).powi(2) + (p[2] - prev[2]).powi(2)).sqrt();
                prop_assert!(step <= bound + 1e-12, "ramp step {k}: {step} > {bound} (last step {v})");
                prop_assert!(p[3..] == last[3..], "ramp step {k} turns: {:?} vs {:?}", &p[3..], &last[3..]);
                prev = *p;
            }
        }
        // 4: bounded time from the last law target to the return.
        if let Some(&(_, t)) = targets[..law_targets].last() {
            let budget = Duration::from_secs(1) + STALE_AFTER;
            outcome.stop_time = returned - t;
            prop_assert!(returned - t <= budget, "the stop took {:?} after the last command", returned - t);
        }
    }
    Ok(outcome)
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// `FAAC_STOP_CASES` cases (default 1000) from seed `FAAC_STOP_SEED` (default fixed, so that
/// CI is repeatable; set it to explore). Fails with proptest's minimal failing case; then
/// checks that the cases did exercise what they are meant to: every fault kind stopped some
/// run, and ramps ran.
#[test]
fn every_stop_is_safe_and_ends() {
    use proptest::test_runner::{RngAlgorithm, TestRng, TestRunner};
    let cases: u32 = env_or("FAAC_STOP_CASES", 1000);
    let seed: u64 = env_or("FAAC_STOP_SEED", 0x0046_4141_4312);
    let mut seed_bytes = [0u8; 32];
    seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let config = ProptestConfig {
        cases,
        max_shrink_iters: 64,
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes));
    let seen: Mutex<Vec<(Case, Outcome)>> = Mutex::new(Vec::new());
    let result = runner.run(&case(), |c| {
        let outcome = check(&c)?;
        seen.lock().unwrap().push((c, outcome));
        Ok(())
    });
    if let Err(e) = result {
        panic!("seed {seed}: {e}");
    }
    let seen = seen.into_inner().unwrap();
    let mut by_limit = std::collections::BTreeMap::<String, u32>::new();
    for (_, o) in &seen {
        *by_limit.entry(o.limit.clone()).or_default() += 1;
    }
    let ramps = seen.iter().filter(|(_, o)| o.ramp > 0).count();
    let slowest = seen.iter().map(|(_, o)| o.stop_time).max().unwrap_or_default();
    eprintln!(
        "{} cases (seed {seed}): stops by limit {by_limit:?}; {ramps} with a ramp; slowest stop {slowest:?}",
        seen.len()
    );
    assert_eq!(seen.len(), cases as usize, "every case ran to its checks");
    if cases >= 200 {
        for kind in FaultKind::ALL {
            let stopped = seen
                .iter()
                .any(|(c, o)| matches!(c.trigger, Trigger::Fault(k, _) if k == kind) && o.limit != "none");
            assert!(stopped, "no case stopped on a {kind:?} fault");
        }
        assert!(by_limit.contains_key("ExternalStop"), "no case stopped on Ctrl+C");
        assert!(ramps >= seen.len() / 10, "only {ramps} cases ran a ramp");
    }
}
