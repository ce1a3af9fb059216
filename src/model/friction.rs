//! Friction parameters of a joint, as written in `<tribo:friction>` (contract §1.1).

use super::Pos;

/// How a revolute joint's radial load becomes a friction torque.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrictionLaw {
    /// Friction-circle arm r_f = R·μ/√(1+μ²) (loose pin).
    FrictionCircle,
    /// r_f = R·μ.
    Linear,
}

/// Where a parameter's value came from, for `tribo check`.
#[derive(Debug, Clone, PartialEq)]
pub enum ValueSource {
    /// Written in the tag.
    Tag,
    /// Derived from collision geometry, with a description of which shape.
    Geometry(String),
    /// The contract's default.
    Default,
}

/// A value with its origin.
#[derive(Debug, Clone, PartialEq)]
pub struct Sourced<T> {
    /// The value, in SI units.
    pub value: T,
    /// Where the value came from.
    pub source: ValueSource,
}

/// The parsed `<tribo:friction>` of one joint (contract §1.1), with the values derived from
/// geometry resolved. Lengths in m, torques in N·m, forces in N, velocities in rad/s or m/s. The
/// scene turns it into a [`crate::friction::LoadLaw`] for the samples.
#[derive(Debug, Clone)]
pub struct FrictionSpec {
    /// Coulomb coefficient μ ≥ 0.
    pub mu: f64,
    /// Journal radius R (revolute/continuous); resolved at import, from the tag or from geometry.
    pub pin_radius: Option<Sourced<f64>>,
    /// How the radial load of a revolute joint becomes a torque (`model` attribute).
    pub law: FrictionLaw,
    /// Whether `model` was written in the tag (else the contract's default, `friction_circle`).
    pub law_tagged: bool,
    /// Arm for the axial load (spatial revolute); 0 = none.
    pub thrust_radius: f64,
    /// Bearing span b: bending moment M adds a radial load 2|M|/b (spatial revolute).
    pub bending_arm: Option<f64>,
    /// Length of the sliding contact along a prismatic axis.
    pub reaction_arm: Option<Sourced<f64>>,
    /// Load-independent friction magnitude added (N·m or N).
    pub preload: f64,
    /// v_s > 0: smooth sign ramp over |v| < v_s; 0: exact sign with sign(0) = 0.
    pub stiction_velocity: f64,
    /// Radius of a spherical joint's ball (`ball_radius`), if given.
    pub ball_radius: Option<f64>,
    /// Position of the `<tribo:friction>` element.
    pub pos: Pos,
}

impl FrictionSpec {
    /// The friction-circle (or linear) arm r_f of a revolute joint; 0 without a pin radius.
    pub fn circle_arm(&self) -> f64 {
        let r = self.pin_radius.as_ref().map_or(0.0, |s| s.value);
        match self.law {
            FrictionLaw::FrictionCircle => r * self.mu / (1.0 + self.mu * self.mu).sqrt(),
            FrictionLaw::Linear => r * self.mu,
        }
    }
}
