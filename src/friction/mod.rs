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
    Journal {
        /// r_f, m.
        arm: f64,
    },
    /// A sliding guide in the plane: y = (N, M), the normal force and the moment at the joint;
    /// h = μ·|N| (eq. 12), or with a contact length a, h = μ·max(|N|, 2|M|/a) (two-end contact).
    Guide {
        /// μ.
        mu: f64,
        /// The contact length a along the axis, if any.
        reaction_arm: Option<f64>,
    },
    /// A journal bearing in space (spatial revolute joint): y = (F_r1, F_r2, F_a, M_b1, M_b2), the
    /// radial force (two components ⊥ the axis), the axial force and the bending moment (two
    /// components ⊥ the axis) at the joint point;
    /// h = arm·(‖F_r‖ + 2‖M_b‖/b) + thrust_arm·|F_a| (contract §1.1: a bending moment loads the
    /// bearing's two ends, adding the radial load 2‖M_b‖/b; without `bending_arm` it adds nothing).
    Bearing {
        /// Friction-circle (or linear) arm r_f of the radial load.
        arm: f64,
        /// μ·R_t: the arm of the axial load (`thrust_radius`).
        thrust_arm: f64,
        /// Bearing span b (`bending_arm`).
        bending_arm: Option<f64>,
    },
    /// A sliding guide in space (spatial prismatic joint): y = (N1, N2, M1, M2), the normal force and
    /// the moment at the joint point, both as components on a basis (u1, u2) ⊥ the axis ê with
    /// u2 = ê × u1. Without a contact length h = μ·‖N‖. With a contact length a, two contact ends
    /// at ±a/2 along the axis carry N/2 ± K with K = (M × ê)/a, and h = μ·(‖N/2 + K‖ + ‖N/2 − K‖):
    /// the sum of the end loads, which is μ·max(‖N‖, 2‖M‖/a) whenever N ∥ M × ê (every planar load,
    /// so it reduces to [`LoadLaw::Guide`]) and at most μ·(‖N‖ + 2‖M‖/a) otherwise. The torsional
    /// moment about the axis adds no friction (it depends on a cross-section the tags do not give).
    Slider {
        /// μ.
        mu: f64,
        /// The contact length a along the axis, if any.
        reaction_arm: Option<f64>,
    },
    /// A ball joint: y = (Fx, Fy, Fz), the reaction force; h = arm·‖F‖ with arm = μ·R_ball, the
    /// torque opposing the relative angular velocity.
    Ball {
        /// μ·R_ball, m.
        arm: f64,
    },
}

impl LoadLaw {
    /// Length of the load vector y.
    pub fn load_dim(&self) -> usize {
        match self {
            LoadLaw::Journal { .. } | LoadLaw::Guide { .. } => 2,
            LoadLaw::Bearing { .. } => 5,
            LoadLaw::Slider { .. } => 4,
            LoadLaw::Ball { .. } => 3,
        }
    }

    /// A bound of |∇h(y)|·c over every load y, for a non-negative `c` (row r's entry `c(r)`, read
    /// only as the law needs): the planar laws' (None for the others, which have no such bound
    /// here). A journal, ∇h = r_f ŷ with ‖ŷ‖ ≤ 1: r_f‖(c₀, c₁)‖; a guide, ∇h = (μ sign N, 0) or,
    /// with a contact length a, (0, 2μ/a sign M): max(μc₀, 2μ/a·c₁) (μc₀ without a contact
    /// length). For `solve::uniqueness`'s test that holds for every direction of the loads.
    pub fn gradient_bound(&self, c: impl Fn(usize) -> f64) -> Option<f64> {
        Some(match *self {
            // (The plain root: an overflow to ∞ only fails a comparison with the bound, an
            // underflow of terms far below the others only makes a true bound smaller.)
            LoadLaw::Journal { arm } => {
                let (c0, c1) = (c(0), c(1));
                arm * (c0 * c0 + c1 * c1).sqrt()
            }
            LoadLaw::Guide {
                mu,
                reaction_arm: None,
            } => mu * c(0),
            LoadLaw::Guide {
                mu,
                reaction_arm: Some(a),
            } => (mu * c(0)).max(mu * 2.0 / a * c(1)),
            _ => return None,
        })
    }

    /// h(y). The planar laws inline (the callers run this for every term of every residual, and
    /// inlined the bounds checks on `y` fold into theirs), the spatial ones in `value_spatial`.
    /// Always: as a hint LLVM dropped it from the residual's law loop after unrelated changes
    /// (callgrind, targets: 0.2k instructions a sample for the calls).
    #[inline(always)]
    pub fn value(&self, y: &[f64]) -> f64 {
        match *self {
            LoadLaw::Journal { arm } => arm * norm2(y[0], y[1]),
            LoadLaw::Guide { mu, reaction_arm } => match reaction_arm {
                Some(a) => mu * y[0].abs().max(2.0 * y[1].abs() / a),
                None => mu * y[0].abs(),
            },
            _ => self.value_spatial(y),
        }
    }

    /// [`Self::value`] of the spatial laws (out of line).
    #[inline(never)]
    fn value_spatial(&self, y: &[f64]) -> f64 {
        match *self {
            // Not reached from there.
            LoadLaw::Journal { .. } | LoadLaw::Guide { .. } => self.value(y),
            LoadLaw::Bearing {
                arm,
                thrust_arm,
                bending_arm,
            } => {
                let bend = bending_arm.map_or(0.0, |b| 2.0 * norm2(y[3], y[4]) / b);
                arm * (norm2(y[0], y[1]) + bend) + thrust_arm * y[2].abs()
            }
            LoadLaw::Slider { mu, reaction_arm } => match reaction_arm {
                Some(a) => {
                    let (k1, k2) = (y[3] / a, -y[2] / a);
                    let (n1, n2) = (0.5 * y[0], 0.5 * y[1]);
                    mu * (norm2(n1 + k1, n2 + k2) + norm2(n1 - k1, n2 - k2))
                }
                None => mu * norm2(y[0], y[1]),
            },
            LoadLaw::Ball { arm } => arm * norm3(y[0], y[1], y[2]),
        }
    }

    /// ∂h/∂y into `g`. At a kink (zero load, or |N| = 2|M|/a) a subgradient is returned: zero at
    /// zero load, the |N| branch at the tie. Each law writes its `load_dim` entries itself (no
    /// zero fill first: this runs a dozen times a sample). The journal's inline (as in
    /// [`Self::value`]; inlining the guide's too measured slower), the others in
    /// `gradient_spatial`.
    #[inline]
    pub fn gradient(&self, y: &[f64], g: &mut [f64]) {
        match *self {
            LoadLaw::Journal { arm } => [g[0], g[1]] = scaled_unit2(arm, y[0], y[1]),
            _ => self.gradient_spatial(y, g),
        }
    }

    /// [`Self::gradient`] of the laws other than the journal (out of line).
    #[inline(never)]
    fn gradient_spatial(&self, y: &[f64], g: &mut [f64]) {
        match *self {
            // Not reached from there.
            LoadLaw::Journal { .. } => self.gradient(y, g),
            LoadLaw::Guide { mu, reaction_arm } => {
                let moment_branch = reaction_arm.is_some_and(|a| 2.0 * y[1].abs() / a > y[0].abs());
                match reaction_arm {
                    Some(a) if moment_branch => {
                        g[0] = 0.0;
                        g[1] = mu * 2.0 / a * sign0(y[1]);
                    }
                    _ => {
                        g[0] = mu * sign0(y[0]);
                        g[1] = 0.0;
                    }
                }
            }
            LoadLaw::Bearing {
                arm,
                thrust_arm,
                bending_arm,
            } => {
                [g[0], g[1]] = scaled_unit2(arm, y[0], y[1]);
                g[2] = thrust_arm * sign0(y[2]);
                [g[3], g[4]] = match bending_arm {
                    Some(b) => {
                        let m = norm2(y[3], y[4]);
                        if m > 0.0 {
                            [arm * 2.0 / b * y[3] / m, arm * 2.0 / b * y[4] / m]
                        } else {
                            [0.0, 0.0]
                        }
                    }
                    None => [0.0, 0.0],
                };
            }
            LoadLaw::Slider { mu, reaction_arm } => match reaction_arm {
                Some(a) => {
                    let (k1, k2) = (y[3] / a, -y[2] / a);
                    let (n1, n2) = (0.5 * y[0], 0.5 * y[1]);
                    let ea = unit2(n1 + k1, n2 + k2);
                    let eb = unit2(n1 - k1, n2 - k2);
                    // ∂/∂N = (e_A + e_B)/2; ∂/∂K = e_A − e_B; K = (M2, −M1)/a.
                    g[0] = mu * 0.5 * (ea[0] + eb[0]);
                    g[1] = mu * 0.5 * (ea[1] + eb[1]);
                    g[2] = -mu * (ea[1] - eb[1]) / a;
                    g[3] = mu * (ea[0] - eb[0]) / a;
                }
                None => {
                    let e = unit2(y[0], y[1]);
                    g[0] = mu * e[0];
                    g[1] = mu * e[1];
                    g[2] = 0.0;
                    g[3] = 0.0;
                }
            },
            LoadLaw::Ball { arm } => {
                let n = norm3(y[0], y[1], y[2]);
                if n > 0.0 {
                    for k in 0..3 {
                        g[k] = arm * y[k] / n;
                    }
                } else {
                    g[..3].fill(0.0);
                }
            }
        }
    }
}

/// (s·a/‖(a, b)‖, s·b/‖(a, b)‖), or zero for the zero vector: the gradient of s‖(a, b)‖ (the
/// subgradient 0 at the kink), evaluated as s·a/r (so the bits of the former inline form).
#[inline]
fn scaled_unit2(s: f64, a: f64, b: f64) -> [f64; 2] {
    let r = norm2(a, b);
    if r > 0.0 {
        [s * a / r, s * b / r]
    } else {
        [0.0, 0.0]
    }
}

/// ‖(a, b)‖: √(a² + b²) where the sum of squares is a normal finite number (every load a
/// mechanism meets), else `hypot`, which guards against overflow and underflow. The two agree to
/// about 1e-16 relative (sqrt is correctly rounded, the sum adds at most an ulp); `hypot` costs
/// about eight times as much, and the laws are evaluated a dozen times a sample.
#[inline]
pub fn norm2(a: f64, b: f64) -> f64 {
    let s = a * a + b * b;
    if s > f64::MIN_POSITIVE && s < f64::MAX {
        s.sqrt()
    } else {
        a.hypot(b)
    }
}

/// Euclidean norm of a 3-vector given by components (as [`norm2`]).
fn norm3(a: f64, b: f64, c: f64) -> f64 {
    let s = a * a + b * b + c * c;
    if s > f64::MIN_POSITIVE && s < f64::MAX {
        s.sqrt()
    } else {
        a.hypot(b).hypot(c)
    }
}

/// The unit vector of (a, b), or zero for the zero vector (the subgradient at a kink).
fn unit2(a: f64, b: f64) -> [f64; 2] {
    let n = norm2(a, b);
    if n > 0.0 {
        [a / n, b / n]
    } else {
        [0.0, 0.0]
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

    /// Central differences of `law` at `y` against its analytic gradient.
    fn check_gradient(law: LoadLaw, y: &[f64]) {
        let n = law.load_dim();
        let mut g = [0.0; 6];
        law.gradient(y, &mut g);
        for k in 0..n {
            let h = 1e-6 * (1.0 + y[k].abs());
            let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
            yp[k] += h;
            ym[k] -= h;
            let fd = (law.value(&yp) - law.value(&ym)) / (2.0 * h);
            let scale = law.value(y).abs().max(1.0);
            assert!(
                (fd - g[k]).abs() < 1e-7 * scale,
                "{law:?} component {k}: finite difference {fd} against {}",
                g[k]
            );
        }
    }

    #[test]
    fn spatial_gradients_match_finite_differences() {
        let bearing = LoadLaw::Bearing {
            arm: 0.0072,
            thrust_arm: 0.3 * 0.04,
            bending_arm: Some(0.08),
        };
        check_gradient(bearing, &[120.0, -35.0, 48.0, 3.5, -2.0]);
        check_gradient(bearing, &[-1.0, 7.0, -48.0, -0.5, 9.0]);
        let no_bend = LoadLaw::Bearing {
            arm: 0.0072,
            thrust_arm: 0.0,
            bending_arm: None,
        };
        check_gradient(no_bend, &[120.0, -35.0, 48.0, 3.5, -2.0]);
        for a in [Some(0.1), None] {
            let slider = LoadLaw::Slider {
                mu: 0.25,
                reaction_arm: a,
            };
            // Both ends loaded in different directions, one end dominant, moment dominant.
            check_gradient(slider, &[100.0, 20.0, 3.0, -4.0]);
            check_gradient(slider, &[-10.0, 60.0, 30.0, 8.0]);
            check_gradient(slider, &[1.0, -2.0, -40.0, 25.0]);
        }
        check_gradient(LoadLaw::Ball { arm: 0.006 }, &[10.0, -4.0, 2.5]);
    }

    #[test]
    fn gradient_overwrites_every_entry_of_its_load() {
        // No zero fill precedes the laws' writes: stale entries (here NaN) must all be replaced,
        // at kinks (zero load, a zero component) as elsewhere.
        let laws = [
            LoadLaw::Journal { arm: 0.007 },
            LoadLaw::Guide {
                mu: 0.3,
                reaction_arm: None,
            },
            LoadLaw::Guide {
                mu: 0.3,
                reaction_arm: Some(0.1),
            },
            LoadLaw::Bearing {
                arm: 0.007,
                thrust_arm: 0.01,
                bending_arm: Some(0.05),
            },
            LoadLaw::Bearing {
                arm: 0.007,
                thrust_arm: 0.0,
                bending_arm: None,
            },
            LoadLaw::Slider {
                mu: 0.25,
                reaction_arm: Some(0.1),
            },
            LoadLaw::Slider {
                mu: 0.25,
                reaction_arm: None,
            },
            LoadLaw::Ball { arm: 0.006 },
        ];
        let loads = [
            [0.0; 5],
            [3.0, -4.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 2.0, -1.0, 0.5],
        ];
        for law in laws {
            for y in &loads {
                let (mut stale, mut zeroed) = ([f64::NAN; 6], [0.0; 6]);
                law.gradient(y, &mut stale);
                law.gradient(y, &mut zeroed);
                let n = law.load_dim();
                assert_eq!(stale[..n], zeroed[..n], "{law:?} at {y:?}");
                assert!(stale[..n].iter().all(|g| g.is_finite()), "{law:?} at {y:?}");
            }
        }
    }

    #[test]
    fn spatial_laws_reduce_to_the_planar_ones() {
        // A radial load alone: the bearing is the journal.
        let bearing = LoadLaw::Bearing {
            arm: 0.007,
            thrust_arm: 0.01,
            bending_arm: Some(0.05),
        };
        let journal = LoadLaw::Journal { arm: 0.007 };
        let y = [120.0, -35.0];
        assert!((bearing.value(&[y[0], y[1], 0.0, 0.0, 0.0]) - journal.value(&y)).abs() < 1e-12);
        // Thrust and bending add their parts.
        let v = bearing.value(&[0.0, 0.0, -20.0, 3.0, 4.0]);
        assert!((v - (0.01 * 20.0 + 0.007 * 2.0 * 5.0 / 0.05)).abs() < 1e-12);
        // A planar load on a guide: N along u1 and the moment about u2 (the plane normal).
        for a in [Some(0.1), None] {
            let guide = LoadLaw::Guide {
                mu: 0.3,
                reaction_arm: a,
            };
            let slider = LoadLaw::Slider {
                mu: 0.3,
                reaction_arm: a,
            };
            for (n, m) in [(100.0, 1.0), (100.0, -10.0), (-7.0, 12.0), (0.0, 0.0)] {
                let s = slider.value(&[n, 0.0, 0.0, m]);
                assert!((s - guide.value(&[n, m])).abs() < 1e-12, "{a:?} {n} {m}");
            }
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
