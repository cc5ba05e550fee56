//! Every entry point's results and error codes: listing, map evaluation against the Rust maps,
//! null pointers, bad names, non-finite inputs, and no input that reaches a panic.

use std::ffi::{c_char, CStr};
use std::ptr::{null, null_mut};

use faac::controller::*;
use faac::rules::*;
use faac::status::{faac_abi_version, faac_status_message};
use faac::{FaacController, FaacMapInfo, FaacState, FaacStatus, FAAC_ABI_VERSION};
use proptest::prelude::*;

const R_EE: [f64; 9] = [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0];

fn text(p: *const c_char) -> String {
    // SAFETY: the library returns static NUL-terminated strings.
    unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_owned()
}

fn new(variant: &CStr) -> *mut FaacController {
    let mut c = null_mut();
    // SAFETY: live locals of the right lengths.
    let s =
        unsafe { faac_controller_new(variant.as_ptr(), [0.0, 0.0, 1e-3].as_ptr(), R_EE.as_ptr(), &mut c) };
    assert_eq!(s, FaacStatus::Ok);
    c
}

/// One step with these inputs (f_d along +z, x_r at the origin).
fn step(c: *mut FaacController, f_ext: [f64; 3], x_c: &mut [f64; 3]) -> FaacStatus {
    let (x, f_d) = ([0.0; 3], [0.0, 0.0, 20.0]);
    // SAFETY: live locals of the right lengths; `c` is live or null.
    unsafe {
        faac_controller_step(
            c,
            f_ext.as_ptr(),
            x.as_ptr(),
            f_d.as_ptr(),
            x.as_ptr(),
            R_EE.as_ptr(),
            x_c.as_mut_ptr(),
        )
    }
}

fn state(c: *mut FaacController) -> FaacState {
    let mut s = std::mem::MaybeUninit::<FaacState>::uninit();
    // SAFETY: a live controller and a local of the right size.
    unsafe {
        assert_eq!(faac_controller_state(c, s.as_mut_ptr()), FaacStatus::Ok);
        s.assume_init()
    }
}

#[test]
fn variants_and_maps_are_listed_as_in_rust() {
    let (mut n, mut name, mut version) = (0usize, null(), 0u32);
    // SAFETY: live locals.
    unsafe {
        assert_eq!(faac_abi_version(&mut version), FaacStatus::Ok);
        assert_eq!(version, FAAC_ABI_VERSION);
        assert_eq!(faac_variant_count(&mut n), FaacStatus::Ok);
        let listed: Vec<String> = (0..n)
            .map(|i| {
                assert_eq!(faac_variant_name(i, &mut name), FaacStatus::Ok);
                text(name)
            })
            .collect();
        assert_eq!(listed, faac_control::variants::names());
        assert_eq!(faac_variant_name(n, &mut name), FaacStatus::IndexOutOfRange);
        assert_eq!(faac_map_count(&mut n), FaacStatus::Ok);
        let maps: Vec<String> = (0..n)
            .map(|i| {
                assert_eq!(faac_map_name(i, &mut name), FaacStatus::Ok);
                text(name)
            })
            .collect();
        assert_eq!(maps, ["mafm", "dmrfm", "rqsfm"]);
        assert_eq!(faac_map_name(n, &mut name), FaacStatus::IndexOutOfRange);
        assert_eq!(faac_map_name(0, null_mut()), FaacStatus::NullPointer);
        assert_eq!(faac_variant_count(null_mut()), FaacStatus::NullPointer);
    }
}

#[test]
fn map_info_gives_the_signature_and_universes() {
    let mut info = std::mem::MaybeUninit::<FaacMapInfo>::uninit();
    // SAFETY: live locals.
    let info = unsafe {
        assert_eq!(faac_map_info(c"mafm".as_ptr(), info.as_mut_ptr()), FaacStatus::Ok);
        info.assume_init()
    };
    let m = &faac_control::maps::MAPS[0];
    assert_eq!(text(info.name), "mafm");
    assert_eq!([text(info.inputs[0]), text(info.inputs[1])], m.inputs);
    assert_eq!(text(info.output), m.output);
    let var = |n: &str| faac_control::maps::VARIABLES.iter().find(|v| v.name == n).unwrap();
    assert_eq!(info.input_lo, [var(m.inputs[0]).lo, var(m.inputs[1]).lo]);
    assert_eq!(info.input_hi, [var(m.inputs[0]).hi, var(m.inputs[1]).hi]);
    assert_eq!((info.output_lo, info.output_hi), (var(m.output).lo, var(m.output).hi));
    let mut out = std::mem::MaybeUninit::<FaacMapInfo>::uninit();
    // SAFETY: live locals.
    unsafe {
        assert_eq!(faac_map_info(c"nope".as_ptr(), out.as_mut_ptr()), FaacStatus::UnknownMap);
        assert_eq!(faac_map_info(c"mafm".as_ptr(), null_mut()), FaacStatus::NullPointer);
    }
}

#[test]
fn map_eval_is_the_compiled_map_nan_included() {
    let points =
        [(0.0, 0.0), (3.2, -150.0), (-7.0, 1e9), (f64::NAN, 1.0), (f64::INFINITY, f64::NEG_INFINITY)];
    for m in faac_control::maps::MAPS {
        let name = std::ffi::CString::new(m.name).unwrap();
        let (x0, x1): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
        let mut many = vec![0.0; points.len()];
        // SAFETY: live locals; n matches every array.
        unsafe {
            assert_eq!(
                faac_map_eval_many(name.as_ptr(), x0.as_ptr(), x1.as_ptr(), many.as_mut_ptr(), points.len()),
                FaacStatus::Ok
            );
            assert_eq!(faac_map_eval_many(name.as_ptr(), null(), null(), null_mut(), 0), FaacStatus::Ok);
            assert_eq!(
                faac_map_eval_many(name.as_ptr(), null(), x1.as_ptr(), many.as_mut_ptr(), 1),
                FaacStatus::NullPointer
            );
        }
        for (i, &(a, b)) in points.iter().enumerate() {
            let mut y = 0.0;
            // SAFETY: live locals.
            assert_eq!(unsafe { faac_map_eval(name.as_ptr(), a, b, &mut y) }, FaacStatus::Ok);
            assert_eq!(y.to_bits(), (m.eval)(a, b).to_bits(), "{} at ({a}, {b})", m.name);
            assert_eq!(many[i].to_bits(), y.to_bits());
        }
    }
    let mut y = 0.0;
    // SAFETY: NUL-terminated literals and live locals.
    unsafe {
        assert_eq!(faac_map_eval(c"MAFM".as_ptr(), 0.0, 0.0, &mut y), FaacStatus::UnknownMap);
        assert_eq!(faac_map_eval(null(), 0.0, 0.0, &mut y), FaacStatus::NullPointer);
        assert_eq!(faac_map_eval(c"mafm".as_ptr(), 0.0, 0.0, null_mut()), FaacStatus::NullPointer);
        assert_eq!(faac_map_eval(c"ma\xfffm".as_ptr(), 0.0, 0.0, &mut y), FaacStatus::InvalidUtf8);
    }
}

#[test]
fn create_refuses_bad_names_and_poses_and_leaves_null() {
    let long = std::ffi::CString::new("f".repeat(faac::args::FAAC_NAME_MAX + 1)).unwrap();
    let cases: [(&CStr, [f64; 3], FaacStatus); 5] = [
        (c"nope", [0.0; 3], FaacStatus::UnknownVariant),
        (c"fa\xc3ac", [0.0; 3], FaacStatus::InvalidUtf8),
        (&long, [0.0; 3], FaacStatus::NameTooLong),
        (c"faac", [0.0, f64::NAN, 0.0], FaacStatus::NonFiniteInput),
        (c"faac", [0.0, 0.0, f64::INFINITY], FaacStatus::NonFiniteInput),
    ];
    for (name, x_c0, want) in cases {
        let mut c = std::ptr::dangling_mut::<FaacController>();
        // SAFETY: live locals of the right lengths.
        let s = unsafe { faac_controller_new(name.as_ptr(), x_c0.as_ptr(), R_EE.as_ptr(), &mut c) };
        assert_eq!(s, want, "{name:?}");
        assert!(c.is_null(), "a failed create leaves null");
    }
    let mut c = null_mut();
    // SAFETY: null pointers are allowed and refused.
    unsafe {
        assert_eq!(
            faac_controller_new(null(), [0.0; 3].as_ptr(), R_EE.as_ptr(), &mut c),
            FaacStatus::NullPointer
        );
        assert_eq!(
            faac_controller_new(c"faac".as_ptr(), null(), R_EE.as_ptr(), &mut c),
            FaacStatus::NullPointer
        );
        assert_eq!(
            faac_controller_new(c"faac".as_ptr(), [0.0; 3].as_ptr(), null(), &mut c),
            FaacStatus::NullPointer
        );
        assert_eq!(
            faac_controller_new(c"faac".as_ptr(), [0.0; 3].as_ptr(), R_EE.as_ptr(), null_mut()),
            FaacStatus::NullPointer
        );
        let mut r = R_EE;
        r[4] = f64::NEG_INFINITY;
        assert_eq!(
            faac_controller_new(c"faac".as_ptr(), [0.0; 3].as_ptr(), r.as_ptr(), &mut c),
            FaacStatus::NonFiniteInput
        );
    }
}

#[test]
fn a_non_finite_step_holds_the_command_and_changes_nothing_else() {
    let c = new(c"faac");
    let mut x_c = [0.0; 3];
    for _ in 0..50 {
        assert_eq!(step(c, [0.0, 0.0, 5.0], &mut x_c), FaacStatus::Ok);
    }
    let before = state(c);
    let held = x_c;
    let mut got = [f64::NAN; 3];
    for bad in [[f64::NAN, 0.0, 5.0], [0.0, f64::INFINITY, 5.0], [0.0, 0.0, f64::NEG_INFINITY]] {
        assert_eq!(step(c, bad, &mut got), FaacStatus::NonFiniteInput);
        assert_eq!(got, held, "the previous command is written");
        let after = state(c);
        assert!(!after.valid);
        assert_eq!(FaacState { valid: true, ..after }, before);
    }
    // The next good step goes on from where the controller was.
    assert_eq!(step(c, [0.0, 0.0, 5.0], &mut got), FaacStatus::Ok);
    assert!(state(c).valid);
    // SAFETY: `c` is live; freed once.
    unsafe { faac_controller_free(c) };
}

#[test]
fn null_controller_and_arguments_are_codes() {
    let c = new(c"faac_m");
    let initial = state(c);
    let (v, mut x_c, mut ts) = ([0.0; 3], [0.0; 3], 0.0);
    // SAFETY: every non-null pointer is a live local of the right length; `c` is freed once.
    unsafe {
        let p = v.as_ptr();
        let r = R_EE.as_ptr();
        let out = x_c.as_mut_ptr();
        assert_eq!(faac_controller_step(null_mut(), p, p, p, p, r, out), FaacStatus::NullPointer);
        assert_eq!(faac_controller_step(c, null(), p, p, p, r, out), FaacStatus::NullPointer);
        assert_eq!(faac_controller_step(c, p, null(), p, p, r, out), FaacStatus::NullPointer);
        assert_eq!(faac_controller_step(c, p, p, null(), p, r, out), FaacStatus::NullPointer);
        assert_eq!(faac_controller_step(c, p, p, p, null(), r, out), FaacStatus::NullPointer);
        assert_eq!(faac_controller_step(c, p, p, p, p, null(), out), FaacStatus::NullPointer);
        assert_eq!(faac_controller_step(c, p, p, p, p, r, null_mut()), FaacStatus::NullPointer);
        assert_eq!(faac_controller_state(null(), null_mut()), FaacStatus::NullPointer);
        assert_eq!(faac_controller_state(c, null_mut()), FaacStatus::NullPointer);
        assert_eq!(faac_controller_sample_time(null(), &mut ts), FaacStatus::NullPointer);
        assert_eq!(faac_controller_sample_time(c, &mut ts), FaacStatus::Ok);
        assert_eq!(ts, faac_control::variants::config("faac_m").unwrap().params.sample_time);
        assert_eq!(faac_controller_reset(null_mut(), p, r), FaacStatus::NullPointer);
        assert_eq!(faac_controller_reset(c, null(), r), FaacStatus::NullPointer);
        assert_eq!(faac_controller_reset(c, [f64::NAN; 3].as_ptr(), r), FaacStatus::NonFiniteInput);
        // None of the refused calls changed the controller.
        assert_eq!(state(c), initial);
        assert_eq!(faac_controller_free(null_mut()), FaacStatus::Ok);
        assert_eq!(faac_controller_free(c), FaacStatus::Ok);
    }
}

#[test]
fn reset_gives_a_new_controller_of_the_same_variant() {
    let c = new(c"faac");
    let fresh = new(c"faac");
    let mut x_c = [0.0; 3];
    for _ in 0..200 {
        step(c, [0.0, 0.0, 12.0], &mut x_c);
    }
    assert_ne!(state(c), state(fresh));
    // SAFETY: live controller and locals.
    assert_eq!(unsafe { faac_controller_reset(c, [0.0, 0.0, 1e-3].as_ptr(), R_EE.as_ptr()) }, FaacStatus::Ok);
    assert_eq!(state(c), state(fresh));
    let mut y = [0.0; 3];
    for _ in 0..50 {
        step(c, [0.0, 0.0, 9.0], &mut x_c);
        step(fresh, [0.0, 0.0, 9.0], &mut y);
        assert_eq!(x_c, y);
    }
    // SAFETY: each freed once.
    unsafe {
        faac_controller_free(c);
        faac_controller_free(fresh);
    }
}

#[test]
fn every_status_has_a_message_and_unknown_codes_say_so() {
    for s in FaacStatus::all() {
        let m = text(faac_status_message(s as i32));
        assert!(!m.is_empty() && !m.ends_with('.'), "{s:?}: {m}");
    }
    assert_eq!(text(faac_status_message(-1)), "unknown status code");
    assert_eq!(text(faac_status_message(i32::MAX)), "unknown status code");
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e4..1e4f64,
        1 => any::<f64>(),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(0.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// No input reaches a panic: every step of random (finite, huge, NaN, infinite) inputs
    /// answers OK when they are finite and NON_FINITE_INPUT when not, never PANIC.
    #[test]
    fn no_input_panics_a_step(inputs in proptest::collection::vec(proptest::array::uniform21(any_f64()), 1..40)) {
        let c = new(c"faac");
        let mut x_c = [0.0; 3];
        for i in &inputs {
            // SAFETY: live locals of the right lengths.
            let s = unsafe {
                faac_controller_step(c, i[0..].as_ptr(), i[3..].as_ptr(), i[6..].as_ptr(), i[9..].as_ptr(), i[12..].as_ptr(), x_c.as_mut_ptr())
            };
            let finite = i.iter().all(|v| v.is_finite());
            prop_assert_eq!(s, if finite { FaacStatus::Ok } else { FaacStatus::NonFiniteInput });
        }
        // SAFETY: freed once.
        unsafe { faac_controller_free(c) };
    }

    /// No name, whatever its bytes, reaches a panic or a wrong code.
    #[test]
    fn no_name_panics(bytes in proptest::collection::vec(1u8..=255, 0..300)) {
        let name = std::ffi::CString::new(bytes.clone()).unwrap();
        let mut y = 0.0;
        // SAFETY: a NUL-terminated string and a live local.
        let s = unsafe { faac_map_eval(name.as_ptr(), 0.0, 0.0, &mut y) };
        let want = match std::str::from_utf8(&bytes) {
            _ if bytes.len() > faac::args::FAAC_NAME_MAX => FaacStatus::NameTooLong,
            Err(_) => FaacStatus::InvalidUtf8,
            Ok(n) if faac_control::maps::MAPS.iter().any(|m| m.name == n) => FaacStatus::Ok,
            Ok(_) => FaacStatus::UnknownMap,
        };
        prop_assert_eq!(s, want);
    }
}
