//! Calibration of DEM micro-properties against lab peaks (argmin loop, run log, resume).
