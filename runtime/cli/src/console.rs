//! Writing to the terminal without ever panicking: the one way the `faac` command writes to
//! stdout and stderr (`print!` and `eprint!` panic when the stream fails; the crate denies
//! them through clippy's `print_stdout` and `print_stderr`).
//!
//! A closed pipe (`faac emit … | head -1`) is [`OutputClosed`]: `main` ends the command
//! quietly with status 141 (128 + SIGPIPE, what a shell reports for a command that a closed
//! pipe ended). `SIGPIPE` itself stays ignored (Rust's default), so that a write to a closed
//! pipe returns an error instead of killing the process: `faac run` keeps control of the
//! robot when its terminal's pipe closes, and `faac eval --engine compiled` reports a helper
//! program that died instead of dying with it.
//!
//! ```text
//! faac_cli::stdoutln!("{} rows", n)?;   // OutputClosed on a closed pipe, an I/O error otherwise
//! faac_cli::stderrln!("note: …")?;
//! ```

use std::fmt::Arguments;
use std::io::Write;

/// The exit status of a command that a closed output pipe ended: 128 + SIGPIPE (13).
pub const CLOSED_PIPE_STATUS: u8 = 141;

/// The reader of stdout or stderr went away (a closed pipe).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("{stream} was closed")]
pub struct OutputClosed {
    /// `stdout` or `stderr`.
    pub stream: &'static str,
}

/// Why a write to the terminal failed.
#[derive(Debug, thiserror::Error)]
pub enum ConsoleError {
    /// The pipe was closed: end quietly ([`CLOSED_PIPE_STATUS`]).
    #[error(transparent)]
    Closed(#[from] OutputClosed),
    /// Any other write error (a full disk behind a redirection, say).
    #[error("cannot write to {stream}")]
    Io {
        /// `stdout` or `stderr`.
        stream: &'static str,
        /// The cause.
        source: std::io::Error,
    },
}

fn write_to(mut w: impl Write, stream: &'static str, args: Arguments) -> Result<(), ConsoleError> {
    match w.write_fmt(args).and_then(|()| w.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(OutputClosed { stream }.into()),
        Err(source) => Err(ConsoleError::Io { stream, source }),
    }
}

/// Writes `args` to stdout and flushes.
pub fn out(args: Arguments) -> Result<(), ConsoleError> {
    write_to(std::io::stdout().lock(), "stdout", args)
}

/// Writes `args` to stderr.
pub fn err(args: Arguments) -> Result<(), ConsoleError> {
    write_to(std::io::stderr().lock(), "stderr", args)
}

/// Stderr as a [`Write`] for code that takes a writer (the live status of `faac run`, which
/// is fed from the log writer's thread): each write goes to stderr whole and is flushed; a
/// closed pipe is a `BrokenPipe` error the caller handles (the status simply stops).
#[derive(Debug, Clone, Copy, Default)]
pub struct Stderr;

impl Write for Stderr {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let mut e = std::io::stderr().lock();
        e.write_all(buf)?;
        e.flush()?;
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        std::io::stderr().flush()
    }
}

/// Whether stderr is a terminal (the status line is then redrawn in place).
pub fn stderr_is_terminal() -> bool {
    use std::io::IsTerminal as _;
    std::io::stderr().is_terminal()
}

/// Whether `e` (an error chain) says that stdout or stderr was closed.
pub fn is_closed(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<OutputClosed>().is_some()
            || c.downcast_ref::<ConsoleError>().is_some_and(|c| matches!(c, ConsoleError::Closed(_)))
    })
}

/// `print!` that returns [`ConsoleError`] instead of panicking.
#[macro_export]
macro_rules! stdout {
    ($($arg:tt)*) => { $crate::console::out(format_args!($($arg)*)) };
}

/// `println!` that returns [`ConsoleError`] instead of panicking.
#[macro_export]
macro_rules! stdoutln {
    ($($arg:tt)*) => { $crate::console::out(format_args!("{}\n", format_args!($($arg)*))) };
}

/// `eprint!` that returns [`ConsoleError`] instead of panicking.
#[macro_export]
macro_rules! stderr {
    ($($arg:tt)*) => { $crate::console::err(format_args!($($arg)*)) };
}

/// `eprintln!` that returns [`ConsoleError`] instead of panicking.
#[macro_export]
macro_rules! stderrln {
    ($($arg:tt)*) => { $crate::console::err(format_args!("{}\n", format_args!($($arg)*))) };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A writer whose reader is gone.
    struct Closed;
    impl Write for Closed {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::ErrorKind::BrokenPipe.into())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    struct Full;
    impl Write for Full {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::from_raw_os_error(28))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_closed_pipe_is_output_closed_and_anything_else_an_io_error() {
        let e = write_to(Closed, "stdout", format_args!("x")).unwrap_err();
        assert!(matches!(e, ConsoleError::Closed(OutputClosed { stream: "stdout" })), "{e:?}");
        assert!(is_closed(&anyhow::Error::new(e).context("while printing")));
        let e = write_to(Full, "stdout", format_args!("x")).unwrap_err();
        assert_eq!(
            format!("{:#}", anyhow::Error::new(e)),
            "cannot write to stdout: No space left on device (os error 28)"
        );
        assert!(write_to(Vec::new(), "stdout", format_args!("x")).is_ok());
    }
}
