//! Bad examples and parameters give typed errors and leave the tracker unchanged.

use coherence_som::{MqeTracker, Som, SomError, SomParams};

#[test]
fn wrong_dimension_nan_and_infinity_are_rejected() {
    let config = SomParams::with_grid(3, 3).validate().unwrap();
    let mut t = MqeTracker::new(config, 2).unwrap();
    t.train_one(&[0.1, 0.2]).unwrap();
    let mqe = t.mqe();
    assert_eq!(
        t.train_one(&[0.1]).unwrap_err(),
        SomError::Dimension {
            got: 1,
            expected: 2
        }
    );
    assert!(matches!(
        t.train_one(&[f64::NAN, 0.0]),
        Err(SomError::NotFinite { index: 0, .. })
    ));
    assert!(matches!(
        t.train_one(&[0.0, f64::INFINITY]),
        Err(SomError::NotFinite { index: 1, .. })
    ));
    assert_eq!(t.len(), 1);
    assert_eq!(t.mqe(), mqe);
    assert_eq!(t.som().steps(), 1);
}

#[test]
fn empty_map_and_zero_dimension_are_rejected() {
    assert_eq!(
        SomParams::with_grid(0, 5).validate().unwrap_err(),
        SomError::EmptyMap {
            width: 0,
            height: 5
        }
    );
    let config = SomParams::with_grid(2, 2).validate().unwrap();
    assert_eq!(Som::new(config, 0).unwrap_err(), SomError::ZeroDimension);
}

#[test]
fn malformed_weights_json_is_rejected() {
    let config = SomParams::with_grid(2, 2).validate().unwrap();
    let som = Som::new(config, 3).unwrap();
    let json = som.to_json().replacen("0.", "\"x\"", 1);
    assert!(matches!(Som::from_json(&json), Err(SomError::Weights(_))));
    let truncated: String = som.to_json().chars().take(40).collect();
    assert!(matches!(
        Som::from_json(&truncated),
        Err(SomError::Weights(_))
    ));
}
