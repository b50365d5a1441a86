//! The one way a figure's mean is taken: the values in row order, summed left to right in f64,
//! divided by their count. The record's streaming accumulator ([`crate::record::Accumulator`]),
//! the Table 1 summary and the eval summary all take it from here, so a report's mean and the
//! record's figure of the same rows are the same bits.

/// A running mean (also a running count and sum: count figures are sums of 0/1).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mean {
    sum: f64,
    n: usize,
}

impl Mean {
    pub fn add(&mut self, v: f64) {
        self.sum += v;
        self.n += 1;
    }
    /// `None` for no values.
    pub fn value(&self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / self.n as f64)
    }
    pub fn sum(&self) -> f64 {
        self.sum
    }
    pub fn count(&self) -> usize {
        self.n
    }
}

/// The mean of `values` (`None` for none).
pub fn mean(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let mut m = Mean::default();
    values.into_iter().for_each(|v| m.add(v));
    m.value()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_is_the_left_to_right_sum_over_the_count() {
        assert_eq!(mean([1.0, 2.0, 6.0]), Some(3.0));
        assert_eq!(mean(std::iter::empty()), None);
        let v = [0.1, 0.2, 0.3, 1e16, -1e16];
        let by_hand = v.iter().fold(0.0, |a, b| a + b) / 5.0;
        assert_eq!(mean(v).map(f64::to_bits), Some(by_hand.to_bits()));
    }
}
