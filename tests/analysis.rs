//! Integration tests of `triax::analysis`.
