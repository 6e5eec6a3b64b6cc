//! Per-connection input rate limit: a token bucket.

use std::time::Instant;

/// `rate` tokens a second, at most `burst` saved up; each message takes one.
#[derive(Debug, Clone)]
pub struct RateLimit {
    rate: f64,
    burst: f64,
    tokens: f64,
    last: Instant,
}

impl RateLimit {
    /// A full bucket.
    pub fn new(rate: f64, burst: f64, now: Instant) -> Self {
        Self {
            rate,
            burst,
            tokens: burst,
            last: now,
        }
    }

    /// Takes a token at `now`; false when the bucket is empty (drop the message).
    pub fn allow(&mut self, now: Instant) -> bool {
        let dt = now.saturating_duration_since(self.last).as_secs_f64();
        self.last = now;
        self.tokens = (self.tokens + dt * self.rate).min(self.burst);
        if self.tokens >= 1.0 {
            self.tokens -= 1.0;
            true
        } else {
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn allows_the_burst_then_the_rate() {
        let t0 = Instant::now();
        let mut r = RateLimit::new(10.0, 5.0, t0);
        assert_eq!((0..8).filter(|_| r.allow(t0)).count(), 5);
        // one second later: ten more tokens, capped at the burst of five
        let t1 = t0 + Duration::from_secs(1);
        assert_eq!((0..8).filter(|_| r.allow(t1)).count(), 5);
        let t2 = t1 + Duration::from_millis(100);
        assert!(r.allow(t2));
        assert!(!r.allow(t2));
    }
}
