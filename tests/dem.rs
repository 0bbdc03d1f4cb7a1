//! Integration tests of `triax::dem`.
