//! The biomechanical model: marker sets → articular centres, the body's segments with their
//! masses and inertias (de Leva 1996; Vaughan et al. 1999 tables in `anthropometry`).

pub mod angles;
pub mod anthropometry;
pub mod axes;
pub mod body;
pub mod cast;
pub mod chain;
pub mod functional;
pub mod geometry;
pub mod grammar;
pub mod landmarks;
pub mod markerset;
pub mod pipeline;
pub mod rig;
