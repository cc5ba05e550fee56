//! `faac_controller_step`, `faac_controller_state` and `faac_map_eval` allocate nothing: the
//! real-time path of a C caller is as allocation-free as the Rust one.

use faac::controller::{
    faac_controller_free, faac_controller_new, faac_controller_state, faac_controller_step,
};
use faac::rules::faac_map_eval;
use faac::{FaacController, FaacState, FaacStatus};

use crate::counting_alloc;

#[test]
fn the_step_state_and_map_calls_allocate_nothing() {
    counting_alloc::assert_counter_sees_allocations();
    let r_ee = [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0];
    let mut c: *mut FaacController = std::ptr::null_mut();
    let mut state = std::mem::MaybeUninit::<FaacState>::uninit();
    let (mut x_c, mut y, mut sum) = ([0.0; 3], 0.0, 0.0);
    // SAFETY: every pointer is to a live local of the length the header asks for; the
    // controller is freed once, after its last use.
    unsafe {
        // The first name lookup builds the static name table (once): not part of a step.
        assert_eq!(faac_map_eval(c"mafm".as_ptr(), 1.0, 2.0, &mut y), FaacStatus::Ok);
        for variant in [c"faac", c"faac_no_tank", c"faac_no_recovery", c"aac1"] {
            assert_eq!(
                faac_controller_new(variant.as_ptr(), [0.0; 3].as_ptr(), r_ee.as_ptr(), &mut c),
                FaacStatus::Ok
            );
            counting_alloc::arm();
            for k in 0..5000 {
                let kf = f64::from(k);
                let f_d = [0.0, 0.0, if (k / 1500) % 2 == 0 { 20.0 } else { 0.0 }];
                let f_ext = [0.1 * (kf * 0.01).sin(), 0.0, 15.0 + 5.0 * (kf * 0.003).sin()];
                let x = [0.0, 0.0, -1e-4 * (kf * 0.02).cos()];
                let s = faac_controller_step(
                    c,
                    f_ext.as_ptr(),
                    x.as_ptr(),
                    f_d.as_ptr(),
                    [0.0; 3].as_ptr(),
                    r_ee.as_ptr(),
                    x_c.as_mut_ptr(),
                );
                assert_eq!(s, FaacStatus::Ok);
                assert_eq!(faac_controller_state(c, state.as_mut_ptr()), FaacStatus::Ok);
                assert_eq!(faac_map_eval(c"rqsfm".as_ptr(), f_ext[2], 1e-4, &mut y), FaacStatus::Ok);
                sum += x_c[2] + state.assume_init().tank + y;
            }
            let allocations = counting_alloc::disarm();
            assert_eq!(allocations, 0, "{variant:?}");
            faac_controller_free(c);
        }
    }
    assert!(sum.is_finite());
}
