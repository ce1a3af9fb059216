//! Gaussian elimination for systems of at most [`SMALL_SOLVE_MAX`] unknowns, compiled for each
//! size: at four unknowns the general [`super::Lu`] (equilibration, runtime sizes) and nalgebra's
//! generic LU cost several times the arithmetic.

/// Largest system [`solve_small`] solves.
pub const SMALL_SOLVE_MAX: usize = 4;

/// Solves A x = `x` in place, A (column-major, `x.len()` square, overwritten by its factors) by
/// Gaussian elimination with partial pivoting in the order of operations of nalgebra's `LU` and
/// `solve_mut` (the first largest |pivot|, multipliers times the pivot's inverse, column-wise
/// updates), so that the results are nalgebra's (which the warm start's predicted equations used
/// before), without its identity padding, permutation sequence and generic loops (which took
/// about 0.6k instructions a Newton step on the slider-crank, this about 0.2k). False where U has
/// a zero pivot (singular).
#[inline(always)]
pub fn solve_small(a: &mut [f64], x: &mut [f64]) -> bool {
    debug_assert!(x.len() <= SMALL_SOLVE_MAX && a.len() == x.len() * x.len());
    // Compiled for each size: constant loop bounds, unrolled, free of bounds checks.
    match x.len() {
        1 => solve_fixed::<1>(a, x),
        2 => solve_fixed::<2>(a, x),
        3 => solve_fixed::<3>(a, x),
        4 => solve_fixed::<4>(a, x),
        _ => false,
    }
}

/// [`solve_small`] for M unknowns. The loops run over all of 0..M with the triangle's bounds as
/// conditions, so that they unroll completely (the conditions fold away).
#[inline(always)]
fn solve_fixed<const M: usize>(a: &mut [f64], x: &mut [f64]) -> bool {
    let (a, x) = (&mut a[..M * M], &mut x[..M]);
    let mut swap = [0; SMALL_SOLVE_MAX];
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
            return false;
        }
        let xi = x[i] / diag;
        x[i] = xi;
        for r in 0..i {
            x[r] -= xi * a[i * M + r];
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The small solve gives nalgebra's LU solution bit for bit (it replaces it in the warm
    /// start's predicted equations), with and without pivoting, and refuses a singular matrix.
    #[test]
    fn small_solve_matches_nalgebra_bit_for_bit() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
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
                assert_eq!(
                    &got[..],
                    &expected.as_slice()[..m],
                    "m = {m}, trial {trial}"
                );
                let back = &a * nalgebra::DVector::from_column_slice(&got);
                assert!((back - &x).amax() < 1e-8, "m = {m}, trial {trial}");
            }
        }
        let mut singular = [1.0, 2.0, 2.0, 4.0];
        assert!(!solve_small(&mut singular, &mut [1.0, 1.0]));
    }
}
