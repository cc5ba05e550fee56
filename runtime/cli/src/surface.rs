//! `faac surface` and `faac plot` without the terminal: the plane a map's surface lies in (two
//! inputs on a grid, the others held) and the surface written as CSV.
//!
//! Any map of a `.fz`, FLL or FIS file: the grid spans the inputs chosen with `--x` and `--y`
//! (default: the first two); every other input is held at the value `--at NAME=VALUE` gives it,
//! or at the middle of its range, and each held input is stated ([`Plane::notes`]; in the CSV,
//! a `#` line before the header: `# food = 5 (the middle of its range [0, 10])`). A map of one
//! input has a line, not a plane.
//!
//! The CSV: the header `x,y,out1,out2…` (the chosen inputs' names, then every output's name),
//! then N² rows. Each axis spans its input's range (`--range NAME=LO:HI` replaces it; an input
//! whose range is not finite needs one) with N points, `x_i = lo + i·(hi − lo)/(N − 1)` (the last
//! point is `hi` exactly); `x` varies fastest. Numbers use Rust's shortest round-trip
//! formatting, so reading a row back gives the exact `f64` values that were evaluated.

use faac_dsl::ir::System;

use crate::evaluate::{Batch, CHUNK};
use crate::table::{format_number, TableFormat, TableWriter};

/// `NAME=VALUE`, VALUE a number (`nan` and `inf` allowed).
pub fn parse_at(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s.split_once('=').ok_or_else(|| format!("`{s}`: expected NAME=VALUE"))?;
    let v = crate::table::parse_number(value.trim())
        .ok_or_else(|| format!("`{s}`: `{value}` is not a number"))?;
    Ok((name.trim().to_string(), v))
}

/// `NAME=LO:HI`, finite, LO < HI.
pub fn parse_range(s: &str) -> Result<(String, (f64, f64)), String> {
    let (name, range) = s.split_once('=').ok_or_else(|| format!("`{s}`: expected NAME=LO:HI"))?;
    let (lo, hi) = range.split_once(':').ok_or_else(|| format!("`{s}`: expected NAME=LO:HI"))?;
    let num = |t: &str| t.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    match (num(lo), num(hi)) {
        (Some(lo), Some(hi)) if lo < hi => Ok((name.trim().to_string(), (lo, hi))),
        _ => Err(format!("`{s}`: LO and HI must be finite numbers with LO < HI")),
    }
}

/// Where the grid lies: the two axes and the held inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    /// The first axis: input index and span.
    pub x: (usize, (f64, f64)),
    /// The second axis, if the map has two inputs or more.
    pub y: Option<(usize, (f64, f64))>,
    /// Every input's value where it is held (the axes' entries are overwritten per point).
    pub base: Vec<f64>,
    /// The held inputs, one line each, as the CSV states them.
    pub notes: Vec<String>,
}

/// Chooses the plane of `system`: the axes named (or the first inputs), each held input's value.
pub fn plane(
    system: &System,
    x: Option<&str>,
    y: Option<&str>,
    at: &[(String, f64)],
    ranges: &[(String, (f64, f64))],
) -> anyhow::Result<Plane> {
    let names = || system.inputs.iter().map(|i| i.name.as_str()).collect::<Vec<_>>().join(", ");
    let find = |name: &str, what: &str| {
        system.input(name).ok_or_else(|| {
            anyhow::anyhow!(
                "{what} `{name}`: map `{}` has no such input; its inputs are: {}",
                system.name,
                names()
            )
        })
    };
    anyhow::ensure!(
        !system.inputs.is_empty(),
        "map `{}` has no inputs: there is no surface to draw",
        system.name
    );
    let xi = match x {
        Some(n) => find(n, "--x")?,
        None => (0..system.inputs.len()).find(|&i| Some(system.inputs[i].name.as_str()) != y).unwrap_or(0),
    };
    let yi = match y {
        Some(n) => Some(find(n, "--y")?),
        None => (0..system.inputs.len()).find(|&i| i != xi),
    };
    anyhow::ensure!(yi != Some(xi), "--x and --y both name `{}`: choose two inputs", system.inputs[xi].name);
    for (name, _) in ranges {
        let i = find(name, "--range")?;
        anyhow::ensure!(i == xi || Some(i) == yi, "--range {name}: `{name}` is not on the grid (--x or --y)");
    }
    let span = |i: usize| -> anyhow::Result<(f64, f64)> {
        let v = &system.inputs[i];
        let given = ranges.iter().rev().find(|(n, _)| *n == v.name).map(|(_, r)| *r);
        let span = given.unwrap_or((v.lo, v.hi));
        anyhow::ensure!(
            span.0.is_finite() && span.1.is_finite() && span.0 < span.1,
            "input `{}` has the range [{}, {}]: give the grid a finite one with --range {}=LO:HI",
            v.name,
            format_number(v.lo),
            format_number(v.hi),
            v.name
        );
        Ok(span)
    };
    let mut base = vec![f64::NAN; system.inputs.len()];
    let mut notes = Vec::new();
    for (name, _) in at {
        let i = find(name, "--at")?;
        anyhow::ensure!(i != xi && Some(i) != yi, "--at {name}: `{name}` is on the grid; hold another input");
    }
    for (i, v) in system.inputs.iter().enumerate().filter(|&(i, _)| i != xi && Some(i) != yi) {
        let given = at.iter().rev().find(|(n, _)| *n == v.name).map(|(_, x)| *x);
        base[i] = given.unwrap_or((v.lo + v.hi) / 2.0);
        let why = match given {
            Some(_) => "held by --at".to_string(),
            None if base[i].is_finite() => {
                format!("the middle of its range [{}, {}]", format_number(v.lo), format_number(v.hi))
            }
            None => anyhow::bail!(
                "input `{}` is held off the grid, and its range [{}, {}] has no middle: give it a value with --at {}=VALUE",
                v.name,
                format_number(v.lo),
                format_number(v.hi),
                v.name
            ),
        };
        notes.push(format!("{} = {} ({why})", v.name, format_number(base[i])));
    }
    let y = match yi {
        Some(i) => Some((i, span(i)?)),
        None => None,
    };
    Ok(Plane { x: (xi, span(xi)?), y, base, notes })
}

/// The `n` grid points spanning `[lo, hi]`, both ends included (`n ≥ 2`).
pub fn grid(lo: f64, hi: f64, n: u32) -> Vec<f64> {
    let last = n.saturating_sub(1).max(1);
    (0..n).map(|i| if i == last { hi } else { lo + f64::from(i) * (hi - lo) / f64::from(last) }).collect()
}

/// Writes the surface as CSV to `out`: the held inputs' lines, the header, then every grid point
/// with its outputs, evaluated in blocks by `engine`.
pub fn write_surface(
    system: &System,
    plane: &Plane,
    n: u32,
    engine: &mut dyn Batch,
    mut out: impl std::io::Write,
) -> anyhow::Result<()> {
    for note in &plane.notes {
        writeln!(out, "# {note}").map_err(anyhow::Error::new)?;
    }
    let mut w = TableWriter::new(out, TableFormat::Csv);
    w.begin();
    w.cell(&system.inputs[plane.x.0].name);
    if let Some((yi, _)) = plane.y {
        w.cell(&system.inputs[yi].name);
    }
    for o in &system.outputs {
        w.cell(&o.name);
    }
    w.end().map_err(anyhow::Error::new)?;
    let xs = grid(plane.x.1 .0, plane.x.1 .1, n);
    let ys = plane.y.map_or(vec![f64::NAN], |(_, (lo, hi))| grid(lo, hi, n));
    let point = |p: usize| (xs[p % xs.len()], ys[p / xs.len()]);
    let total = xs.len() * ys.len();
    let (ni, m) = (system.inputs.len(), system.outputs.len());
    let mut inputs = Vec::with_capacity(CHUNK * ni);
    let mut outputs = vec![0.0; CHUNK * m];
    for start in (0..total).step_by(CHUNK) {
        let rows = CHUNK.min(total - start);
        inputs.clear();
        for p in start..start + rows {
            let (x, y) = point(p);
            let at = inputs.len();
            inputs.extend_from_slice(&plane.base);
            inputs[at + plane.x.0] = x;
            if let Some((yi, _)) = plane.y {
                inputs[at + yi] = y;
            }
        }
        engine.process(&inputs, &mut outputs[..rows * m], rows).map_err(anyhow::Error::msg)?;
        for (r, p) in (start..start + rows).enumerate() {
            let (x, y) = point(p);
            w.begin();
            w.number(x);
            if plane.y.is_some() {
                w.number(y);
            }
            for &v in &outputs[r * m..(r + 1) * m] {
                w.number(v);
            }
            w.end().map_err(anyhow::Error::new)?;
        }
    }
    w.flush().map_err(anyhow::Error::new)
}
