//! Integration tests of `triax::dem`: every case against an analytic answer.
//! Chung & Ooi (2011) impact benchmarks, parallel-bond closed forms and objectivity, energy
//! conservation and balance, chain dispersion and the stability limit, determinism.

mod bonds;
mod chain;
mod chung_ooi;
mod density;
mod determinism;
mod energy;
mod impact;
mod interface;
mod scene;
