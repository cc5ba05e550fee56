//! Axes of every figure: the one tick formatter ([`fmt_tick`]), linear or log scales
//! ([`Scale`]), the y-range rule ([`y_range`]) and the one mesh style ([`mesh`]).

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::e;

/// Digits as Unicode superscripts, with a superscript minus: `-3` → "⁻³".
fn superscript(n: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(c.to_digit(10).map_or(c, |d| DIGITS[d as usize]));
    }
    s
}

/// A unit as figures and the report print it, from the ASCII of a rules file: `*` as `·`
/// (`N*s/m` → `N·s/m`), `^n` as a superscript (`m^2` → `m²`, `s^-1` → `s⁻¹`), and the micro
/// prefix written `u` as `µ` (`um` → `µm`, `us` → `µs`). Anything else is kept as it is.
pub fn pretty_unit(unit: &str) -> String {
    let mut out = String::with_capacity(unit.len());
    let mut chars = unit.chars().peekable();
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        match word.as_str() {
            "um" => out.push_str("µm"),
            "us" => out.push_str("µs"),
            w => out.push_str(w),
        }
        word.clear();
    };
    while let Some(c) = chars.next() {
        match c {
            '*' => {
                flush(&mut word, &mut out);
                out.push('·');
            }
            '^' => {
                flush(&mut word, &mut out);
                let mut exp = String::new();
                while let Some(&d) = chars.peek() {
                    if d.is_ascii_digit() || (d == '-' && exp.is_empty()) {
                        exp.push(d);
                        chars.next();
                    } else {
                        break;
                    }
                }
                match exp.parse::<i32>() {
                    Ok(n) => out.push_str(&superscript(n)),
                    Err(_) => {
                        out.push('^');
                        out.push_str(&exp);
                    }
                }
            }
            c if c.is_alphanumeric() => word.push(c),
            c => {
                flush(&mut word, &mut out);
                out.push(c);
            }
        }
    }
    flush(&mut word, &mut out);
    out
}

/// `text` without trailing zeros after a decimal point, nor the point itself: "80.0" → "80".
fn strip_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

/// The typographic minus for a leading ASCII one.
fn minus(text: &str) -> String {
    text.strip_prefix('-').map_or_else(|| text.to_string(), |rest| format!("−{rest}"))
}

/// Formats `v` as a tick label on an axis whose largest magnitude is `scale`: plain decimals
/// (three significant digits of the scale, no trailing zeros) when 10⁻² ≤ scale < 10⁴, else
/// `m·10ᵉ` (`10ᵉ` when m = 1). Zero, and values below 10⁻⁹ of the scale, print "0", never
/// "-0"; NaN prints "n/a".
pub fn fmt_tick(v: f64, scale: f64) -> String {
    if v.is_nan() {
        return "n/a".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "∞".into() } else { "−∞".into() };
    }
    let scale = if scale.is_finite() && scale > 0.0 { scale } else { v.abs() };
    if v == 0.0 || v.abs() < scale * 1e-9 {
        return "0".into();
    }
    if (1e-2..1e4).contains(&scale) {
        #[allow(clippy::cast_possible_truncation, reason = "log10 of a value in [1e-2, 1e4)")]
        let mag = scale.log10().floor() as i32;
        let decimals = usize::try_from((2 - mag).clamp(0, 6)).unwrap_or(0);
        let text = format!("{v:.decimals$}");
        let text = strip_zeros(&text);
        return if text.parse::<f64>().is_ok_and(|x| x == 0.0) { "0".into() } else { minus(text) };
    }
    #[allow(clippy::cast_possible_truncation, reason = "the exponent of a finite f64")]
    let mut exp = v.abs().log10().floor() as i32;
    let mut m = v / 10f64.powi(exp);
    if (m.abs() * 100.0).round() >= 1000.0 {
        m /= 10.0;
        exp += 1;
    }
    let mantissa = format!("{m:.2}");
    match strip_zeros(&mantissa) {
        "1" => format!("10{}", superscript(exp)),
        "-1" => format!("−10{}", superscript(exp)),
        mant => format!("{}·10{}", minus(mant), superscript(exp)),
    }
}

/// One number on its own (annotations, legend keys, captions): `fmt_tick(v, |v|)`.
pub fn fmt_num(v: f64) -> String {
    fmt_tick(v, v.abs())
}

/// How values map to an axis: as they are, or as log₁₀ with values at or below `floor` (zero
/// included) drawn at the floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scale {
    /// A linear axis.
    Linear,
    /// A log axis; values ≤ `floor` are drawn at `floor`.
    Log {
        /// The smallest value drawn (a power of ten).
        floor: f64,
    },
}

impl Scale {
    /// A log scale when the positive finite values span at least two decades, else linear. The
    /// floor is the power of ten at or below the smallest positive value, but at most six
    /// decades below the largest (smaller values, and zeros, are drawn at the floor).
    pub fn for_values(values: impl IntoIterator<Item = f64>) -> Scale {
        Scale::for_values_spanning(values, 100.0)
    }

    /// As [`Scale::for_values`], with a log scale from a ratio `min_ratio` of the largest to
    /// the smallest positive value on.
    pub fn for_values_spanning(values: impl IntoIterator<Item = f64>, min_ratio: f64) -> Scale {
        let (lo, hi) = values
            .into_iter()
            .filter(|v| v.is_finite() && *v > 0.0)
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
        if hi <= 0.0 || hi / lo < min_ratio {
            return Scale::Linear;
        }
        Scale::Log { floor: 10f64.powf(lo.log10().floor().max(hi.log10().floor() - 6.0)) }
    }

    /// Where `v` is drawn, in axis coordinates (log₁₀ of the value on a log scale).
    pub fn to_axis(self, v: f64) -> f64 {
        match self {
            Scale::Linear => v,
            Scale::Log { floor } => v.max(floor).log10(),
        }
    }

    /// The axis range, in axis coordinates, holding every finite value with a margin of `pad`
    /// of the span (at least a tenth of a decade on a log scale).
    pub fn range(self, values: &[&[f64]], pad: f64) -> (f64, f64) {
        let drawn: Vec<f64> = values
            .iter()
            .flat_map(|s| s.iter())
            .filter(|v| v.is_finite())
            .map(|&v| self.to_axis(v))
            .collect();
        let (lo, hi) = padded(&drawn, pad);
        match self {
            Scale::Linear => (lo, hi),
            Scale::Log { .. } => (lo.min(self.to_axis(0.0) - 0.1), hi.max(lo + 1.0)),
        }
    }

    /// The tick label at axis coordinate `u` on an axis from `lo` to `hi` (axis coordinates):
    /// every value on a linear scale, only whole decades on a log scale.
    pub fn label(self, u: f64, lo: f64, hi: f64) -> String {
        match self {
            Scale::Linear => fmt_tick(u, lo.abs().max(hi.abs())),
            Scale::Log { .. } if (u - u.round()).abs() < 1e-6 => {
                // Decades as plain numbers when all of them read well so (0.01 … 1000), else
                // all as powers of ten: one style per axis.
                #[allow(clippy::cast_possible_truncation, reason = "a decade of a finite axis")]
                let n = u.round() as i32;
                if lo.ceil() >= -2.0 && hi.floor() <= 3.0 {
                    fmt_num(10f64.powi(n))
                } else {
                    format!("10{}", superscript(n))
                }
            }
            Scale::Log { .. } => String::new(),
        }
    }
}

/// The range of `values` (finite ones) widened by `pad` of its span on each side; a flat or
/// empty series gets a unit-wide range.
pub(super) fn padded(values: &[f64], pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * hi.abs().max(1.0) {
        let w = hi.abs().max(1.0) * 0.1;
        return (lo - w, hi + w);
    }
    let p = (hi - lo) * pad;
    (lo - p, hi + p)
}

/// A value of a panel that is not drawn inside its y range: a peak above, a dip below, or the
/// first non-finite sample (`value` NaN or infinite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outside {
    /// Where (x axis units, e.g. s).
    pub x: f64,
    /// The value (y axis units).
    pub value: f64,
}

/// The y range of a panel and what lies outside it.
#[derive(Debug, Clone, PartialEq)]
pub struct YRange {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// The values outside, to be annotated: the highest above `hi`, the lowest below `lo`,
    /// the first non-finite one.
    pub outside: Vec<Outside>,
}

/// The y-range rule of every time-series panel: the range of the data with a margin of `pad`
/// of its span when `fixed` is `None`; else `fixed` (for panels that must share a range), with
/// the highest value above it, the lowest below it and the first non-finite value listed in
/// `outside`, so that no peak is lost without a note. `x` gives the position of each sample.
pub fn y_range(x: &[f64], series: &[&[f64]], fixed: Option<(f64, f64)>, pad: f64) -> YRange {
    let all: Vec<f64> = series.iter().flat_map(|s| s.iter().copied()).collect();
    let (lo, hi) = fixed.unwrap_or_else(|| padded(&all, pad));
    let mut above: Option<Outside> = None;
    let mut below: Option<Outside> = None;
    let mut bad: Option<Outside> = None;
    for s in series {
        for (&xi, &v) in x.iter().zip(s.iter()) {
            if !v.is_finite() {
                if bad.is_none_or(|b| xi < b.x) {
                    bad = Some(Outside { x: xi, value: v });
                }
            } else if v > hi && above.is_none_or(|a| v > a.value) {
                above = Some(Outside { x: xi, value: v });
            } else if v < lo && below.is_none_or(|b| v < b.value) {
                below = Some(Outside { x: xi, value: v });
            }
        }
    }
    YRange { lo, hi, outside: [above, below, bad].into_iter().flatten().collect() }
}

/// One axis of a chart: its description, scale, range (axis coordinates) and tick count.
#[derive(Debug, Clone)]
pub struct Axis {
    /// Description with unit, e.g. "time (s)".
    pub desc: String,
    /// Linear or log.
    pub scale: Scale,
    /// Range in axis coordinates.
    pub range: (f64, f64),
    /// Number of ticks to aim for.
    pub ticks: usize,
    /// Counts: only whole numbers get a label.
    pub integer: bool,
}

impl Axis {
    /// A linear axis over `range`.
    pub fn linear(desc: impl Into<String>, range: (f64, f64), ticks: usize) -> Self {
        Axis { desc: desc.into(), scale: Scale::Linear, range, ticks, integer: false }
    }

    /// The tick label at axis coordinate `u` (none between whole numbers on a count axis).
    pub fn label(&self, u: f64) -> String {
        if self.integer && (u - u.round()).abs() > 1e-9 {
            return String::new();
        }
        self.scale.label(u, self.range.0, self.range.1)
    }
}

/// The chart type of every figure: linear f64 coordinates (a log axis is drawn as log₁₀).
pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws the axes and grid of `chart` in the one style of every figure: ticks through
/// [`Scale::label`] (so through [`fmt_tick`]), major grid lines only.
pub fn mesh<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, x: &Axis, y: &Axis) -> Result<(), String> {
    let fx = |u: &f64| x.label(*u);
    let fy = |u: &f64| y.label(*u);
    let y_ticks = match y.scale {
        // One tick per decade where that is few enough, so that every decade gets a label.
        Scale::Log { .. } => decades(y.range).min(y.ticks.max(2)),
        Scale::Linear => y.ticks,
    };
    let x_ticks = match x.scale {
        Scale::Log { .. } => decades(x.range).min(x.ticks.max(2)),
        Scale::Linear => x.ticks,
    };
    chart
        .configure_mesh()
        .x_desc(x.desc.as_str())
        .y_desc(y.desc.as_str())
        .x_labels(x_ticks)
        .y_labels(y_ticks)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .light_line_style(TRANSPARENT)
        .bold_line_style(BLACK.mix(0.12))
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 13))
        .draw()
        .map_err(e)
}

/// Whole decades in an axis range (log₁₀ coordinates), plus one.
fn decades((lo, hi): (f64, f64)) -> usize {
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "a few decades")]
    let n = (hi.floor() - lo.ceil()).max(0.0) as usize;
    n + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_no_trailing_zero_no_negative_zero_and_short_exponents() {
        assert_eq!(fmt_num(400_000.0), "4·10⁵");
        assert_eq!(fmt_num(80.0), "80");
        assert_eq!(fmt_num(-0.0), "0");
        assert_eq!(fmt_num(0.001), "10⁻³");
        assert_eq!(fmt_num(0.0025), "2.5·10⁻³");
        assert_eq!(fmt_num(-5e6), "−5·10⁶");
        assert_eq!(fmt_num(9.999e5), "10⁶", "a mantissa that rounds to 10 moves to the next decade");
        assert_eq!(fmt_num(f64::NAN), "n/a");
        // On an axis, the scale decides: ticks of a 0…40 N axis, of a ±5·10⁶ axis, of 0…0.002 m.
        let on = |scale: f64, ticks: &[f64]| ticks.iter().map(|&v| fmt_tick(v, scale)).collect::<Vec<_>>();
        assert_eq!(on(40.0, &[0.0, 10.0, 12.5, -0.0]), ["0", "10", "12.5", "0"]);
        assert_eq!(on(5e6, &[-5e6, -2.5e6, 0.0, 1e6]), ["−5·10⁶", "−2.5·10⁶", "0", "10⁶"]);
        assert_eq!(on(2e-3, &[0.0, 5e-4, 1e-3]), ["0", "5·10⁻⁴", "10⁻³"]);
        assert_eq!(on(1.0, &[0.30000000000000004, -1e-17]), ["0.3", "0"], "float noise and -0");
        assert_eq!(on(5000.0, &[2500.0, 5000.0]), ["2500", "5000"]);
    }

    #[test]
    fn units_print_with_their_symbols() {
        assert_eq!(pretty_unit("N*s/m"), "N·s/m");
        assert_eq!(pretty_unit("kg*m^2"), "kg·m²");
        assert_eq!(pretty_unit("s^-1"), "s⁻¹");
        assert_eq!(pretty_unit("um"), "µm");
        assert_eq!(pretty_unit("N/m/N/s"), "N/m/N/s");
        assert_eq!(pretty_unit("mum"), "mum", "only a whole word `um` is micrometres");
        assert_eq!(pretty_unit(""), "");
    }

    #[test]
    fn log_scale_only_where_values_span_decades_with_zeros_on_the_floor() {
        assert_eq!(Scale::for_values([1.0, 5.0, 20.0, 0.0]), Scale::Linear);
        let s = Scale::for_values([0.0, 0.0017, 12.0, 1246.0]);
        assert_eq!(s, Scale::Log { floor: 1e-3 });
        assert_eq!(s.to_axis(0.0), -3.0, "zero is drawn at the floor");
        assert!((s.to_axis(1246.0) - 1246f64.log10()).abs() < 1e-12);
        assert_eq!(Scale::for_values([1e-12, 1e3]), Scale::Log { floor: 1e-3 }, "at most six decades");
        let (lo, hi) = s.range(&[&[0.0, 0.0017, 1246.0]], 0.05);
        assert!(lo < -3.0 && hi > 1246f64.log10(), "floor and peak inside: {lo} {hi}");
        assert_eq!(s.label(2.0, lo, hi), "10²", "decades down to 10⁻³: all as powers of ten");
        assert_eq!(s.label(-3.0, lo, hi), "10⁻³");
        assert_eq!(s.label(2.0, -1.2, 3.1), "100", "decades 0.1 … 1000 read as plain numbers");
        assert_eq!(s.label(-1.0, -1.2, 3.1), "0.1");
        assert_eq!(s.label(2.5, lo, hi), "", "no label between decades");
        assert_eq!(Scale::for_values([1e3, 1e6]).label(6.0, 3.0, 6.0), "10⁶");
    }

    /// The y-range rule: every sample is inside the range, or the extreme beyond it is listed.
    #[test]
    fn every_peak_is_inside_the_range_or_annotated() {
        let t: Vec<f64> = (0..1000).map(|i| f64::from(i) * 1e-3).collect();
        let mut f: Vec<f64> = t.iter().map(|x| 20.0 * (1.0 - (-x * 10.0).exp())).collect();
        f[36] = 137.4;
        f[500] = -3.0;
        let fd = vec![20.0; 1000];
        let own = y_range(&t, &[&f, &fd], None, 0.05);
        assert!(own.outside.is_empty());
        assert!(own.lo < -3.0 && own.hi > 137.4, "{own:?}");
        let fixed = y_range(&t, &[&f, &fd], Some((0.0, 40.0)), 0.05);
        assert_eq!((fixed.lo, fixed.hi), (0.0, 40.0));
        assert_eq!(
            fixed.outside,
            vec![Outside { x: t[36], value: 137.4 }, Outside { x: t[500], value: -3.0 }]
        );
        f[700] = f64::NAN;
        f[800] = f64::INFINITY;
        let bad = y_range(&t, &[&f], Some((0.0, 40.0)), 0.05);
        assert!(bad.outside.iter().any(|o| o.value.is_nan() && o.x == t[700]), "{bad:?}");
        for r in [&own, &fixed, &bad] {
            for &v in f.iter().filter(|v| v.is_finite()) {
                let inside = (r.lo..=r.hi).contains(&v);
                let noted =
                    r.outside.iter().any(|o| (o.value >= v && v > r.hi) || (o.value <= v && v < r.lo));
                assert!(inside || noted, "{v} neither inside {}..{} nor annotated", r.lo, r.hi);
            }
        }
    }
}
