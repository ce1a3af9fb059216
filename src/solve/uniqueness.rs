//! Is the solution of a sample's friction equations unique? A cheap test from the orientation of
//! the friction-augmented matrix.
//!
//! The equations R(λ) = φ_qᵀλ − b − Σₖ dₖ (hₖ(Lₖλ) + cₖ) = 0 have every hₖ even and positively
//! homogeneous of degree one (μ|N|, the friction circle's r‖F‖, the bearings' and guides' sums
//! and maxima of such norms), so the Jacobian K(λ) = φ_qᵀ − Σₖ dₖ ∇hₖᵀLₖ of λ ↦ R(λ) depends only
//! on the directions of the joint loads. In the low-rank form of the friction-augmented matrix
//! (`solve::low_rank`: D the columns dₖ, W = φ_q⁻ᵀD, G the rows ∇hₖᵀLₖ),
//! det K(λ) = det φ_qᵀ · det(I − G(λ)W), and since ∇hₖ is odd, K(−λ) = φ_qᵀ + Σₖ dₖ ∇hₖᵀLₖ has
//! det φ_qᵀ · det(I + G(λ)W).
//!
//! The criterion: the sample is flagged as not unique when det(I − GW) at the solution is not
//! positive, or det(I + GW), or one of the determinants with a single joint's load reversed (row k
//! of G negated: K where that joint's load points the other way); i.e. when the
//! friction-augmented matrix at the solution, or at the same loads with some reversed, is oriented
//! against the frictionless φ_qᵀ.
//! * For one friction term with a one-component load (a planar slider's normal force, h = μ|N|)
//!   it is exact: the map is linear on each side of N = 0 with determinants det φ_qᵀ (1 ∓ x), and
//!   it folds (each right-hand side it reaches has two solutions, one on each side, the others
//!   none) exactly when the two have opposite signs, |x| ≥ 1, which is when one of the two tested
//!   determinants is not positive.
//! * In general, a solution with det(I − GW) < 0 is on a sheet of the equations that is folded
//!   over the frictionless one: it is not what raising μ continuously from 0 reaches without a
//!   fold, and (when the map is proper, i.e. short of self-locking) the degree argument gives at
//!   least two more solutions. A reversed determinant ≤ 0 says the map is not coherently oriented
//!   (it folds between the solution's loads and the reversed ones, so some right-hand sides have
//!   several solutions); it does not prove a second solution for this right-hand side, so the flag
//!   reads "may not be unique" there rather than a count.
//!
//! Cost: first a bound on the spectral radius of |GW| that holds for every direction of the
//! loads, from the couplings B = L W alone (each row of B times a vector, one norm a journal; it
//! holds at nearly every sample of the slider-crank's moderate friction). Where it does not, t
//! loads and gradients (t the number of friction terms), one t × t product and a bound on
//! the spectral radius of |GW| (t × t products with a vector, usually one: the power steps start
//! from the last sample's vector); only when that bound is not
//! below 1 (below it every tested determinant is positive), t + 2 t × t determinants (Gaussian
//! elimination, one buffer). After Newton GW = ∇h B is formed from the couplings B = L W of its
//! magnitude form (`solve::magnitudes`); after the paper's method from the W it prepared; after the
//! fixed point W = φ_q⁻ᵀD is computed here (t solves).
//! Beyond 24 terms (`low_rank::MAX_TERMS`, the full-matrix path) the test is not made.

use super::{low_rank, magnitudes, Problem, Workspace, MAX_LOAD};
use crate::friction::LoadLaw;
use crate::linalg::Factorization;
use nalgebra::DVector;

/// det(I − G W) at `lambda`, and the smallest of det(I + G W) and of the determinants with one
/// joint's load reversed (row k of G negated): the orientation of the friction-augmented matrix at
/// the solution and at the reversed loads, relative to φ_qᵀ (positive: as without friction).
/// When a bound shows them all positive (ρ(|GW|) < 1), both values returned are 1 instead (a
/// positive stand-in, not the determinants).
/// `prepared` says the workspace's W is of this problem (the last solve of `p` used the paper's
/// method or Newton); otherwise it is computed here with `jlu`, the LU of φ_q. None when the problem
/// has no terms or too many for the low-rank form.
pub fn orientation(
    p: &Problem,
    lambda: &DVector<f64>,
    prepared: bool,
    jlu: &mut Factorization,
    ws: &mut Workspace,
) -> Option<[f64; 2]> {
    let t = p.terms.len();
    if t == 0 || t > low_rank::MAX_TERMS {
        return None;
    }
    // G W, row k = ∇hₖᵀ Lₖ W, zero to start with; on the stack for the usual few terms, in the
    // smallest of two sizes that holds it (the zero fill is a share of the cost). Up to FEW terms
    // it is padded to FEW × FEW with zeros, so that the spectral bound runs at a size known when
    // compiling (a zero row or column changes neither |GW|x on the others nor the verdict).
    if t <= FEW {
        orientation_in(p, lambda, prepared, jlu, ws, &mut [0.0; FEW * FEW], FEW)
    } else if t <= SMALL {
        orientation_in(
            p,
            lambda,
            prepared,
            jlu,
            ws,
            &mut [0.0; SMALL * SMALL][..t * t],
            t,
        )
    } else {
        orientation_in(p, lambda, prepared, jlu, ws, &mut vec![0.0; t * t], t)
    }
}

/// [`orientation`] for t = `p.terms.len()` within the low-rank form, with `gw` (`size` × `size`
/// row-major, size ≥ t, zero) to form G W in: its first t rows and columns.
fn orientation_in(
    p: &Problem,
    lambda: &DVector<f64>,
    prepared: bool,
    jlu: &mut Factorization,
    ws: &mut Workspace,
    gw: &mut [f64],
    size: usize,
) -> Option<[f64; 2]> {
    let t = p.terms.len();
    let n = p.b.len();
    // The couplings B = L W: row k of G W is ∇hₖᵀ Bₖ. Newton's magnitude form left them; otherwise
    // they are formed here from W = φ_q⁻ᵀD (column-major, n × t), which the paper's method left
    // in the low-rank form (unless it factorised a small dense system in full,
    // `Workspace::prepare`) or which is computed here (t solves with φ_q).
    let (coupling, first_row): (&[f64], &[usize]) =
        if prepared && ws.magnitudes_ready && ws.magnitudes.coupling().1.len() == t {
            ws.magnitudes.coupling()
        } else {
            let w: &[f64] = if prepared && ws.use_low_rank && ws.low_rank.w().shape() == (n, t) {
                ws.low_rank.w().as_slice()
            } else {
                if ws.uniqueness_y.len() != n {
                    ws.uniqueness_y = DVector::zeros(n);
                }
                let w = &mut ws.uniqueness_w;
                w.resize(n * t, 0.0);
                low_rank::solve_directions(p, jlu, &mut ws.uniqueness_y, w);
                &ws.uniqueness_w
            };
            magnitudes::couplings(p, w, &mut ws.uniqueness_b, &mut ws.uniqueness_rows, None);
            (&ws.uniqueness_b, &ws.uniqueness_rows)
        };
    // The common case, moderate friction, shown for every direction of the loads at once.
    if below_one_for_any_loads(p, coupling, first_row, &ws.uniqueness_x, size) {
        return Some([1.0, 1.0]);
    }
    let (mut y, mut grad) = ([0.0; MAX_LOAD], [0.0; MAX_LOAD]);
    // The loads and law values at the solution: those of the solve's last residual evaluation
    // when it was at this λ (Newton's convergence test), else computed here.
    let evaluated = super::evaluated_at(&ws.evaluated, &ws.evaluated_lambda, lambda, t);
    for (k, term) in p.terms.iter().enumerate() {
        let dim = term.law.load_dim();
        // The residual's loads read in place (no copy) when they are of this λ.
        let (load, h) = match evaluated {
            Some(e) => (&e[k].load, e[k].h),
            None => {
                let h = term.load_and_value(k, lambda.as_slice(), None, &mut y);
                (&y, h)
            }
        };
        if h <= 0.0 {
            continue;
        }
        term.law.gradient(&load[..dim], &mut grad);
        let row = &mut gw[k * size..][..t];
        let rows = &coupling[first_row[k] * t..][..dim * t];
        // The usual size as a constant: the compiler unrolls the rows.
        if t == FEW {
            add_gradient_rows(FEW, row, &grad[..dim], rows);
        } else {
            add_gradient_rows(t, row, &grad[..dim], rows);
        }
    }
    // With ρ(|GW|) < 1 (the spectral radius of the entrywise absolute value), I − S·GW is regular
    // for every diagonal S of entries in [−1, 1] (ρ(S·GW) ≤ ρ(|GW|)), which joins each tested
    // matrix to I: every determinant is positive. The bound on ρ(|GW|) is Collatz–Wielandt's,
    // max (|GW|x)ₖ/xₖ for x > 0, with x from a few power steps (from the last sample's x). The
    // common case, moderate friction, stops here.
    if spectral_radius_below_one(size, gw, &mut ws.uniqueness_x) {
        return Some([1.0, 1.0]);
    }
    // det(I − S·GW) for S = I (here), −I (every load reversed) and I with one −1 (one reversed).
    let mut buf = vec![0.0; t * t];
    let mut det = |flip: &dyn Fn(usize) -> f64| {
        for k in 0..t {
            for j in 0..t {
                buf[k * t + j] = f64::from(u8::from(k == j)) - flip(k) * gw[k * size + j];
            }
        }
        determinant(t, &mut buf)
    };
    let here = det(&|_| 1.0);
    let mut reversed = det(&|_| -1.0);
    if t > 1 {
        for one in 0..t {
            reversed = reversed.min(det(&|k| if k == one { -1.0 } else { 1.0 }));
        }
    }
    Some([here, reversed])
}

/// Whether ρ(|GW|) < 1 holds whatever the directions of the loads: a bound of (|GW|x)ₖ below xₖ
/// for every k, with x the last spectral bound's vector (`x`, `size` entries, t ≤ size used), from
/// the couplings B alone. Row k of GW is ∇hₖᵀBₖ with one gradient for all columns, so with
/// cᵣ = |Bₖᵣ|·x (row r of term k's couplings, entrywise absolute values) (|GW|x)ₖ ≤ |∇hₖ|·c,
/// which the law bounds for every load ([`LoadLaw::gradient_bound`]).
///
/// Then, as in [`spectral_radius_below_one`], ρ(|GW|) ≤ maxₖ (|GW|x)ₖ/xₖ < 1. It needs neither
/// the loads nor the gradients, and at the slider-crank's loads it nearly always holds from the
/// last sample's x (callgrind, targets: 0.37k instructions a sample less than the test at the
/// loads, which it precedes). False when it does not hold, for the other laws, or without a vector of
/// `size` entries: the test at the loads decides then.
fn below_one_for_any_loads(
    p: &Problem,
    coupling: &[f64],
    first_row: &[usize],
    x: &[f64],
    size: usize,
) -> bool {
    let t = p.terms.len();
    if x.len() != size || first_row.len() != t {
        return false;
    }
    let x = &x[..t];
    let c = |k: usize, r: usize| -> f64 {
        let row = &coupling[(first_row[k] + r) * t..][..t];
        row.iter().zip(x).map(|(b, x)| b.abs() * x).sum()
    };
    p.terms.iter().enumerate().all(|(k, term)| {
        term.law
            .gradient_bound(|r| c(k, r))
            .is_some_and(|bound| bound < x[k])
    })
}

/// `row` (t entries) += Σᵣ gᵣ Bᵣ over the rows Bᵣ of `rows` (t entries each), one per entry of
/// `grad`: a row of G W.
#[inline(always)]
fn add_gradient_rows(t: usize, row: &mut [f64], grad: &[f64], rows: &[f64]) {
    for (&g, b) in grad.iter().zip(rows.chunks_exact(t)) {
        // (A guide's gradient has a zero component.)
        if g != 0.0 {
            for (x, bj) in row.iter_mut().zip(b) {
                *x += g * bj;
            }
        }
    }
}

/// Terms up to which the scratch of [`orientation`] is on the stack.
const SMALL: usize = 8;

/// Terms up to which it takes the smaller stack buffer (the slider-crank has three or four).
const FEW: usize = 4;

/// Whether a bound shows the spectral radius of |m| (entrywise, t × t row-major) below 1:
/// Collatz–Wielandt's ρ(|m|) ≤ maxₖ (|m|x)ₖ/xₖ for x > 0, with x = `x` (the last call's, the
/// last sample's friction terms: its loads' directions change little from one sample to the
/// next, so that one step usually holds where x = 1, the ∞-norm, takes two or three), or 1 when
/// its length is not t, and then up to seven power steps from it; `x` is left at the last vector
/// tried. The test maxₖ (|m|x)ₖ/xₖ < 1 is made as (|m|x)ₖ < xₖ for every k, without the
/// divisions. Any x > 0 gives a bound: the start changes how soon it holds, not what it proves.
fn spectral_radius_below_one(t: usize, m: &[f64], x: &mut Vec<f64>) -> bool {
    if x.len() != t {
        x.clear();
        x.resize(t, 1.0);
    }
    // The usual size as a constant: the compiler unrolls the products.
    if t == FEW {
        power_steps(FEW, m, x)
    } else {
        power_steps(t, m, x)
    }
}

/// The power steps of [`spectral_radius_below_one`] from `x` (t entries, positive).
#[inline(always)]
fn power_steps(t: usize, m: &[f64], x: &mut [f64]) -> bool {
    let mut ys = [0.0; SMALL];
    let mut yh = Vec::new();
    let y: &mut [f64] = if t <= SMALL {
        &mut ys[..t]
    } else {
        yh.resize(t, 0.0);
        &mut yh
    };
    for _ in 0..8 {
        let (mut below, mut top) = (true, 0.0f64);
        for ((yk, &xk), row) in y.iter_mut().zip(x.iter()).zip(m.chunks_exact(t)) {
            *yk = row
                .iter()
                .zip(x.iter())
                .map(|(a, b)| a.abs() * b)
                .sum::<f64>();
            below &= *yk < xk;
            top = top.max(*yk);
        }
        // (A zero |m|x, where the ratio test would stop, is below x.)
        if below {
            return true;
        }
        // The next x, kept positive and normalised.
        let s = 1.0 / top;
        for (xk, yk) in x.iter_mut().zip(y.iter()) {
            *xk = (yk * s).max(1e-12);
        }
    }
    false
}

/// The determinant of the t × t row-major matrix `a` (overwritten), by Gaussian elimination with
/// partial pivoting.
fn determinant(t: usize, a: &mut [f64]) -> f64 {
    let mut det = 1.0;
    for c in 0..t {
        let p = (c..t)
            .max_by(|&i, &j| a[i * t + c].abs().total_cmp(&a[j * t + c].abs()))
            .unwrap_or(c);
        if a[p * t + c] == 0.0 {
            return 0.0;
        }
        if p != c {
            for j in 0..t {
                a.swap(p * t + j, c * t + j);
            }
            det = -det;
        }
        let pivot = a[c * t + c];
        det *= pivot;
        for i in c + 1..t {
            let f = a[i * t + c] / pivot;
            if f != 0.0 {
                for j in c..t {
                    a[i * t + j] -= f * a[c * t + j];
                }
            }
        }
    }
    det
}

/// The flag of a sample of `p` whose friction equations may have several solutions (see the
/// module documentation), or None. `orientation` is from [`orientation`].
pub fn flag(p: &Problem, orientation: Option<[f64; 2]>) -> Option<&'static str> {
    // One term whose law reads one load component (a guide without a contact length, μ|N|): the
    // criterion is exact either way.
    let exact = p.terms.len() == 1
        && matches!(
            p.terms[0].law,
            LoadLaw::Guide {
                reaction_arm: None,
                ..
            }
        );
    match orientation? {
        [here, _] if here <= 0.0 => Some("several_friction_solutions"),
        [_, reversed] if reversed <= 0.0 && exact => Some("several_friction_solutions"),
        [_, reversed] if reversed <= 0.0 => Some("friction_solution_may_not_be_unique"),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::{FrictionGeometry, Jacobian};
    use crate::linalg::Lu;
    use crate::solve::FrictionTerm;

    /// φ_q = I (2 × 2) and one guide, h = μ|λ₀| along λ₀: λ₀ − μ|λ₀| = b₀. For μ > 1 and b₀ < 0 it
    /// has the two solutions b₀/(1 − μ) > 0 and b₀/(1 + μ) < 0; for μ < 1 one.
    fn flags_at(mu: f64, lambda0: f64) -> Option<&'static str> {
        let mut jac = Jacobian::new(2);
        for r in 0..2 {
            jac.push(r, 1.0);
            jac.end_row();
        }
        let moment_rows = vec![false; 2];
        let p = Problem {
            jac: &jac,
            b: DVector::from_vec(vec![-1.0, 0.0]),
            terms: vec![FrictionTerm {
                joint: 0,
                geometry: FrictionGeometry {
                    dir: vec![(0, 1.0)],
                    load: vec![vec![(0, 1.0)], vec![]],
                },
                law: LoadLaw::Guide {
                    mu,
                    reaction_arm: None,
                },
                constant: 0.0,
            }],
            moment_rows: &moment_rows,
            unreduced: None,
        };
        let mut jlu = Factorization::Dense(Lu::new(2));
        assert!(jlu.factor_jacobian(&jac, false));
        let mut ws = Workspace::new(2);
        let lambda = DVector::from_vec(vec![lambda0, 0.0]);
        flag(&p, orientation(&p, &lambda, false, &mut jlu, &mut ws))
    }

    #[test]
    fn a_single_guide_is_flagged_exactly_when_it_folds() {
        let mu = 1.5;
        for lambda0 in [-1.0 / (1.0 - mu), -1.0 / (1.0 + mu)] {
            assert_eq!(
                flags_at(mu, lambda0),
                Some("several_friction_solutions"),
                "{lambda0}"
            );
        }
        assert_eq!(flags_at(0.5, -1.0 / 1.5), None);
    }

    #[test]
    fn spectral_test_sees_past_a_norm_above_one() {
        let below = |t, m: &[f64]| spectral_radius_below_one(t, m, &mut Vec::new());
        // |m| = [[0.3, 2.5], [0.1, 0.3]] has ρ = 0.3 + √0.25 = 0.8, its ∞-norm 2.8 and 1-norm 2.8:
        // the power steps find a bound below 1. With the off-diagonal product 1 and a zero
        // diagonal, ρ = 1 exactly: never below.
        assert!(below(2, &[0.3, -2.5, 0.1, 0.3]));
        assert!(!below(2, &[0.0, 2.5, -0.4, 0.0]));
        // The slider-crank's shape: one large row, the others small (ρ ≈ 0.1).
        let m = [
            0.0, -7e-4, 7.2e-3, -7e-4, 0.0, -8e-5, 7.2e-3, -8e-5, 0.0, 1.05, 7e-3, 1.05, 0.0,
            2.4e-3, -7.1e-3, 2.4e-3,
        ];
        assert!(below(4, &m));
        // ρ(|m|) ≥ 1 whatever the signs: a diagonal entry of magnitude 1.
        assert!(!below(2, &[-1.0, 0.0, 0.0, 0.2]));
        assert!(below(3, &[0.0; 9]));
    }

    #[test]
    fn spectral_test_starts_from_the_last_vector() {
        // The ∞-norm (x = 1) is 2.8: the first call takes power steps, and leaves the x that held.
        let m = [0.3, -2.5, 0.1, 0.3];
        let mut x = Vec::new();
        assert!(spectral_radius_below_one(2, &m, &mut x));
        assert!(x.len() == 2 && x != [1.0, 1.0] && x.iter().all(|&e| e > 0.0));
        // From it the next call holds at once (x unchanged); a stale x still gives the verdict.
        let kept = x.clone();
        assert!(spectral_radius_below_one(2, &m, &mut x));
        assert_eq!(x, kept);
        assert!(!spectral_radius_below_one(
            2,
            &[0.0, 2.5, -0.4, 0.0],
            &mut x
        ));
        // A vector of another length is not used: x = 1 again, here of three entries.
        assert!(spectral_radius_below_one(3, &[0.0; 9], &mut x));
        assert_eq!(x, [1.0; 3]);
    }

    /// Where the bound for every load direction holds, so does the test at the loads from the same
    /// vector, at loads in every direction (a journal, a guide and a guide with a contact length
    /// on either branch); and with larger friction it fails somewhere.
    #[test]
    fn the_bound_for_any_loads_holds_only_where_the_test_at_the_loads_does() {
        let jac = Jacobian::new(3);
        let moment_rows = vec![false; 3];
        let laws = |scale: f64| {
            [
                LoadLaw::Journal { arm: 0.02 * scale },
                LoadLaw::Guide {
                    mu: 0.1 * scale,
                    reaction_arm: None,
                },
                LoadLaw::Guide {
                    mu: 0.1 * scale,
                    reaction_arm: Some(0.5),
                },
            ]
        };
        let (mut held, mut failed) = (0, 0);
        for scale in [0.5, 1.0, 2.0, 4.0, 8.0] {
            let terms = laws(scale)
                .into_iter()
                .enumerate()
                .map(|(joint, law)| FrictionTerm {
                    joint,
                    geometry: FrictionGeometry {
                        dir: vec![],
                        load: vec![vec![], vec![]],
                    },
                    law,
                    constant: 0.0,
                })
                .collect();
            let p = Problem {
                jac: &jac,
                b: DVector::zeros(3),
                terms,
                moment_rows: &moment_rows,
                unreduced: None,
            };
            let (t, size) = (3, FEW);
            // Two load rows of B for each term, t entries each.
            let coupling: Vec<f64> = (0..6 * t).map(|i| (i as f64 * 1.7).sin() * 3.0).collect();
            let first_row = [0, 2, 4];
            let x = [1.0, 0.6, 1.4, 0.8];
            let any = below_one_for_any_loads(&p, &coupling, &first_row, &x, size);
            for case in 0..40 {
                let mut gw = [0.0; FEW * FEW];
                for (k, term) in p.terms.iter().enumerate() {
                    let angle = case as f64 * 0.41 + k as f64;
                    let load = [angle.cos() * 50.0, angle.sin() * 20.0];
                    let mut grad = [0.0; MAX_LOAD];
                    term.law.gradient(&load, &mut grad);
                    let rows = &coupling[first_row[k] * t..][..2 * t];
                    add_gradient_rows(t, &mut gw[k * size..][..t], &grad[..2], rows);
                }
                let at_loads = gw.chunks_exact(size).zip(x).all(|(row, xk)| {
                    let y: f64 = row.iter().zip(x).map(|(a, b)| a.abs() * b).sum();
                    y < xk
                });
                assert!(!any || at_loads, "scale {scale}, case {case}");
            }
            if any {
                held += 1;
            } else {
                failed += 1;
            }
        }
        assert!(held > 0 && failed > 0, "{held} held, {failed} failed");
    }

    #[test]
    fn determinant_with_pivoting() {
        // det [[0, 2, 1], [1, 1, 0], [3, 0, 2]] = 0·2 − 2·2 + 1·(−3) = −7.
        let mut a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 2.0];
        assert!((determinant(3, &mut a) + 7.0).abs() < 1e-12);
        let mut singular = [1.0, 2.0, 2.0, 4.0];
        assert_eq!(determinant(2, &mut singular), 0.0);
    }
}
