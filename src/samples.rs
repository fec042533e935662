//! The sample trial embedded in the binary: OpenSim's `subject01_walk1` treadmill walk (markers
//! at 60 Hz and the two feet's ground reactions at 600 Hz). Apache-2.0, from opensim-core; see
//! `assets/samples/README.md`.

use crate::io::{self, OpenOptions, ReadError};
use crate::trial::Trial;
use std::path::Path;

pub const SAMPLE_TRC_NAME: &str = "subject01_walk1.trc";
pub const SAMPLE_TRC: &[u8] = include_bytes!("../assets/samples/subject01_walk1.trc");
pub const SAMPLE_GRF_NAME: &str = "subject01_walk1_grf.mot";
pub const SAMPLE_GRF: &[u8] = include_bytes!("../assets/samples/subject01_walk1_grf.mot");
/// OpenSim's ExternalLoads for the sample: which columns belong to which foot.
pub const SAMPLE_GRF_XML: &str = include_str!("../assets/samples/subject01_walk1_grf.xml");
/// The subject's mass from OpenSim's scale setup (subject01_Setup_Scale.xml).
pub const SAMPLE_MASS_KG: f64 = 72.6;
pub const SAMPLE_HEIGHT_M: f64 = 1.8034;

/// The sample as one trial: its markers and its measured ground reactions (from its `_grf.mot`).
pub fn sample() -> Result<Trial, ReadError> {
    let opts = OpenOptions::default();
    let markers = io::read_bytes(Path::new(SAMPLE_TRC_NAME), SAMPLE_TRC, &opts)?;
    let text = std::str::from_utf8(SAMPLE_GRF).unwrap_or_default();
    let loads = io::mot::external_loads(SAMPLE_GRF_XML);
    let mut grf = io::mot::read(
        text,
        &loads,
        opts.c3d.cop_threshold_n,
        crate::trial::Format::Mot,
    )
    .map_err(|cause| ReadError::Text {
        path: SAMPLE_GRF_NAME.into(),
        format: "MOT",
        cause,
    })?;
    grf.path = Some(SAMPLE_GRF_NAME.into());
    let mut trial = markers;
    io::take_forces(&mut trial, grf);
    Ok(trial)
}
