//! heft's integration tests, one test binary: the end-to-end tests of the
//! `heft` binary, the contract, the goldens, the layering rule and the
//! optimizer's properties. One binary links heft once instead of once per
//! file.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests fail loudly

mod common;

mod asymmetric;
mod calibration_cli;
mod contract;
mod design_cli;
mod design_table;
mod fabrication_cli;
mod golden;
mod layers;
mod model_targets;
mod optimizer;
mod paper_model;
mod properties;
mod ranges;
mod reach_table;
mod robustness;
mod scans;
mod serve_api;
mod serve_lanes;
mod study;
mod weights;
