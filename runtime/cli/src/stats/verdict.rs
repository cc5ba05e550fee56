//! A claim's verdict: its margin's interval against the smallest meaningful difference δ
//! (issue 19, item 2; `../shared/notes/sensitivity.md`, "Claims as margins").
//!
//! A claim such as "FAAC has the lowest force STD" is a margin `m` (the best other controller's
//! value minus FAAC's, positive when FAAC wins) with a declared δ > 0 or ≥ 0. Over seeds, `m`
//! has an interval; the claim
//! - **holds** when the interval's low end is above δ: a meaningful advantage, beyond the noise;
//! - **fails** when its high end is below δ: no meaningful advantage, or a reversed one; or,
//!   forced by the caller, when the claimed winner does not track (never reaches contact, or its
//!   steady error exceeds the tolerance): a controller that does not track cannot win;
//! - is **inconclusive** when the interval straddles δ (an end equal to δ straddles it).

use super::Interval;

/// Why a claim fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Failure {
    /// The margin's interval lies below δ: no meaningful advantage, or a reversed one.
    BelowDelta,
    /// The claimed winner does not track, whatever its margin.
    NotTracking,
}

/// A claim's verdict at one setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Verdict {
    /// The interval's low end is above δ.
    Holds,
    /// The interval straddles δ.
    Inconclusive,
    /// The interval lies below δ, or the winner does not track.
    Fails(Failure),
}

impl Verdict {
    /// The verdict of a claim whose winner does not track: a fail, whatever the margin.
    pub const NOT_TRACKING: Verdict = Verdict::Fails(Failure::NotTracking);

    /// This verdict, or [`Verdict::NOT_TRACKING`] when `tracks` is false.
    #[must_use]
    pub fn unless_untracked(self, tracks: bool) -> Verdict {
        if tracks {
            self
        } else {
            Verdict::NOT_TRACKING
        }
    }

    /// The word a report prints: `holds`, `inconclusive`, `fails`, `fails (does not track)`.
    pub fn label(&self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Inconclusive => "inconclusive",
            Verdict::Fails(Failure::BelowDelta) => "fails",
            Verdict::Fails(Failure::NotTracking) => "fails (does not track)",
        }
    }
}

/// The verdict of a margin's `interval` against the smallest meaningful difference `delta`:
/// holds if `low > δ`, fails if `high < δ`, inconclusive otherwise (an interval with a NaN end
/// is inconclusive: it shows nothing).
pub fn verdict(interval: Interval, delta: f64) -> Verdict {
    if interval.low > delta {
        Verdict::Holds
    } else if interval.high < delta {
        Verdict::Fails(Failure::BelowDelta)
    } else {
        Verdict::Inconclusive
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn iv(low: f64, high: f64) -> Interval {
        Interval { low, high }
    }

    #[test]
    fn a_margin_holds_fails_or_is_inconclusive_against_delta() {
        assert_eq!(verdict(iv(0.6, 1.2), 0.5), Verdict::Holds);
        assert_eq!(verdict(iv(-1.0, 0.4), 0.5), Verdict::Fails(Failure::BelowDelta));
        assert_eq!(
            verdict(iv(-3.0, -2.0), 0.5),
            Verdict::Fails(Failure::BelowDelta),
            "a reversed advantage fails"
        );
        assert_eq!(verdict(iv(0.2, 0.9), 0.5), Verdict::Inconclusive);
        assert_eq!(verdict(iv(0.5, 0.9), 0.5), Verdict::Inconclusive, "an end on δ straddles it");
        assert_eq!(verdict(iv(0.1, 0.5), 0.5), Verdict::Inconclusive);
        assert_eq!(verdict(iv(f64::NAN, 1.0), 0.5), Verdict::Inconclusive);
    }

    #[test]
    fn a_winner_that_does_not_track_fails_whatever_its_margin() {
        let v = verdict(iv(2.0, 3.0), 0.5);
        assert_eq!(v.unless_untracked(true), Verdict::Holds);
        assert_eq!(v.unless_untracked(false), Verdict::NOT_TRACKING);
        assert_eq!(Verdict::NOT_TRACKING.label(), "fails (does not track)");
    }
}
