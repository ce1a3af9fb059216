//! Problems shared by the solver's unit tests.

use super::{FrictionTerm, Problem};
use crate::constraints::{FrictionGeometry, Jacobian};
use crate::friction::LoadLaw;
use nalgebra::DVector;

/// The parts a [`Problem`] borrows.
pub struct Fixture {
    pub jac: Jacobian,
    pub terms: Vec<FrictionTerm>,
    pub b: DVector<f64>,
    pub moment_rows: Vec<bool>,
}

impl Fixture {
    /// The problem (force rows only, not reduced).
    pub fn problem(&self) -> Problem<'_> {
        Problem {
            jac: &self.jac,
            b: self.b.clone(),
            terms: self.terms.clone(),
            moment_rows: &self.moment_rows,
            unreduced: None,
        }
    }
}

/// A 4 × 4 φ_q with two journals (arm `arm`, preload 0.1) whose friction feeds each other's loads,
/// and a right-hand side b.
pub fn two_journals(arm: f64) -> Fixture {
    let dense = [
        [2.0, 0.3, 0.0, 1.0],
        [0.1, 1.5, 0.2, 0.0],
        [0.0, 0.4, 3.0, 0.5],
        [1.0, 0.0, 0.2, 2.5],
    ];
    let mut jac = Jacobian::new(4);
    for row in dense {
        for (c, v) in row.iter().enumerate() {
            jac.push(c, *v);
        }
        jac.end_row();
    }
    let term = |joint, dir: Vec<(usize, f64)>, load: Vec<Vec<(usize, f64)>>| FrictionTerm {
        joint,
        geometry: FrictionGeometry { dir, load },
        law: LoadLaw::Journal { arm },
        constant: 0.1,
    };
    let terms = vec![
        term(
            0,
            vec![(2, 1.0), (0, -0.5)],
            vec![vec![(0, 1.0)], vec![(1, 1.0), (3, 0.5)]],
        ),
        term(1, vec![(3, 1.0)], vec![vec![(2, 1.0)], vec![(0, -0.3)]]),
    ];
    Fixture {
        jac,
        terms,
        b: DVector::from_vec(vec![1.0, 2.0, -1.0, 0.5]),
        moment_rows: vec![false; 4],
    }
}
