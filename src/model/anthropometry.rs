//! Body-segment inertial parameters (BSIP) for Newton–Euler inverse dynamics of
//! walking, following Pronost & Dumont, *Validating retargeted and interpolated
//! locomotions by dynamics-based analysis*, §4.3:
//!
//! * lower limbs (thigh, calf/shank, foot): regression equations of
//!   Vaughan, Davis & O'Connor, *Dynamics of Human Gait*, 2nd ed. (1999), ch. 2 —
//!   mass `m = a·M + b·l·c² + c₀` (Pronost eq. 1) and principal moments
//!   `I = a·M·(b·l² + c·c²) + d` (Pronost eq. 2), **`M` being the total body
//!   mass** in both;
//! * upper body (head, trunk, arms): de Leva (1996) mass fractions scaled by body
//!   mass and `I = m·(l·r)²` (Pronost eq. 3), `r` the radius of gyration as a
//!   fraction of segment length `l`.
//!
//! Everything is SI (kg, m, kg·m²). Names carry their unit (`mass_kg`,
//! `length_m`) or say that they are a dimensionless fraction
//! (`mass_fraction`, `com_from_proximal`, `radius_gyration_*`).
//!
//! # 1. de Leva (1996), Table 4
//!
//! de Leva P. *Adjustments to Zatsiorsky–Seluyanov's segment inertia
//! parameters.* J Biomech 29(9):1223–1230, 1996. Table 4 gives, for 15 women and
//! 100 men, the mean segment length, segment mass (% body mass), centre of mass
//! (COM) position (% of length from the *proximal*/cranial endpoint) and radii of
//! gyration (% of length) about the sagittal, transverse and longitudinal axes.
//! The numbers are stored in [`DE_LEVA_TABLE_4`] exactly as printed (mm and %),
//! and converted to metres / fractions by [`de_leva`].
//!
//! **Endpoints (the upper, "recommended" half of Table 4)** — the ones
//! [`de_leva`] returns:
//!
//! | segment | proximal → distal |
//! |---|---|
//! | head (+ neck) | vertex (VERT) → mid-gonion (MIDG) |
//! | trunk | suprasternale (SUPR) → mid-hip joint centre (MIDH) |
//! | upper / middle / lower trunk | SUPR → xiphion (XYPH) → omphalion (OMPH) → MIDH |
//! | upper arm | shoulder JC → elbow JC |
//! | forearm | elbow JC → wrist JC (WJC) |
//! | hand | wrist JC → **3rd metacarpale** (MET3) — *not* dactylion |
//! | thigh | hip JC → knee JC |
//! | shank | knee JC → lateral malleolus (LMAL) |
//! | foot | heel (pternion) → tip of the longest toe (acropodion, TTIP) |
//!
//! The alternative endpoints of the lower half of Table 4 that matter for marker
//! based motion capture (cervicale/C7 head and trunk, stylion forearm, dactylion
//! hand, ankle-JC shank, mid-shoulder trunk) are available through
//! [`de_leva_variant`]. Segment masses do not depend on the endpoints.
//!
//! **Radius-of-gyration axes.** de Leva labels the columns "sagittal",
//! "transverse" and "longitudinal". We read them, as the table headers say, as
//! the radius *about* the sagittal (antero-posterior) axis — i.e. frontal-plane
//! rotation (ab/adduction) —, *about* the transverse (medio-lateral) axis —
//! sagittal-plane rotation (flexion/extension) —, and about the segment's long
//! axis. This is also the reading of R. Gurchiek's `deleva.m`, which argues it
//! from the hand and trunk values; others (e.g. Ren et al. 2008) swap the two
//! transverse columns. The two differ by a few percent at most, except for the
//! hand, head and trunk subdivisions.
//!
//! **Sources and cross-checks** (public code transcribing Table 4; the paper
//! itself was not available to this module's author):
//! * `BMClab/BMC` (M. Duarte), `data/BSP_ZdeLeva.txt`, `data/BSPmale_ZdeLeva.txt`
//!   and `data/BSPfemale_ZdeLeva.txt`: masses, COM, all three radii, both sexes,
//!   both halves of the table (no lengths).
//! * R. Gurchiek, `deleva.m` (2018, public MATLAB lookup table of "table 4 in de
//!   Leva 1996"): every column including the mean lengths and the reference
//!   statures/masses, both sexes, all variants.
//! * `pyomeca/biobuddy`, `biobuddy/characteristics/de_leva.py`: masses, COM,
//!   radii (cervicale head/trunk), both sexes.
//! * HAS-Motion Visual3D wiki, "Adjusted Zatsiorsky-Seluyanov's segment inertia
//!   parameters": masses, COM, radii, both sexes.
//! * HeiMan RBDL Lua model scripts (public): male lengths (head, upper arm,
//!   forearm, thigh, ankle-JC shank, trunk subdivisions, dactylion hand);
//!   `GabrielEGC/review-sim-amber-robot`, `Functions/Zatsiorsky_parameters.m`:
//!   male head/trunk/thigh/shank/foot lengths as fractions of 1.741 m.
//!
//! Every mass, COM and radius cell agrees between at least BMClab and Gurchiek.
//! Disagreements found and resolved by majority: biobuddy has the female head
//! mass as 6.69 % (BMClab, Gurchiek, Visual3D: 6.68 %) and the female foot
//! longitudinal radius as 12.4 % (BMClab, Gurchiek, Visual3D: 13.9 %); Visual3D
//! has the female hand sagittal radius as 63.1 % (BMClab, Gurchiek, biobuddy:
//! 53.1 %). Male lengths agree with the HeiMan and Zatsiorsky_parameters.m
//! sources; **female lengths come from Gurchiek alone**, but they pass the
//! internal check that upper + middle + lower trunk lengths add up to the trunk
//! (and, with the cervicale upper trunk, to the cervicale trunk) to 0.1 mm, for
//! both sexes (tested below).
//!
//! Reference samples: men 1.741 m / 73.0 kg, women 1.735 m / 61.9 kg (Gurchiek;
//! 1.741 m also used by the HeiMan and Zatsiorsky_parameters.m sources to turn
//! lengths into fractions of stature).
//!
//! # 2. Vaughan, Davis & O'Connor (1999): lower-limb regressions
//!
//! `M` = total body mass (kg); lengths and circumferences in metres:
//!
//! | | mass (kg) |
//! |---|---|
//! | thigh | `0.1032·M + 12.76·L_thigh·C_midthigh² − 1.023` |
//! | calf  | `0.0226·M + 31.33·L_calf·C_calf² + 0.016` |
//! | foot  | `0.0083·M + 254.5·L_foot·W_malleolus·H_malleolus − 0.065` |
//!
//! | kg·m² | flexion/extension | abduction/adduction | internal/external rotation |
//! |---|---|---|---|
//! | thigh | `0.00762·M·(L² + 0.076·C²) + 0.0115` | `0.00726·M·(L² + 0.076·C²) + 0.0121` | `0.00151·M·C² + 0.00313` |
//! | calf  | `0.00347·M·(L² + 0.076·C²) + 0.00511` | `0.00387·M·(L² + 0.076·C²) + 0.00138` | `0.00041·M·C² + 0.00012` |
//! | foot  | `0.00023·M·(4·H² + 3·L²) + 0.00022` | `0.00021·M·(4·H² + 3·L²) + 0.00067` | `0.00141·M·(H² + W²) − 0.00008` |
//!
//! (`0.076 ≈ 3/(4π²)` is the cylinder term `m·(L² + 3r²)/12` written with the
//! circumference.) COM positions used by the book (from memory, not checked
//! against any transcription): thigh 0.39 of hip→knee, calf 0.42 of
//! knee→ankle, foot 0.44 of heel→toe ([`VAUGHAN_COM_THIGH_FROM_HIP`] …).
//!
//! **Provenance — read this.** The book text could not be found in the
//! searchable corpora available when this module was written. The coefficients
//! above are the ones the author knows from the book; they were then checked
//! against the book's sample-subject *results* as transcribed in a public MATLAB
//! inverse-dynamics validation script (`ANTHROvar.m`, loaded by a script whose
//! comments say it loads "Vaughans variables" to check code: right/left thigh
//! 6.863/6.823 kg, calf 3.278 kg, foot 0.767/0.763 kg, and all nine moments of
//! inertia to 3 decimals). That transcription does not carry the subject's
//! body mass, circumferences or malleolus dimensions: the test
//! `vaughan_published_example` uses 64.9 kg (the author's recollection of the
//! book's sample subject) and circumferences/malleolus dimensions back-solved
//! from the published *masses* — they come out as whole millimetres, which
//! supports both. With them, all 24 published numbers (3 masses + 9 moments,
//! per leg) are reproduced to the printed precision. The moments were not used
//! to reconstruct the inputs. The numeric coefficients of seven of the nine
//! inertia equations match them exactly as recalled; the check *decided* three
//! points where the author's memory was doubtful (for these the published
//! values were a selection criterion, not an independent test): the inertia equations use the **total body
//! mass** (with the segment mass the results are 5–10× too small — consistent
//! with Pronost's eq. 2, which is written with `M`), the thigh-rotation constant
//! is 0.00313 (0.00031 misses the published 0.023/0.022), and the foot rotation
//! term is `H² + W²` (with `W² + L²` it would be ≈0.007, not the published
//! 0.001). Thigh-length, circumference and malleolus definitions
//! (see [`LegMeasures`]) are likewise from memory of the book's Table 2.1.
//!
//! # 3. Estimating what was not measured
//!
//! * [`estimate_circumferences`]: take the de Leva thigh / shank mass for the
//!   body mass and sex, and the circumference of a homogeneous cylinder of that
//!   mass and the given length: `m = ρ·L·C²/(4π)` ⇒ `C = √(4π·m/(ρ·L))`, with
//!   `ρ =` [`SEGMENT_DENSITY_KG_M3`] `= 1050 kg/m³` (soft tissue + bone; de Leva
//!   and Zatsiorsky assume uniform density, Dempster's cadaver limb densities
//!   tabulated by Winter are 1.05–1.10 g/cm³). This is the circumference of the
//!   *equal-volume* cylinder. For the de Leva reference man (73 kg) it gives a
//!   plausible mid-thigh circumference (0.54 m), but the shank tapers, so the
//!   calf value (0.295 m) is below a typical *maximal* calf circumference, which
//!   is what Vaughan's calf equation expects. Note also that the two models do
//!   not segment the leg alike (Vaughan's regressions were fitted to cadaver
//!   data, de Leva's thigh starts at the hip joint centre): fed these
//!   circumferences, Vaughan's equations give thigh 8.09 kg and calf 2.85 kg,
//!   against de Leva's 10.34 kg and 3.16 kg (test
//!   `estimated_circumferences_feed_vaughan`). Vaughan's own sample subject has
//!   a thigh of 10.6 % of body mass, de Leva's man 14.2 %. Prefer a tape
//!   measure.
//! * [`estimate_height_from_segments`]: stature ≈ reference stature × (Σ measured
//!   lengths / Σ de Leva mean lengths), i.e. proportional scaling of de Leva's
//!   sample. Thigh + shank (HJC → lateral malleolus) make up ≈ 49 % of stature.
//! * [`estimate_mass_from_height`]: body mass = BMI × height², with the BMI of
//!   de Leva's own samples (73.0 kg / 1.741² m ≈ 24.1 kg/m² for men,
//!   61.9 / 1.735² ≈ 20.6 kg/m² for women), so that the reference person maps
//!   onto the reference mass and the de Leva fractions stay self-consistent.
//!   A population-neutral alternative is [`NEUTRAL_BMI_KG_M2`] (22.5).
//!
//! # 4. Geometry helpers
//!
//! [`cylinder_radius_m`] (radius of the homogeneous cylinder of given mass,
//! length and density, for the visual model) and [`inertia_from_gyration`]
//! (Pronost eq. 3).

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use thiserror::Error;

// ---------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------

/// Invalid input to, or non-physical output of, an anthropometric estimate.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnthroError {
    /// An input that must be a finite, strictly positive number was not.
    #[error("{name} must be finite and > 0, got {value}")]
    NotPositive {
        /// Field or argument name (with its unit).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A list of measurements was empty.
    #[error("no segment lengths given")]
    NoMeasurements,
    /// A regression produced a zero/negative mass or inertia: the subject is
    /// far outside the range of the regression sample.
    #[error(
        "regression gave a non-physical {quantity} = {value}; inputs are outside the range of the regression sample"
    )]
    NonPhysical {
        /// Segment whose mass or moment came out non-positive.
        quantity: &'static str,
        /// The computed value.
        value: f64,
    },
}

fn positive(name: &'static str, value: f64) -> Result<f64, AnthroError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(AnthroError::NotPositive { name, value })
    }
}

// ---------------------------------------------------------------------------
// de Leva (1996) Table 4
// ---------------------------------------------------------------------------

/// Sex of the subject (selects the de Leva column).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Sex {
    /// de Leva's male sample (n = 100, 1.741 m, 73.0 kg).
    Male,
    /// de Leva's female sample (n = 15, 1.735 m, 61.9 kg).
    Female,
}

impl Sex {
    /// Both sexes, for iteration.
    pub const ALL: [Sex; 2] = [Sex::Male, Sex::Female];
}

/// Body segments of de Leva's Table 4.
///
/// `Trunk` is the whole trunk; `UpperTrunk`, `MiddleTrunk` and `LowerTrunk`
/// are its three subdivisions (use either the whole or the three parts, never
/// both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Segment {
    /// Head and neck.
    Head,
    /// Whole trunk.
    Trunk,
    /// Upper part of the trunk (thorax, down to the xiphoid).
    UpperTrunk,
    /// Middle part of the trunk (xiphoid to navel).
    MiddleTrunk,
    /// Lower part of the trunk (navel to hip joint centres; "pelvis").
    LowerTrunk,
    /// Upper arm (one side).
    UpperArm,
    /// Forearm (one side).
    Forearm,
    /// Hand (one side).
    Hand,
    /// Thigh (one side).
    Thigh,
    /// Shank / calf (one side).
    Shank,
    /// Foot (one side).
    Foot,
}

impl Segment {
    /// All segments, in table order.
    pub const ALL: [Segment; 11] = [
        Segment::Head,
        Segment::Trunk,
        Segment::UpperTrunk,
        Segment::MiddleTrunk,
        Segment::LowerTrunk,
        Segment::UpperArm,
        Segment::Forearm,
        Segment::Hand,
        Segment::Thigh,
        Segment::Shank,
        Segment::Foot,
    ];

    /// `true` for the limb segments that exist on both sides of the body.
    pub const fn is_bilateral(self) -> bool {
        matches!(
            self,
            Segment::UpperArm
                | Segment::Forearm
                | Segment::Hand
                | Segment::Thigh
                | Segment::Shank
                | Segment::Foot
        )
    }

    /// `true` for the three subdivisions of the trunk.
    pub const fn is_trunk_subdivision(self) -> bool {
        matches!(
            self,
            Segment::UpperTrunk | Segment::MiddleTrunk | Segment::LowerTrunk
        )
    }
}

/// Alternative segment endpoints (lower half of de Leva's Table 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum DeLevaVariant {
    /// Head + neck, vertex → cervicale (C7 spinous process).
    HeadVertexToCervicale,
    /// Trunk, cervicale → mid-hip joint centre.
    TrunkCervicaleToMidHip,
    /// Trunk, mid-shoulder joint centre → mid-hip joint centre.
    TrunkMidShoulderToMidHip,
    /// Upper trunk, cervicale → xiphion.
    UpperTrunkCervicaleToXiphion,
    /// Forearm, elbow joint centre → radial stylion.
    ForearmElbowToStylion,
    /// Hand, wrist joint centre → 3rd dactylion (tip of the middle finger).
    HandWristToDactylion,
    /// Shank, knee joint centre → ankle joint centre.
    ShankKneeToAnkleJointCentre,
}

impl DeLevaVariant {
    /// All variants, in table order.
    pub const ALL: [DeLevaVariant; 7] = [
        DeLevaVariant::HeadVertexToCervicale,
        DeLevaVariant::TrunkCervicaleToMidHip,
        DeLevaVariant::TrunkMidShoulderToMidHip,
        DeLevaVariant::UpperTrunkCervicaleToXiphion,
        DeLevaVariant::ForearmElbowToStylion,
        DeLevaVariant::HandWristToDactylion,
        DeLevaVariant::ShankKneeToAnkleJointCentre,
    ];
}

/// One sex's numbers of a Table 4 line, **as printed**: length in mm, the rest
/// in percent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeLevaPrinted {
    /// Mean segment length (mm).
    pub length_mm: f64,
    /// Segment mass (% of body mass).
    pub mass_pct: f64,
    /// COM position (% of length from the proximal endpoint).
    pub com_pct: f64,
    /// Radius of gyration about the sagittal axis (% of length).
    pub r_sagittal_pct: f64,
    /// Radius of gyration about the transverse axis (% of length).
    pub r_transverse_pct: f64,
    /// Radius of gyration about the longitudinal axis (% of length).
    pub r_longitudinal_pct: f64,
}

/// One line of de Leva's Table 4 (both sexes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeLevaLine {
    /// Anatomical segment.
    pub segment: Segment,
    /// Proximal (cranial) endpoint, de Leva's abbreviation and name.
    pub proximal_landmark: &'static str,
    /// Distal (caudal) endpoint.
    pub distal_landmark: &'static str,
    /// Female column.
    pub female: DeLevaPrinted,
    /// Male column.
    pub male: DeLevaPrinted,
}

const fn printed(
    length_mm: f64,
    mass_pct: f64,
    com_pct: f64,
    r_sagittal_pct: f64,
    r_transverse_pct: f64,
    r_longitudinal_pct: f64,
) -> DeLevaPrinted {
    DeLevaPrinted {
        length_mm,
        mass_pct,
        com_pct,
        r_sagittal_pct,
        r_transverse_pct,
        r_longitudinal_pct,
    }
}

const VERT: &str = "VERT (vertex)";
const MIDG: &str = "MIDG (mid-gonion)";
const CERV: &str = "CERV (cervicale, C7)";
const SUPR: &str = "SUPR (suprasternale)";
const XYPH: &str = "XYPH (xiphion)";
const OMPH: &str = "OMPH (omphalion)";
const MIDH: &str = "MIDH (mid-hip joint centre)";
const MIDS: &str = "MIDS (mid-shoulder joint centre)";
const SJC: &str = "SJC (shoulder joint centre)";
const EJC: &str = "EJC (elbow joint centre)";
const WJC: &str = "WJC (wrist joint centre)";
const STYL: &str = "STYL (radial stylion)";
const MET3: &str = "MET3 (3rd metacarpale)";
const DAC3: &str = "DAC3 (3rd dactylion)";
const HJC: &str = "HJC (hip joint centre)";
const KJC: &str = "KJC (knee joint centre)";
const LMAL: &str = "LMAL (lateral malleolus)";
const AJC: &str = "AJC (ankle joint centre)";
const HEEL: &str = "HEEL (pternion)";
const TTIP: &str = "TTIP (acropodion, tip of longest toe)";

/// de Leva (1996) Table 4, upper half (recommended endpoints), in
/// [`Segment::ALL`] order. Columns per sex: length (mm), mass (%), COM (% from
/// proximal), r sagittal, r transverse, r longitudinal (% of length).
/// Sources: see the module documentation.
pub const DE_LEVA_TABLE_4: [DeLevaLine; 11] = [
    DeLevaLine {
        segment: Segment::Head,
        proximal_landmark: VERT,
        distal_landmark: MIDG,
        female: printed(200.2, 6.68, 58.94, 33.0, 35.9, 31.8),
        male: printed(203.3, 6.94, 59.76, 36.2, 37.6, 31.2),
    },
    DeLevaLine {
        segment: Segment::Trunk,
        proximal_landmark: SUPR,
        distal_landmark: MIDH,
        female: printed(529.3, 42.57, 41.51, 35.7, 33.9, 17.1),
        male: printed(531.9, 43.46, 44.86, 37.2, 34.7, 19.1),
    },
    DeLevaLine {
        segment: Segment::UpperTrunk,
        proximal_landmark: SUPR,
        distal_landmark: XYPH,
        female: printed(142.5, 15.45, 20.77, 74.6, 50.2, 71.8),
        male: printed(170.7, 15.96, 29.99, 71.6, 45.4, 65.9),
    },
    DeLevaLine {
        segment: Segment::MiddleTrunk,
        proximal_landmark: XYPH,
        distal_landmark: OMPH,
        female: printed(205.3, 14.65, 45.12, 43.3, 35.4, 41.5),
        male: printed(215.5, 16.33, 45.02, 48.2, 38.3, 46.8),
    },
    DeLevaLine {
        segment: Segment::LowerTrunk,
        proximal_landmark: OMPH,
        distal_landmark: MIDH,
        female: printed(181.5, 12.47, 49.20, 43.3, 40.2, 44.4),
        male: printed(145.7, 11.17, 61.15, 61.5, 55.1, 58.7),
    },
    DeLevaLine {
        segment: Segment::UpperArm,
        proximal_landmark: SJC,
        distal_landmark: EJC,
        female: printed(275.1, 2.55, 57.54, 27.8, 26.0, 14.8),
        male: printed(281.7, 2.71, 57.72, 28.5, 26.9, 15.8),
    },
    DeLevaLine {
        segment: Segment::Forearm,
        proximal_landmark: EJC,
        distal_landmark: WJC,
        female: printed(264.3, 1.38, 45.59, 26.1, 25.7, 9.4),
        male: printed(268.9, 1.62, 45.74, 27.6, 26.5, 12.1),
    },
    DeLevaLine {
        segment: Segment::Hand,
        proximal_landmark: WJC,
        distal_landmark: MET3,
        female: printed(78.0, 0.56, 74.74, 53.1, 45.4, 33.5),
        male: printed(86.2, 0.61, 79.00, 62.8, 51.3, 40.1),
    },
    DeLevaLine {
        segment: Segment::Thigh,
        proximal_landmark: HJC,
        distal_landmark: KJC,
        female: printed(368.5, 14.78, 36.12, 36.9, 36.4, 16.2),
        male: printed(422.2, 14.16, 40.95, 32.9, 32.9, 14.9),
    },
    DeLevaLine {
        segment: Segment::Shank,
        proximal_landmark: KJC,
        distal_landmark: LMAL,
        female: printed(432.3, 4.81, 44.16, 27.1, 26.7, 9.3),
        male: printed(434.0, 4.33, 44.59, 25.5, 24.9, 10.3),
    },
    DeLevaLine {
        segment: Segment::Foot,
        proximal_landmark: HEEL,
        distal_landmark: TTIP,
        female: printed(228.3, 1.29, 40.14, 29.9, 27.9, 13.9),
        male: printed(258.1, 1.37, 44.15, 25.7, 24.5, 12.4),
    },
];

/// de Leva (1996) Table 4, lower half (alternative endpoints), in
/// [`DeLevaVariant::ALL`] order. Same columns as [`DE_LEVA_TABLE_4`]; the mass
/// is the segment's, repeated.
pub const DE_LEVA_TABLE_4_VARIANTS: [(DeLevaVariant, DeLevaLine); 7] = [
    (
        DeLevaVariant::HeadVertexToCervicale,
        DeLevaLine {
            segment: Segment::Head,
            proximal_landmark: VERT,
            distal_landmark: CERV,
            female: printed(243.7, 6.68, 48.41, 27.1, 29.5, 26.1),
            male: printed(242.9, 6.94, 50.02, 30.3, 31.5, 26.1),
        },
    ),
    (
        DeLevaVariant::TrunkCervicaleToMidHip,
        DeLevaLine {
            segment: Segment::Trunk,
            proximal_landmark: CERV,
            distal_landmark: MIDH,
            female: printed(614.8, 42.57, 49.64, 30.7, 29.2, 14.7),
            male: printed(603.3, 43.46, 51.38, 32.8, 30.6, 16.9),
        },
    ),
    (
        DeLevaVariant::TrunkMidShoulderToMidHip,
        DeLevaLine {
            segment: Segment::Trunk,
            proximal_landmark: MIDS,
            distal_landmark: MIDH,
            female: printed(497.9, 42.57, 37.82, 37.9, 36.1, 18.2),
            male: printed(515.5, 43.46, 43.10, 38.4, 35.8, 19.7),
        },
    ),
    (
        DeLevaVariant::UpperTrunkCervicaleToXiphion,
        DeLevaLine {
            segment: Segment::UpperTrunk,
            proximal_landmark: CERV,
            distal_landmark: XYPH,
            female: printed(228.0, 15.45, 50.50, 46.6, 31.4, 44.9),
            male: printed(242.1, 15.96, 50.66, 50.5, 32.0, 46.5),
        },
    ),
    (
        DeLevaVariant::ForearmElbowToStylion,
        DeLevaLine {
            segment: Segment::Forearm,
            proximal_landmark: EJC,
            distal_landmark: STYL,
            female: printed(262.4, 1.38, 45.92, 26.3, 25.9, 9.5),
            male: printed(266.9, 1.62, 46.08, 27.8, 26.7, 12.2),
        },
    ),
    (
        DeLevaVariant::HandWristToDactylion,
        DeLevaLine {
            segment: Segment::Hand,
            proximal_landmark: WJC,
            distal_landmark: DAC3,
            female: printed(170.1, 0.56, 34.27, 24.4, 20.8, 15.4),
            male: printed(187.9, 0.61, 36.24, 28.8, 23.5, 18.4),
        },
    ),
    (
        DeLevaVariant::ShankKneeToAnkleJointCentre,
        DeLevaLine {
            segment: Segment::Shank,
            proximal_landmark: KJC,
            distal_landmark: AJC,
            female: printed(438.6, 4.81, 43.52, 26.7, 26.3, 9.2),
            male: printed(440.3, 4.33, 43.95, 25.1, 24.6, 10.2),
        },
    ),
];

/// One segment's de Leva parameters for one sex, in SI units / fractions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DeLevaRow {
    /// Sex column the row was taken from.
    pub sex: Sex,
    /// Anatomical segment.
    pub segment: Segment,
    /// Proximal (cranial) endpoint the length, COM and radii refer to.
    pub proximal_landmark: &'static str,
    /// Distal endpoint.
    pub distal_landmark: &'static str,
    /// Mean segment length of de Leva's sample (m).
    pub mean_length_m: f64,
    /// Segment mass / body mass.
    pub mass_fraction: f64,
    /// COM distance from the proximal endpoint / segment length.
    pub com_from_proximal: f64,
    /// Radius of gyration about the sagittal (antero-posterior) axis / length.
    pub radius_gyration_sagittal: f64,
    /// Radius of gyration about the transverse (medio-lateral) axis / length.
    pub radius_gyration_transverse: f64,
    /// Radius of gyration about the segment's longitudinal axis / length.
    pub radius_gyration_longitudinal: f64,
}

/// A de Leva row scaled to one subject (Pronost eq. 3 for the inertias).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ScaledSegment {
    /// Segment mass (kg).
    pub mass_kg: f64,
    /// Segment length used for the scaling (m).
    pub length_m: f64,
    /// COM distance from the proximal endpoint (m).
    pub com_from_proximal_m: f64,
    /// Principal moment about the sagittal axis, through the COM (kg·m²).
    pub inertia_sagittal_kg_m2: f64,
    /// Principal moment about the transverse axis, through the COM (kg·m²).
    pub inertia_transverse_kg_m2: f64,
    /// Principal moment about the longitudinal axis, through the COM (kg·m²).
    pub inertia_longitudinal_kg_m2: f64,
}

impl DeLevaRow {
    fn from_line(sex: Sex, line: &DeLevaLine) -> Self {
        let p = match sex {
            Sex::Male => &line.male,
            Sex::Female => &line.female,
        };
        DeLevaRow {
            sex,
            segment: line.segment,
            proximal_landmark: line.proximal_landmark,
            distal_landmark: line.distal_landmark,
            mean_length_m: p.length_mm / 1000.0,
            mass_fraction: p.mass_pct / 100.0,
            com_from_proximal: p.com_pct / 100.0,
            radius_gyration_sagittal: p.r_sagittal_pct / 100.0,
            radius_gyration_transverse: p.r_transverse_pct / 100.0,
            radius_gyration_longitudinal: p.r_longitudinal_pct / 100.0,
        }
    }

    /// Segment mass (kg) for a body mass.
    pub fn mass_kg(&self, total_mass_kg: f64) -> f64 {
        self.mass_fraction * total_mass_kg
    }

    /// Scale to a subject: mass from body mass, COM and the three principal
    /// moments `m·(l·r)²` from the subject's own segment length `length_m`
    /// (measured between *this row's* landmarks).
    pub fn scaled(&self, total_mass_kg: f64, length_m: f64) -> ScaledSegment {
        let mass_kg = self.mass_kg(total_mass_kg);
        ScaledSegment {
            mass_kg,
            length_m,
            com_from_proximal_m: self.com_from_proximal * length_m,
            inertia_sagittal_kg_m2: inertia_from_gyration(
                mass_kg,
                length_m,
                self.radius_gyration_sagittal,
            ),
            inertia_transverse_kg_m2: inertia_from_gyration(
                mass_kg,
                length_m,
                self.radius_gyration_transverse,
            ),
            inertia_longitudinal_kg_m2: inertia_from_gyration(
                mass_kg,
                length_m,
                self.radius_gyration_longitudinal,
            ),
        }
    }
}

impl DeLevaRow {
    /// The principal moments `m·(l·r)²` of a segment of `mass_kg` and `length_m` with this row's
    /// radii of gyration, in the body model's order: [about the antero-posterior axis ("sagittal"),
    /// about the longitudinal axis, about the medio-lateral axis ("transverse")].
    pub fn principal_inertia_kg_m2(&self, mass_kg: f64, length_m: f64) -> [f64; 3] {
        [
            self.radius_gyration_sagittal,
            self.radius_gyration_longitudinal,
            self.radius_gyration_transverse,
        ]
        .map(|r| inertia_from_gyration(mass_kg, length_m, r))
    }
}

/// de Leva (1996) Table 4 row (recommended endpoints) for a sex and segment.
pub fn de_leva(sex: Sex, segment: Segment) -> DeLevaRow {
    // The table is stored in `Segment::ALL` order (checked by a test).
    DeLevaRow::from_line(sex, &DE_LEVA_TABLE_4[segment as usize])
}

/// de Leva (1996) Table 4 row for one of the alternative endpoint definitions.
pub fn de_leva_variant(sex: Sex, variant: DeLevaVariant) -> DeLevaRow {
    // Stored in `DeLevaVariant::ALL` order (checked by a test).
    DeLevaRow::from_line(sex, &DE_LEVA_TABLE_4_VARIANTS[variant as usize].1)
}

/// Mean stature of de Leva's (Zatsiorsky's) sample (m): 1.741 male, 1.735 female.
pub const fn de_leva_reference_stature_m(sex: Sex) -> f64 {
    match sex {
        Sex::Male => 1.741,
        Sex::Female => 1.735,
    }
}

/// Mean body mass of de Leva's (Zatsiorsky's) sample (kg): 73.0 male, 61.9 female.
pub const fn de_leva_reference_body_mass_kg(sex: Sex) -> f64 {
    match sex {
        Sex::Male => 73.0,
        Sex::Female => 61.9,
    }
}

// ---------------------------------------------------------------------------
// Vaughan, Davis & O'Connor (1999)
// ---------------------------------------------------------------------------

/// Thigh COM as a fraction of hip JC → knee JC (Vaughan et al. 1999).
pub const VAUGHAN_COM_THIGH_FROM_HIP: f64 = 0.39;
/// Calf COM as a fraction of knee JC → ankle JC (Vaughan et al. 1999).
pub const VAUGHAN_COM_CALF_FROM_KNEE: f64 = 0.42;
/// Foot COM as a fraction of heel → toe (Vaughan et al. 1999).
pub const VAUGHAN_COM_FOOT_FROM_HEEL: f64 = 0.44;

/// Anthropometric measurements of one leg for Vaughan's regressions.
///
/// Definitions (Vaughan et al. 1999, Table 2.1, as recalled — see the module
/// documentation on provenance):
/// thigh length greater trochanter → lateral femoral epicondyle; mid-thigh
/// circumference halfway along it; calf length lateral femoral epicondyle →
/// lateral malleolus; calf circumference at its maximum; foot length heel →
/// tip of the longest toe; malleolus height floor → lateral malleolus (subject
/// standing); malleolus width across the malleoli (medio-lateral).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LegMeasures {
    /// Total body mass `M` (kg).
    pub total_mass_kg: f64,
    /// Thigh length (m).
    pub thigh_length_m: f64,
    /// Mid-thigh circumference (m).
    pub mid_thigh_circumference_m: f64,
    /// Calf (shank) length (m).
    pub calf_length_m: f64,
    /// Maximal calf circumference (m).
    pub calf_circumference_m: f64,
    /// Foot length (m).
    pub foot_length_m: f64,
    /// Malleolus height (m).
    pub malleolus_height_m: f64,
    /// Malleolus width (m).
    pub malleolus_width_m: f64,
    /// Knee diameter across the femoral condyles (m). Not used by the
    /// mass/inertia regressions; Vaughan uses it to place the knee joint centre.
    #[serde(default)]
    pub knee_diameter_m: Option<f64>,
    /// Foot breadth across the metatarsal heads (m). Not used by the
    /// regressions; kept for the visual / contact model.
    #[serde(default)]
    pub foot_breadth_m: Option<f64>,
}

impl LegMeasures {
    /// Check that every measurement used by [`vaughan_leg`] (and the optional
    /// ones, when given) is finite and strictly positive.
    pub fn validate(&self) -> Result<(), AnthroError> {
        positive("total_mass_kg", self.total_mass_kg)?;
        positive("thigh_length_m", self.thigh_length_m)?;
        positive("mid_thigh_circumference_m", self.mid_thigh_circumference_m)?;
        positive("calf_length_m", self.calf_length_m)?;
        positive("calf_circumference_m", self.calf_circumference_m)?;
        positive("foot_length_m", self.foot_length_m)?;
        positive("malleolus_height_m", self.malleolus_height_m)?;
        positive("malleolus_width_m", self.malleolus_width_m)?;
        if let Some(v) = self.knee_diameter_m {
            positive("knee_diameter_m", v)?;
        }
        if let Some(v) = self.foot_breadth_m {
            positive("foot_breadth_m", v)?;
        }
        Ok(())
    }
}

/// Mass, COM fraction and principal moments of one lower-limb segment.
/// Moments are about axes through the segment COM.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SegmentInertia {
    /// Segment mass (kg).
    pub mass_kg: f64,
    /// COM position as a fraction of the proximal → distal landmark vector
    /// (hip → knee, knee → ankle, heel → toe).
    pub com_from_proximal: f64,
    /// Moment about the flexion/extension axis (kg·m²).
    pub inertia_flexion_kg_m2: f64,
    /// Moment about the abduction/adduction axis (kg·m²).
    pub inertia_abduction_kg_m2: f64,
    /// Moment about the internal/external rotation axis (kg·m²).
    pub inertia_rotation_kg_m2: f64,
}

impl SegmentInertia {
    fn check(&self, segment: &'static str) -> Result<(), AnthroError> {
        let quantities = [
            self.mass_kg,
            self.inertia_flexion_kg_m2,
            self.inertia_abduction_kg_m2,
            self.inertia_rotation_kg_m2,
        ];
        for value in quantities {
            if !(value.is_finite() && value > 0.0) {
                return Err(AnthroError::NonPhysical {
                    quantity: segment,
                    value,
                });
            }
        }
        Ok(())
    }
}

/// Vaughan et al. (1999) parameters of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VaughanLeg {
    /// Thigh.
    pub thigh: SegmentInertia,
    /// Calf (shank).
    pub calf: SegmentInertia,
    /// Foot.
    pub foot: SegmentInertia,
}

/// Vaughan et al. (1999) masses (Pronost eq. 1) and principal moments of
/// inertia (Pronost eq. 2) of the thigh, calf and foot of one leg.
///
/// Pure evaluation of the regressions: inputs are not checked (see
/// [`try_vaughan_leg`]).
pub fn vaughan_leg(m: &LegMeasures) -> VaughanLeg {
    let body = m.total_mass_kg;

    let (lt, ct) = (m.thigh_length_m, m.mid_thigh_circumference_m);
    let thigh_shape = lt * lt + 0.076 * ct * ct;
    let thigh = SegmentInertia {
        mass_kg: 0.1032 * body + 12.76 * lt * ct * ct - 1.023,
        com_from_proximal: VAUGHAN_COM_THIGH_FROM_HIP,
        inertia_flexion_kg_m2: 0.00762 * body * thigh_shape + 0.0115,
        inertia_abduction_kg_m2: 0.00726 * body * thigh_shape + 0.0121,
        inertia_rotation_kg_m2: 0.00151 * body * ct * ct + 0.00313,
    };

    let (lc, cc) = (m.calf_length_m, m.calf_circumference_m);
    let calf_shape = lc * lc + 0.076 * cc * cc;
    let calf = SegmentInertia {
        mass_kg: 0.0226 * body + 31.33 * lc * cc * cc + 0.016,
        com_from_proximal: VAUGHAN_COM_CALF_FROM_KNEE,
        inertia_flexion_kg_m2: 0.00347 * body * calf_shape + 0.00511,
        inertia_abduction_kg_m2: 0.00387 * body * calf_shape + 0.00138,
        inertia_rotation_kg_m2: 0.00041 * body * cc * cc + 0.00012,
    };

    let (lf, h, w) = (m.foot_length_m, m.malleolus_height_m, m.malleolus_width_m);
    let foot_shape = 4.0 * h * h + 3.0 * lf * lf;
    let foot = SegmentInertia {
        mass_kg: 0.0083 * body + 254.5 * lf * w * h - 0.065,
        com_from_proximal: VAUGHAN_COM_FOOT_FROM_HEEL,
        inertia_flexion_kg_m2: 0.00023 * body * foot_shape + 0.00022,
        inertia_abduction_kg_m2: 0.00021 * body * foot_shape + 0.00067,
        inertia_rotation_kg_m2: 0.00141 * body * (h * h + w * w) - 0.00008,
    };

    VaughanLeg { thigh, calf, foot }
}

/// [`vaughan_leg`] with the inputs validated and every output checked to be a
/// positive mass / moment.
pub fn try_vaughan_leg(m: &LegMeasures) -> Result<VaughanLeg, AnthroError> {
    m.validate()?;
    let leg = vaughan_leg(m);
    leg.thigh.check("thigh")?;
    leg.calf.check("calf")?;
    leg.foot.check("foot")?;
    Ok(leg)
}

// ---------------------------------------------------------------------------
// Estimation when measurements are missing
// ---------------------------------------------------------------------------

/// Uniform segment density assumed by the cylinder estimates (kg/m³).
pub const SEGMENT_DENSITY_KG_M3: f64 = 1050.0;

/// A population-neutral body-mass index (kg/m²), for callers who prefer it to
/// the de Leva sample BMI used by [`estimate_mass_from_height`].
pub const NEUTRAL_BMI_KG_M2: f64 = 22.5;

/// Circumference (m) of a homogeneous cylinder of `mass_kg`, `length_m` and
/// `density_kg_m3`: `C = √(4π·m / (ρ·L))`.
pub fn cylinder_circumference_m(mass_kg: f64, length_m: f64, density_kg_m3: f64) -> f64 {
    (4.0 * PI * mass_kg / (density_kg_m3 * length_m)).sqrt()
}

/// Radius (m) of a homogeneous cylinder of `mass_kg`, `length_m` and
/// `density_kg_m3`: `r = √(m / (π·ρ·L))`. NaN/∞ for non-positive inputs.
pub fn cylinder_radius_m(mass_kg: f64, length_m: f64, density_kg_m3: f64) -> f64 {
    (mass_kg / (PI * density_kg_m3 * length_m)).sqrt()
}

/// Pronost eq. 3: principal moment `I = m·(l·r)²` (kg·m²) of a segment of
/// `mass_kg` and `length_m` whose radius of gyration is `r_fraction`·length.
pub fn inertia_from_gyration(mass_kg: f64, length_m: f64, r_fraction: f64) -> f64 {
    let k = length_m * r_fraction;
    mass_kg * k * k
}

/// Mid-thigh and calf circumferences (m), `(thigh_circ_m, calf_circ_m)`, of
/// homogeneous cylinders ([`SEGMENT_DENSITY_KG_M3`]) having the de Leva thigh
/// and shank masses of a subject of `total_mass_kg` and `sex`, and the given
/// lengths. Lets Vaughan's eq. 1/eq. 2 run without a tape measure; see the
/// module documentation for the calf bias.
pub fn estimate_circumferences(
    total_mass_kg: f64,
    sex: Sex,
    thigh_length_m: f64,
    calf_length_m: f64,
) -> (f64, f64) {
    let thigh_mass_kg = de_leva(sex, Segment::Thigh).mass_kg(total_mass_kg);
    let calf_mass_kg = de_leva(sex, Segment::Shank).mass_kg(total_mass_kg);
    (
        cylinder_circumference_m(thigh_mass_kg, thigh_length_m, SEGMENT_DENSITY_KG_M3),
        cylinder_circumference_m(calf_mass_kg, calf_length_m, SEGMENT_DENSITY_KG_M3),
    )
}

/// Stature (m) from thigh (HJC → KJC) and shank (KJC → lateral malleolus)
/// lengths, scaling de Leva's reference stature by the ratio of their sum to
/// de Leva's mean thigh + shank.
pub fn estimate_height_from_segments(sex: Sex, thigh_length_m: f64, shank_length_m: f64) -> f64 {
    let reference_m =
        de_leva(sex, Segment::Thigh).mean_length_m + de_leva(sex, Segment::Shank).mean_length_m;
    de_leva_reference_stature_m(sex) * (thigh_length_m + shank_length_m) / reference_m
}

/// Stature (m) from any set of measured segment lengths (between the de Leva
/// landmarks of [`de_leva`]), scaling de Leva's reference stature by
/// Σ measured / Σ de Leva mean lengths.
pub fn estimate_height_from_segment_lengths(
    sex: Sex,
    lengths: &[(Segment, f64)],
) -> Result<f64, AnthroError> {
    if lengths.is_empty() {
        return Err(AnthroError::NoMeasurements);
    }
    let mut measured_m = 0.0;
    let mut reference_m = 0.0;
    for &(segment, length_m) in lengths {
        measured_m += positive("segment length_m", length_m)?;
        reference_m += de_leva(sex, segment).mean_length_m;
    }
    Ok(de_leva_reference_stature_m(sex) * measured_m / reference_m)
}

/// Body-mass index of de Leva's sample (kg/m²): reference mass / stature².
pub fn reference_bmi_kg_m2(sex: Sex) -> f64 {
    let h = de_leva_reference_stature_m(sex);
    de_leva_reference_body_mass_kg(sex) / (h * h)
}

/// Body mass (kg) for a stature when nothing else is known:
/// [`reference_bmi_kg_m2`]`(sex) · height²` (≈24.1 kg/m² men, ≈20.6 kg/m²
/// women).
pub fn estimate_mass_from_height(height_m: f64, sex: Sex) -> f64 {
    reference_bmi_kg_m2(sex) * height_m * height_m
}

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[track_caller]
    fn assert_close(actual: f64, expected: f64, tol: f64) {
        assert!(
            close(actual, expected, tol),
            "actual {actual} vs expected {expected} (tol {tol})"
        );
    }

    // --- de Leva -----------------------------------------------------------

    #[test]
    fn table_is_stored_in_enum_order() {
        for (i, segment) in Segment::ALL.iter().enumerate() {
            assert_eq!(DE_LEVA_TABLE_4[i].segment, *segment);
            assert_eq!(*segment as usize, i);
        }
        for (i, variant) in DeLevaVariant::ALL.iter().enumerate() {
            assert_eq!(DE_LEVA_TABLE_4_VARIANTS[i].0, *variant);
            assert_eq!(*variant as usize, i);
        }
    }

    #[test]
    fn accessor_returns_the_row_of_each_segment() {
        for sex in Sex::ALL {
            for segment in Segment::ALL {
                let row = de_leva(sex, segment);
                assert_eq!(row.segment, segment);
                assert_eq!(row.sex, sex);
                let line = &DE_LEVA_TABLE_4[segment as usize];
                let p = match sex {
                    Sex::Male => line.male,
                    Sex::Female => line.female,
                };
                assert_close(row.mass_fraction * 100.0, p.mass_pct, 1e-9);
                assert_close(row.mean_length_m * 1000.0, p.length_mm, 1e-9);
                assert_ne!(row.proximal_landmark, row.distal_landmark);
            }
        }
    }

    #[test]
    fn mass_fractions_sum_to_one() {
        for sex in Sex::ALL {
            let whole_body: f64 = Segment::ALL
                .iter()
                .filter(|s| !s.is_trunk_subdivision())
                .map(|&s| {
                    let n = if s.is_bilateral() { 2.0 } else { 1.0 };
                    n * de_leva(sex, s).mass_fraction
                })
                .sum();
            assert_close(whole_body, 1.0, 0.001);
        }
    }

    #[test]
    fn trunk_subdivisions_add_up_to_the_trunk() {
        let parts = [
            Segment::UpperTrunk,
            Segment::MiddleTrunk,
            Segment::LowerTrunk,
        ];
        for sex in Sex::ALL {
            let trunk = de_leva(sex, Segment::Trunk);
            let mass: f64 = parts.iter().map(|&s| de_leva(sex, s).mass_fraction).sum();
            assert_close(mass, trunk.mass_fraction, 1e-6);
            // SUPR->XYPH->OMPH->MIDH chains to SUPR->MIDH (lengths to 0.1 mm).
            let length: f64 = parts.iter().map(|&s| de_leva(sex, s).mean_length_m).sum();
            assert_close(length, trunk.mean_length_m, 1e-4);
            // CERV->XYPH + XYPH->OMPH + OMPH->MIDH chains to CERV->MIDH.
            let cerv_ut = de_leva_variant(sex, DeLevaVariant::UpperTrunkCervicaleToXiphion);
            let cerv_trunk = de_leva_variant(sex, DeLevaVariant::TrunkCervicaleToMidHip);
            let cerv_len = cerv_ut.mean_length_m
                + de_leva(sex, Segment::MiddleTrunk).mean_length_m
                + de_leva(sex, Segment::LowerTrunk).mean_length_m;
            assert_close(cerv_len, cerv_trunk.mean_length_m, 1e-4);
        }
    }

    #[test]
    fn variants_keep_the_segment_mass() {
        for sex in Sex::ALL {
            for variant in DeLevaVariant::ALL {
                let alt = de_leva_variant(sex, variant);
                let main = de_leva(sex, alt.segment);
                assert_eq!(alt.mass_fraction, main.mass_fraction);
                assert_ne!(
                    (alt.proximal_landmark, alt.distal_landmark),
                    (main.proximal_landmark, main.distal_landmark)
                );
            }
        }
    }

    #[test]
    fn well_known_cells() {
        let m = |s| de_leva(Sex::Male, s);
        let f = |s| de_leva(Sex::Female, s);
        let tol = 1e-12;
        // Male masses (% -> fraction).
        assert_close(m(Segment::Head).mass_fraction, 0.0694, tol);
        assert_close(m(Segment::Trunk).mass_fraction, 0.4346, tol);
        assert_close(m(Segment::UpperArm).mass_fraction, 0.0271, tol);
        assert_close(m(Segment::Forearm).mass_fraction, 0.0162, tol);
        assert_close(m(Segment::Hand).mass_fraction, 0.0061, tol);
        assert_close(m(Segment::Thigh).mass_fraction, 0.1416, tol);
        assert_close(m(Segment::Shank).mass_fraction, 0.0433, tol);
        assert_close(m(Segment::Foot).mass_fraction, 0.0137, tol);
        // Female masses, including the cell biobuddy has as 6.69 %.
        assert_close(f(Segment::Head).mass_fraction, 0.0668, tol);
        assert_close(f(Segment::Thigh).mass_fraction, 0.1478, tol);
        assert_close(f(Segment::Shank).mass_fraction, 0.0481, tol);
        // COM positions.
        assert_close(m(Segment::Thigh).com_from_proximal, 0.4095, tol);
        assert_close(f(Segment::Thigh).com_from_proximal, 0.3612, tol);
        assert_close(m(Segment::Shank).com_from_proximal, 0.4459, tol);
        assert_close(m(Segment::Foot).com_from_proximal, 0.4415, tol);
        assert_close(m(Segment::Hand).com_from_proximal, 0.7900, tol);
        // Radii, including the two disputed female cells.
        assert_close(m(Segment::Thigh).radius_gyration_sagittal, 0.329, tol);
        assert_close(m(Segment::Thigh).radius_gyration_longitudinal, 0.149, tol);
        assert_close(f(Segment::Foot).radius_gyration_longitudinal, 0.139, tol);
        assert_close(f(Segment::Hand).radius_gyration_sagittal, 0.531, tol);
        // Mean lengths (m).
        assert_close(m(Segment::Thigh).mean_length_m, 0.4222, tol);
        assert_close(m(Segment::Shank).mean_length_m, 0.4340, tol);
        assert_close(f(Segment::Thigh).mean_length_m, 0.3685, tol);
        // Cervicale head variant (used by biobuddy) and dactylion hand.
        let head_c7 = de_leva_variant(Sex::Male, DeLevaVariant::HeadVertexToCervicale);
        assert_close(head_c7.com_from_proximal, 0.5002, tol);
        assert_close(head_c7.radius_gyration_transverse, 0.315, tol);
        let hand_d = de_leva_variant(Sex::Male, DeLevaVariant::HandWristToDactylion);
        assert_close(hand_d.mean_length_m, 0.1879, tol);
        assert_close(hand_d.com_from_proximal, 0.3624, tol);
    }

    #[test]
    fn fractions_are_plausible() {
        let rows = Sex::ALL.iter().flat_map(|&sex| {
            Segment::ALL.iter().map(move |&s| de_leva(sex, s)).chain(
                DeLevaVariant::ALL
                    .iter()
                    .map(move |&v| de_leva_variant(sex, v)),
            )
        });
        for row in rows {
            assert!(
                row.mean_length_m > 0.05 && row.mean_length_m < 0.7,
                "{row:?}"
            );
            assert!(
                row.mass_fraction > 0.0 && row.mass_fraction < 0.5,
                "{row:?}"
            );
            for r in [
                row.com_from_proximal,
                row.radius_gyration_sagittal,
                row.radius_gyration_transverse,
                row.radius_gyration_longitudinal,
            ] {
                assert!(r > 0.0 && r < 1.0, "{row:?}");
            }
            // Long bones: longitudinal radius is the smallest.
            if row.segment.is_bilateral() {
                assert!(row.radius_gyration_longitudinal < row.radius_gyration_transverse);
            }
        }
    }

    #[test]
    fn reference_sample() {
        assert_eq!(de_leva_reference_stature_m(Sex::Male), 1.741);
        assert_eq!(de_leva_reference_stature_m(Sex::Female), 1.735);
        assert_eq!(de_leva_reference_body_mass_kg(Sex::Male), 73.0);
        assert_eq!(de_leva_reference_body_mass_kg(Sex::Female), 61.9);
    }

    #[test]
    fn scaled_row_applies_eq3() {
        // Hand calculation: male thigh, 80 kg, 0.45 m.
        // m = 0.1416 * 80 = 11.328 kg; COM = 0.4095 * 0.45 = 0.184275 m;
        // I_sag = 11.328 * (0.45 * 0.329)^2 = 11.328 * 0.14805^2
        //       = 11.328 * 0.0219188025 = 0.248296195...
        // I_long = 11.328 * (0.45 * 0.149)^2 = 11.328 * 0.06705^2
        //        = 11.328 * 0.0044957025 = 0.050927317...
        let s = de_leva(Sex::Male, Segment::Thigh).scaled(80.0, 0.45);
        assert_close(s.mass_kg, 11.328, 1e-12);
        assert_close(s.com_from_proximal_m, 0.184275, 1e-12);
        assert_close(s.inertia_sagittal_kg_m2, 0.248_296_195, 1e-8);
        assert_close(s.inertia_transverse_kg_m2, 0.248_296_195, 1e-8);
        assert_close(s.inertia_longitudinal_kg_m2, 0.050_927_318, 1e-8);
    }

    // --- Vaughan -------------------------------------------------------------

    /// Vaughan et al. (1999) sample subject.
    ///
    /// OUTPUTS (`published_*`): the book's results for this subject as
    /// transcribed, to 3 decimals, in the public MATLAB check script
    /// `ANTHROvar.m` ("Vaughans variables"): thigh R/L 6.863/6.823 kg,
    /// (flex, abd, rot) R 0.124/0.119/0.023, L 0.126/0.121/0.022 kg·m²; calf
    /// 3.278 kg, 0.049/0.050/0.004; foot R/L 0.767/0.763 kg, 0.003/0.004/0.001.
    /// Segment lengths (thigh 0.460/0.465 m, calf 0.430 m, foot 0.260 m) are
    /// from the same transcription.
    ///
    /// INPUTS NOT IN THAT TRANSCRIPTION — RECONSTRUCTED, NOT QUOTED: body mass
    /// 64.9 kg (the author's recollection of the book's sample subject), and
    /// the circumferences / malleolus dimensions, back-solved from the
    /// published *masses* with that body mass. They come out as whole
    /// millimetres (mid-thigh 0.450/0.440, calf 0.365, malleolus height 0.060,
    /// width 0.074/0.073), which is what supports them. The nine moments of
    /// inertia per leg were not used in the reconstruction and are an
    /// independent check of the inertia coefficients (and of inertias being
    /// driven by the total body mass).
    fn vaughan_sample(right: bool) -> LegMeasures {
        LegMeasures {
            total_mass_kg: 64.9,
            thigh_length_m: if right { 0.460 } else { 0.465 },
            mid_thigh_circumference_m: if right { 0.450 } else { 0.440 },
            calf_length_m: 0.430,
            calf_circumference_m: 0.365,
            foot_length_m: 0.260,
            malleolus_height_m: 0.060,
            malleolus_width_m: if right { 0.074 } else { 0.073 },
            knee_diameter_m: None,
            foot_breadth_m: None,
        }
    }

    #[track_caller]
    fn assert_printed(actual: f64, printed_3dp: f64) {
        // Agreement to the printed precision: within half a unit of the last
        // digit (plus float noise).
        assert_close(actual, printed_3dp, 0.0005 + 1e-9);
    }

    #[test]
    fn vaughan_published_example() {
        let cases = [
            (
                true,
                [
                    (6.863, 0.124, 0.119, 0.023),
                    (3.278, 0.049, 0.050, 0.004),
                    (0.767, 0.003, 0.004, 0.001),
                ],
            ),
            (
                false,
                [
                    (6.823, 0.126, 0.121, 0.022),
                    (3.278, 0.049, 0.050, 0.004),
                    (0.763, 0.003, 0.004, 0.001),
                ],
            ),
        ];
        for (right, published) in cases {
            let leg = try_vaughan_leg(&vaughan_sample(right)).unwrap();
            for (seg, (mass, flex, abd, rot)) in
                [leg.thigh, leg.calf, leg.foot].iter().zip(published)
            {
                assert_printed(seg.mass_kg, mass);
                assert_printed(seg.inertia_flexion_kg_m2, flex);
                assert_printed(seg.inertia_abduction_kg_m2, abd);
                assert_printed(seg.inertia_rotation_kg_m2, rot);
            }
        }
    }

    #[test]
    fn vaughan_hand_calculation() {
        // HAND CALCULATION (not published): M = 80 kg, thigh 0.45 m / 0.50 m,
        // calf 0.40 m / 0.38 m, foot 0.27 m, malleolus height = width = 0.07 m.
        let leg = vaughan_leg(&LegMeasures {
            total_mass_kg: 80.0,
            thigh_length_m: 0.45,
            mid_thigh_circumference_m: 0.50,
            calf_length_m: 0.40,
            calf_circumference_m: 0.38,
            foot_length_m: 0.27,
            malleolus_height_m: 0.07,
            malleolus_width_m: 0.07,
            knee_diameter_m: Some(0.10),
            foot_breadth_m: Some(0.10),
        });
        let tol = 1e-9;
        // thigh: 0.1032*80 = 8.256; 12.76*0.45*0.25 = 1.4355; -1.023 -> 8.6685
        assert_close(leg.thigh.mass_kg, 8.6685, tol);
        // L^2 + 0.076 C^2 = 0.2025 + 0.019 = 0.2215
        // flex: 0.00762*80*0.2215 = 0.1350264 (+0.0115) = 0.1465264
        assert_close(leg.thigh.inertia_flexion_kg_m2, 0.1465264, tol);
        // abd: 0.00726*80*0.2215 = 0.1286472 (+0.0121) = 0.1407472
        assert_close(leg.thigh.inertia_abduction_kg_m2, 0.1407472, tol);
        // rot: 0.00151*80*0.25 = 0.0302 (+0.00313) = 0.03333
        assert_close(leg.thigh.inertia_rotation_kg_m2, 0.03333, tol);
        // calf: 0.0226*80 = 1.808; 31.33*0.40*0.1444 = 1.8096208; +0.016 -> 3.6336208
        assert_close(leg.calf.mass_kg, 3.6336208, tol);
        // L^2 + 0.076 C^2 = 0.16 + 0.0109744 = 0.1709744
        // flex: 0.00347*80*0.1709744 = 0.04746249... + 0.00511 = 0.05257249...
        assert_close(leg.calf.inertia_flexion_kg_m2, 0.052_572_493_44, tol);
        // abd: 0.00387*80*0.1709744 = 0.05293367... + 0.00138 = 0.05431367...
        assert_close(leg.calf.inertia_abduction_kg_m2, 0.054_313_674_24, tol);
        // rot: 0.00041*80*0.1444 = 0.00473632 + 0.00012 = 0.00485632
        assert_close(leg.calf.inertia_rotation_kg_m2, 0.00485632, tol);
        // foot: 0.0083*80 = 0.664; 254.5*0.27*0.07*0.07 = 0.3367035; -0.065 -> 0.9357035
        assert_close(leg.foot.mass_kg, 0.9357035, tol);
        // 4 h^2 + 3 L^2 = 0.0196 + 0.2187 = 0.2383
        // flex: 0.00023*80*0.2383 = 0.00438472 + 0.00022 = 0.00460472
        assert_close(leg.foot.inertia_flexion_kg_m2, 0.00460472, tol);
        // abd: 0.00021*80*0.2383 = 0.00400344 + 0.00067 = 0.00467344
        assert_close(leg.foot.inertia_abduction_kg_m2, 0.00467344, tol);
        // rot: 0.00141*80*(0.0049 + 0.0049) = 0.00110544 - 0.00008 = 0.00102544
        assert_close(leg.foot.inertia_rotation_kg_m2, 0.00102544, tol);
        // COM fractions.
        assert_eq!(leg.thigh.com_from_proximal, 0.39);
        assert_eq!(leg.calf.com_from_proximal, 0.42);
        assert_eq!(leg.foot.com_from_proximal, 0.44);
    }

    #[test]
    fn vaughan_rejects_bad_inputs_and_outputs() {
        let mut m = vaughan_sample(true);
        m.calf_circumference_m = -0.3;
        assert!(matches!(
            try_vaughan_leg(&m),
            Err(AnthroError::NotPositive {
                name: "calf_circumference_m",
                ..
            })
        ));
        let mut m = vaughan_sample(true);
        m.knee_diameter_m = Some(f64::NAN);
        assert!(m.validate().is_err());
        // A 5 kg "subject" with tiny segments drives the thigh regression
        // negative: 0.1032*5 + 12.76*0.1*0.1^2 - 1.023 = -0.49424 kg.
        let tiny = LegMeasures {
            total_mass_kg: 5.0,
            thigh_length_m: 0.1,
            mid_thigh_circumference_m: 0.1,
            ..vaughan_sample(true)
        };
        assert!(matches!(
            try_vaughan_leg(&tiny),
            Err(AnthroError::NonPhysical {
                quantity: "thigh",
                ..
            })
        ));
    }

    // --- estimation & geometry ----------------------------------------------

    #[test]
    fn cylinder_helpers_round_trip() {
        // Hand calculation: 1050 kg/m^3, r = 0.05 m, L = 0.4 m
        // -> m = 1050 * pi * 0.0025 * 0.4 = 1.05 * pi = 3.298672286 kg.
        let mass_kg = 1.05 * PI;
        assert_close(cylinder_radius_m(mass_kg, 0.4, 1050.0), 0.05, 1e-12);
        assert_close(
            cylinder_circumference_m(mass_kg, 0.4, 1050.0),
            2.0 * PI * 0.05,
            1e-12,
        );
    }

    #[test]
    fn inertia_from_gyration_eq3() {
        // 10 kg, 0.4 m, r = 0.3 -> 10 * 0.12^2 = 0.144 kg m^2.
        assert_close(inertia_from_gyration(10.0, 0.4, 0.3), 0.144, 1e-12);
    }

    #[test]
    fn estimated_circumferences_reproduce_de_leva_mass() {
        for sex in Sex::ALL {
            let body = 70.0;
            let (ct, cc) = estimate_circumferences(body, sex, 0.42, 0.43);
            // Mass of the cylinder with that circumference: rho L C^2 / (4 pi).
            let cyl = |c: f64, l: f64| SEGMENT_DENSITY_KG_M3 * l * c * c / (4.0 * PI);
            assert_close(
                cyl(ct, 0.42),
                de_leva(sex, Segment::Thigh).mass_kg(body),
                1e-9,
            );
            assert_close(
                cyl(cc, 0.43),
                de_leva(sex, Segment::Shank).mass_kg(body),
                1e-9,
            );
        }
        // Hand calculation, de Leva reference man (73 kg, 0.4222 m thigh):
        // m = 0.1416*73 = 10.3368 kg; C = sqrt(4 pi 10.3368 / (1050*0.4222))
        //   = sqrt(129.8959 / 443.31) = sqrt(0.293014) = 0.54131 m.
        let (ct, _) = estimate_circumferences(73.0, Sex::Male, 0.4222, 0.4340);
        assert_close(ct, 0.54131, 1e-4);
    }

    #[test]
    fn estimated_circumferences_feed_vaughan() {
        // End to end without a tape measure, de Leva reference man.
        // HAND CALCULATION: C_thigh = 0.541308 m (above), C_calf =
        // sqrt(4 pi 0.0433*73 / (1050*0.4340)) = sqrt(39.7210 / 455.7)
        // = 0.295237 m.
        // Vaughan thigh: 0.1032*73 + 12.76*0.4222*0.541308^2 - 1.023
        //   = 7.5336 + 1.578546 - 1.023 = 8.089146 kg (de Leva: 10.3368 kg);
        // Vaughan calf: 0.0226*73 + 31.33*0.4340*0.295237^2 + 0.016
        //   = 1.6498 + 1.185200 + 0.016 = 2.851000 kg (de Leva: 3.1609 kg).
        let body = 73.0;
        let (ct, cc) = estimate_circumferences(body, Sex::Male, 0.4222, 0.4340);
        let leg = try_vaughan_leg(&LegMeasures {
            total_mass_kg: body,
            thigh_length_m: 0.4222,
            mid_thigh_circumference_m: ct,
            calf_length_m: 0.4340,
            calf_circumference_m: cc,
            foot_length_m: 0.2581,
            malleolus_height_m: 0.065,
            malleolus_width_m: 0.070,
            knee_diameter_m: None,
            foot_breadth_m: None,
        })
        .unwrap();
        assert_close(leg.thigh.mass_kg, 8.089146, 1e-5);
        assert_close(leg.calf.mass_kg, 2.851000, 1e-5);
        // The documented systematic gap between the two models.
        assert!(leg.thigh.mass_kg < de_leva(Sex::Male, Segment::Thigh).mass_kg(body));
        assert!(leg.calf.mass_kg < de_leva(Sex::Male, Segment::Shank).mass_kg(body));
    }

    #[test]
    fn height_from_segments() {
        for sex in Sex::ALL {
            let t = de_leva(sex, Segment::Thigh).mean_length_m;
            let s = de_leva(sex, Segment::Shank).mean_length_m;
            let h_ref = de_leva_reference_stature_m(sex);
            assert_close(estimate_height_from_segments(sex, t, s), h_ref, 1e-12);
            // Proportional: 10 % longer legs -> 10 % taller.
            assert_close(
                estimate_height_from_segments(sex, 1.1 * t, 1.1 * s),
                1.1 * h_ref,
                1e-12,
            );
            let general = estimate_height_from_segment_lengths(
                sex,
                &[(Segment::Thigh, t), (Segment::Shank, s)],
            )
            .unwrap();
            assert_close(general, h_ref, 1e-12);
        }
        // Hand calculation, male: 1.741 * (0.45 + 0.45) / (0.4222 + 0.4340)
        //   = 1.741 * 0.9 / 0.8562 = 1.8300631...
        assert_close(
            estimate_height_from_segments(Sex::Male, 0.45, 0.45),
            1.830_063_1,
            1e-6,
        );
        assert_eq!(
            estimate_height_from_segment_lengths(Sex::Male, &[]),
            Err(AnthroError::NoMeasurements)
        );
        assert!(estimate_height_from_segment_lengths(Sex::Male, &[(Segment::Thigh, 0.0)]).is_err());
    }

    #[test]
    fn mass_from_height() {
        for sex in Sex::ALL {
            let h = de_leva_reference_stature_m(sex);
            assert_close(
                estimate_mass_from_height(h, sex),
                de_leva_reference_body_mass_kg(sex),
                1e-9,
            );
        }
        // Hand calculation: BMI_male = 73 / 1.741^2 = 73 / 3.031081 = 24.0839...
        assert_close(reference_bmi_kg_m2(Sex::Male), 24.0839, 1e-4);
        // BMI_female = 61.9 / 1.735^2 = 61.9 / 3.010225 = 20.5632...
        assert_close(reference_bmi_kg_m2(Sex::Female), 20.5632, 1e-4);
        // 1.80 m man: 24.0839 * 3.24 = 78.03 kg.
        assert_close(estimate_mass_from_height(1.80, Sex::Male), 78.03, 0.01);
    }
}
