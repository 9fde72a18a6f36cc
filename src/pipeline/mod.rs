//! Whole jobs: one dome with its extra outputs ([`dome`]) and a time-lapse sequence
//! ([`timelapse`]). Both assemble their domes through [`assemble`] and write through
//! [`crate::export::stage`]; a run's files are data ([`outputs`]).

pub mod assemble;
pub mod baked;
pub mod budget;
pub mod dome;
pub mod max_error;
pub mod outputs;
pub mod settings;
pub mod sun;
pub mod terrain;
pub mod timelapse;
