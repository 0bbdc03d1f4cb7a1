//! triax's integration tests, one binary (so the heavy dependencies link once).
//! Each module opens with the invariant or behaviour it checks.

mod analysis;
mod browser;
mod calibrate;
mod cli;
mod dem;
mod extremes;
mod fuzz_corpus;
mod labdata;
mod loading_rate;
mod report;
mod scenes;
mod study;
mod triaxial;
