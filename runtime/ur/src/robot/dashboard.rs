//! A minimal client of the UR dashboard server (port 29999, a line protocol: a greeting line on
//! connect, then one answer line per command; docs/rtde.md §4), for what `faac run` asks before
//! it connects over RTDE: the software version and, on an e-Series, whether the robot is in
//! remote control (in local mode a program sent to the script port does not run).

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

/// The longest answer line read, bytes.
pub const MAX_LINE: u64 = 4096;

/// How long a connect, a write or a line read may take.
pub const TIMEOUT: Duration = Duration::from_secs(2);

/// What the dashboard says about the robot.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DashboardState {
    /// The greeting line.
    pub greeting: String,
    /// The answer to `PolyscopeVersion` (`URSoftware 5.15.0.0 (…)`).
    pub version: String,
    /// The answer to `robotmode` (`Robotmode: RUNNING`).
    pub robot_mode: String,
    /// The answer to `is in remote control` (`true`/`false`), asked on e-Series controllers
    /// (software 5.6 and later) only; `None` on a CB3.
    pub remote_control: Option<String>,
}

impl DashboardState {
    /// The major software version from [`DashboardState::version`] (`URSoftware 5.15.0.0` → 5).
    pub fn major(&self) -> Option<u32> {
        let v =
            self.version.split_whitespace().find(|w| w.chars().next().is_some_and(|c| c.is_ascii_digit()))?;
        v.split('.').next()?.parse().ok()
    }
}

fn read_line(r: &mut impl BufRead) -> std::io::Result<String> {
    let mut line = Vec::new();
    r.take(MAX_LINE).read_until(b'\n', &mut line)?;
    if line.is_empty() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::UnexpectedEof,
            "the dashboard closed the connection",
        ));
    }
    if line.last() != Some(&b'\n') {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("an answer line longer than {MAX_LINE} bytes"),
        ));
    }
    Ok(String::from_utf8_lossy(&line).trim().to_owned())
}

/// Connects to the dashboard at `addr` and asks the version, the robot mode and (software 5 or
/// later) whether the robot is in remote control; each step bounded by [`TIMEOUT`].
pub fn query(addr: SocketAddr) -> std::io::Result<DashboardState> {
    let stream = TcpStream::connect_timeout(&addr, TIMEOUT)?;
    stream.set_read_timeout(Some(TIMEOUT))?;
    stream.set_write_timeout(Some(TIMEOUT))?;
    let mut writer = stream.try_clone()?;
    let mut reader = BufReader::new(stream);
    let greeting = read_line(&mut reader)?;
    let mut ask = |command: &str| -> std::io::Result<String> {
        writer.write_all(command.as_bytes())?;
        writer.write_all(b"\n")?;
        read_line(&mut reader)
    };
    let version = ask("PolyscopeVersion")?;
    let robot_mode = ask("robotmode")?;
    let mut state = DashboardState { greeting, version, robot_mode, remote_control: None };
    if state.major().is_some_and(|m| m >= 5) {
        state.remote_control = Some(ask("is in remote control")?);
    }
    Ok(state)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_major_version_is_read_from_the_answer() {
        let s = |v: &str| DashboardState {
            greeting: String::new(),
            version: v.into(),
            robot_mode: String::new(),
            remote_control: None,
        };
        assert_eq!(s("URSoftware 5.15.0.0 (faac virtual robot)").major(), Some(5));
        assert_eq!(s("URSoftware 3.15.7.106331 (Mar 22 2022)").major(), Some(3));
        assert_eq!(s("could not understand").major(), None);
    }
}
