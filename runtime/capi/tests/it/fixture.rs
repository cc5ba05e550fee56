//! The step fixture `tests/fixtures/sim_steps.txt`: controller inputs recorded from the Rust
//! simulation (`faac_control::sim::simulate_observed`) with the controller's outputs, for the C
//! test program (`tests/c/step_fixture.c`, run by `.ci/steps/c_api.sh`) to replay and compare
//! bit for bit.
//!
//! [`render`] is the generator. `fixture_is_what_the_sim_produces` fails when the committed
//! file differs from what it produces now (the controller or the sim changed); rewrite it with
//! `FAAC_BLESS=1 cargo test -p faac-capi --test it fixture`. `replay_through_the_c_api_is_bit_identical`
//! does what the C program does, from Rust.

use std::fmt::Write as _;
use std::path::PathBuf;

use faac::{FaacController, FaacState, FaacStatus};
use faac_control::plant::SensingCase;
use faac_control::sim::{simulate_observed, Scenario};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

fn path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/sim_steps.txt")
}

/// The runs of the fixture: (name, variant, scenario).
fn runs() -> Vec<(&'static str, &'static str, Scenario)> {
    // A surface tilted 12° about an axis in the horizontal plane, the tool square to it: every
    // component of every vector and of R_EE is non-zero. Low-passed noisy sensing; a 20 N
    // command from the start, released at 0.6 s (contact, adaptation, tank, recovery).
    let tilt = Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(1.0, 0.5, 0.0)), 0.21);
    let mut tilted = Scenario::flat(450, 3e4, 1e-3, vec![(0.0, 20.0), (0.6, 0.0)], SensingCase::Filtered, 7);
    tilted.surface.normal = tilt * Vector3::z();
    tilted.r_ee = tilt.matrix() * Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0));
    tilted.start = tilt * (tilted.start + Vector3::new(0.01, -0.02, 0.0));
    tilted.x_r = tilted.start;
    // The AAC baseline on a flat surface with additive noise.
    let flat = Scenario::flat(150, 1e4, 1e-3, vec![(0.0, 20.0)], SensingCase::Noisy, 3);
    vec![("faac_tilted", "faac", tilted), ("aac1_flat", "aac1", flat)]
}

fn hex(out: &mut String, values: &[f64]) {
    for v in values {
        write!(out, " {:x}", v.to_bits()).unwrap();
    }
}

/// The state's doubles in `FaacState` field order.
fn doubles(s: &FaacState) -> [f64; 20] {
    let [x, y, z] = s.x_c;
    [
        x,
        y,
        z,
        s.lambda_m3,
        s.r_md,
        s.lambda_d3,
        s.lambda_k3,
        s.lambda_s,
        s.tank,
        s.eta_t,
        s.beta_r,
        s.beta_f,
        s.beta_m,
        s.eps,
        s.std,
        s.f_e,
        s.dfe,
        s.d_lambda_m3,
        s.d_r_md,
        s.d_lambda_s,
    ]
}

fn flags(s: &FaacState) -> u8 {
    u8::from(s.valid) | u8::from(s.in_contact) << 1 | u8::from(s.maps_ran) << 2 | u8::from(s.recovering) << 3
}

/// The fixture's text: what the simulation feeds the controller and what it answers.
pub fn render() -> String {
    let mut out = String::from(
        "# faac-capi step fixture, recorded from faac_control::sim by runtime/capi/tests/it/fixture.rs\n\
         # (rewrite: FAAC_BLESS=1 cargo test -p faac-capi --test it fixture). Each number is the\n\
         # IEEE 754 bit pattern of an f64 in hex. A run is the line `run NAME VARIANT STEPS`, the line\n\
         # `start x_c0[3] r_ee[9]`, then one line per step:\n\
         # `s f_ext[3] x[3] f_d[3] x_r[3] r_ee[9] | FaacState's 20 doubles in field order | flags`,\n\
         # r_ee column-major, flags = valid + 2 in_contact + 4 maps_ran + 8 recovering.\n",
    );
    for (name, variant, sc) in runs() {
        let cfg = faac_control::variants::config(variant).expect("a shipped variant");
        writeln!(out, "run {name} {variant} {}", sc.steps).unwrap();
        out.push_str("start");
        hex(&mut out, sc.start.as_slice());
        hex(&mut out, sc.r_ee.as_slice());
        out.push('\n');
        simulate_observed(&cfg, &sc, |i, o| {
            out.push('s');
            for v in [&i.f_ext, &i.x, &i.f_d, &i.x_r] {
                hex(&mut out, v.as_slice());
            }
            hex(&mut out, i.r_ee.as_slice());
            out.push_str(" |");
            let s = FaacState::from(o);
            hex(&mut out, &doubles(&s));
            writeln!(out, " | {}", flags(&s)).unwrap();
        });
    }
    out
}

#[test]
fn fixture_is_what_the_sim_produces() {
    let now = render();
    if std::env::var_os("FAAC_BLESS").is_some() {
        std::fs::write(path(), &now).unwrap();
    }
    let committed = std::fs::read_to_string(path()).expect("the committed fixture");
    assert!(
        committed == now,
        "{} is not what the simulation produces now; if the change is intended, rewrite it with \
         FAAC_BLESS=1 cargo test -p faac-capi --test it fixture",
        path().display()
    );
}

/// A run of the fixture, parsed.
struct Run {
    variant: String,
    start: Vec<f64>,
    steps: Vec<(Vec<f64>, Vec<f64>, u8)>,
}

fn parse_hex(words: &[&str]) -> Vec<f64> {
    words.iter().map(|w| f64::from_bits(u64::from_str_radix(w, 16).expect("hex"))).collect()
}

fn parse(text: &str) -> Vec<Run> {
    let mut runs: Vec<Run> = Vec::new();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words[0] {
            "run" => runs.push(Run { variant: words[2].to_owned(), start: Vec::new(), steps: Vec::new() }),
            "start" => runs.last_mut().unwrap().start = parse_hex(&words[1..]),
            "s" => {
                let input = parse_hex(&words[1..22]);
                assert_eq!(words[22], "|");
                let expected = parse_hex(&words[23..43]);
                assert_eq!(words[43], "|");
                runs.last_mut().unwrap().steps.push((input, expected, words[44].parse().unwrap()));
            }
            w => panic!("unexpected line `{w} ...`"),
        }
    }
    runs
}

#[test]
fn replay_through_the_c_api_is_bit_identical() {
    let runs = parse(&std::fs::read_to_string(path()).expect("the committed fixture"));
    assert_eq!(runs.len(), 2);
    let mut compared = 0;
    for run in &runs {
        let name = std::ffi::CString::new(run.variant.as_str()).unwrap();
        let mut c: *mut FaacController = std::ptr::null_mut();
        let mut x_c = [0.0; 3];
        let mut state = std::mem::MaybeUninit::<FaacState>::uninit();
        // SAFETY: every pointer is to a live local or fixture vector of the length the header
        // asks for; the controller is freed once, after its last use.
        unsafe {
            let s0 = faac::controller::faac_controller_new(
                name.as_ptr(),
                run.start.as_ptr(),
                run.start[3..].as_ptr(),
                &mut c,
            );
            assert_eq!(s0, FaacStatus::Ok);
            for (k, (i, expected, fl)) in run.steps.iter().enumerate() {
                let p = |o: usize| i[o..].as_ptr();
                let status = faac::controller::faac_controller_step(
                    c,
                    p(0),
                    p(3),
                    p(6),
                    p(9),
                    p(12),
                    x_c.as_mut_ptr(),
                );
                assert_eq!(status, FaacStatus::Ok);
                assert_eq!(faac::controller::faac_controller_state(c, state.as_mut_ptr()), FaacStatus::Ok);
                let s = state.assume_init();
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&doubles(&s)), bits(expected), "{} step {k}", run.variant);
                assert_eq!(bits(&x_c), bits(&expected[..3]));
                assert_eq!(flags(&s), *fl);
                compared += 1;
            }
            faac::controller::faac_controller_free(c);
        }
    }
    assert_eq!(compared, 600);
}
