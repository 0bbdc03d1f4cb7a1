//! Bad input: an error naming file, line (and column), or a warning; never a panic.
