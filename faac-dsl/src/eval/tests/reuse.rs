//! What the evaluator keeps between calls (its buffers, the sample points and term shapes it
//! prepares once) carries nothing from one row to the next: one engine row after row gives, bit
//! for bit, what a fresh engine gives on each row. And the exact aggregate's knot merge is the
//! concatenate-sort-dedup it replaced, element for element.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::eval::exact::merge_knots;
use crate::eval::{eval, Evaluator};
use crate::ir::{Defuzzifier, IntegralKind, Sampling, System};
use crate::testing::shipped_maps;

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// `system` with its output's integral defuzzifier replaced.
fn with(system: &System, kind: IntegralKind, sampling: Sampling) -> System {
    let mut s = system.clone();
    s.outputs[0].defuzzifier = Some(Defuzzifier::Integral { kind, sampling });
    s
}

#[test]
fn one_engine_row_after_row_equals_a_fresh_engine_per_row() {
    use IntegralKind::*;
    let kinds = [Centroid, Bisector, SmallestOfMaximum, LargestOfMaximum, MeanOfMaximum];
    let samplings = [Sampling::Exact, Sampling::Midpoint(100), Sampling::Endpoints(101)];
    let mut rows = 0;
    for map in &shipped_maps().maps {
        assert!(map.outputs.iter().all(|o| !o.lock_previous), "a stateless map");
        for kind in kinds {
            for sampling in samplings {
                let s = with(map, kind, sampling);
                let mut ev = Evaluator::new(&s);
                let mut rng = ChaCha8Rng::seed_from_u64(22);
                for _ in 0..100 {
                    let x: Vec<f64> = s
                        .inputs
                        .iter()
                        .map(|v| {
                            let w = v.hi - v.lo;
                            rng.gen_range(v.lo - 0.1 * w..v.hi + 0.1 * w)
                        })
                        .collect();
                    let reused = ev.infer(&x).to_vec();
                    assert_eq!(
                        bits(&reused),
                        bits(&eval(&s, &x)),
                        "{} {kind:?} {sampling:?} at {x:?}",
                        s.name
                    );
                    // The copying call gives the same values as the borrowing one.
                    assert_eq!(bits(&ev.process(&x)), bits(&reused));
                    rows += 1;
                }
            }
        }
    }
    assert_eq!(rows, 3 * 5 * 3 * 100);
}

/// Knot lists as the aggregates hold them: sorted by `total_cmp`, consecutive `==` removed; with
/// both zeros, repeated values and ends.
fn knot_list() -> impl Strategy<Value = Vec<f64>> {
    let x = prop_oneof![Just(0.0), Just(-0.0), Just(1.0), Just(-1.0), Just(0.5), -2.0..2.0f64];
    prop::collection::vec(x, 0..10).prop_map(|mut v| {
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    })
}

proptest! {
    #[test]
    fn merge_knots_is_concatenate_sort_dedup(a in knot_list(), b in knot_list()) {
        let mut want: Vec<f64> = a.iter().chain(&b).copied().collect();
        want.sort_by(f64::total_cmp);
        want.dedup();
        let mut got = vec![7.0];
        merge_knots(&a, &b, &mut got);
        prop_assert_eq!(bits(&got), bits(&want));
    }
}
