//! How well estimated beats (or downbeats, or onsets) match reference ones: the F-measure of
//! `mir_eval.beat.f_measure` and `mir_eval.onset.f_measure`, the field's standard score.

/// `mir_eval.beat.f_measure(reference, estimated, f_measure_threshold=window_s)`: the harmonic
/// mean of precision and recall, where an estimated time counts as a hit when it lies within
/// `window_s` seconds of a reference time that no other estimate took (a maximum one-to-one
/// matching). Both lists are seconds, sorted increasingly. mir_eval's conventions: both empty
/// gives 0 (not 1), and so does either list empty. mir_eval's beat form also drops the times
/// before 5 s first (`trim_beats`); do that before calling, where it applies.
///
/// ```
/// use audio_features::scores::f_measure;
/// let reference = [1.0, 2.0, 3.0, 4.0];
/// assert_eq!(f_measure(&reference, &[1.01, 2.05, 3.0, 4.2], 0.07), 0.75);
/// assert_eq!(f_measure(&reference, &[], 0.07), 0.0);
/// ```
pub fn f_measure(reference: &[f64], estimated: &[f64], window_s: f64) -> f64 {
    if reference.is_empty() || estimated.is_empty() {
        return 0.0;
    }
    let hits = matched_pairs(reference, estimated, window_s) as f64;
    let precision = hits / estimated.len() as f64;
    let recall = hits / reference.len() as f64;
    if hits == 0.0 {
        0.0
    } else {
        2.0 * precision * recall / (precision + recall)
    }
}

/// The size of a maximum one-to-one matching between sorted `a` and `b` with `|a_i - b_j| <=
/// window`. On sorted lists of times a greedy sweep (match the earliest compatible pair) is
/// maximum: an interval-order bipartite graph.
pub fn matched_pairs(a: &[f64], b: &[f64], window: f64) -> usize {
    let (mut i, mut j, mut hits) = (0, 0, 0);
    while i < a.len() && j < b.len() {
        let d = a[i] - b[j];
        if d.abs() <= window {
            hits += 1;
            i += 1;
            j += 1;
        } else if d < 0.0 {
            i += 1;
        } else {
            j += 1;
        }
    }
    hits
}

/// The beats from `from_s` on (mir_eval's `trim_beats` drops those before 5 s).
pub fn trimmed(times: &[f64], from_s: f64) -> Vec<f64> {
    times.iter().copied().filter(|&t| t >= from_s).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matching_is_one_to_one() {
        // Two estimates near one reference: only one counts.
        assert_eq!(matched_pairs(&[1.0], &[0.98, 1.02], 0.07), 1);
        // A greedy choice that would block a later pair: 1.0-1.06 and 1.1-1.06 ... the sweep
        // matches 1.0 with 0.95 and 1.1 with 1.06.
        assert_eq!(matched_pairs(&[1.0, 1.1], &[0.95, 1.06], 0.07), 2);
        assert_eq!(f_measure(&[1.0, 2.0], &[1.0, 2.0], 0.07), 1.0);
        // Precision 1/2, recall 1/1: F = 2/3.
        assert!((f_measure(&[1.0], &[1.0, 1.5], 0.07) - 2.0 / 3.0).abs() < 1e-12);
    }
}
