//! `FaacController`: a [`faac_control::controller::Controller`] of a shipped variant, behind
//! an opaque pointer.
//!
//! Conventions of every function here (the header repeats them):
//! - vectors are `double[3]` in the world frame, SI units, the sensor's sign convention
//!   (`f_ext` is the force the environment exerts on the tool);
//! - `r_ee` is the tool rotation R_EE as `double[9]` in column-major order: `r_ee[0..3]` is
//!   the tool x axis in the world frame, `r_ee[3..6]` its y axis, `r_ee[6..9]` its z axis (the
//!   layout of an Eigen `Matrix3d`'s `data()`);
//! - the controller runs at its variant's sample time (`faac_controller_sample_time`): call
//!   `faac_controller_step` once per sample.

use faac_control::controller::{Controller, StepInput, StepOutput};
use faac_control::variants::{self, VariantError};
use nalgebra::{Matrix3, Vector3};
use std::ffi::c_char;

use crate::args::{self, non_null};
use crate::status::{guard, FaacStatus};

/// A controller (opaque). Create it with `faac_controller_new`, free it with
/// `faac_controller_free`. One thread at a time may use it; it may move between threads.
pub struct FaacController {
    inner: Controller,
    /// An earlier call panicked inside this controller: its state may be half-updated.
    poisoned: bool,
}

/// The controller's state after its last step (or, before the first, its initial state): the
/// command, the adapted parameters, the tank, the gates and the step's diagnostics. The fields
/// are the Rust `StepOutput`'s, in SI units.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaacState {
    /// Command position x_c (m), world frame.
    pub x_c: [f64; 3],
    /// Applied λ_M,3 (kg), the contact-axis virtual mass.
    pub lambda_m3: f64,
    /// Applied r_MD, the damper–mass ratio.
    pub r_md: f64,
    /// Applied λ_D,3 (N·s/m), the contact-axis damping (Eq. 27).
    pub lambda_d3: f64,
    /// Applied λ_K,3 (N/m), the contact-axis stiffness.
    pub lambda_k3: f64,
    /// Applied λ_s (kg), the lower bound of λ_M,3.
    pub lambda_s: f64,
    /// Tank energy T after the step (J).
    pub tank: f64,
    /// Admissibility factor η_T of the step (Eqs. 35–37).
    pub eta_t: f64,
    /// Controller-side gate β'_r on the reference-spring power (Eq. 46); 1 with the tank off.
    pub beta_r: f64,
    /// Controller-side gate β'_f on the force-drive power (Eq. 46); 1 with the tank off.
    pub beta_f: f64,
    /// Tank-side gate β_m on the parametric energy (Eq. 45).
    pub beta_m: f64,
    /// Rendering-quality index ε (N), Eq. (16).
    pub eps: f64,
    /// STD(x_c − x) over the window (m).
    pub std: f64,
    /// Force error f_e (N), Eq. (23).
    pub f_e: f64,
    /// Force-error rate Δf_e (N/s), Eq. (24).
    pub dfe: f64,
    /// MAFM's output Δλ*_M,3 of the step (kg); 0 when the maps did not run.
    pub d_lambda_m3: f64,
    /// DMRFM's output Δr*_MD of the step; 0 when the maps did not run.
    pub d_r_md: f64,
    /// RQ-SFM's output Δλ*_s of the step (kg); 0 when the maps did not run.
    pub d_lambda_s: f64,
    /// The contact-axis force exceeded F_contact.
    pub in_contact: bool,
    /// The step took its input: false after a step refused for a non-finite input.
    pub valid: bool,
    /// The maps were evaluated this step (force command and contact, not AAC).
    pub maps_ran: bool,
    /// Recovery (Algorithm 2) set this step's candidates.
    pub recovering: bool,
}

impl From<&StepOutput> for FaacState {
    fn from(o: &StepOutput) -> Self {
        FaacState {
            x_c: o.x_c.into(),
            lambda_m3: o.lambda_m3,
            r_md: o.r_md,
            lambda_d3: o.lambda_d3,
            lambda_k3: o.lambda_k3,
            lambda_s: o.lambda_s,
            tank: o.tank,
            eta_t: o.eta_t,
            beta_r: o.beta_r,
            beta_f: o.beta_f,
            beta_m: o.beta_m,
            eps: o.eps,
            std: o.std,
            f_e: o.f_e,
            dfe: o.dfe,
            d_lambda_m3: o.d_lambda_m3,
            d_r_md: o.d_r_md,
            d_lambda_s: o.d_lambda_s,
            in_contact: o.in_contact,
            valid: o.valid,
            maps_ran: o.maps_ran,
            recovering: o.recovering,
        }
    }
}

/// The start pose at `x_c0` and `r_ee`, refused if not finite.
///
/// # Safety
/// As for [`faac_controller_new`].
unsafe fn start_pose(x_c0: *const f64, r_ee: *const f64) -> Result<(Vector3<f64>, Matrix3<f64>), FaacStatus> {
    // SAFETY: the caller's contract.
    let (x, r) = unsafe { (args::read::<3>(x_c0)?, args::read::<9>(r_ee)?) };
    if !x.iter().chain(r.iter()).all(|v| v.is_finite()) {
        return Err(FaacStatus::NonFiniteInput);
    }
    Ok((Vector3::from(x), Matrix3::from_column_slice(&r)))
}

/// Runs `body` on the controller at `c`, unless null or poisoned; a panic poisons it.
///
/// # Safety
/// `c` is null or a controller from `faac_controller_new`, not yet freed, not in use by another
/// thread.
unsafe fn with_controller(
    c: *mut FaacController,
    body: impl FnOnce(&mut Controller) -> Result<(), FaacStatus>,
) -> FaacStatus {
    if c.is_null() {
        return FaacStatus::NullPointer;
    }
    // SAFETY: non-null, and the caller's contract gives exclusive access to a live controller.
    let ctl = unsafe { &mut *c };
    if ctl.poisoned {
        return FaacStatus::Poisoned;
    }
    let status = guard(|| body(&mut ctl.inner));
    if status == FaacStatus::Panic {
        ctl.poisoned = true;
    }
    status
}

/// Runs `body` on the controller at `c` to read it, unless null or poisoned.
///
/// # Safety
/// `c` is null or a controller from `faac_controller_new`, not yet freed, not being changed by
/// another thread.
unsafe fn read_controller(
    c: *const FaacController,
    body: impl FnOnce(&Controller) -> Result<(), FaacStatus>,
) -> FaacStatus {
    if c.is_null() {
        return FaacStatus::NullPointer;
    }
    // SAFETY: non-null, and the caller's contract gives a live controller nobody changes now.
    let ctl = unsafe { &*c };
    if ctl.poisoned {
        return FaacStatus::Poisoned;
    }
    guard(|| body(&ctl.inner))
}

/// Creates a controller of the shipped variant `variant` (`"faac"`, `"faac_m"`, `"aac1"`, ...:
/// see `faac_variant_name`), at rest at the command position `x_c0[3]` with tool rotation
/// `r_ee[9]`, its parameters at their initial values, and writes it to `*out`. On error `*out`
/// is set to null (if `out` is not null). The controller allocates here, never in a step.
///
/// # Safety
/// `variant` is null or a NUL-terminated string; `x_c0` and `r_ee` are null or point to 3 and
/// 9 readable doubles; `out` is null or points to a writable `FaacController *`.
#[no_mangle]
pub unsafe extern "C" fn faac_controller_new(
    variant: *const c_char,
    x_c0: *const f64,
    r_ee: *const f64,
    out: *mut *mut FaacController,
) -> FaacStatus {
    guard(|| {
        // SAFETY: the caller's contract, passed on.
        unsafe { args::write(out, std::ptr::null_mut())? };
        // SAFETY: as above.
        let (x, r) = unsafe { start_pose(x_c0, r_ee)? };
        // SAFETY: as above.
        let cfg = unsafe { args::with_name(variant, |name| variants::config(name).map_err(variant_status))? };
        let c = Box::new(FaacController { inner: Controller::new(cfg, x, r), poisoned: false });
        // SAFETY: as above.
        unsafe { args::write(out, Box::into_raw(c)) }
    })
}

fn variant_status(e: VariantError) -> FaacStatus {
    match e {
        VariantError::Unknown { .. } => FaacStatus::UnknownVariant,
        VariantError::Config(_) => FaacStatus::InvalidConfig,
    }
}

/// Frees a controller; null is allowed (and does nothing). Always `FAAC_STATUS_OK`.
///
/// # Safety
/// `c` is null or a controller from `faac_controller_new` not yet freed; it is not used after.
#[no_mangle]
pub unsafe extern "C" fn faac_controller_free(c: *mut FaacController) -> FaacStatus {
    guard(|| {
        if !c.is_null() {
            // SAFETY: the caller's contract: `c` came from `Box::into_raw` and is freed once.
            drop(unsafe { Box::from_raw(c) });
        }
        Ok(())
    })
}

/// One control step: the measured force `f_ext[3]` (N) and position `x[3]` (m), the desired
/// contact force `f_d[3]` (N; zero for free motion), the reference position `x_r[3]` (m) and
/// the tool rotation `r_ee[9]`; writes the command position to `x_c[3]` (m).
///
/// Allocation-free, bounded in time, never blocks: fit for a real-time loop. If an input is NaN
/// or infinite the step is refused (`FAAC_STATUS_NON_FINITE_INPUT`): the previous command is
/// written to `x_c` (so a caller that ignores the code still sends a held command), the state
/// is unchanged but for `valid = false`.
///
/// # Safety
/// `c` is null or a controller from `faac_controller_new`, not yet freed, not in use by another
/// thread; `f_ext`, `x`, `f_d`, `x_r` are null or point to 3 readable doubles, `r_ee` to 9;
/// `x_c` is null or points to 3 writable doubles.
#[no_mangle]
pub unsafe extern "C" fn faac_controller_step(
    c: *mut FaacController,
    f_ext: *const f64,
    x: *const f64,
    f_d: *const f64,
    x_r: *const f64,
    r_ee: *const f64,
    x_c: *mut f64,
) -> FaacStatus {
    // SAFETY: the caller's contract, passed on (every pointer is read before the step runs).
    unsafe {
        with_controller(c, |ctl| {
            non_null(x_c)?;
            let input = StepInput {
                f_ext: Vector3::from(args::read::<3>(f_ext)?),
                x: Vector3::from(args::read::<3>(x)?),
                f_d: Vector3::from(args::read::<3>(f_d)?),
                x_r: Vector3::from(args::read::<3>(x_r)?),
                r_ee: Matrix3::from_column_slice(&args::read::<9>(r_ee)?),
            };
            let out = ctl.step(&input);
            args::write_array(x_c, out.x_c.into())?;
            if out.valid {
                Ok(())
            } else {
                Err(FaacStatus::NonFiniteInput)
            }
        })
    }
}

/// Writes the controller's state after its last step (before the first: its initial state) to
/// `*state`.
///
/// # Safety
/// `c` is null or a controller from `faac_controller_new`, not yet freed, not being stepped or
/// reset by another thread (reading it from several threads at once is allowed); `state` is
/// null or points to a writable `FaacState`.
#[no_mangle]
pub unsafe extern "C" fn faac_controller_state(
    c: *const FaacController,
    state: *mut FaacState,
) -> FaacStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { read_controller(c, |ctl| args::write(state, FaacState::from(ctl.last_output()))) }
}

/// Writes the controller's sample time T_s (s) to `*seconds`: step it once per T_s.
///
/// # Safety
/// As for `faac_controller_state`; `seconds` is null or points to a writable double.
#[no_mangle]
pub unsafe extern "C" fn faac_controller_sample_time(
    c: *const FaacController,
    seconds: *mut f64,
) -> FaacStatus {
    // SAFETY: the caller's contract, passed on.
    unsafe { read_controller(c, |ctl| args::write(seconds, ctl.config().params.sample_time)) }
}

/// Resets the controller to rest at `x_c0[3]` with tool rotation `r_ee[9]`, as newly created
/// with its variant; clears a poisoned controller. Allocates (call it when activating, not in
/// the control loop). A non-finite pose is refused and nothing changes.
///
/// # Safety
/// `c` is null or a controller from `faac_controller_new`, not yet freed, not in use by another
/// thread; `x_c0` and `r_ee` are null or point to 3 and 9 readable doubles.
#[no_mangle]
pub unsafe extern "C" fn faac_controller_reset(
    c: *mut FaacController,
    x_c0: *const f64,
    r_ee: *const f64,
) -> FaacStatus {
    guard(|| {
        args::non_null(c)?;
        // SAFETY: the caller's contract, passed on.
        let (x, r) = unsafe { start_pose(x_c0, r_ee)? };
        // SAFETY: non-null, and the caller's contract gives exclusive access to a live controller.
        let ctl = unsafe { &mut *c };
        *ctl = FaacController { inner: Controller::new(ctl.inner.config().clone(), x, r), poisoned: false };
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A controller whose MAFM panics: the panic path inside a real step, as the guard sees it.
    #[test]
    fn a_panic_inside_a_step_is_a_code_and_poisons_the_controller() {
        let mut cfg = variants::config("faac").unwrap();
        cfg.mafm = Some(std::sync::Arc::new(|_, _| panic!("forced by the test")));
        let r_ee = [1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0];
        let r = Matrix3::from_column_slice(&r_ee);
        let c = Box::into_raw(Box::new(FaacController {
            inner: Controller::new(cfg, Vector3::zeros(), r),
            poisoned: false,
        }));
        // In contact under a force command, so that the maps run.
        let (f_ext, x, f_d, x_r) = ([0.0, 0.0, 5.0], [0.0; 3], [0.0, 0.0, 20.0], [0.0; 3]);
        let mut x_c = [f64::NAN; 3];
        let mut state = std::mem::MaybeUninit::<FaacState>::uninit();
        // SAFETY: every pointer is to a live local of the right size; `c` is freed once, last.
        unsafe {
            let step = |x_c: &mut [f64; 3]| {
                faac_controller_step(
                    c,
                    f_ext.as_ptr(),
                    x.as_ptr(),
                    f_d.as_ptr(),
                    x_r.as_ptr(),
                    r_ee.as_ptr(),
                    x_c.as_mut_ptr(),
                )
            };
            assert_eq!(step(&mut x_c), FaacStatus::Panic);
            assert_eq!(step(&mut x_c), FaacStatus::Poisoned);
            assert_eq!(faac_controller_state(c, state.as_mut_ptr()), FaacStatus::Poisoned);
            assert_eq!(faac_controller_reset(c, x.as_ptr(), r_ee.as_ptr()), FaacStatus::Ok);
            assert_eq!(faac_controller_state(c, state.as_mut_ptr()), FaacStatus::Ok);
            assert!(state.assume_init().valid);
            assert_eq!(faac_controller_free(c), FaacStatus::Ok);
        }
    }
}
