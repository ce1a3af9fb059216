//! The fast path of a fully driven tree: the dynamics with friction in one backward pass, no
//! iteration.
//!
//! **Why it is valid.** In a tree whose every freedom is driven, every joint has a driver row, and
//! φ_q is block lower triangular over the tree ([`TreeLu`]): the equations of a body involve only
//! the multipliers of its own joint (block Aⱼ) and of its children's joints. Friction at a driven
//! joint acts on the child along/about the joint's own axis, which is the gradient of the joint's
//! coordinate, i.e. of its driver row: its generalized force dⱼ satisfies Aⱼ⁻ᵀ dⱼ,child = e_driver
//! (exactly on the constraint manifold for a revolute joint, identically for a prismatic one), so
//! friction fⱼ adds fⱼ to the driver's multiplier and nothing to the joint's reaction rows. The
//! reactions are therefore the frictionless ones, each joint's friction follows explicitly from
//! its reaction through its law, and the drive effort is the frictionless effort minus it:
//! reactions = frictionless reactions, drive effort = frictionless effort + friction effort.
//! The pass below does not assume that identity, it checks it: the friction of joint j is taken
//! after its own multipliers are known, and is admitted only if Aⱼ⁻ᵀ dⱼ,child does not feed
//! joint j's load (Lⱼ Aⱼ⁻ᵀ dⱼ,child = 0 to roundoff); its parent-side part dⱼ,parent goes into the
//! parent's right-hand side before the parent's block is solved, which the backward order
//! guarantees. The result is the solution of the same equations φ_qᵀλ = b + Σ dₖ fₖ(λ) that the
//! general methods solve ([`super::solve`]), to roundoff, with zero friction iterations.
//!
//! Cost: one LU of each joint's 6 × 6 (planar 3 × 3) block per sample (shared with the
//! kinematics) and O(1) work per joint: O(n) in the number of bodies, against the general path's
//! factorisations of the whole system.

use super::{relative_residual, Problem, Solution, Workspace};
use crate::linalg::{Factorization, TreeLu};
use nalgebra::DVector;

/// Relative size below which a friction's effect on its own joint's load counts as roundoff.
const SELF_LOAD: f64 = 1e-9;

/// Solves the sample's equations by the tree's backward pass when `lu` is a tree factorisation
/// of φ_q (the kinematics chose one: [`crate::constraints::Model::tree_blocks`]) and every
/// friction term is absorbed by its joint's driver; `None` otherwise, with `lambda` untouched,
/// and the caller takes the general path.
pub fn solve(
    p: &Problem,
    lu: &mut Factorization,
    ws: &mut Workspace,
    lambda: &mut DVector<f64>,
) -> Option<Solution> {
    // Whatever the workspace prepared for an earlier problem is not this one's.
    ws.magnitudes_ready = false;
    let tree = lu.tree_mut()?;
    let directions = absorbed_directions(p, tree)?;
    tree.begin_backward(p.b.as_slice());
    let mut l = DVector::zeros(0);
    for b in (0..tree.blocks().len()).rev() {
        let k = tree.blocks()[b].rows.len();
        if l.len() != k {
            l = DVector::zeros(k);
        }
        tree.child_multipliers(b, &mut l);
        for (i, &r) in tree.blocks()[b].rows.iter().enumerate() {
            lambda[r] = l[i];
        }
        if let Some((k, x)) = &directions[b] {
            let term = &p.terms[*k];
            let f = term.magnitude(lambda.as_slice());
            l.axpy(f, x, 1.0);
            for (i, &r) in tree.blocks()[b].rows.iter().enumerate() {
                lambda[r] = l[i];
            }
            let child = tree.blocks()[b].child.clone();
            for &(c, d) in &term.geometry.dir {
                if !child.contains(&c) {
                    tree.add_to_rhs(c, f * d);
                }
            }
        }
        tree.subtract_from_parent(b, l.as_slice());
    }
    tree.fast_samples += 1;
    let residual = relative_residual(p, lambda, ws);
    Some(Solution {
        iterations: 0,
        residual,
    })
}

/// For each block, its friction term (if any) and Aⱼ⁻ᵀ dⱼ,child: the change of the block's
/// multipliers per unit friction. `None` when a term is not one joint's, touches coordinates
/// other than its joint's two bodies, or feeds its own joint's load.
#[allow(clippy::type_complexity)]
fn absorbed_directions(
    p: &Problem,
    tree: &mut TreeLu,
) -> Option<Vec<Option<(usize, DVector<f64>)>>> {
    let mut out: Vec<Option<(usize, DVector<f64>)>> = vec![None; tree.blocks().len()];
    for (k, term) in p.terms.iter().enumerate() {
        let first = term.geometry.load.iter().flatten().next()?.0;
        let (b, _) = tree.place(first);
        let block = &tree.blocks()[b];
        let mut x = DVector::zeros(block.rows.len());
        for &(c, d) in &term.geometry.dir {
            if block.child.contains(&c) {
                x[c - block.child.start] += d;
            } else if !block.parent.as_ref().is_some_and(|pc| pc.contains(&c)) {
                return None;
            }
        }
        tree.child_solve_transpose(b, &mut x);
        for row in &term.geometry.load {
            let (mut y, mut scale) = (0.0f64, 0.0f64);
            for &(r, v) in row {
                let (rb, i) = tree.place(r);
                if rb != b {
                    return None;
                }
                y += v * x[i];
                scale += v.abs();
            }
            if y.abs() > SELF_LOAD * scale * x.amax() {
                return None;
            }
        }
        if out[b].replace((k, x)).is_some() {
            return None;
        }
    }
    Some(out)
}
