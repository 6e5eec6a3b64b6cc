//! Scaling to the unit cube the maps learn in: sensors by their 0..1023 range, wheel speeds
//! by their ±20 unit range.

/// Highest IR reading.
pub const SENSOR_MAX: f64 = coherence_sim::khepera::MAX_READING;
/// Largest wheel speed in Khepera units.
pub const SPEED_MAX: f64 = coherence_sim::khepera::MAX_SPEED_UNITS;

/// A sensor reading in [0, 1].
pub fn sensor(v: f64) -> f64 {
    v / SENSOR_MAX
}

/// A wheel speed in [0, 1].
pub fn speed(v: f64) -> f64 {
    (v + SPEED_MAX) / (2.0 * SPEED_MAX)
}

/// A scaled wheel speed back in Khepera units.
pub fn unscale_speed(v: f64) -> f64 {
    v * 2.0 * SPEED_MAX - SPEED_MAX
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_round_trip() {
        for v in [-20.0, -3.5, 0.0, 7.0, 20.0] {
            assert!((unscale_speed(speed(v)) - v).abs() < 1e-12);
        }
        assert_eq!(speed(-20.0), 0.0);
        assert_eq!(speed(20.0), 1.0);
        assert_eq!(sensor(1023.0), 1.0);
    }
}
