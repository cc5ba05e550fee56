//! The robot behind a trait: state, target pose, stop.
