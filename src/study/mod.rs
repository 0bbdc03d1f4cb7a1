//! Studies: many triaxial scenes run for one purpose. A calibration ([`crate::calibrate`])
//! and the fidelity ladder ([`crate::fidelity`]) are siblings over the same service,
//! [`runner`]: a queue of jobs run on a thread pool the caller owns, longest first, results in
//! job order, progress reported to the caller's [`crate::progress::Observer`].

pub mod runner;
