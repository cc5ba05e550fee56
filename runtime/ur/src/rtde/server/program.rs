//! The script port's side of the virtual robot, without the socket: when uploaded text is a
//! complete program, whether it is this project's servo program (the only one that runs), and
//! which registers the program uses (docs/rtde.md §4).

/// Registers used by a recognised program.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    /// Name after `def`.
    pub name: String,
    /// First of six input double registers holding the target pose.
    pub target_reg: usize,
    /// Input int register with the command (1 servo, 2 stop).
    pub command_reg: usize,
    /// Input int register watched by `rtde_set_watchdog`, if any.
    pub heartbeat_reg: Option<usize>,
    /// Output int register set to 1 while the program runs.
    pub handshake_reg: usize,
    /// Watchdog minimum frequency, Hz (0 = none).
    pub watchdog_hz: f64,
}

/// Recognises an uploaded program: `def name():` first, `end` last.
pub fn parse_program(text: &str) -> Option<Program> {
    let lines: Vec<&str> =
        text.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with('#')).collect();
    let name = lines.first()?.strip_prefix("def ")?.strip_suffix("():")?.trim().to_owned();
    if *lines.last()? != "end" || name.is_empty() {
        return None;
    }
    let mut p = Program {
        name,
        target_reg: 24,
        command_reg: 24,
        heartbeat_reg: None,
        handshake_reg: 24,
        watchdog_hz: 0.0,
    };
    for line in &lines {
        let line = line.strip_prefix("global ").unwrap_or(line);
        if let Some((key, value)) = line.split_once('=') {
            let value = value.trim().parse::<usize>().ok().filter(|v| *v < 48);
            match (key.trim(), value) {
                ("target_reg", Some(v)) if v + 6 <= 48 => p.target_reg = v,
                ("command_reg", Some(v)) => p.command_reg = v,
                ("heartbeat_reg", Some(v)) => p.heartbeat_reg = Some(v),
                ("handshake_reg", Some(v)) => p.handshake_reg = v,
                _ => {}
            }
        }
        if let Some(args) = line.strip_prefix("rtde_set_watchdog(") {
            if let Some(hz) = args.split(',').nth(1).and_then(|s| s.trim().parse::<f64>().ok()) {
                p.watchdog_hz = hz;
            }
        }
    }
    Some(p)
}

/// The name of this project's servo program, the only program the virtual robot runs: the
/// name its template (`runtime/ur/script/faac_servo.script`) defines.
pub(super) fn servo_program_name() -> String {
    parse_program(crate::robot::script::TEMPLATE).map(|p| p.name).unwrap_or_default()
}

/// The most text one script connection may send, bytes; beyond it the upload is dropped.
pub(super) const MAX_UPLOAD: usize = 1 << 20;

/// Whether the bytes received so far end a program, so the upload is complete.
pub(super) fn upload_complete(text: &[u8]) -> bool {
    std::str::from_utf8(text).is_ok_and(|t| t.trim_end().ends_with("\nend") && parse_program(t).is_some())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_upload_is_complete_at_the_end_of_its_program() {
        assert!(!upload_complete(b"def prog():\n  sync()\n"));
        assert!(upload_complete(b"def prog():\n  sync()\nend\n"));
        assert!(!upload_complete(b"textmsg(1)\nend\n"));
        assert!(!upload_complete(b"def prog():\n  \xff\nend\n"));
    }

    #[test]
    fn the_servo_program_is_named_by_its_template() {
        assert_eq!(servo_program_name(), "faac_servo");
        // A foreign program is still a complete upload, so that it can be refused.
        assert!(upload_complete(b"def rtde_control():\n  sync()\nend\n"));
    }
}
