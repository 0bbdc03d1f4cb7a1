//! # triax
//!
//! A toolkit for triaxial tests on rock and soil: import load-frame records, derive
//! stress-strain properties and failure envelopes, simulate the same tests with an embedded
//! DEM core that follows PFC3D 4.0's bonded-particle model, calibrate DEM micro-properties
//! against lab peaks, and report SVG figures and JSON results.
//!
//! The pipeline, one module per stage: [`labdata`] (import) -> [`analysis`] (reduction,
//! properties, envelopes, under one [`analysis::AnalysisProfile`]) -> [`dem`] (the particle
//! engine) -> [`scene`] (scene descriptions and protocols) -> [`calibrate`] and [`fidelity`]
//! (siblings: many scenes each, through [`study`]'s runner on the caller's pool), with
//! [`report`] drawing the figures and tables of all of them. [`record::Record`] is the
//! canonical test record shared by lab files and simulations; [`units`] is the only place
//! unit strings are known; long work reports to a [`progress::Observer`]. The layers and
//! the data flow are drawn in `docs/architecture.md`.
//!
//! SI units are used everywhere inside; every struct field states its unit.

#![warn(missing_docs)]

pub mod analysis;
pub mod atomic;
pub mod bench;
pub mod calibrate;
pub mod dem;
pub mod error;
pub mod fidelity;
pub mod labdata;
pub mod memory;
pub mod progress;
pub mod record;
pub mod report;
pub mod scene;
pub mod study;
pub mod units;

pub use error::{Error, Result};
