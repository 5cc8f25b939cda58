//! numpy's median, for the `f32` onset bands and the `f64` beat-tracking scores.

use std::cmp::Ordering;
use std::ops::{Add, Mul};

/// The float types [`median`] works on.
pub(crate) trait Float: Copy + Add<Output = Self> + Mul<Output = Self> + From<f32> {
    /// IEEE total order (NaNs sort after everything else, as numpy sorts them).
    fn total_order(&self, other: &Self) -> Ordering;
}

impl Float for f32 {
    fn total_order(&self, other: &Self) -> Ordering {
        self.total_cmp(other)
    }
}

impl Float for f64 {
    fn total_order(&self, other: &Self) -> Ordering {
        self.total_cmp(other)
    }
}

/// `np.median(values)`: the middle value, or the mean of the two middle values for an even
/// count; `None` for no values. Sorts `values` in place.
pub(crate) fn median<T: Float>(values: &mut [T]) -> Option<T> {
    if values.is_empty() {
        return None;
    }
    values.sort_unstable_by(T::total_order);
    let middle = values.len() / 2;
    Some(if values.len().is_multiple_of(2) {
        T::from(0.5) * (values[middle - 1] + values[middle])
    } else {
        values[middle]
    })
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn odd_and_even_counts_match_numpy() {
        // np.median([3, 1, 2]) == 2.0, np.median([4, 1, 3, 2]) == 2.5
        assert_eq!(median(&mut [3.0f32, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&mut [4.0f64, 1.0, 3.0, 2.0]), Some(2.5));
        assert_eq!(median::<f64>(&mut []), None);
    }
}
