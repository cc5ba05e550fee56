//! The one palette of every figure that tells series apart by colour alone: the ten colours of
//! Tableau 10 (chosen to stay apart for most colour-vision deficiencies), then, for an eleventh
//! series on, hues a golden angle apart at alternating lightness, so that no two indices ever
//! share a colour. The study gives each declared variant the colour of its index among the
//! declared variants, so a variant reads the same in every figure.

use plotters::style::RGBColor;

/// Tableau 10.
const TABLEAU: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of series `i`.
pub fn colour(i: usize) -> RGBColor {
    if let Some(c) = TABLEAU.get(i) {
        return *c;
    }
    let k = i - TABLEAU.len();
    #[allow(clippy::cast_precision_loss, reason = "a series index")]
    let hue = (15.0 + 137.507_764 * k as f64).rem_euclid(360.0);
    let lightness = if k.is_multiple_of(2) { 0.35 } else { 0.55 };
    hsl(hue, 0.65, lightness)
}

/// An HSL colour (hue in degrees, saturation and lightness in [0, 1]) as RGB.
fn hsl(h: f64, s: f64, l: f64) -> RGBColor {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = h / 60.0;
    let x = c * (1.0 - (hp.rem_euclid(2.0) - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss, reason = "clamped to 0..=255")]
    let byte = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    RGBColor(byte(r), byte(g), byte(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance of two colours in a roughly perceptual RGB metric ("redmean").
    fn distance(a: RGBColor, b: RGBColor) -> f64 {
        let (r1, g1, b1) = (f64::from(a.0), f64::from(a.1), f64::from(a.2));
        let (r2, g2, b2) = (f64::from(b.0), f64::from(b.1), f64::from(b.2));
        let rm = (r1 + r2) / 2.0;
        let (dr, dg, db) = (r1 - r2, g1 - g2, b1 - b2);
        ((2.0 + rm / 256.0) * dr * dr + 4.0 * dg * dg + (2.0 + (255.0 - rm) / 256.0) * db * db).sqrt()
    }

    #[test]
    fn every_index_of_a_large_study_has_its_own_colour() {
        let colours: Vec<RGBColor> = (0..16).map(colour).collect();
        for (i, a) in colours.iter().enumerate() {
            for (j, b) in colours.iter().enumerate().skip(i + 1) {
                assert!(distance(*a, *b) > 60.0, "colours {i} and {j} are too close: {a:?} {b:?}");
            }
        }
    }
}
