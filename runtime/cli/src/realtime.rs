//! `faac run --realtime [--cpu N]` (docs/deploy.md, "Real time"): the control thread asks for
//! SCHED_FIFO at [`PRIORITY`], is pinned to one CPU, and the process locks its memory
//! (`mlockall(MCL_CURRENT | MCL_FUTURE)`). Each step that the system refuses is named with the
//! reason (the errno text, and the limit that decides it), and the run goes on without it: a
//! run without real-time scheduling is slower to react, not unsafe (the safety layer and the
//! robot's watchdog hold either way).
//!
//! Only the calling thread is scheduled and pinned: the log writer and the signal thread, started
//! before, stay ordinary threads, so that a writer flushing the trace never holds the control
//! thread's CPU at the same priority.

#![allow(unsafe_code, reason = "the libc calls sched_setscheduler, sched_setaffinity, mlockall, getrlimit")]

use std::fmt::Write as _;

/// The SCHED_FIFO priority of the control thread: above the threaded interrupt handlers of a
/// PREEMPT_RT kernel (priority 50 by default), so a NIC's interrupt thread does not preempt the
/// cycle once its package is in, below the kernel's own watchdogs at 99.
pub const PRIORITY: i32 = 80;

/// What `--realtime [--cpu N]` asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Request {
    /// The CPU to pin the control thread to.
    pub cpu: Option<usize>,
}

/// The number of CPUs online (at least 1).
pub fn cpus_online() -> usize {
    // SAFETY: sysconf reads a system value; it has no preconditions.
    let n = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) };
    usize::try_from(n).ok().filter(|&n| n > 0).unwrap_or(1)
}

/// `--cpu N`'s check: a CPU that is online (0 to [`cpus_online`] − 1).
pub fn check_cpu(cpu: usize) -> Result<(), String> {
    let n = cpus_online();
    if cpu < n {
        Ok(())
    } else {
        Err(format!("--cpu {cpu}: this machine has CPUs 0 to {} online", n - 1))
    }
}

/// One step of the request and how it went.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Outcome {
    /// What was asked, e.g. `SCHED_FIFO priority 80`.
    pub what: String,
    /// `Err(reason)` when the system refused it.
    pub result: Result<(), String>,
}

impl Outcome {
    /// The line for stderr: `realtime: set X` or `realtime: could not set X: reason`.
    pub fn line(&self) -> String {
        match &self.result {
            Ok(()) => format!("realtime: set {}", self.what),
            Err(why) => format!("realtime: could not set {}: {why}; running without it", self.what),
        }
    }
}

/// The text of the last OS error (errno), with its number.
fn last_error() -> std::io::Error {
    std::io::Error::last_os_error()
}

/// A resource limit's soft and hard values, as text (`unlimited` for RLIM_INFINITY).
fn limit(resource: libc::__rlimit_resource_t) -> String {
    let mut r = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: getrlimit writes into the struct we pass; no other precondition.
    if unsafe { libc::getrlimit(resource, &mut r) } != 0 {
        return "unknown".into();
    }
    let text =
        |v: libc::rlim_t| if v == libc::RLIM_INFINITY { "unlimited".to_owned() } else { v.to_string() };
    format!("soft {}, hard {}", text(r.rlim_cur), text(r.rlim_max))
}

/// The reason for a refused SCHED_FIFO: the errno and, for EPERM, the limit that decides it.
fn fifo_reason(e: &std::io::Error) -> String {
    if e.raw_os_error() == Some(libc::EPERM) {
        format!(
            "{e} (needs CAP_SYS_NICE or RLIMIT_RTPRIO >= {PRIORITY}; RLIMIT_RTPRIO is {}: `ulimit -r`, /etc/security/limits.conf `rtprio`)",
            limit(libc::RLIMIT_RTPRIO)
        )
    } else {
        e.to_string()
    }
}

/// SCHED_FIFO at [`PRIORITY`] for the calling thread.
fn set_fifo() -> Outcome {
    let what = format!("SCHED_FIFO priority {PRIORITY} on the control thread");
    let param = libc::sched_param { sched_priority: PRIORITY };
    // SAFETY: pid 0 is the calling thread; `param` is a valid sched_param.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    let result = if rc == 0 { Ok(()) } else { Err(fifo_reason(&last_error())) };
    Outcome { what, result }
}

/// Pins the calling thread to `cpu`.
fn set_affinity(cpu: usize) -> Outcome {
    let what = format!("CPU affinity {cpu} (of {}) on the control thread", cpus_online());
    // SAFETY: a zeroed cpu_set_t is the empty set; CPU_SET writes within it for cpu < CPU_SETSIZE
    // (checked below); pid 0 is the calling thread.
    let result = unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if cpu >= 8 * std::mem::size_of::<libc::cpu_set_t>() {
            Err(format!("CPU {cpu} is beyond the CPU set's size"))
        } else {
            libc::CPU_SET(cpu, &mut set);
            if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) == 0 {
                Ok(())
            } else {
                Err(last_error().to_string())
            }
        }
    };
    Outcome { what, result }
}

/// Locks the process's memory, present and future.
fn lock_memory() -> Outcome {
    let what = "mlockall(MCL_CURRENT | MCL_FUTURE)".to_owned();
    // SAFETY: mlockall takes flags only.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    let result = if rc == 0 {
        Ok(())
    } else {
        let e = last_error();
        Err(format!(
            "{e} (RLIMIT_MEMLOCK is {}: `ulimit -l`, limits.conf `memlock`)",
            limit(libc::RLIMIT_MEMLOCK)
        ))
    };
    Outcome { what, result }
}

/// Applies `request` to the calling thread (and, for the memory lock, the process): each step
/// is tried whatever the others did.
pub fn apply(request: &Request) -> Vec<Outcome> {
    let mut out = vec![set_fifo()];
    if let Some(cpu) = request.cpu {
        out.push(set_affinity(cpu));
    }
    out.push(lock_memory());
    out
}

/// What [`apply`] would do, for the dry run, with what decides whether the system grants it.
pub fn plan(request: &Request) -> String {
    let mut s = String::from("realtime (dry run; nothing set): would set");
    // SAFETY: geteuid has no preconditions.
    let uid = unsafe { libc::geteuid() };
    let _ = write!(
        s,
        " SCHED_FIFO priority {PRIORITY} on the control thread (euid {uid}, RLIMIT_RTPRIO {})",
        limit(libc::RLIMIT_RTPRIO)
    );
    if let Some(cpu) = request.cpu {
        let _ = write!(s, ", CPU affinity {cpu} of {} online", cpus_online());
    }
    let _ =
        write!(s, ", mlockall(MCL_CURRENT | MCL_FUTURE) (RLIMIT_MEMLOCK {})", limit(libc::RLIMIT_MEMLOCK));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cpu_beyond_the_machine_is_refused() {
        assert!(check_cpu(0).is_ok());
        let n = cpus_online();
        assert_eq!(
            check_cpu(n).unwrap_err(),
            format!("--cpu {n}: this machine has CPUs 0 to {} online", n - 1)
        );
    }

    #[test]
    fn a_refusal_names_the_step_and_the_reason() {
        let o = Outcome {
            what: "SCHED_FIFO priority 80 on the control thread".into(),
            result: Err("Operation not permitted (os error 1)".into()),
        };
        assert_eq!(
            o.line(),
            "realtime: could not set SCHED_FIFO priority 80 on the control thread: Operation not permitted (os error 1); running without it"
        );
        let e = std::io::Error::from_raw_os_error(libc::EPERM);
        assert!(fifo_reason(&e).contains("RLIMIT_RTPRIO is "), "{}", fifo_reason(&e));
        assert!(plan(&Request { cpu: Some(0) }).contains("CPU affinity 0 of "));
    }
}
