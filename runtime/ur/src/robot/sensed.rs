//! An external force/torque sensor as part of the robot's reading: [`SensedRobot`], a [`Robot`]
//! decorator that goes *below* the safety layer (`SafeRobot<SensedRobot<R>>`).
//!
//! Every state read from the robot is completed with the sensor's base-frame wrench
//! ([`ForceSensor::wrench`], given that state) in `ft_raw_wrench`, which the controller reads
//! with [`ForceSource::External`](super::task::ForceSource::External). So the sensor's reading
//! passes the safety layer's checks like the robot's (NaN/∞ in `ft_raw_wrench` is a stop), and a
//! sensor fault is a failed state read: the safety layer answers it with its controlled stop
//! (ramp, program stop, report), the message naming the sensor and the fault. After a fault the
//! decorator passes the robot's states through untouched, so that the stop's ramp can run.
//!
//! Bias zeroing comes first: while [`SensedRobot::zeroing`] is true, each state read is a
//! zeroing step ([`ForceSensor::zero`]) and carries no wrench (`ft_raw_wrench = None`); the
//! caller holds the robot (`send_hold`) meanwhile. Call [`zero_bias`] before the task: it does
//! this through the safety layer, bounded. A target sent before the sensor is zeroed is refused.
//! A sensor with nothing to zero is ready at its first state read, which then carries its
//! wrench.

use std::io::Write;
use std::time::{Duration, Instant};

use super::safety::SafeRobot;
use super::task::ForceSensor;
use super::{Pose, Robot, RobotError, RobotState};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Zeroing,
    Ready,
    Faulted,
}

/// A robot whose states carry an external sensor's wrench (see the module doc).
pub struct SensedRobot<R: Robot> {
    inner: R,
    sensor: Option<Box<dyn ForceSensor>>,
    mode: Mode,
}

impl<R: Robot> SensedRobot<R> {
    /// `inner` with `sensor`, zeroing first.
    pub fn new(inner: R, sensor: Box<dyn ForceSensor>) -> Self {
        Self { inner, sensor: Some(sensor), mode: Mode::Zeroing }
    }

    /// `inner` without a sensor: states pass through unchanged.
    pub fn plain(inner: R) -> Self {
        Self { inner, sensor: None, mode: Mode::Ready }
    }

    /// The wrapped robot.
    pub fn inner(&self) -> &R {
        &self.inner
    }

    /// Whether the sensor is still being zeroed.
    pub fn zeroing(&self) -> bool {
        self.mode == Mode::Zeroing
    }

    /// Whether there is a sensor.
    pub fn has_sensor(&self) -> bool {
        self.sensor.is_some()
    }

    /// The sensor's bias (sensor frame), once zeroed.
    pub fn bias(&self) -> Option<Pose> {
        self.sensor.as_ref().and_then(|s| s.bias())
    }

    fn fault(&mut self, e: std::io::Error) -> RobotError {
        self.mode = Mode::Faulted;
        RobotError::Sensor(e)
    }
}

impl<R: Robot> Robot for SensedRobot<R> {
    fn read_state(&mut self) -> Result<RobotState, RobotError> {
        let mut state = self.inner.read_state()?;
        let Some(sensor) = self.sensor.as_mut() else {
            return Ok(state);
        };
        if self.mode == Mode::Zeroing {
            match sensor.zero(&state) {
                // Zeroed: this cycle's reading follows at once.
                Ok(true) => self.mode = Mode::Ready,
                Ok(false) => {
                    state.ft_raw_wrench = None;
                    return Ok(state);
                }
                Err(e) => return Err(self.fault(e)),
            }
        }
        if self.mode == Mode::Faulted {
            return Ok(state);
        }
        match sensor.wrench(&state) {
            Ok(w) => {
                state.ft_raw_wrench = Some(w);
                Ok(state)
            }
            Err(e) => Err(self.fault(e)),
        }
    }

    fn send_target(&mut self, pose: &Pose) -> Result<(), RobotError> {
        if self.mode == Mode::Zeroing {
            return Err(RobotError::Sensor(std::io::Error::other(
                "a target was sent before the sensor's bias was zeroed",
            )));
        }
        self.inner.send_target(pose)
    }

    fn send_hold(&mut self) -> Result<(), RobotError> {
        self.inner.send_hold()
    }

    fn stop(&mut self) -> Result<(), RobotError> {
        self.inner.stop()
    }

    fn period(&self) -> f64 {
        self.inner.period()
    }

    fn log_wait(&self) -> f64 {
        self.inner.log_wait()
    }
}

/// What [`zero_bias`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Zeroed {
    /// Cycles the robot held while zeroing.
    pub cycles: u64,
    /// The bias (sensor frame), if the sensor reports one.
    pub bias: Option<Pose>,
}

/// Zeroes the sensor of `robot` while holding the robot, cycle by cycle through the safety
/// layer (every state checked), for at most `max_time` of wall time; `Ok(None)` without a
/// sensor. A sensor that cannot be zeroed ends in the safety layer's stop, naming the cause;
/// one that has not finished within `max_time` is an error too (the robot is then stopped).
pub fn zero_bias<R: Robot>(
    robot: &mut SafeRobot<SensedRobot<R>>,
    max_time: Duration,
    log: &mut dyn Write,
) -> Result<Option<Zeroed>, RobotError> {
    if !robot.inner().has_sensor() {
        return Ok(None);
    }
    let mut cycles = 0;
    let start = Instant::now();
    while robot.inner().zeroing() {
        if start.elapsed() > max_time {
            let _ = robot.stop();
            return Err(RobotError::Sensor(std::io::Error::new(
                std::io::ErrorKind::TimedOut,
                format!(
                    "bias zeroing did not finish within {:.1} s ({cycles} cycles)",
                    max_time.as_secs_f64()
                ),
            )));
        }
        robot.read_state()?;
        robot.send_hold()?;
        cycles += 1;
    }
    let bias = robot.inner().bias();
    if let Some(b) = bias {
        let _ = writeln!(
            log,
            "force sensor zeroed in {cycles} cycles: bias force [{:.3}, {:.3}, {:.3}] N, torque [{:.4}, {:.4}, {:.4}] N·m (sensor frame)",
            b[0], b[1], b[2], b[3], b[4], b[5]
        );
    }
    Ok(Some(Zeroed { cycles, bias }))
}
