//! A stop requested from outside the control loop: a signal (Ctrl+C, SIGTERM, SIGHUP) or the
//! caller. The safety layer polls it once per cycle and answers the first request with its
//! controlled stop ([`super::safety::SafeRobot`]); the request records its cause, which the
//! stop report names.

use std::sync::atomic::{AtomicU8, Ordering};

/// Why a stop was requested from outside the loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopCause {
    /// SIGINT: Ctrl+C on the terminal.
    Interrupt,
    /// SIGTERM: `kill`, a service manager, a batch scheduler.
    Terminate,
    /// SIGHUP: the terminal or the session went away.
    HangUp,
    /// The program itself (a test, an embedding application).
    Requested,
}

impl StopCause {
    const ALL: [StopCause; 4] =
        [StopCause::Interrupt, StopCause::Terminate, StopCause::HangUp, StopCause::Requested];

    /// How the stop report names the cause: `ctrl+c (SIGINT)`, `SIGTERM`, `SIGHUP`, `request`.
    pub fn name(self) -> &'static str {
        match self {
            StopCause::Interrupt => "ctrl+c (SIGINT)",
            StopCause::Terminate => "SIGTERM",
            StopCause::HangUp => "SIGHUP",
            StopCause::Requested => "request",
        }
    }

    fn code(self) -> u8 {
        match self {
            StopCause::Interrupt => 1,
            StopCause::Terminate => 2,
            StopCause::HangUp => 3,
            StopCause::Requested => 4,
        }
    }
}

/// A stop request shared between whoever requests (a signal thread) and the safety layer. The
/// first request's cause is kept; later ones only count as "again".
#[derive(Debug, Default)]
pub struct StopRequest(AtomicU8);

impl StopRequest {
    /// No stop requested yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Requests a stop for `cause`; `true` when this is the first request.
    pub fn request(&self, cause: StopCause) -> bool {
        self.0.compare_exchange(0, cause.code(), Ordering::SeqCst, Ordering::SeqCst).is_ok()
    }

    /// The first request's cause, if a stop was requested.
    pub fn cause(&self) -> Option<StopCause> {
        let code = self.0.load(Ordering::SeqCst);
        StopCause::ALL.into_iter().find(|c| c.code() == code)
    }

    /// Whether a stop was requested.
    pub fn requested(&self) -> bool {
        self.cause().is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_request_wins_and_later_ones_say_so() {
        let r = StopRequest::new();
        assert_eq!(r.cause(), None);
        assert!(!r.requested());
        assert!(r.request(StopCause::Terminate));
        assert!(!r.request(StopCause::Interrupt));
        assert_eq!(r.cause(), Some(StopCause::Terminate));
        for c in StopCause::ALL {
            let r = StopRequest::new();
            r.request(c);
            assert_eq!(r.cause(), Some(c), "{}", c.name());
        }
    }
}
