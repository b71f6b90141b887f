//! Statistics of a sweep: means with 95 % confidence intervals (Student's t), and paired
//! differences between planners on the same seeds.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A sample's mean, standard deviation and 95 % confidence interval of the mean.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// Sample size.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1); 0 for fewer than two values.
    pub sd: f64,
    /// Lower end of the 95 % interval of the mean (the mean itself for fewer than two).
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// Two-sided confidence level of every interval.
pub const CONFIDENCE: f64 = 0.95;

/// Streaming mean and variance (Welford), so a sweep's statistics need not keep its rows.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Accumulator {
    n: usize,
    mean: f64,
    m2: f64,
}

impl Accumulator {
    /// Add one value.
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// The estimate of the values pushed; `None` when none were.
    pub fn estimate(&self) -> Option<Estimate> {
        Estimate::from_moments(self.n, self.mean, self.m2)
    }
}

impl Estimate {
    /// The estimate of `xs`; `None` when empty.
    pub fn of(xs: &[f64]) -> Option<Estimate> {
        let mut acc = Accumulator::default();
        for &x in xs {
            acc.push(x);
        }
        acc.estimate()
    }

    /// From the count, mean and sum of squared deviations.
    fn from_moments(n: usize, mean: f64, m2: f64) -> Option<Estimate> {
        if n == 0 {
            return None;
        }
        if n < 2 {
            return Some(Estimate {
                n,
                mean,
                sd: 0.0,
                lo: mean,
                hi: mean,
            });
        }
        let sd = (m2 / (n - 1) as f64).sqrt();
        let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
            .expect("n − 1 ≥ 1 degrees of freedom")
            .inverse_cdf(0.5 + CONFIDENCE / 2.0);
        let half = t * sd / (n as f64).sqrt();
        Some(Estimate {
            n,
            mean,
            sd,
            lo: mean - half,
            hi: mean + half,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interval_matches_a_textbook_example() {
        // 10 values, mean 5.5, sd 3.02765; t(0.975, 9) = 2.262157.
        let xs: Vec<f64> = (1..=10).map(f64::from).collect();
        let e = Estimate::of(&xs).unwrap();
        assert!((e.mean - 5.5).abs() < 1e-12);
        assert!((e.sd - 3.027_650_354).abs() < 1e-8);
        let half = 2.262_157_163 * e.sd / 10f64.sqrt();
        assert!((e.hi - e.mean - half).abs() < 1e-6, "{e:?}");
        assert_eq!(Estimate::of(&[]), None);
        assert_eq!(Estimate::of(&[2.0]).unwrap().lo, 2.0);
    }
}
