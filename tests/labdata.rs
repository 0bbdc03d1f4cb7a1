//! Integration tests of `triax::labdata`.
