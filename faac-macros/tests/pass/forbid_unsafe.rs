// A crate that forbids unsafe code can include the rules with `intrinsics = false`.
#![forbid(unsafe_code)]

faac_macros::include_fz!("../rules/faac.fz", intrinsics = false);

fn main() {
    // Table 4: (f_e ZE, Δf_e ZE) → ZE.
    assert!(faac::mafm(0.0, 0.0).abs() < 1e-12);
    assert!(faac::mafm(f64::NAN, 0.0).is_nan());
}
