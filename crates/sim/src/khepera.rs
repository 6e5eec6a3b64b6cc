//! The Khepera's fixed numbers, in one place: every crate that needs the control tick, the
//! reading range or the speed limit takes it from here instead of writing its own literal.

/// Control tick, s (10 Hz).
pub const TICK_S: f64 = 0.1;
/// Highest IR reading (the sensors read 0..=1023).
pub const MAX_READING: f64 = 1023.0;
/// Wheel commands clamp to ± this many Khepera speed units.
pub const MAX_SPEED_UNITS: f64 = 20.0;
/// mm/s per Khepera speed unit.
pub const SPEED_UNIT_MM_S: f64 = 8.0;
/// Distance between the wheels, mm.
pub const WHEEL_BASE_MM: f64 = 53.0;
