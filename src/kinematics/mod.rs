//! Kinematics: filtering, gap filling and derivatives of trajectories (joint angles are in
//! [`crate::model::angles`], where the centres they are made of are).

pub mod eigen;
pub mod signal;
