//! Integration tests of `triax::report`.
