//! `Controller::step` allocates nothing: a counting global allocator watches a long run of steps
//! for every mechanism combination, after construction.
#![allow(unsafe_code, reason = "a counting #[global_allocator] must implement the unsafe GlobalAlloc trait")]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use faac_runtime::config::{ControllerConfig, MapFn, Mechanisms};
use faac_runtime::controller::{Controller, StepInput};
use nalgebra::{Matrix3, Vector3};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counter is a side effect.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ARMED.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ARMED.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A hard-coded copy of `rules/faac.fz`'s flattened values (test code only).
const VALUES: &[(&str, f64)] = &[
    ("lambda_m3_min", 2.0),
    ("lambda_m3_max", 10.0),
    ("r_md_min", 1.0),
    ("r_md_max", 20.0),
    ("lambda_s_min", 2.0),
    ("lambda_s_max", 5.0),
    ("f_contact", 2.0),
    ("n_w", 200.0),
    ("tank_min", 0.2),
    ("tank_max", 10.0),
    ("zeta_min", 1.0),
    ("lambda_k_eps", 1e-6),
    ("tau_base", 1.0),
    ("tau_max", 5.0),
    ("gamma_d", 5.0),
    ("rho", 1e-3),
    ("sample_time", 0.002),
    ("lambda_m3_init", 3.0),
    ("lambda_d3_init", 6000.0),
    ("r_md_init", 1.0),
    ("lambda_s_init", 2.0),
    ("lambda_k3_nom", 5000.0),
    ("lambda_m_trans", 3.0),
    ("lambda_d_trans", 6000.0),
    ("lambda_k_trans", 5000.0),
    ("tank_init", 5.0),
    ("aac_gain", 2000.0),
    ("aac_ref_offset", 0.05),
    ("aac_stiffness_min", 10.0),
    ("aac_stiffness_max", 100000.0),
    ("aac_stiffness_init", 1000.0),
];

fn lookup(name: &str) -> Option<f64> {
    VALUES.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}

fn map(scale: f64) -> Option<MapFn> {
    Some(Arc::new(move |a: f64, b: f64| scale * (a * 1e-3 + b * 1e-4).tanh()))
}

#[test]
fn step_allocates_nothing() {
    for (tank, recovery, stiffness_adaptation) in
        [(true, true, false), (false, true, false), (true, false, false), (false, false, true)]
    {
        let cfg = ControllerConfig::new(
            "alloc",
            map(0.5),
            map(2.5),
            map(0.05),
            Mechanisms { tank, recovery, stiffness_adaptation },
            &|_| None,
            &lookup,
        )
        .expect("valid values");
        let mut c = Controller::new(cfg, Vector3::zeros(), Matrix3::identity());
        let mut sum = 0.0;
        ARMED.with(|a| a.set(true));
        for k in 0..20_000 {
            let kf = f64::from(k);
            let fd = if (k / 3000) % 2 == 0 { 20.0 } else { 0.0 };
            let input = StepInput {
                f_ext: Vector3::new(0.1 * (kf * 0.01).sin(), 0.0, 15.0 + 5.0 * (kf * 0.003).sin()),
                x: Vector3::new(0.0, 0.0, -1e-4 * (kf * 0.02).cos()),
                r_ee: Matrix3::identity(),
                f_d: Vector3::new(0.0, 0.0, fd),
                x_r: Vector3::zeros(),
            };
            sum += c.step(&input).x_c.z;
        }
        ARMED.with(|a| a.set(false));
        assert!(sum.is_finite());
        assert_eq!(
            ALLOCATIONS.load(Ordering::Relaxed),
            0,
            "tank {tank} recovery {recovery} aac {stiffness_adaptation}"
        );
    }
}
