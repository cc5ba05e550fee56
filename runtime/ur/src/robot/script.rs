//! The robot-side servo program: template substitution and upload.
//!
//! `runtime/ur/script/faac_servo.script` holds `{{NAME}}` placeholders. [`render`] replaces them
//! with numbers only, after checking every one (servo time t > 0, lookahead in [0.03, 0.2] s,
//! gain in [100, 2000], register indices inside 0..=47, watchdog frequency in [10 Hz, half
//! the control rate]); anything
//! else is refused, so no text from a config file ever reaches the controller.

use std::io::Write;
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

use thiserror::Error;

use super::Registers;

/// The slowest watchdog accepted, Hz: a client that goes silent (killed, hung, unplugged)
/// stops the program within 1/`MIN_WATCHDOG_HZ` = 0.1 s.
pub const MIN_WATCHDOG_HZ: f64 = 10.0;

/// The template, as shipped.
pub const TEMPLATE: &str = include_str!("../../script/faac_servo.script");

/// Errors rendering or uploading the program.
#[derive(Debug, Error)]
pub enum ScriptError {
    /// A parameter is outside its range.
    #[error("script parameter `{name}` = {value} is outside {range}")]
    OutOfRange {
        /// Parameter name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// Allowed range.
        range: &'static str,
    },
    /// The template has a placeholder no parameter fills.
    #[error("script template has an unknown placeholder `{0}`")]
    UnknownPlaceholder(String),
    /// Upload failed.
    #[error("cannot upload the script to {addr}")]
    Upload {
        /// Script port address.
        addr: SocketAddr,
        /// Cause.
        source: std::io::Error,
    },
}

/// Servo parameters of the program.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoParams {
    /// servoj `t`, s (one control period).
    pub t: f64,
    /// servoj `lookahead_time`, s, in [0.03, 0.2].
    pub lookahead: f64,
    /// servoj `gain`, in [100, 2000].
    pub gain: f64,
    /// `rtde_set_watchdog` minimum frequency, Hz.
    pub watchdog_hz: f64,
    /// stopj deceleration, rad/s², in (0, 40].
    pub stop_decel: f64,
}

impl ServoParams {
    /// ur_rtde's defaults (lookahead 0.1 s, gain 300) for a control period `t`; the watchdog
    /// fires after ten missed periods.
    pub fn for_period(t: f64) -> Self {
        Self { t, lookahead: 0.1, gain: 300.0, watchdog_hz: 1.0 / (10.0 * t), stop_decel: 2.0 }
    }
}

fn check(name: &'static str, value: f64, ok: bool, range: &'static str) -> Result<String, ScriptError> {
    if value.is_finite() && ok {
        Ok(format!("{value}"))
    } else {
        Err(ScriptError::OutOfRange { name, value, range })
    }
}

fn register(name: &'static str, index: u8, span: u8) -> Result<String, ScriptError> {
    let ok = u16::from(index) + u16::from(span) <= 48;
    check(name, f64::from(index), ok, if span == 6 { "0..=42 (six registers)" } else { "0..=47" })
        .map(|_| index.to_string())
}

/// The program with every placeholder replaced by a checked number.
pub fn render(servo: &ServoParams, regs: &Registers) -> Result<String, ScriptError> {
    let values = [
        ("SERVO_T", check("servo_t", servo.t, servo.t > 0.0 && servo.t <= 1.0, "(0, 1] s")?),
        (
            "SERVO_LOOKAHEAD",
            check("lookahead", servo.lookahead, (0.03..=0.2).contains(&servo.lookahead), "[0.03, 0.2] s")?,
        ),
        ("SERVO_GAIN", check("gain", servo.gain, (100.0..=2000.0).contains(&servo.gain), "[100, 2000]")?),
        (
            "WATCHDOG_HZ",
            check(
                "watchdog_hz",
                servo.watchdog_hz,
                (MIN_WATCHDOG_HZ..=0.5 / servo.t).contains(&servo.watchdog_hz),
                "[10, 1/(2 servo_t)] Hz",
            )?,
        ),
        (
            "STOP_DECEL",
            check(
                "stop_decel",
                servo.stop_decel,
                servo.stop_decel > 0.0 && servo.stop_decel <= 40.0,
                "(0, 40] rad/s^2",
            )?,
        ),
        ("TARGET_REG", register("target_register", regs.target, 6)?),
        ("COMMAND_REG", register("command_register", regs.command, 1)?),
        ("HEARTBEAT_REG", register("heartbeat_register", regs.heartbeat, 1)?),
        ("HANDSHAKE_REG", register("handshake_register", regs.handshake, 1)?),
    ];
    let mut out = String::with_capacity(TEMPLATE.len());
    let mut rest = TEMPLATE;
    while let Some(open) = rest.find("{{") {
        out.push_str(&rest[..open]);
        let after = &rest[open + 2..];
        let close = after
            .find("}}")
            .ok_or_else(|| ScriptError::UnknownPlaceholder(after.chars().take(20).collect()))?;
        let key = &after[..close];
        let (_, value) = values
            .iter()
            .find(|(k, _)| *k == key)
            .ok_or_else(|| ScriptError::UnknownPlaceholder(key.to_owned()))?;
        out.push_str(value);
        rest = &after[close + 2..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Sends the program text to the script port (30002/30003) and closes the connection.
pub fn upload(addr: SocketAddr, program: &str, timeout: Duration) -> Result<(), ScriptError> {
    let fail = |source| ScriptError::Upload { addr, source };
    let mut s = TcpStream::connect_timeout(&addr, timeout).map_err(fail)?;
    s.set_write_timeout(Some(timeout)).map_err(fail)?;
    s.write_all(program.as_bytes()).map_err(fail)?;
    s.flush().map_err(fail)?;
    s.shutdown(std::net::Shutdown::Write).map_err(fail)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substitutes_every_placeholder_with_numbers() {
        let text = render(&ServoParams::for_period(0.002), &Registers::default()).unwrap();
        assert!(!text.contains("{{"), "{text}");
        assert!(text.contains("global servo_t = 0.002\n"));
        assert!(text.contains("global servo_lookahead = 0.1\n"));
        assert!(text.contains("global servo_gain = 300\n"));
        assert!(text.contains("rtde_set_watchdog(\"input_int_register_25\", 50, \"stop\")"));
        assert!(text.contains("global target_reg = 24\n"));
        assert!(text.starts_with("def faac_servo():\n"));
        assert!(text.trim_end().ends_with("\nend"));
        let p = crate::rtde::server::parse_program(&text).unwrap();
        assert_eq!((p.target_reg, p.command_reg, p.heartbeat_reg, p.handshake_reg), (24, 24, Some(25), 24));
        assert_eq!(p.watchdog_hz, 50.0);
    }

    #[test]
    fn refuses_out_of_range_parameters() {
        let regs = Registers::default();
        let base = ServoParams::for_period(0.008);
        let cases: [(ServoParams, &str); 9] = [
            (ServoParams { t: 0.0, ..base }, "script parameter `servo_t` = 0 is outside (0, 1] s"),
            (ServoParams { t: f64::NAN, ..base }, "script parameter `servo_t` = NaN is outside (0, 1] s"),
            (
                ServoParams { lookahead: 0.02, ..base },
                "script parameter `lookahead` = 0.02 is outside [0.03, 0.2] s",
            ),
            (
                ServoParams { lookahead: 0.21, ..base },
                "script parameter `lookahead` = 0.21 is outside [0.03, 0.2] s",
            ),
            (ServoParams { gain: 2001.0, ..base }, "script parameter `gain` = 2001 is outside [100, 2000]"),
            (
                ServoParams { watchdog_hz: 0.0, ..base },
                "script parameter `watchdog_hz` = 0 is outside [10, 1/(2 servo_t)] Hz",
            ),
            (
                ServoParams { watchdog_hz: 1e-9, ..base },
                "script parameter `watchdog_hz` = 0.000000001 is outside [10, 1/(2 servo_t)] Hz",
            ),
            (
                ServoParams { watchdog_hz: 251.0, ..base },
                "script parameter `watchdog_hz` = 251 is outside [10, 1/(2 servo_t)] Hz",
            ),
            (
                ServoParams { stop_decel: f64::INFINITY, ..base },
                "script parameter `stop_decel` = inf is outside (0, 40] rad/s^2",
            ),
        ];
        for (params, message) in cases {
            assert_eq!(render(&params, &regs).unwrap_err().to_string(), message);
        }
        let bad = Registers { target: 43, ..regs };
        assert_eq!(
            render(&base, &bad).unwrap_err().to_string(),
            "script parameter `target_register` = 43 is outside 0..=42 (six registers)"
        );
        let bad = Registers { heartbeat: 48, ..regs };
        assert_eq!(
            render(&base, &bad).unwrap_err().to_string(),
            "script parameter `heartbeat_register` = 48 is outside 0..=47"
        );
    }
}
