//! Reading and writing the caller's pointers. Each function checks for null first and is one
//! pointer access; the contract on the rest (the pointer points to what the header says) is the
//! caller's, stated in each entry point's `# Safety`.
//!
//! Arrays and out-parameters are read and written unaligned, so that any buffer will do (a
//! Python `bytes` object, a packed struct); a name is read a byte at a time up to its NUL, and
//! never more than [`FAAC_NAME_MAX`] bytes.

use std::ffi::c_char;

use crate::status::FaacStatus;

/// The most bytes a name may have before its NUL (variant and map names are far shorter).
pub const FAAC_NAME_MAX: usize = 255;

/// Calls `body` with the name at `p`: NUL-terminated UTF-8 of at most [`FAAC_NAME_MAX`] bytes.
///
/// # Safety
/// `p` is null or points to a NUL-terminated string, or to at least `FAAC_NAME_MAX + 1`
/// readable bytes.
pub unsafe fn with_name<T>(
    p: *const c_char,
    body: impl FnOnce(&str) -> Result<T, FaacStatus>,
) -> Result<T, FaacStatus> {
    if p.is_null() {
        return Err(FaacStatus::NullPointer);
    }
    let mut buf = [0u8; FAAC_NAME_MAX];
    let mut len = 0;
    loop {
        // SAFETY: bytes 0..len were not NUL, so byte `len` (≤ FAAC_NAME_MAX) is inside the
        // caller's string or its NUL.
        let byte = unsafe { p.add(len).cast::<u8>().read() };
        if byte == 0 {
            break;
        }
        if len == FAAC_NAME_MAX {
            return Err(FaacStatus::NameTooLong);
        }
        buf[len] = byte;
        len += 1;
    }
    body(std::str::from_utf8(&buf[..len]).map_err(|_| FaacStatus::InvalidUtf8)?)
}

/// The `N` doubles at `p`.
///
/// # Safety
/// `p` is null or points to `N` readable doubles.
pub unsafe fn read<const N: usize>(p: *const f64) -> Result<[f64; N], FaacStatus> {
    if p.is_null() {
        return Err(FaacStatus::NullPointer);
    }
    // SAFETY: non-null, and the caller's contract gives `N` readable doubles.
    Ok(unsafe { p.cast::<[f64; N]>().read_unaligned() })
}

/// Writes `value` to `*p`.
///
/// # Safety
/// `p` is null or points to a writable `T`.
pub unsafe fn write<T>(p: *mut T, value: T) -> Result<(), FaacStatus> {
    if p.is_null() {
        return Err(FaacStatus::NullPointer);
    }
    // SAFETY: non-null, and the caller's contract gives a writable `T`.
    unsafe { p.write_unaligned(value) };
    Ok(())
}

/// Writes the `N` doubles of `value` to `p`.
///
/// # Safety
/// `p` is null or points to `N` writable doubles.
pub unsafe fn write_array<const N: usize>(p: *mut f64, value: [f64; N]) -> Result<(), FaacStatus> {
    // SAFETY: the caller's contract, for an array of `N` doubles.
    unsafe { write(p.cast::<[f64; N]>(), value) }
}

/// Fails with [`FaacStatus::NullPointer`] if `p` is null (to check an out-parameter before any
/// work, so that a failed call changes nothing).
pub fn non_null<T>(p: *const T) -> Result<(), FaacStatus> {
    if p.is_null() {
        Err(FaacStatus::NullPointer)
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn name_of(bytes: &[u8]) -> Result<String, FaacStatus> {
        // SAFETY: the test's buffers are NUL-terminated.
        unsafe { with_name(bytes.as_ptr().cast(), |s| Ok(s.to_owned())) }
    }

    #[test]
    fn names_are_bounded_utf8() {
        assert_eq!(name_of(b"faac\0"), Ok("faac".to_owned()));
        assert_eq!(name_of(b"\0"), Ok(String::new()));
        assert_eq!(name_of(b"fa\xffac\0"), Err(FaacStatus::InvalidUtf8));
        let mut long = vec![b'a'; FAAC_NAME_MAX];
        long.push(0);
        assert_eq!(name_of(&long).map(|s| s.len()), Ok(FAAC_NAME_MAX));
        let mut too_long = vec![b'a'; FAAC_NAME_MAX + 1];
        too_long.push(0);
        assert_eq!(name_of(&too_long), Err(FaacStatus::NameTooLong));
        // SAFETY: null is allowed.
        assert_eq!(unsafe { with_name(std::ptr::null(), |_| Ok(())) }, Err(FaacStatus::NullPointer));
    }

    #[test]
    fn arrays_may_be_unaligned() {
        let mut bytes = [0u8; 1 + 3 * 8];
        let p = bytes[1..].as_mut_ptr().cast::<f64>();
        // SAFETY: 24 writable, then readable, bytes at `p`.
        unsafe {
            write_array(p, [1.0, -2.5, 3e300]).unwrap();
            assert_eq!(read::<3>(p), Ok([1.0, -2.5, 3e300]));
            assert_eq!(read::<3>(std::ptr::null()), Err(FaacStatus::NullPointer));
            assert_eq!(write_array(std::ptr::null_mut(), [0.0; 3]), Err(FaacStatus::NullPointer));
        }
    }
}
