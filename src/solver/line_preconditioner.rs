//! Line preconditioner for layered meshes: the exact inverse of the block-tridiagonal part of the
//! system along the vertex lines (the layer columns), block Jacobi on every other free vertex
//! (Saad 2003, §10.3 "block preconditioners"; line relaxation for anisotropic problems).
//!
//! Why lines: a boundary layer's cells are far thinner than wide (first height / wall spacing down
//! to 1e-3), so the stiffness K = G Gᵀ couples a vertex to the ones above and below it ~(w/h)²
//! times more strongly than to its neighbours along the wall. Block Jacobi leaves that coupling to
//! CG (its iteration count grows with w/h); a line solve takes it exactly, and what is left is the
//! weak, surface-like coupling between columns.
//!
//! A line is a run of consecutive block rows 0..m of [`super::block_system`] (the system orders
//! each line's free vertices consecutively). Its block-tridiagonal matrix T, with the diagonal
//! blocks A_kk and the coupling blocks L_k = A_{k,k−1} (zero when the two vertices share no
//! simplex), is factored as T = (I + E) S (I + E)ᵀ (block LDLᵀ, the block Thomas algorithm):
//!   S_0 = A_00,  E_k = L_k S_{k−1}⁻¹,  S_k = A_kk − E_k L_kᵀ   (k = 1..m−1)
//! and T z = r is solved by
//!   y_0 = r_0,  y_k = r_k − E_k y_{k−1};   z_{m−1} = S_{m−1}⁻¹ y_{m−1},  z_k = S_k⁻¹ y_k − E_{k+1}ᵀ z_{k+1}.
//! Every S_k⁻¹ is stored (D × D, by Cholesky). T is SPD when A is diagonally dominant along the
//! line; should an S_k not be SPD, that line falls back to block Jacobi (its S_k = A_kk, E = 0),
//! which is always SPD (sums of a_f K_f,ii M_f with M_f SPD, plus the damping).
//!
//! Block Jacobi alone ([`LinePreconditioner::block_jacobi`]) is the same with every row its own
//! line. Setup O(n D³), application O(n D²), both in parallel over groups of whole lines.

use rayon::prelude::*;

use super::block_system::{Block, BlockSystem};
use super::conjugate_gradient::Preconditioner;

/// Rows per parallel group (whole lines are never split).
const ROWS_PER_GROUP: usize = 4096;

/// The factored block-tridiagonal line preconditioner.
pub struct LinePreconditioner<const D: usize> {
    /// Runs (start, end) of rows solved together, covering every row in order.
    runs: Vec<(usize, usize)>,
    /// Groups of consecutive runs for the parallel application: runs `group_start[g]..group_start[g + 1]`.
    group_start: Vec<usize>,
    /// S_k⁻¹ and E_k per row (E of a run's first row is 0).
    s_inverse: Vec<Block<D>>,
    e: Vec<Block<D>>,
    /// Lines that fell back to block Jacobi (an S_k was not SPD).
    fallback_lines: usize,
}

/// Inverse of a symmetric positive definite block by Cholesky (None when not SPD).
fn spd_inverse<const D: usize>(a: &Block<D>) -> Option<Block<D>> {
    let mut l = [[0.0; D]; D];
    for j in 0..D {
        let mut diagonal = a[j][j];
        for k in 0..j {
            diagonal -= l[j][k] * l[j][k];
        }
        if !(diagonal > 0.0) || !diagonal.is_finite() {
            return None;
        }
        l[j][j] = diagonal.sqrt();
        for i in j + 1..D {
            let mut value = 0.5 * (a[i][j] + a[j][i]);
            for k in 0..j {
                value -= l[i][k] * l[j][k];
            }
            l[i][j] = value / l[j][j];
        }
    }
    // A⁻¹ = L⁻ᵀ L⁻¹, column by column
    let mut inverse = [[0.0; D]; D];
    for c in 0..D {
        let mut y = [0.0; D];
        for i in 0..D {
            let mut value = if i == c { 1.0 } else { 0.0 };
            for k in 0..i {
                value -= l[i][k] * y[k];
            }
            y[i] = value / l[i][i];
        }
        for i in (0..D).rev() {
            let mut value = y[i];
            for k in i + 1..D {
                value -= l[k][i] * inverse[k][c];
            }
            inverse[i][c] = value / l[i][i];
        }
    }
    Some(inverse)
}

fn multiply<const D: usize>(a: &Block<D>, b: &Block<D>) -> Block<D> {
    let mut c = [[0.0; D]; D];
    for i in 0..D {
        for j in 0..D {
            for k in 0..D {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

/// Factors one run; false when an S_k is not SPD.
fn factor_run<const D: usize>(system: &BlockSystem<D>, start: usize, s_inverse: &mut [Block<D>], e: &mut [Block<D>]) -> bool {
    for k in 0..s_inverse.len() {
        let row = start + k;
        let mut s = *system.diagonal(row);
        e[k] = [[0.0; D]; D];
        if k > 0 {
            if let Some(l) = system.lower(row, row - 1) {
                e[k] = multiply(l, &s_inverse[k - 1]);
                // S_k = A_kk − E_k L_kᵀ
                for i in 0..D {
                    for j in 0..D {
                        for c in 0..D {
                            s[i][j] -= e[k][i][c] * l[j][c];
                        }
                    }
                }
            }
        }
        match spd_inverse(&s) {
            Some(inverse) => s_inverse[k] = inverse,
            None => return false,
        }
    }
    true
}

/// Block Jacobi on a run (the fallback); always succeeds on the damped system, else the scalar
/// diagonal's inverse.
fn jacobi_run<const D: usize>(system: &BlockSystem<D>, start: usize, s_inverse: &mut [Block<D>], e: &mut [Block<D>]) {
    for k in 0..s_inverse.len() {
        let a = system.diagonal(start + k);
        e[k] = [[0.0; D]; D];
        s_inverse[k] = spd_inverse(a).unwrap_or_else(|| {
            let mut d = [[0.0; D]; D];
            for r in 0..D {
                d[r][r] = if a[r][r] > 0.0 { 1.0 / a[r][r] } else { 0.0 };
            }
            d
        });
    }
}

impl<const D: usize> LinePreconditioner<D> {
    /// Block-tridiagonal solves along the system's vertex lines, block Jacobi elsewhere.
    pub fn lines(system: &BlockSystem<D>) -> Self {
        let mut runs = Vec::new();
        let mut next = 0;
        for &(start, end) in system.lines() {
            runs.extend((next..start).map(|b| (b, b + 1)));
            runs.push((start, end));
            next = end;
        }
        runs.extend((next..system.n_rows()).map(|b| (b, b + 1)));
        Self::factor(system, runs)
    }

    /// Block Jacobi: the D × D diagonal blocks inverted.
    pub fn block_jacobi(system: &BlockSystem<D>) -> Self {
        Self::factor(system, (0..system.n_rows()).map(|b| (b, b + 1)).collect())
    }

    fn factor(system: &BlockSystem<D>, runs: Vec<(usize, usize)>) -> Self {
        let mut group_start = vec![0];
        let mut rows = 0;
        for (k, &(start, end)) in runs.iter().enumerate() {
            rows += end - start;
            if rows >= ROWS_PER_GROUP {
                group_start.push(k + 1);
                rows = 0;
            }
        }
        if *group_start.last().expect("non-empty") != runs.len() {
            group_start.push(runs.len());
        }
        let n = system.n_rows();
        let mut s_inverse = vec![[[0.0; D]; D]; n];
        let mut e = vec![[[0.0; D]; D]; n];
        let fallback_lines: usize = split_by_groups(&runs, &group_start, &mut s_inverse)
            .into_par_iter()
            .zip(split_by_groups(&runs, &group_start, &mut e))
            .enumerate()
            .map(|(g, (s_group, e_group))| {
                let mut fallbacks = 0;
                let mut offset = 0;
                for &(start, end) in &runs[group_start[g]..group_start[g + 1]] {
                    let (s, e) = (&mut s_group[offset..offset + end - start], &mut e_group[offset..offset + end - start]);
                    if !factor_run(system, start, s, e) {
                        jacobi_run(system, start, s, e);
                        fallbacks += 1;
                    }
                    offset += end - start;
                }
                fallbacks
            })
            .sum();
        Self { runs, group_start, s_inverse, e, fallback_lines }
    }

    /// Lines whose block-tridiagonal part was not SPD (solved by block Jacobi instead).
    pub fn fallback_lines(&self) -> usize {
        self.fallback_lines
    }
}

/// `values` cut into the row ranges of the groups of runs.
fn split_by_groups<'a, T>(runs: &[(usize, usize)], group_start: &[usize], mut values: &'a mut [T]) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(group_start.len());
    for g in 0..group_start.len() - 1 {
        let (first, last) = (runs.get(group_start[g]), group_start[g + 1].checked_sub(1).and_then(|k| runs.get(k)));
        let length = match (first, last) {
            (Some(&(start, _)), Some(&(_, end))) if group_start[g + 1] > group_start[g] => end - start,
            _ => 0,
        };
        let (head, tail) = values.split_at_mut(length);
        out.push(head);
        values = tail;
    }
    out
}

impl<const D: usize> Preconditioner<D> for LinePreconditioner<D> {
    fn apply(&self, r: &[[f64; D]], z: &mut [[f64; D]]) {
        let groups = split_by_groups(&self.runs, &self.group_start, z);
        groups.into_par_iter().enumerate().for_each(|(g, z_group)| {
            let mut offset = 0;
            for &(start, end) in &self.runs[self.group_start[g]..self.group_start[g + 1]] {
                let z = &mut z_group[offset..offset + end - start];
                offset += end - start;
                let (s_inverse, e) = (&self.s_inverse[start..end], &self.e[start..end]);
                // forward: y_k = r_k − E_k y_{k−1} (y kept in z)
                for k in 0..z.len() {
                    let mut y = r[start + k];
                    if k > 0 {
                        for i in 0..D {
                            for c in 0..D {
                                y[i] -= e[k][i][c] * z[k - 1][c];
                            }
                        }
                    }
                    z[k] = y;
                }
                // backward: z_k = S_k⁻¹ y_k − E_{k+1}ᵀ z_{k+1}
                for k in (0..z.len()).rev() {
                    let y = z[k];
                    let mut out = [0.0; D];
                    for i in 0..D {
                        for c in 0..D {
                            out[i] += s_inverse[k][i][c] * y[c];
                        }
                    }
                    if k + 1 < z.len() {
                        for i in 0..D {
                            for c in 0..D {
                                out[i] -= e[k + 1][c][i] * z[k + 1][c];
                            }
                        }
                    }
                    z[k] = out;
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::slim_local_step::LocalTerms;

    /// One column of 5 free vertices above a fixed one, in 2D, each layer two triangles with hand-made
    /// local terms: the line preconditioner inverts the (exactly block-tridiagonal) system.
    #[test]
    fn the_line_solve_inverts_a_column_system_exactly() {
        // vertices 2k (left) and 2k + 1 (right) at level k; level 0 fixed; lines: the two columns
        let levels = 6;
        let mut triangles = Vec::new();
        for k in 0..levels - 1 {
            let (a, b, c, d) = (2 * k, 2 * k + 1, 2 * k + 3, 2 * k + 2);
            triangles.extend_from_slice(&[a, b, c, a, c, d]);
        }
        let n_vertices = 2 * levels;
        let fixed: Vec<bool> = (0..n_vertices).map(|v| v < 2).collect();
        let lines = vec![(0..levels).map(|k| 2 * k).collect::<Vec<_>>(), (0..levels).map(|k| 2 * k + 1).collect()];
        let n_simplices = triangles.len() / 3;
        let mut terms = LocalTerms::default();
        terms.resize::<2>(n_simplices);
        for f in 0..n_simplices {
            // an SPD-ish stiffness with a strong vertical part, and an anisotropic M
            let k = [[2.0 + f as f64 * 0.1, -1.0, -1.0], [-1.0, 1.5, -0.5], [-1.0, -0.5, 1.5]];
            for i in 0..3 {
                for j in 0..3 {
                    terms.stiffness[f * 9 + i * 3 + j] = k[i][j];
                }
            }
            terms.weight_squared[f * 4..f * 4 + 4].copy_from_slice(&[2.0, 0.3, 0.3, 1.0]);
            for c in 0..6 {
                terms.rhs[f * 6 + c] = ((f * 6 + c) as f64 * 0.37).sin();
            }
        }
        // one column: the right column fixed too, so the left one is a chain and T = A
        let mut one_column = fixed.clone();
        for k in 0..levels {
            one_column[2 * k + 1] = true;
        }
        let mut system = BlockSystem::<2>::new(&triangles, &one_column, &lines).unwrap();
        system.assemble(&terms, 1e-8);
        assert_eq!(system.lines(), &[(0, levels - 1)]);
        let preconditioner = LinePreconditioner::lines(&system);
        assert_eq!(preconditioner.fallback_lines(), 0);
        let mut z = vec![[0.0; 2]; system.n_rows()];
        preconditioner.apply(system.rhs(), &mut z);
        let mut az = vec![[0.0; 2]; z.len()];
        system.multiply(&z, &mut az);
        for (a, b) in az.iter().zip(system.rhs()) {
            for c in 0..2 {
                assert!((a[c] - b[c]).abs() <= 1e-12 * (1.0 + b[c].abs()), "{a:?} vs {b:?}");
            }
        }

        // two columns: the preconditioner is exact on its block-tridiagonal part only; the
        // result is the solve of T z = r, checked row by row
        let mut system = BlockSystem::<2>::new(&triangles, &fixed, &lines).unwrap();
        system.assemble(&terms, 1e-8);
        assert_eq!(system.lines(), &[(0, levels - 1), (levels - 1, 2 * (levels - 1))]);
        let preconditioner = LinePreconditioner::lines(&system);
        let mut z = vec![[0.0; 2]; system.n_rows()];
        preconditioner.apply(system.rhs(), &mut z);
        for &(start, end) in system.lines() {
            for row in start..end {
                let mut t = [0.0; 2];
                let mut add = |block: &Block<2>, x: &[f64; 2], transposed: bool| {
                    for r in 0..2 {
                        for s in 0..2 {
                            t[r] += if transposed { block[s][r] } else { block[r][s] } * x[s];
                        }
                    }
                };
                add(system.diagonal(row), &z[row], false);
                if row > start {
                    add(system.lower(row, row - 1).unwrap(), &z[row - 1], false);
                }
                if row + 1 < end {
                    add(system.lower(row + 1, row).unwrap(), &z[row + 1], true);
                }
                for c in 0..2 {
                    let b = system.rhs()[row][c];
                    assert!((t[c] - b).abs() <= 1e-12 * (1.0 + b.abs()), "row {row}: {t:?} vs {b}");
                }
            }
        }
        // block Jacobi: the diagonal blocks alone
        let jacobi = LinePreconditioner::block_jacobi(&system);
        jacobi.apply(system.rhs(), &mut z);
        for row in 0..system.n_rows() {
            let a = system.diagonal(row);
            for r in 0..2 {
                let t = a[r][0] * z[row][0] + a[r][1] * z[row][1];
                assert!((t - system.rhs()[row][r]).abs() <= 1e-12 * (1.0 + t.abs()));
            }
        }
    }

    #[test]
    fn spd_inverse_inverts_and_refuses_indefinite_blocks() {
        let a = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let inverse = spd_inverse(&a).unwrap();
        let product = multiply(&a, &inverse);
        for i in 0..3 {
            for j in 0..3 {
                assert!((product[i][j] - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        assert!(spd_inverse(&[[1.0, 2.0], [2.0, 1.0]]).is_none());
    }
}
