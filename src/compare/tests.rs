//! The judging arithmetic on values chosen for each rule: the ratio to the
//! bound, the ULP histogram's buckets, the worst list's order, the error
//! statistics and a pixel's class.

use super::*;
use crate::reference::{Alt, RefPixel};

fn alt(value: [f64; 4], bound: [f64; 4]) -> Alt {
    Alt {
        value,
        bound,
        terms: Default::default(),
    }
}

#[test]
fn the_ratio_is_the_worst_channel_s_error_over_its_bound() {
    let a = alt([0.5, 0.25, 0.0, 1.0], [0.01, 0.02, 0.0, 0.1]);
    assert_eq!(ratio([0.5, 0.25, 0.0, 1.0], &a), 0.0);
    // 0.005 of 0.01 in red, 0.01 of 0.02 in green: both 0.5 (to f32).
    let q = ratio([0.505, 0.26, 0.0, 1.0], &a);
    assert!((q - 0.5).abs() < 1e-6, "{q}");
    // The worst channel decides: 0.3 of 0.1 in alpha.
    let q = ratio([0.5, 0.25, 0.0, 0.7], &a);
    assert!((q - 3.0).abs() < 1e-5, "{q}");
}

#[test]
fn a_zero_bound_allows_only_the_exact_value_and_no_bound_allows_any() {
    let a = alt([0.5, 0.5, 0.5, 1.0], [0.0, 0.0, 0.0, 0.0]);
    assert_eq!(ratio([0.5, 0.5, 0.5, 1.0], &a), 0.0);
    assert_eq!(ratio([0.5, 0.5, 0.5, 0.999_999_9], &a), f64::INFINITY);
    // An infinite bound (a value beyond f32's range) states nothing.
    let free = alt([1e300, 0.5, 0.5, 1.0], [f64::INFINITY, 0.0, 0.0, 0.0]);
    assert_eq!(ratio([f32::MAX, 0.5, 0.5, 1.0], &free), 0.0);
}

#[test]
fn a_device_value_or_reference_that_is_not_finite_is_infinitely_far() {
    let a = alt([0.5; 4], [1.0; 4]);
    for g in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        assert_eq!(ratio([0.5, g, 0.5, 0.5], &a), f64::INFINITY, "{g}");
    }
    let nan = alt([0.5, f64::NAN, 0.5, 0.5], [1.0; 4]);
    assert_eq!(ratio([0.5; 4], &nan), f64::INFINITY);
}

#[test]
fn ulp_buckets_count_representable_floats_between_and_match_their_labels() {
    let up = |x: f32, n: u32| f32::from_bits(x.to_bits() + n);
    assert_eq!(ulp_bucket(1.0, 1.0), 0);
    assert_eq!(ulp_bucket(0.0, -0.0), 0, "+0 and -0 are one value");
    assert_eq!(ulp_bucket(1.0, up(1.0, 1)), 1);
    assert_eq!(ulp_bucket(up(1.0, 2), 1.0), 2);
    // Across zero: the smallest denormals either side are two apart.
    assert_eq!(ulp_bucket(f32::from_bits(1), -f32::from_bits(1)), 2);
    for (n, label) in [(3, "<=4"), (4, "<=4"), (5, "<=8"), (1 << 21, "<=2097152")] {
        assert_eq!(ulp_bucket_label(ulp_bucket(1.0, up(1.0, n))), label, "{n}");
    }
    assert_eq!(ulp_bucket(1.0, up(1.0, (1 << 21) + 1)), ULP_BUCKETS - 1);
    assert_eq!(ulp_bucket(f32::MIN, f32::MAX), ULP_BUCKETS - 1);
    assert_eq!(ulp_bucket_label(ULP_BUCKETS - 1), ">2097152");
}

fn worst(x: u32, y: u32, ratio: f64) -> WorstPixel {
    WorstPixel {
        x,
        y,
        class: Class::Mismatch,
        gpu: [0.0; 4],
        reference: None,
        diff: None,
        bound: None,
        ratio,
        terms: None,
        hard: Vec::new(),
    }
}

#[test]
fn the_worst_list_keeps_the_largest_ratios_ties_in_reading_order() {
    let mut v = vec![
        worst(5, 1, 2.0),
        worst(0, 0, 1.5),
        worst(3, 1, 2.0),
        worst(9, 0, 2.0),
        worst(1, 1, f64::INFINITY),
    ];
    keep_worst(&mut v, 4);
    let order: Vec<(u32, u32)> = v.iter().map(|w| (w.x, w.y)).collect();
    assert_eq!(order, [(1, 1), (9, 0), (3, 1), (5, 1)]);
}

#[test]
fn error_statistics_and_histograms_record_each_channel() {
    let mut acc = Acc::new();
    let a = alt([0.5, 0.25, 0.0, 1.0], [1.0; 4]);
    acc.record_error([0.5, 0.25, 0.0, 1.0], &a, 0.0);
    acc.record_error([0.5, 0.25, 0.0, 0.5], &a, 0.5);
    assert_eq!(acc.channels, 8);
    assert_eq!(acc.max_abs, 0.5);
    assert_eq!(acc.max_ratio, 0.5);
    assert_eq!(acc.sum_abs, 0.5);
    // Seven exact channels, one 0.5 off: bin 0, and the bin whose upper
    // edge is the first at or above 0.5 (1e-12 * 10^(k/20)).
    assert_eq!(acc.abs_hist[0], 7);
    let k = ((0.5f64 / 1e-12).log10() * 20.0).ceil() as usize;
    assert_eq!(acc.abs_hist[k], 1);
    assert_eq!(acc.ulps[0], 7);
    assert_eq!(acc.ulps.iter().sum::<u64>(), 8);
    // 99% of 8 channels is all 8: the 99th percentile is that bin's edge.
    assert!(acc.p99() >= 0.5 && acc.p99() < 0.5 * 10f64.powf(1.0 / 20.0));
}

#[test]
fn flags_rank_unstable_over_ambiguous_over_edge() {
    let p = |edge, ambiguous, hard| RefPixel {
        covered: true,
        edge,
        ambiguous,
        hard,
        ..Default::default()
    };
    assert_eq!(flagged(&p(false, false, 0)), None);
    assert_eq!(flagged(&p(true, false, 0)), Some(Class::Edge));
    assert_eq!(flagged(&p(true, true, 0)), Some(Class::Ambiguous));
    assert_eq!(flagged(&p(true, true, 1)), Some(Class::Unstable));
}

#[test]
fn every_class_has_its_own_code_and_colour() {
    use Class::*;
    let all = [
        Background, Pass, Edge, Ambiguous, Unstable, Mismatch, Coverage,
    ];
    let codes: std::collections::BTreeSet<u8> = all.iter().map(|c| class_code(*c)).collect();
    let colours: std::collections::BTreeSet<[u8; 3]> =
        all.iter().map(|c| class_colour(*c)).collect();
    assert_eq!((codes.len(), colours.len()), (all.len(), all.len()));
}
