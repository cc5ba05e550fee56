//! Large generated `.fz` files, for the linear-time test of the front end and the `check`
//! benchmark: the small valid program `faac-dsl/tests/data/small.fz` followed by `n` repeated
//! declarations.

/// The small valid program every large file starts from.
pub const BASE: &str = include_str!("../../faac-dsl/tests/data/small.fz");

/// `BASE` and `n` variants `variant vK : v { tank off }` (about 31 bytes each: 40 000 variants
/// make a 1.2 MB file). It compiles, without diagnostics.
pub fn variants(n: usize) -> String {
    repeated(n, |k| format!("variant v{k} : v {{ tank off }}\n"))
}

/// `BASE` and `n` empty parameter blocks `params pK { }`. It compiles, without diagnostics.
pub fn empty_params(n: usize) -> String {
    repeated(n, |k| format!("params p{k} {{ }}\n"))
}

/// `BASE` and `n` blocks `params bK { bogus = 1 }`: `n` `unknown-parameter` errors.
pub fn bad_params(n: usize) -> String {
    repeated(n, |k| format!("params b{k} {{ bogus = 1 }}\n"))
}

fn repeated(n: usize, line: impl Fn(usize) -> String) -> String {
    let mut s = String::from(BASE);
    for k in 0..n {
        s.push_str(&line(k));
    }
    s
}
