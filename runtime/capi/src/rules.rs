//! The shipped rules (`rules/faac.fz`, compiled into `faac-control` by `include_fz!`): the
//! names of their variants and maps, each map's inputs and universes, and map evaluation
//! through the generated branch-free functions.
//!
//! Maps are evaluated as in Rust, with one semantics: an input outside its universe is clamped
//! to it, NaN in gives NaN out (not an error), nothing fired gives the map's default
//! (`docs/codegen.md`). Inputs and outputs are in SI units.

use std::ffi::{c_char, CString};
use std::sync::OnceLock;

use faac_control::maps::faac::{Map, Variable};
use faac_control::maps::{MAPS, VARIABLES, VARIANTS};

use crate::args::{self, non_null};
use crate::status::{guard, FaacStatus};

/// A shipped map's signature: its name, its two inputs and its output, each with its universe
/// `[lo, hi]` in SI units. The strings are static: never free them.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaacMapInfo {
    /// The map's name.
    pub name: *const c_char,
    /// The inputs' names, in argument order (`x0`, `x1` of `faac_map_eval`).
    pub inputs: [*const c_char; 2],
    /// The output's name.
    pub output: *const c_char,
    /// Lower ends of the inputs' universes.
    pub input_lo: [f64; 2],
    /// Upper ends of the inputs' universes.
    pub input_hi: [f64; 2],
    /// Lower end of the output's universe.
    pub output_lo: f64,
    /// Upper end of the output's universe.
    pub output_hi: f64,
}

/// NUL-terminated copies of the shipped names, made once.
struct Names {
    variants: Vec<CString>,
    maps: Vec<CString>,
    variables: Vec<CString>,
}

fn names() -> &'static Names {
    static NAMES: OnceLock<Names> = OnceLock::new();
    // A name never holds a NUL (they are identifiers); were one to, it would read as "".
    let c = |s: &str| CString::new(s).unwrap_or_default();
    NAMES.get_or_init(|| Names {
        variants: VARIANTS.iter().map(|v| c(v.name)).collect(),
        maps: MAPS.iter().map(|m| c(m.name)).collect(),
        variables: VARIABLES.iter().map(|v| c(v.name)).collect(),
    })
}

/// The index in `MAPS` of the map called `name`.
fn map_index(name: &str) -> Result<usize, FaacStatus> {
    MAPS.iter().position(|m| m.name == name).ok_or(FaacStatus::UnknownMap)
}

/// The map called `name`.
fn map(name: &str) -> Result<&'static Map, FaacStatus> {
    Ok(&MAPS[map_index(name)?])
}

/// The variable called `name` and its NUL-terminated name.
fn variable(name: &str) -> Result<(&'static Variable, *const c_char), FaacStatus> {
    let i = VARIABLES.iter().position(|v| v.name == name).ok_or(FaacStatus::UnknownMap)?;
    Ok((&VARIABLES[i], names().variables[i].as_ptr()))
}

/// Writes the `index`-th of `list` to `*out`.
///
/// # Safety
/// `out` is null or points to a writable `const char *`.
unsafe fn nth(list: &'static [CString], index: usize, out: *mut *const c_char) -> Result<(), FaacStatus> {
    non_null(out)?;
    let name = list.get(index).ok_or(FaacStatus::IndexOutOfRange)?;
    // SAFETY: the caller's contract, passed on.
    unsafe { args::write(out, name.as_ptr()) }
}

/// Writes the number of controller variants of the shipped rules to `*count`.
///
/// # Safety
/// `count` is null or points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn faac_variant_count(count: *mut usize) -> FaacStatus {
    // SAFETY: the caller's contract, passed on.
    guard(|| unsafe { args::write(count, VARIANTS.len()) })
}

/// Writes the name of variant `index` (0 ≤ index < `faac_variant_count`) to `*name`: a static
/// NUL-terminated string, never to be freed.
///
/// # Safety
/// `name` is null or points to a writable `const char *`.
#[no_mangle]
pub unsafe extern "C" fn faac_variant_name(index: usize, name: *mut *const c_char) -> FaacStatus {
    // SAFETY: the caller's contract, passed on.
    guard(|| unsafe { nth(&names().variants, index, name) })
}

/// Writes the number of maps of the shipped rules to `*count`.
///
/// # Safety
/// `count` is null or points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn faac_map_count(count: *mut usize) -> FaacStatus {
    // SAFETY: the caller's contract, passed on.
    guard(|| unsafe { args::write(count, MAPS.len()) })
}

/// Writes the name of map `index` (0 ≤ index < `faac_map_count`) to `*name`: a static
/// NUL-terminated string, never to be freed.
///
/// # Safety
/// `name` is null or points to a writable `const char *`.
#[no_mangle]
pub unsafe extern "C" fn faac_map_name(index: usize, name: *mut *const c_char) -> FaacStatus {
    // SAFETY: the caller's contract, passed on.
    guard(|| unsafe { nth(&names().maps, index, name) })
}

/// Writes the signature of map `map` (its inputs, output and universes) to `*info`.
///
/// # Safety
/// `map` is null or a NUL-terminated string; `info` is null or points to a writable
/// `FaacMapInfo`.
#[no_mangle]
pub unsafe extern "C" fn faac_map_info(map: *const c_char, info: *mut FaacMapInfo) -> FaacStatus {
    guard(|| {
        non_null(info)?;
        // SAFETY: the caller's contract, passed on.
        let index = unsafe { args::with_name(map, map_index)? };
        let m = &MAPS[index];
        let ((a, a_name), (b, b_name)) = (variable(m.inputs[0])?, variable(m.inputs[1])?);
        let (y, y_name) = variable(m.output)?;
        let value = FaacMapInfo {
            name: names().maps[index].as_ptr(),
            inputs: [a_name, b_name],
            output: y_name,
            input_lo: [a.lo, b.lo],
            input_hi: [a.hi, b.hi],
            output_lo: y.lo,
            output_hi: y.hi,
        };
        // SAFETY: as above.
        unsafe { args::write(info, value) }
    })
}

/// Evaluates map `map` (`"mafm"`, `"dmrfm"`, `"rqsfm"`) at `(x0, x1)`, inputs in the map's
/// argument order (`faac_map_info`), and writes the output to `*y`. Any input is accepted, NaN
/// included (NaN in, NaN out).
///
/// # Safety
/// `map` is null or a NUL-terminated string; `y` is null or points to a writable double.
#[no_mangle]
pub unsafe extern "C" fn faac_map_eval(map: *const c_char, x0: f64, x1: f64, y: *mut f64) -> FaacStatus {
    guard(|| {
        non_null(y)?;
        // SAFETY: the caller's contract, passed on.
        let m = unsafe { args::with_name(map, self::map)? };
        // SAFETY: as above.
        unsafe { args::write(y, (m.eval)(x0, x1)) }
    })
}

/// Evaluates map `map` at the `n` points `(x0[i], x1[i])` and writes the outputs to `y[i]`, as
/// `n` calls of `faac_map_eval` would. With `n = 0` the arrays are not read and may be null.
///
/// # Safety
/// `map` is null or a NUL-terminated string; `x0` and `x1` are null or point to `n` readable
/// doubles, `y` to `n` writable doubles (`y` may be `x0` or `x1`).
#[no_mangle]
pub unsafe extern "C" fn faac_map_eval_many(
    map: *const c_char,
    x0: *const f64,
    x1: *const f64,
    y: *mut f64,
    n: usize,
) -> FaacStatus {
    guard(|| {
        // SAFETY: the caller's contract, passed on.
        let m = unsafe { args::with_name(map, self::map)? };
        if n == 0 {
            return Ok(());
        }
        non_null(x0)?;
        non_null(x1)?;
        non_null(y)?;
        for i in 0..n {
            // SAFETY: i < n, and the caller's contract gives n doubles at each pointer; each
            // element is read before it is written, so `y` may alias an input.
            unsafe {
                let (a, b) = (x0.add(i).read_unaligned(), x1.add(i).read_unaligned());
                y.add(i).write_unaligned((m.eval)(a, b));
            }
        }
        Ok(())
    })
}
