//! Friction laws (contract §1.1, paper eqs. 11–12) and their derivatives.
//!
//! A joint's friction magnitude is h(y) + c: h is the load-dependent part, a function of the joint's
//! load vector y (linear in the multipliers λ), c the load-independent part (preload, URDF
//! `<dynamics friction>`). The direction comes from the relative velocity through [`direction`].

/// The load-dependent part of a friction magnitude, as a function of the joint's load vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LoadLaw {
    /// A journal bearing in the plane: y = (Fx, Fy), h = r_f·‖y‖ with r_f the friction-circle (or
    /// linear) arm (eq. 11).
    Journal { arm: f64 },
    /// A sliding guide in the plane: y = (N, M), the normal force and the moment at the joint;
    /// h = μ·|N| (eq. 12), or with a contact length a, h = μ·max(|N|, 2|M|/a) (two-end contact).
    Guide { mu: f64, reaction_arm: Option<f64> },
}

impl LoadLaw {
    /// Length of the load vector y.
    pub fn load_dim(&self) -> usize {
        2
    }

    /// h(y).
    pub fn value(&self, y: &[f64]) -> f64 {
        match *self {
            LoadLaw::Journal { arm } => arm * y[0].hypot(y[1]),
            LoadLaw::Guide { mu, reaction_arm } => match reaction_arm {
                Some(a) => mu * y[0].abs().max(2.0 * y[1].abs() / a),
                None => mu * y[0].abs(),
            },
        }
    }

    /// ∂h/∂y into `g`. At a kink (zero load, or |N| = 2|M|/a) a subgradient is returned: zero at
    /// zero load, the |N| branch at the tie.
    pub fn gradient(&self, y: &[f64], g: &mut [f64]) {
        g[..2].fill(0.0);
        match *self {
            LoadLaw::Journal { arm } => {
                let r = y[0].hypot(y[1]);
                if r > 0.0 {
                    g[0] = arm * y[0] / r;
                    g[1] = arm * y[1] / r;
                }
            }
            LoadLaw::Guide { mu, reaction_arm } => {
                let moment_branch = reaction_arm.is_some_and(|a| 2.0 * y[1].abs() / a > y[0].abs());
                match reaction_arm {
                    Some(a) if moment_branch => g[1] = mu * 2.0 / a * sign0(y[1]),
                    _ => g[0] = mu * sign0(y[0]),
                }
            }
        }
    }
}

/// sign with sign(0) = 0.
pub fn sign0(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The factor s in friction = s·(h + c) opposing the relative velocity v: −sign(v), or with a
/// stiction velocity v_s > 0 the C¹ cubic ramp −(v/v_s)(3 − (v/v_s)²)/2 over |v| < v_s.
/// `zero` is the speed below which v counts as exactly zero (a scale-free threshold chosen by the
/// caller); the flag says that sign(0) = 0 was used.
pub fn direction(v: f64, stiction_velocity: f64, zero: f64) -> (f64, bool) {
    if stiction_velocity > 0.0 {
        let x = v / stiction_velocity;
        if x.abs() < 1.0 {
            return (-0.5 * x * (3.0 - x * x), false);
        }
        return (-sign0(v), false);
    }
    if v.abs() <= zero {
        (0.0, true)
    } else {
        (-sign0(v), false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn journal_gradient_matches_finite_differences() {
        let law = LoadLaw::Journal { arm: 0.0075 };
        let y = [120.0, -35.0];
        let mut g = [0.0; 2];
        law.gradient(&y, &mut g);
        for k in 0..2 {
            let mut yp = y;
            yp[k] += 1e-5;
            let mut ym = y;
            ym[k] -= 1e-5;
            let fd = (law.value(&yp) - law.value(&ym)) / 2e-5;
            assert!((fd - g[k]).abs() < 1e-9, "{k}: {fd} vs {}", g[k]);
        }
    }

    #[test]
    fn two_end_contact_takes_the_larger_load() {
        let law = LoadLaw::Guide {
            mu: 0.3,
            reaction_arm: Some(0.1),
        };
        assert!((law.value(&[100.0, 1.0]) - 30.0).abs() < 1e-12);
        assert!((law.value(&[100.0, -10.0]) - 0.3 * 200.0).abs() < 1e-12);
        let mut g = [0.0; 2];
        law.gradient(&[100.0, -10.0], &mut g);
        assert_eq!(g[0], 0.0);
        assert!((g[1] + 0.3 * 20.0).abs() < 1e-12);
    }

    #[test]
    fn ramp_is_continuous_at_the_stiction_velocity() {
        let (s_in, _) = direction(0.999_999, 1.0, 0.0);
        let (s_out, _) = direction(1.000_001, 1.0, 0.0);
        assert!((s_in - s_out).abs() < 1e-6);
        assert_eq!(direction(0.0, 0.0, 1e-12), (0.0, true));
        assert_eq!(direction(-2.0, 0.0, 1e-12), (1.0, false));
    }
}
