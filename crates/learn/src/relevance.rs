//! Per-dimension relevance of the sensor readings: how much of a reading's variation is a
//! smooth signal rather than tick-to-tick noise, estimated from readings the robot saw before
//! it learned anything.
//!
//! Why smoothness (issue 18, item 5): in case 2, sensors 4–6 are replaced by i.i.d.
//! U(0, 1024). Those three dimensions then carry 24× the variance of the other five in the
//! sensor map's input, so the map spends its nodes on noise and the share of the teacher's
//! turn its nodes explain falls from R² 0.64 (case 1) to 0.09–0.13. A relevance measured by
//! rank correlation with the teacher's commands is too weak (|ρ| ≤ 0.23 on a case-2 lap,
//! floor 0.13), because wall following is not monotone in any one sensor. What i.i.d. noise
//! lacks is temporal smoothness: an IR reading at 10 Hz moves little from one tick to the next
//! as the robot drives past a wall, while U(0, 1024) has lag-1 autocorrelation ≈ 0.
//!
//! The weight of a dimension is its lag-1 autocorrelation r₁ (Box & Jenkins' estimator:
//! Σ (x_t − x̄)(x_{t+1} − x̄) / Σ (x_t − x̄)²), clamped to [0, 1]. For a reading that is a
//! smooth signal plus white noise, r₁ ≈ σ²_signal / (σ²_signal + σ²_noise): the share of its
//! variance that is signal, which is also the gain of the best linear estimate of the signal
//! from the reading (Wiener shrinkage). Scaling the reading by r₁ is that estimate up to an
//! offset, and the maps' distances do not see offsets. So there is no constant to tune: a
//! pure-noise dimension gets ≈ 0, a smooth one ≈ 1. A dimension that does not vary at all in
//! the readings seen (or with fewer than 3 of them) gives no evidence either way and keeps
//! weight 1, the paper's learner.
//!
//! The estimate is streamed (shifted sums, O(1) memory), so a long teleoperation lap costs
//! nothing, and it is exact arithmetic on the readings in order: the same readings give the
//! same weights bit for bit.
//!
//! [`crate::LearnerConfig::relevance`] (off by default: the paper's learner) weights each
//! sensor dimension by how smooth its readings were before the first example: readings the
//! robot saw are handed to [`crate::Learner::observe`] (in a session, every tick of the
//! teleoperation lap: the learner is fed its readings, not its examples), and the first
//! [`crate::Learner::learn`] freezes the weights. Every reading the maps see, learn from or act on
//! is then scaled by them before the sensor map, so the sensor map and its MQE (eq. 2) live
//! in the weighted space: eq. 2 and eq. 3 keep their meaning — the quantization error of the
//! map the robot acts from, over every example as that map sees it — and with every weight 1
//! they are the paper's to the bit. The action map is never weighted.
//!
//! Measured (protocol fixed before measuring, in the commit that opens branch `relevance`):
//! `coherence study --behavior wall-following --subjects 30 --seed S --heldout
//! [--relevance smoothness]`, S = 2 reported (S = 1 in brackets); per subject, paired sign
//! tests over 30 subjects; held-out error averaged over laps 1–9, "mean action" predicting
//! the mean action of laps 1..k.
//!
//! | case | eq. 4 after lap 10, off → smoothness | held-out error, off → smoothness | mean action (smoothness arm) | sessions uncensored after lap 10 |
//! |---|---|---|---|---|
//! | 1 | 2.17 → 2.19 (+0.07, p = 0.043) [2.16 → 2.18, p = 0.36] | 3.79 → 3.95 (p = 0.20) [p = 1.0] | 5.80 | 30 → 30 |
//! | 2 | 10.22 → 8.49 (−1.68, p < 0.001) [10.11 → 8.87, p = 0.016] | 5.78 → 4.99 (p < 0.001) [5.77 → 4.96] | 5.25 | 1 → 18 [1 → 14] |
//! | 4 | 10.15 → 7.69 (−2.32, p = 0.005) [10.12 → 8.06, p = 0.016] | 6.00 → 5.13 (p < 0.001) [5.99 → 5.27] | 5.46 | 2 → 18 [0 → 16] |
//!
//! So with the option the case-2/4 learner predicts its teacher better than the mean action
//! (median −0.34 and −0.29 per wheel, p < 0.001; without it, +0.10 worse), drives better, and
//! most of its sessions are no longer censored. It stays far from the bound (eq. 4 = 1.12 for a
//! controller evolved on case 2's view; the learner's median over laps 8–10 is 8.23, 7.3×) and
//! from the case-1 learner (2.19). Why, measured on one intermediate teacher's session (seed
//! 1): the weights come out ≈ 0 for the three noise sensors (r₁ 0.04, −0.00, −0.08), but also
//! for sensors 1 and 2 (0.03, −0.02), which see no wall in the teleoperation lap and read only
//! their own noise; what remains is sensor 3 (0.57) and the back sensors 7–8 (0.68, 0.62). In
//! 84 % of the case-2 examples all five clean sensors read under 50 of 1023: the teachers keep
//! the wall 10–40 mm away on the right, where only the lost sensors 4–6 see it, and sensor 7
//! sees it in 12 % of them. The bound drives 6.8 mm from the wall, a state the teachers never
//! show. The option's price in case 1 is those left-hand sensors weighted out: +0.07 on eq. 4
//! on seed 2 (significant, 3 %), +0.06 on seed 1 (not). The paper's learner stays the default.

use serde::{Deserialize, Serialize};

/// Whether and how the learner weights its sensor dimensions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Relevance {
    /// Every dimension weighs 1: the paper's learner (default).
    #[default]
    Off,
    /// Each dimension scaled by the lag-1 autocorrelation of the readings the learner
    /// observed before its first example ([`crate::Learner::observe`]: in a session, the
    /// teleoperation lap's readings).
    Smoothness,
}

impl Relevance {
    /// Every option, in the order the command line lists them.
    pub const ALL: [Relevance; 2] = [Relevance::Off, Relevance::Smoothness];

    /// Its name on the command line and in settings files.
    pub fn name(self) -> &'static str {
        match self {
            Relevance::Off => "off",
            Relevance::Smoothness => "smoothness",
        }
    }

    /// The option named `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.name() == name)
    }

    /// Whether this is the paper's learner (the settings files leave it out then, so that
    /// they read as they always did).
    pub fn is_off(&self) -> bool {
        *self == Relevance::Off
    }
}

/// Readings that move less than this (in 0..1023 units, as a standard deviation) over the
/// observed readings count as constant: far below the sensors' own noise, so only a sensor
/// that read the same value throughout falls under it.
const CONSTANT_SD: f64 = 1e-6;

/// The running sums behind the lag-1 autocorrelation of each of the 8 readings.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothness {
    n: u64,
    /// Each dimension's first reading: the shift that keeps the sums small.
    shift: [f64; 8],
    first: [f64; 8],
    last: [f64; 8],
    sum: [f64; 8],
    sum_sq: [f64; 8],
    sum_lag: [f64; 8],
}

impl Default for Smoothness {
    fn default() -> Self {
        Self::new()
    }
}

impl Smoothness {
    /// Nothing observed yet.
    pub fn new() -> Self {
        Self {
            n: 0,
            shift: [0.0; 8],
            first: [0.0; 8],
            last: [0.0; 8],
            sum: [0.0; 8],
            sum_sq: [0.0; 8],
            sum_lag: [0.0; 8],
        }
    }

    /// Readings observed.
    pub fn len(&self) -> u64 {
        self.n
    }

    /// Whether nothing was observed.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Adds the next tick's readings (0..1023 each, in tick order). Readings that are not
    /// finite numbers are skipped whole: they come from no sensor.
    pub fn observe(&mut self, readings: &[f64; 8]) {
        if readings.iter().any(|v| !v.is_finite()) {
            return;
        }
        if self.n == 0 {
            self.shift = *readings;
        }
        for (i, &x) in readings.iter().enumerate() {
            let y = x - self.shift[i];
            if self.n == 0 {
                self.first[i] = y;
            } else {
                self.sum_lag[i] += self.last[i] * y;
            }
            self.sum[i] += y;
            self.sum_sq[i] += y * y;
            self.last[i] = y;
        }
        self.n += 1;
    }

    /// The lag-1 autocorrelation of dimension `i` (0..8); `None` with fewer than 3 readings
    /// or no variation.
    pub fn autocorrelation(&self, i: usize) -> Option<f64> {
        if self.n < 3 || i >= 8 {
            return None;
        }
        let n = self.n as f64;
        let m = self.sum[i] / n;
        let var = self.sum_sq[i] - n * m * m;
        if var <= n * CONSTANT_SD * CONSTANT_SD {
            return None;
        }
        // Σ_{t<n} (y_t − m)(y_{t+1} − m), expanded over the sums: the pairs leave out the
        // last reading on the left and the first on the right.
        let lag = self.sum_lag[i] - m * (2.0 * self.sum[i] - self.first[i] - self.last[i])
            + (n - 1.0) * m * m;
        Some(lag / var)
    }

    /// Each dimension's weight in [0, 1]: its autocorrelation clamped, or 1 where there is
    /// no evidence ([`Smoothness::autocorrelation`] is `None`).
    pub fn weights(&self) -> [f64; 8] {
        std::array::from_fn(|i| self.autocorrelation(i).map_or(1.0, |r| r.clamp(0.0, 1.0)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::rngs::SmallRng;
    use rand::{RngExt, SeedableRng};

    /// The textbook two-pass estimator, to check the streamed sums against.
    fn two_pass(x: &[f64]) -> f64 {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let num: f64 = x.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum();
        let den: f64 = x.iter().map(|v| (v - m) * (v - m)).sum();
        num / den
    }

    fn observed(rows: &[[f64; 8]]) -> Smoothness {
        let mut s = Smoothness::new();
        rows.iter().for_each(|r| s.observe(r));
        s
    }

    /// A slow sine (a wall passing the sensor) in dimension 0, i.i.d. U(0, 1024) in
    /// dimensions 3–5, a constant in the rest.
    fn case2_like(ticks: usize, seed: u64) -> Vec<[f64; 8]> {
        let mut rng = SmallRng::seed_from_u64(seed);
        (0..ticks)
            .map(|t| {
                let mut r = [300.0; 8];
                r[0] = 500.0 + 400.0 * (t as f64 / 30.0).sin();
                for v in &mut r[3..6] {
                    *v = rng.random::<f64>() * 1024.0;
                }
                r
            })
            .collect()
    }

    #[test]
    fn noise_gets_about_zero_a_smooth_signal_about_one_a_constant_one() {
        let w = observed(&case2_like(1000, 7)).weights();
        assert!(w[0] > 0.99, "{w:?}");
        for &v in &w[3..6] {
            // sd of r₁ for white noise is 1/√n ≈ 0.03: 0.1 is over 3 of them.
            assert!(v < 0.1, "{w:?}");
        }
        assert_eq!((w[1], w[6], w[7]), (1.0, 1.0, 1.0), "constant: no evidence");
    }

    #[test]
    fn names_round_trip() {
        for r in Relevance::ALL {
            assert_eq!(Relevance::from_name(r.name()), Some(r));
        }
        assert_eq!(Relevance::from_name("on"), None);
    }

    #[test]
    fn too_few_or_invalid_readings_give_no_evidence() {
        let mut s = observed(&case2_like(2, 1));
        assert_eq!(s.weights(), [1.0; 8]);
        s.observe(&[f64::NAN; 8]);
        assert_eq!(s.len(), 2, "a reading that is not a number is skipped");
        assert_eq!(s.autocorrelation(8), None);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        #[test]
        fn weights_are_in_the_unit_interval_and_the_sums_match_two_passes(
            rows in prop::collection::vec(prop::array::uniform8(0.0f64..1023.0), 3..200),
        ) {
            let s = observed(&rows);
            for (i, w) in s.weights().iter().enumerate() {
                prop_assert!((0.0..=1.0).contains(w));
                let col: Vec<f64> = rows.iter().map(|r| r[i]).collect();
                if let Some(r) = s.autocorrelation(i) {
                    prop_assert!((r - two_pass(&col)).abs() < 1e-9, "{r} vs {}", two_pass(&col));
                }
            }
        }

        #[test]
        fn smooth_signals_score_high_and_white_noise_low(seed in 0u64..1000, period in 20.0f64..200.0) {
            let mut rng = SmallRng::seed_from_u64(seed);
            let rows: Vec<[f64; 8]> = (0..600)
                .map(|t| {
                    let mut r = [0.0; 8];
                    // a wall passing by, with 1 % sensor noise on it
                    r[0] = 500.0 + 400.0 * (t as f64 / period).sin() + 5.0 * (rng.random::<f64>() - 0.5);
                    r[1] = rng.random::<f64>() * 1024.0;
                    r
                })
                .collect();
            let w = observed(&rows).weights();
            prop_assert!(w[0] > 0.95, "{w:?}");
            // 4.5 standard errors of white noise's r₁ at n = 600.
            prop_assert!(w[1] < 4.5 / 600f64.sqrt(), "{w:?}");
        }
    }
}
