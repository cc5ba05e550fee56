//! What every function returns, what each code means, and the guard that keeps panics in Rust.

use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The version of the ABI this header describes. It changes whenever a function's signature or
/// meaning, a struct's layout or a status code's value changes; compare it with
/// `faac_abi_version()` to check that the library loaded is the one the program was built for.
pub const FAAC_ABI_VERSION: u32 = 1;

/// The result of every function (but `faac_status_message`). `FAAC_STATUS_OK` is 0; every other
/// value is an error, and the function changed nothing but what its documentation says.
/// The values are part of the ABI: they never change, and new codes are only appended.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaacStatus {
    /// Success.
    Ok = 0,
    /// A pointer argument that must not be null is null.
    NullPointer = 1,
    /// A name is not valid UTF-8.
    InvalidUtf8 = 2,
    /// A name has more than `FAAC_NAME_MAX` bytes before its NUL.
    NameTooLong = 3,
    /// No controller variant of that name in the shipped rules (list them with
    /// `faac_variant_count` and `faac_variant_name`).
    UnknownVariant = 4,
    /// No map of that name in the shipped rules (list them with `faac_map_count` and
    /// `faac_map_name`).
    UnknownMap = 5,
    /// An index past the end of a list.
    IndexOutOfRange = 6,
    /// An input is NaN or infinite. A step holds the previous command (written to `x_c`) and
    /// changes nothing else; a create or reset does nothing.
    NonFiniteInput = 7,
    /// The variant's parameters are refused by the controller (never for the shipped rules,
    /// whose every variant is checked when the library is built and tested).
    InvalidConfig = 8,
    /// An internal error: a Rust panic was caught at the boundary. A controller it happened in
    /// is poisoned. Please report it as a bug.
    Panic = 9,
    /// This controller was poisoned by an earlier `FAAC_STATUS_PANIC`; reset or free it.
    Poisoned = 10,
}

impl FaacStatus {
    /// Every status, in code order. (A function, not an associated constant, which cbindgen
    /// would put in the header.)
    pub fn all() -> [FaacStatus; 11] {
        [
            FaacStatus::Ok,
            FaacStatus::NullPointer,
            FaacStatus::InvalidUtf8,
            FaacStatus::NameTooLong,
            FaacStatus::UnknownVariant,
            FaacStatus::UnknownMap,
            FaacStatus::IndexOutOfRange,
            FaacStatus::NonFiniteInput,
            FaacStatus::InvalidConfig,
            FaacStatus::Panic,
            FaacStatus::Poisoned,
        ]
    }

    /// The status with this code, if any.
    pub fn from_code(code: i32) -> Option<FaacStatus> {
        FaacStatus::all().into_iter().find(|s| *s as i32 == code)
    }

    /// The message of this status: lowercase, no trailing stop, NUL-terminated.
    pub fn message(self) -> &'static std::ffi::CStr {
        match self {
            FaacStatus::Ok => c"ok",
            FaacStatus::NullPointer => c"a pointer argument that must not be null is null",
            FaacStatus::InvalidUtf8 => c"the name is not valid UTF-8",
            FaacStatus::NameTooLong => c"the name is longer than FAAC_NAME_MAX bytes",
            FaacStatus::UnknownVariant => {
                c"no controller variant of that name in the shipped rules (see faac_variant_name)"
            }
            FaacStatus::UnknownMap => c"no map of that name in the shipped rules (see faac_map_name)",
            FaacStatus::IndexOutOfRange => c"index past the end of the list",
            FaacStatus::NonFiniteInput => {
                c"an input is NaN or infinite: the command was held and nothing else changed"
            }
            FaacStatus::InvalidConfig => c"the variant's parameters are refused by the controller",
            FaacStatus::Panic => {
                c"internal error: a Rust panic was caught at the C boundary (please report it as a bug)"
            }
            FaacStatus::Poisoned => {
                c"the controller was poisoned by an earlier internal error: reset or free it"
            }
        }
    }
}

/// The message of a status code, a static NUL-terminated string the caller must not free; an
/// unknown code gives "unknown status code". Never fails, never returns null.
#[no_mangle]
pub extern "C" fn faac_status_message(status: i32) -> *const c_char {
    FaacStatus::from_code(status).map_or(c"unknown status code", FaacStatus::message).as_ptr()
}

/// Writes `FAAC_ABI_VERSION` as the library was built to `*version`.
///
/// # Safety
/// `version` is null or points to a writable `uint32_t`.
#[no_mangle]
pub unsafe extern "C" fn faac_abi_version(version: *mut u32) -> FaacStatus {
    // SAFETY: the caller's contract, passed on.
    guard(|| unsafe { crate::args::write(version, FAAC_ABI_VERSION) })
}

/// Runs `body` and turns its result into a status; a panic inside it becomes
/// [`FaacStatus::Panic`] instead of unwinding into C. Every entry point runs its work in here.
pub fn guard(body: impl FnOnce() -> Result<(), FaacStatus>) -> FaacStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => FaacStatus::Ok,
        Ok(Err(status)) => status,
        Err(payload) => {
            // Dropping the payload runs foreign code that could panic again, outside the guard.
            std::mem::forget(payload);
            FaacStatus::Panic
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_dense_stable_and_each_has_its_own_message() {
        for (i, s) in FaacStatus::all().iter().enumerate() {
            assert_eq!(*s as i32, i32::try_from(i).unwrap());
            assert_eq!(FaacStatus::from_code(*s as i32), Some(*s));
        }
        let messages: std::collections::HashSet<_> = FaacStatus::all().iter().map(|s| s.message()).collect();
        assert_eq!(messages.len(), FaacStatus::all().len());
        assert_eq!(FaacStatus::from_code(11), None);
        assert_eq!(FaacStatus::from_code(-1), None);
    }

    #[test]
    fn the_guard_turns_a_panic_into_a_code() {
        assert_eq!(guard(|| Ok(())), FaacStatus::Ok);
        assert_eq!(guard(|| Err(FaacStatus::UnknownMap)), FaacStatus::UnknownMap);
        assert_eq!(guard(|| panic!("forced by the test")), FaacStatus::Panic);
    }
}
