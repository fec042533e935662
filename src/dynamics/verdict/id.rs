//! The checks' identifiers: one enum, so that the verdict decides on types, never on strings.

use serde::Serialize;

/// Which check. Serialised as its snake-case name (`"vertical_double_hump"`), the identifier the
/// JSON documents and the survey rows carry.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckId {
    // Physics, every motion whatever its gait (no plates needed).
    GroundOnlyPushes,
    StanceFootOnFloor,
    StanceFootStill,
    PlantedFootLevel,
    BonesKeepTheirLength,
    MotionIsContinuous,
    FloorIsLevel,
    FrictionCone,
    FlightIsFreeFall,
    CopInSupport,
    FlightSpinIsConstant,
    StandingFootStill,
    // The literature of walking and running (the paper's shapes).
    VerticalDoubleHump,
    VerticalPeakWalking,
    ForeAftRange,
    BrakingThenPropulsion,
    LateralSmall,
    StanceShareWalking,
    Cadence,
    VerticalPeakRunning,
    StanceShareRunning,
    // The plates.
    PlatesUnderTheirFoot,
    PlatesMatchTheEvents,
    TotalGrfVsPlates,
    BodyWeightVsPlates,
    PlatesKeepTimeWithTheMotion,
}

/// What a check is about: the kind of evidence it reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Laws every motion obeys (no plates, no gait label).
    Physics,
    /// The literature's shapes of a walk or a run.
    Literature,
    /// The force plates.
    Plates,
}

impl CheckId {
    pub const ALL: [CheckId; 26] = [
        CheckId::GroundOnlyPushes,
        CheckId::StanceFootOnFloor,
        CheckId::StanceFootStill,
        CheckId::PlantedFootLevel,
        CheckId::BonesKeepTheirLength,
        CheckId::MotionIsContinuous,
        CheckId::FloorIsLevel,
        CheckId::FrictionCone,
        CheckId::FlightIsFreeFall,
        CheckId::CopInSupport,
        CheckId::FlightSpinIsConstant,
        CheckId::StandingFootStill,
        CheckId::VerticalDoubleHump,
        CheckId::VerticalPeakWalking,
        CheckId::ForeAftRange,
        CheckId::BrakingThenPropulsion,
        CheckId::LateralSmall,
        CheckId::StanceShareWalking,
        CheckId::Cadence,
        CheckId::VerticalPeakRunning,
        CheckId::StanceShareRunning,
        CheckId::PlatesUnderTheirFoot,
        CheckId::PlatesMatchTheEvents,
        CheckId::TotalGrfVsPlates,
        CheckId::BodyWeightVsPlates,
        CheckId::PlatesKeepTimeWithTheMotion,
    ];

    /// The identifier as the JSON writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            CheckId::GroundOnlyPushes => "ground_only_pushes",
            CheckId::StanceFootOnFloor => "stance_foot_on_floor",
            CheckId::StanceFootStill => "stance_foot_still",
            CheckId::PlantedFootLevel => "planted_foot_level",
            CheckId::BonesKeepTheirLength => "bones_keep_their_length",
            CheckId::MotionIsContinuous => "motion_is_continuous",
            CheckId::FloorIsLevel => "floor_is_level",
            CheckId::FrictionCone => "friction_cone",
            CheckId::FlightIsFreeFall => "flight_is_free_fall",
            CheckId::CopInSupport => "cop_in_support",
            CheckId::FlightSpinIsConstant => "flight_spin_is_constant",
            CheckId::StandingFootStill => "standing_foot_still",
            CheckId::VerticalDoubleHump => "vertical_double_hump",
            CheckId::VerticalPeakWalking => "vertical_peak_walking",
            CheckId::ForeAftRange => "fore_aft_range",
            CheckId::BrakingThenPropulsion => "braking_then_propulsion",
            CheckId::LateralSmall => "lateral_small",
            CheckId::StanceShareWalking => "stance_share_walking",
            CheckId::Cadence => "cadence",
            CheckId::VerticalPeakRunning => "vertical_peak_running",
            CheckId::StanceShareRunning => "stance_share_running",
            CheckId::PlatesUnderTheirFoot => "plates_under_their_foot",
            CheckId::PlatesMatchTheEvents => "plates_match_the_events",
            CheckId::TotalGrfVsPlates => "total_grf_vs_plates",
            CheckId::BodyWeightVsPlates => "body_weight_vs_plates",
            CheckId::PlatesKeepTimeWithTheMotion => "plates_keep_time_with_the_motion",
        }
    }

    /// A few letters for a narrow row label (the window's physics track).
    pub fn short_name(self) -> &'static str {
        use CheckId::*;
        match self {
            GroundOnlyPushes => "pushes",
            StanceFootOnFloor => "on floor",
            StanceFootStill => "skate",
            PlantedFootLevel => "lift/sink",
            BonesKeepTheirLength => "bones",
            MotionIsContinuous => "jumps",
            FloorIsLevel => "floor",
            FrictionCone => "friction",
            FlightIsFreeFall => "flight",
            CopInSupport => "COP",
            FlightSpinIsConstant => "spin",
            StandingFootStill => "standing",
            _ => self.as_str(),
        }
    }

    /// The check named `s` (its JSON identifier).
    pub fn parse(s: &str) -> Option<CheckId> {
        CheckId::ALL.into_iter().find(|c| c.as_str() == s)
    }

    pub fn family(self) -> Family {
        use CheckId::*;
        match self {
            GroundOnlyPushes | StanceFootOnFloor | StanceFootStill | PlantedFootLevel
            | BonesKeepTheirLength | MotionIsContinuous | FloorIsLevel | FrictionCone
            | FlightIsFreeFall | CopInSupport | FlightSpinIsConstant | StandingFootStill => {
                Family::Physics
            }
            VerticalDoubleHump
            | VerticalPeakWalking
            | ForeAftRange
            | BrakingThenPropulsion
            | LateralSmall
            | StanceShareWalking
            | Cadence
            | VerticalPeakRunning
            | StanceShareRunning => Family::Literature,
            PlatesUnderTheirFoot
            | PlatesMatchTheEvents
            | TotalGrfVsPlates
            | BodyWeightVsPlates
            | PlatesKeepTimeWithTheMotion => Family::Plates,
        }
    }

    /// Whether the check reads the estimated ground reactions (so it cannot be trusted when the
    /// estimate disagrees with the plates), or the motion and the plates alone.
    pub fn on_estimate(self) -> bool {
        use CheckId::*;
        !matches!(
            self,
            StanceFootOnFloor
                | StanceFootStill
                | StandingFootStill
                | PlantedFootLevel
                | BonesKeepTheirLength
                | MotionIsContinuous
                | FloorIsLevel
                | StanceShareWalking
                | StanceShareRunning
                | Cadence
                | PlatesUnderTheirFoot
                | PlatesMatchTheEvents
                | BodyWeightVsPlates
        )
    }

    /// Whether the check needs both legs observed: the whole-body estimate (its forces, its
    /// centre of pressure, its flights), both feet's events and the plates' feet. What one leg's
    /// markers say of themselves (its bones, its planted foot, the motion's continuity) and the
    /// plates' weighing do not.
    pub fn needs_both_legs(self) -> bool {
        use CheckId::*;
        !matches!(
            self,
            StanceFootOnFloor
                | StanceFootStill
                | PlantedFootLevel
                | BonesKeepTheirLength
                | MotionIsContinuous
                | BodyWeightVsPlates
        )
    }

    /// Whether the check judges a motion of any gait (it needs neither a gait label nor the
    /// gait detectors' events): the laws of physics read off the kinematics.
    pub fn any_gait(self) -> bool {
        use CheckId::*;
        matches!(
            self,
            GroundOnlyPushes
                | StanceFootStill
                | PlantedFootLevel
                | BonesKeepTheirLength
                | MotionIsContinuous
                | FloorIsLevel
                | FrictionCone
                | FlightIsFreeFall
                | CopInSupport
                | FlightSpinIsConstant
                | StandingFootStill
        )
    }
}

impl std::fmt::Display for CheckId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The serialised name is the one `as_str` gives, every identifier is parsed back, and no
    /// two share a name.
    #[test]
    fn every_identifier_round_trips() {
        let mut seen = std::collections::BTreeSet::new();
        for id in CheckId::ALL {
            let json = serde_json::to_string(&id).unwrap();
            assert_eq!(json, format!("\"{}\"", id.as_str()));
            assert_eq!(CheckId::parse(id.as_str()), Some(id));
            assert!(seen.insert(id.as_str()), "{id} twice");
        }
        assert_eq!(CheckId::parse("no_such_check"), None);
    }
}
