//! Nothing here: a crate needs a target, and its tests are in `tests/`.
