//! Gaussian elimination for systems of at most [`SMALL_SOLVE_MAX`] unknowns, compiled for each
//! size: at four unknowns the general [`super::Lu`] (equilibration, runtime sizes) and nalgebra's
//! generic LU cost several times the arithmetic.

/// Largest system [`solve_small`] solves.
pub const SMALL_SOLVE_MAX: usize = 4;

/// Solves A x = `x` in place, A (column-major, `x.len()` square, overwritten by its factors) by
/// Gaussian elimination with partial pivoting in the order of operations of nalgebra's `LU` and
/// `solve_mut` (the first largest |pivot|, multipliers times the pivot's inverse, column-wise
/// updates), without its identity padding, permutation sequence and generic loops (which took
/// about 0.6k instructions a Newton step on the slider-crank, this about 0.2k). The back
/// substitution multiplies by the pivots' inverses where nalgebra divides by the pivots (1.5 % of
/// the slider-crank's time a sample, `examples/time_samples`): the results are nalgebra's within
/// rounding. False where U has a zero pivot (singular).
#[inline(always)]
pub fn solve_small(a: &mut [f64], x: &mut [f64]) -> bool {
    debug_assert!(x.len() <= SMALL_SOLVE_MAX && a.len() == x.len() * x.len());
    // Compiled for each size: constant loop bounds, unrolled, free of bounds checks.
    match x.len() {
        1 => solve_fixed::<1>(a, x).is_some(),
        2 => solve_fixed::<2>(a, x).is_some(),
        3 => solve_fixed::<3>(a, x).is_some(),
        4 => solve_fixed::<4>(a, x).is_some(),
        _ => false,
    }
}

/// [`solve_small`] for M unknowns, with the smallest and largest |pivot| (None where one is zero).
/// The loops run over all of 0..M with the triangle's bounds as conditions, so that they unroll
/// completely (the conditions fold away).
#[inline(always)]
fn solve_fixed<const M: usize>(a: &mut [f64], x: &mut [f64]) -> Option<(f64, f64)> {
    let (a, x) = (&mut a[..M * M], &mut x[..M]);
    let mut swap = [0; SMALL_SOLVE_MAX];
    // The pivots' inverses, which the back substitution multiplies by (see below).
    let mut inverse = [0.0; SMALL_SOLVE_MAX];
    // (A NaN pivot becomes the smallest, which the equilibrated solve refuses.)
    let (mut pmin, mut pmax) = (f64::INFINITY, 0.0f64);
    for i in 0..M {
        swap[i] = i;
        let (mut piv, mut best) = (i, a[i * M + i].abs());
        for r in 0..M {
            if r > i {
                let v = a[i * M + r].abs();
                if v > best {
                    piv = r;
                    best = v;
                }
            }
        }
        if best < pmin || best.is_nan() {
            pmin = best;
        }
        if best > pmax {
            pmax = best;
        }
        let diag = a[i * M + piv];
        if diag == 0.0 {
            // A zero column below the diagonal: left as it is; the solve below refuses it.
            continue;
        }
        if piv != i {
            swap[i] = piv;
            for c in 0..M {
                a.swap(c * M + i, c * M + piv);
            }
        }
        let inv = 1.0 / diag;
        inverse[i] = inv;
        for r in 0..M {
            if r > i {
                a[i * M + r] *= inv;
            }
        }
        for c in 0..M {
            if c > i {
                let p = a[c * M + i];
                for r in 0..M {
                    if r > i {
                        a[c * M + r] -= p * a[i * M + r];
                    }
                }
            }
        }
    }
    for (i, &p) in swap[..M].iter().enumerate() {
        x.swap(i, p);
    }
    for i in 0..M {
        let xi = x[i];
        for r in 0..M {
            if r > i {
                x[r] -= xi * a[i * M + r];
            }
        }
    }
    for i in (0..M).rev() {
        let diag = a[i * M + i];
        if diag == 0.0 {
            return None;
        }
        // Times the pivot's inverse, not divided by it: each unknown waits for the one before,
        // and a division is the slowest link of that chain (see `super::dense`'s solves).
        let xi = x[i] * inverse[i];
        x[i] = xi;
        for r in 0..i {
            x[r] -= xi * a[i * M + r];
        }
    }
    Some((pmin, pmax))
}

/// Solves A x = `x` in place as [`solve_small`] does, after scaling the rows and then the
/// columns of A to unit max-norm (as the dense [`super::Lu`] does), and returns the smallest over
/// the largest |pivot| of the scaled matrix: a singularity measure that does not depend on the
/// units of the rows and columns. None where a pivot is zero or not finite. For the t × t
/// matrix of Newton on the friction magnitudes, whose entries mix moments and forces.
#[inline(always)]
pub fn solve_small_equilibrated(a: &mut [f64], x: &mut [f64]) -> Option<f64> {
    debug_assert!(x.len() <= SMALL_SOLVE_MAX && a.len() == x.len() * x.len());
    match x.len() {
        1 => solve_equilibrated::<1>(a, x),
        2 => solve_equilibrated::<2>(a, x),
        3 => solve_equilibrated::<3>(a, x),
        4 => solve_equilibrated::<4>(a, x),
        _ => None,
    }
}

/// [`solve_small_equilibrated`] for M unknowns: R A C y = R x, x = C y.
#[inline(always)]
pub fn solve_equilibrated<const M: usize>(a: &mut [f64], x: &mut [f64]) -> Option<f64> {
    let (a, x) = (&mut a[..M * M], &mut x[..M]);
    let mut rs = [0.0f64; SMALL_SOLVE_MAX];
    for c in 0..M {
        for r in 0..M {
            let v = a[c * M + r].abs();
            rs[r] = if v > rs[r] { v } else { rs[r] };
        }
    }
    for r in 0..M {
        rs[r] = if rs[r] > 0.0 { 1.0 / rs[r] } else { 1.0 };
        x[r] *= rs[r];
    }
    let mut cs = [1.0f64; SMALL_SOLVE_MAX];
    for c in 0..M {
        let mut m = 0.0f64;
        for r in 0..M {
            let v = a[c * M + r] * rs[r];
            a[c * M + r] = v;
            m = if v.abs() > m { v.abs() } else { m };
        }
        cs[c] = if m > 0.0 { 1.0 / m } else { 1.0 };
        for r in 0..M {
            a[c * M + r] *= cs[c];
        }
    }
    let (pmin, pmax) = solve_fixed::<M>(a, x)?;
    if pmin.is_nan() || pmin <= 0.0 || pmax == f64::INFINITY {
        return None;
    }
    for r in 0..M {
        x[r] *= cs[r];
    }
    Some(pmin / pmax)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reproducible numbers in [−0.5, 0.5) (a linear congruential generator from `seed`).
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// The small solve gives nalgebra's LU solution within rounding (it replaces it in the warm
    /// start's predicted equations), with and without pivoting, and refuses a singular matrix.
    #[test]
    fn small_solve_matches_nalgebra_to_rounding() {
        let mut next = uniform(7);
        for m in 1..=SMALL_SOLVE_MAX {
            for trial in 0..20 {
                // Diagonally dominant (no pivoting) on even trials, arbitrary on odd ones.
                let dominant = if trial % 2 == 0 { 4.0 } else { 0.0 };
                let a = nalgebra::DMatrix::from_fn(m, m, |i, j| {
                    next() * 10f64.powi((i + j) as i32 % 3 - 1)
                        + if i == j { dominant } else { 0.0 }
                });
                let x = nalgebra::DVector::from_fn(m, |_, _| next());
                let mut padded =
                    nalgebra::SMatrix::<f64, SMALL_SOLVE_MAX, SMALL_SOLVE_MAX>::identity();
                padded.view_mut((0, 0), (m, m)).copy_from(&a);
                let mut expected = nalgebra::SVector::<f64, SMALL_SOLVE_MAX>::zeros();
                expected.rows_mut(0, m).copy_from(&x);
                assert!(padded.lu().solve_mut(&mut expected));
                let (mut factors, mut got) = (a.as_slice().to_vec(), x.as_slice().to_vec());
                assert!(solve_small(&mut factors, &mut got));
                let expected = nalgebra::DVector::from_column_slice(&expected.as_slice()[..m]);
                let apart = (nalgebra::DVector::from_column_slice(&got) - &expected).amax();
                assert!(
                    apart <= 1e-12 * expected.amax(),
                    "m = {m}, trial {trial}: {apart:e}"
                );
                let back = &a * nalgebra::DVector::from_column_slice(&got);
                assert!((back - &x).amax() < 1e-8, "m = {m}, trial {trial}");
            }
        }
        let mut singular = [1.0, 2.0, 2.0, 4.0];
        assert!(!solve_small(&mut singular, &mut [1.0, 1.0]));
    }

    /// The equilibrated small solve solves to round-off and gives the dense `Lu`'s pivot ratio
    /// (the same scaling and pivoting), whatever the scales of the rows and columns.
    #[test]
    fn equilibrated_small_solve_gives_the_dense_pivot_ratio() {
        let mut next = uniform(11);
        for m in 1..=SMALL_SOLVE_MAX {
            for trial in 0..20 {
                let a = nalgebra::DMatrix::from_fn(m, m, |i, j| {
                    next() * 10f64.powi((3 * i + j + trial) as i32 % 7 - 3)
                });
                let x = nalgebra::DVector::from_fn(m, |_, _| next());
                let mut lu = super::super::Lu::new(m);
                assert!(lu.factor(&a));
                let (mut factors, mut got) = (a.as_slice().to_vec(), x.as_slice().to_vec());
                let ratio = solve_small_equilibrated(&mut factors, &mut got).expect("regular");
                assert!(
                    (ratio - lu.pivot_ratio).abs() <= 1e-12 * lu.pivot_ratio,
                    "m = {m}, trial {trial}: {ratio} vs {}",
                    lu.pivot_ratio
                );
                let mut expected = x.clone();
                lu.solve(&mut expected);
                let err = (nalgebra::DVector::from_column_slice(&got) - &expected).amax();
                assert!(
                    err <= 1e-9 * expected.amax(),
                    "m = {m}, trial {trial}: {err:e}"
                );
            }
        }
        let mut singular = [1.0, 2.0, 2.0, 4.0];
        assert_eq!(
            solve_small_equilibrated(&mut singular, &mut [1.0, 1.0]),
            None
        );
    }
}
