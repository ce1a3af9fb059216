//! The equations of one sample (paper eq. 10): the right-hand side b = Qᵉ + Q* − M v̇ with the
//! load-independent friction, and one friction term per joint whose friction depends on the loads.
//!
//! The buffers live in the workspace from one sample to the next and are written over: their sizes
//! are those of the scene (one entry per joint, nv rows), and a joint's friction geometry has the
//! same pattern at every sample, so that a sample only writes values (no clearing, resizing or
//! copying of storage, which was a good part of the per-sample cost on small mechanisms).

use super::ZERO_SPEED;
use crate::constraints::{FrictionGeometry, Model, SparseVec};
use crate::friction;
use crate::kinematics::Kinematics;
use crate::model::JointKind;
use crate::scene::{AppliedLoad, Scene};
use crate::solve::FrictionTerm;
use nalgebra::DVector;

/// The equations of the current sample, as [`Equations::applied_forces`] and
/// [`Equations::friction`] build them.
#[derive(Debug, Default)]
pub(super) struct Equations {
    /// Qᵉ + Q* − M v̇, then with the load-independent friction (damping, and the constant friction
    /// of joints without a load-dependent law).
    pub b: DVector<f64>,
    /// One term per joint with load-dependent friction and a non-zero relative velocity.
    pub terms: Vec<FrictionTerm>,
    /// Joints with load-dependent friction at rest (sign(0) = 0): their terms with the unsigned
    /// direction, for the range of friction the sample admits.
    pub resting: Vec<FrictionTerm>,
    /// The friction sign of every joint (0 without friction or at rest).
    pub signs: Vec<f64>,
    /// Whether [`Self::friction`] put load-independent friction into b (damping, a constant
    /// friction): without, b is the applied forces' and its frictionless solution is theirs.
    pub friction_in_b: bool,
    /// Every joint's position and rate (None: no coordinate), for this sample.
    coordinates: Vec<Option<(f64, f64)>>,
    /// Scratch for the friction geometry of a joint that has neither a term nor a resting one.
    unit: FrictionGeometry,
    /// Terms not used by this sample, kept with their storage for the next.
    spare_terms: Vec<FrictionTerm>,
    /// Per joint: when the model says its geometry is the same at every configuration, bit for
    /// bit ([`Model::friction_geometry_is_fixed`]), its unsigned direction (empty until the
    /// joint's first term computes it), else None; empty until the first sample. The geometry
    /// itself is computed into the term that takes the joint, and kept there: a copy of each,
    /// kept besides and cloned into the terms, was 25 allocations of the first sample on the
    /// targets' slider-crank (the directions are 4).
    fixed: Vec<Option<SparseVec>>,
    /// Per term: whether its geometry is its joint's fixed one (load rows and pattern), so that
    /// only the signed direction's values need writing.
    holds_fixed: Vec<bool>,
}

impl Equations {
    /// b ← Qᵉ + Q* − M v̇ at sample `k` of `scene`, at the kinematic state `kin`: gravity, the
    /// inertia terms and the scenario's loads, no friction.
    pub fn applied_forces(&mut self, scene: &Scene, kin: &Kinematics, k: usize) {
        let model = scene.model.as_ref();
        let (q, v, vdot) = (kin.q.as_slice(), kin.v.as_slice(), kin.vdot.as_slice());
        if self.b.len() != model.nv() {
            self.b = DVector::zeros(model.nv());
        }
        // Writes every row (no clearing first).
        let b = self.b.as_mut_slice();
        model.inertia_and_gravity(q, v, vdot, &scene.gravity, b);
        for load in &scene.loads {
            match load {
                AppliedLoad::Force { at, kind } => {
                    let f = kind.at_sample(k);
                    model.add_point_force_at(at.link, &at.point, &f, q, &kin.eval, b);
                }
                AppliedLoad::Spring {
                    a,
                    b: pb,
                    stiffness,
                    rest_length,
                    damping,
                } => {
                    let (pa, va) = model.point_motion(a.link, &a.point, q, v);
                    let (pbp, vb) = model.point_motion(pb.link, &pb.point, q, v);
                    let d = pbp - pa;
                    let l = d.norm();
                    if l > 0.0 {
                        let e = d / l;
                        let tension = stiffness * (l - rest_length) + damping * e.dot(&(vb - va));
                        model.add_point_force(a.link, &a.point, &(e * tension), q, b);
                        model.add_point_force(pb.link, &pb.point, &(-e * tension), q, b);
                    }
                }
            }
        }
    }

    /// The friction of every joint, in one pass over the joints: its relative velocity (into
    /// `rel`, one entry per joint), its sign, its geometry, the load-independent part into b and
    /// the term of a load-dependent law (written over the last sample's terms). A joint with
    /// friction at rest is flagged into `flags`.
    pub fn friction(
        &mut self,
        scene: &Scene,
        kin: &Kinematics,
        flags: &mut Vec<String>,
        rel: &mut Vec<f64>,
    ) {
        let model = scene.model.as_ref();
        let (q, v) = (kin.q.as_slice(), kin.v.as_slice());
        let nj = scene.mechanism.joints.len();
        for x in [&mut *rel, &mut self.signs] {
            if x.len() != nj {
                x.clear();
                x.resize(nj, 0.0);
            }
        }
        let mut scales = RestScales::new(model, q, v);
        self.coordinates.resize(nj, None);
        model.joint_coordinates_at(q, v, &kin.eval, &mut self.coordinates);
        if self.fixed.len() != nj {
            self.fixed = scene
                .friction
                .iter()
                .enumerate()
                .map(|(j, f)| {
                    f.law
                        .filter(|law| model.friction_geometry_is_fixed(j, law))
                        .map(|_| SparseVec::new())
                })
                .collect();
        }
        let Self {
            b,
            terms,
            resting,
            signs,
            unit,
            spare_terms,
            fixed,
            holds_fixed,
            coordinates,
            friction_in_b,
        } = self;
        // Over the slice: nalgebra's indexing costs several times as much.
        let b = b.as_mut_slice();
        *friction_in_b = false;
        // (The last sample's resting terms join the spares, with their storage.)
        spare_terms.append(resting);
        // (A failed sample loses its terms: then none holds a fixed geometry.)
        holds_fixed.truncate(terms.len());
        holds_fixed.resize(terms.len(), false);
        // With redundant constraints the load rows are reduced at every sample.
        let fixed: &mut [Option<SparseVec>] = if kin.reduction.is_none() {
            fixed
        } else {
            &mut []
        };
        // Terms are written over the last sample's (keeping their storage), `used` of them.
        let mut used = 0;
        for (j, f) in scene.friction.iter().enumerate() {
            (rel[j], signs[j]) = (0.0, 0.0);
            let Some((_, rate)) = coordinates[j] else {
                continue;
            };
            rel[j] = rate;
            if !f.is_active() {
                continue;
            }
            let prismatic = scene.mechanism.joints[j].kind == JointKind::Prismatic;
            let zero = if f.stiction_velocity > 0.0 {
                0.0 // (not used by the ramp)
            } else {
                scales.zero(model, q, v, rate, prismatic)
            };
            let (s, at_rest) = friction::direction(rate, f.stiction_velocity, zero);
            signs[j] = s;
            if at_rest && (f.law.is_some() || f.constant > 0.0) {
                flags.push(format!(
                    "zero_relative_velocity:{}",
                    scene.mechanism.joints[j].name
                ));
            }
            let law = f.law.unwrap_or(friction::LoadLaw::Journal { arm: 0.0 });
            // Load-independent parts go to the right-hand side: damping, and the constant friction
            // of joints without a load-dependent law.
            let constant = -f.damping * rate + if f.law.is_some() { 0.0 } else { s * f.constant };
            *friction_in_b |= constant != 0.0;
            let term = f.law.is_some() && s != 0.0;
            if let (true, Some(Some(dir))) = (term, fixed.get_mut(j)) {
                // The geometry the term kept from an earlier sample: only the direction's signs
                // are new. (A term taking the joint computes it, the same at any configuration.)
                term_slot(terms, spare_terms, holds_fixed, used, (j, law, f.constant));
                let t = &mut terms[used];
                if !(holds_fixed[used] && t.joint == j) {
                    (t.joint, t.law, t.constant) = (j, law, f.constant);
                    model.friction_geometry_at(j, &law, q, v, &kin.eval, &mut t.geometry);
                    if dir.is_empty() {
                        dir.clone_from(&t.geometry.dir);
                    }
                    holds_fixed[used] = true;
                }
                used += 1;
                for (e, &(i, d)) in t.geometry.dir.iter_mut().zip(&*dir) {
                    b[i] += constant * d;
                    e.1 = d * s;
                }
                continue;
            }
            // A moving joint's geometry goes straight into its term, a resting one's into its
            // resting term (over a spare term's storage: computed into `unit` and cloned, it also
            // took `unit`'s four allocations), the others' into `unit`.
            let geometry = if term {
                term_slot(terms, spare_terms, holds_fixed, used, (j, law, f.constant));
                holds_fixed[used] = false;
                let t = &mut terms[used];
                used += 1;
                (t.joint, t.law, t.constant) = (j, law, f.constant);
                &mut t.geometry
            } else if at_rest && f.law.is_some() {
                let mut rest = spare_terms.pop().unwrap_or_else(|| FrictionTerm {
                    joint: j,
                    geometry: FrictionGeometry::default(),
                    law,
                    constant: f.constant,
                });
                (rest.joint, rest.law, rest.constant) = (j, law, f.constant);
                resting.push(rest);
                &mut resting.last_mut().expect("just pushed").geometry
            } else {
                &mut *unit
            };
            model.friction_geometry_at(j, &law, q, v, &kin.eval, geometry);
            if let Some(red) = &kin.reduction {
                for row in &mut geometry.load {
                    *row = red.reduce_row(row);
                }
            }
            for &(i, d) in &geometry.dir {
                b[i] += constant * d;
            }
            if term {
                for e in &mut geometry.dir {
                    e.1 *= s;
                }
            }
        }
        // (Asked first: a drain of nothing still costs its setup and its drop.)
        if terms.len() > used {
            spare_terms.extend(terms.drain(used..));
        }
        holds_fixed.truncate(used);
    }
}

/// The speeds against which a relative velocity counts as zero: the largest link angular speed
/// (rotational joints), and the largest point speed, centre of mass speed plus angular speed times
/// the length scale (prismatic joints); [`ZERO_SPEED`] times those.
///
/// A rate well above the threshold of the model's cheap upper bounds ([`Model::speed_bounds`]) is
/// above the exact threshold too: it gets 0 for a threshold (the same verdict, not at rest), and
/// the exact scales ([`Model::speed_scales`], a `hypot` a body in the plane) are only taken, once
/// a sample, for a rate near them (a reversal).
struct RestScales {
    /// From the bounds, twice (a margin for `hypot`'s rounding).
    bound: (f64, f64),
    /// The exact ones, once asked.
    exact: Option<(f64, f64)>,
}

impl RestScales {
    fn new(model: &dyn Model, q: &[f64], v: &[f64]) -> Self {
        let (omega, speed) = model.speed_bounds(q, v);
        let bound = (2.0 * omega, 2.0 * (speed + omega * model.length_scale()));
        Self { bound, exact: None }
    }

    /// The zero-speed threshold for `rate`: the exact one, or 0 when `rate` is above it anyway.
    fn zero(&mut self, model: &dyn Model, q: &[f64], v: &[f64], rate: f64, prismatic: bool) -> f64 {
        let pick = |(omega, speed): (f64, f64)| if prismatic { speed } else { omega };
        if rate.abs() > ZERO_SPEED * pick(self.bound) {
            return 0.0;
        }
        let exact = *self.exact.get_or_insert_with(|| {
            let (omega, speed) = model.speed_scales(q, v);
            (omega, speed + omega * model.length_scale())
        });
        ZERO_SPEED * pick(exact)
    }
}

/// Makes room for the sample's term number `used` (one past the last one kept, at most): a spare
/// term from an earlier sample, with its storage, or a new one of `(joint, law, constant)`; its
/// `holds_fixed` entry starts false.
fn term_slot(
    terms: &mut Vec<FrictionTerm>,
    spare_terms: &mut Vec<FrictionTerm>,
    holds_fixed: &mut Vec<bool>,
    used: usize,
    (joint, law, constant): (usize, friction::LoadLaw, f64),
) {
    if used == terms.len() {
        terms.push(spare_terms.pop().unwrap_or_else(|| FrictionTerm {
            joint,
            geometry: FrictionGeometry::default(),
            law,
            constant,
        }));
        holds_fixed.push(false);
    }
}
