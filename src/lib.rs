//! locoproof: is a locomotion physically valid? Readers, biomechanical model, support phases,
//! Newton–Euler inverse dynamics and validation, after Pronost & Dumont, "Validating retargeted
//! and interpolated locomotions by dynamics-based analysis".
//!
//! The analysis core (everything but `render` and `ui`) has no GUI dependency.

pub mod adapt;
pub mod cli;
pub mod dynamics;
pub mod events;
pub mod io;
pub mod kinematics;
pub mod model;
pub mod plot;
pub mod report;
pub mod samples;
pub mod session;
pub mod trial;

#[cfg(feature = "gui")]
pub mod render;
#[cfg(feature = "gui")]
pub mod ui;
