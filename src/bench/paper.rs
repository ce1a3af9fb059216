//! The paper's Tables 2 and 3 on the shipped slider-crank: total friction iterations and solve time
//! of each method for μ = 0.05 … 0.30 in the translational joint only, the revolute joints only, and
//! both, at the paper's criterion |Xᵢ − Xᵢ₋₁| < 1e-5 and at a relative 1e-10.

use super::timing::time_analysis;
use crate::analysis::Options;
use crate::error::Result;
use crate::model::{JointKind, Mechanism};
use crate::scenario::Scenario;
use crate::scene::{ModelChoice, Scene};
use crate::solve::{Criterion, Method};
use serde::Serialize;

/// Which joints get the friction coefficient (the rest get μ = 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FrictionCase {
    /// μ in the prismatic joint (the piston), the revolute joints frictionless.
    TranslationalOnly,
    /// μ in the revolute joints, the prismatic one frictionless.
    RevoluteOnly,
    /// μ in every joint.
    Both,
}

impl FrictionCase {
    /// The three cases in the order of the paper's tables.
    pub const ALL: [FrictionCase; 3] = [
        FrictionCase::TranslationalOnly,
        FrictionCase::RevoluteOnly,
        FrictionCase::Both,
    ];

    /// The case as the paper's tables name it.
    pub fn label(self) -> &'static str {
        match self {
            FrictionCase::TranslationalOnly => "translational joint only",
            FrictionCase::RevoluteOnly => "revolute joints only",
            FrictionCase::Both => "translational and revolute",
        }
    }

    fn applies(self, kind: JointKind) -> bool {
        match self {
            FrictionCase::TranslationalOnly => kind == JointKind::Prismatic,
            FrictionCase::RevoluteOnly => kind.is_rotational(),
            FrictionCase::Both => true,
        }
    }
}

/// The paper's Table 2 (total iterations, conventional and new method) and Table 3 (CYBER 835 CPU
/// seconds), indexed by case and μ = 0.05·(k+1). Table 3 gives no 0.30 row for the first two cases.
pub fn paper_values(case: FrictionCase, k: usize) -> (u32, u32, Option<(f64, f64)>) {
    const IT: [[(u32, u32); 6]; 3] = [
        [
            (402, 75),
            (465, 75),
            (513, 75),
            (554, 75),
            (594, 75),
            (629, 75),
        ],
        [
            (320, 179),
            (346, 186),
            (381, 194),
            (390, 196),
            (406, 203),
            (421, 226),
        ],
        [
            (468, 180),
            (542, 188),
            (612, 195),
            (664, 200),
            (722, 206),
            (775, 223),
        ],
    ];
    const T: [[Option<(f64, f64)>; 6]; 3] = [
        [
            Some((9.529, 4.107)),
            Some((10.612, 4.103)),
            Some((11.410, 4.102)),
            Some((12.124, 4.114)),
            Some((12.803, 4.107)),
            None,
        ],
        [
            Some((8.139, 5.887)),
            Some((8.574, 5.998)),
            Some((9.138, 6.175)),
            Some((9.273, 6.198)),
            Some((9.574, 6.295)),
            None,
        ],
        [
            Some((10.607, 5.879)),
            Some((11.808, 6.010)),
            Some((12.963, 6.124)),
            Some((13.824, 6.209)),
            Some((14.720, 6.335)),
            Some((15.632, 6.616)),
        ],
    ];
    let c = case as usize;
    (IT[c][k].0, IT[c][k].1, T[c][k])
}

/// The mechanism with μ on the joints of `case` and 0 elsewhere (pin radii and laws as shipped).
pub fn with_friction(mech: &Mechanism, case: FrictionCase, mu: f64) -> Mechanism {
    let mut m = mech.clone();
    for j in &mut m.joints {
        let applies = case.applies(j.kind);
        if let Some(f) = &mut j.friction {
            f.mu = if applies { mu } else { 0.0 };
        }
    }
    m
}

/// One row of the reproduced tables.
#[derive(Debug, Clone, Serialize)]
pub struct PaperRow {
    /// Which joints have friction.
    pub case: FrictionCase,
    /// The friction coefficient of those joints.
    pub mu: f64,
    /// `--method` name.
    pub method: String,
    /// "abs_step_1e-5" (the paper's) or "relative_1e-10".
    pub criterion: String,
    /// Samples of the trajectory.
    pub samples: usize,
    /// Friction iterations over the whole trajectory.
    pub total_iterations: usize,
    /// Measured here: median time of one whole trajectory, s.
    pub solve_seconds: f64,
    /// Median time per sample, s.
    pub seconds_per_sample: f64,
    /// The paper's iterations for this case and μ: (conventional, new).
    pub paper_iterations: (u32, u32),
    /// The paper's CYBER 835 seconds: (conventional, new), where Table 3 has the row.
    pub paper_seconds: Option<(f64, f64)>,
}

impl PaperRow {
    /// The case as the paper's tables name it.
    pub fn case_label(&self) -> &'static str {
        self.case.label()
    }
}

/// The criteria compared: the paper's and the default relative one.
pub const CRITERIA: [(&str, Criterion); 2] = [
    ("abs_step_1e-5", Criterion::AbsoluteStep(1e-5)),
    ("relative_1e-10", Criterion::Relative(1e-10)),
];

/// Runs every case, μ, method and criterion; `min_seconds` of repetitions per timing.
pub fn tables(mech: &Mechanism, scenario: &Scenario, min_seconds: f64) -> Result<Vec<PaperRow>> {
    let mut rows = Vec::new();
    for case in FrictionCase::ALL {
        for k in 0..6 {
            let mu = 0.05 * (k + 1) as f64;
            let scene = Scene::new(with_friction(mech, case, mu), scenario, ModelChoice::Auto)?;
            let (ci, ni, secs) = paper_values(case, k);
            for (cname, criterion) in CRITERIA {
                for method in [Method::FixedPoint, Method::Paper, Method::Newton] {
                    let t = time_analysis(
                        &scene,
                        &Options {
                            method,
                            criterion,
                            link_states: false,
                        },
                        min_seconds,
                    )?;
                    rows.push(PaperRow {
                        case,
                        mu,
                        method: method.name().into(),
                        criterion: cname.into(),
                        samples: t.samples,
                        total_iterations: t.total_iterations,
                        solve_seconds: t.seconds_per_sample * t.samples as f64,
                        seconds_per_sample: t.seconds_per_sample,
                        paper_iterations: (ci, ni),
                        paper_seconds: secs,
                    });
                }
            }
        }
    }
    Ok(rows)
}
