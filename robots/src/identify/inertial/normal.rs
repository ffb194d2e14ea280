//! The normal equations of the fit and their ridge solutions, on any subset of the columns.

use nalgebra::{DMatrix, DVector};

/// The normal equations of rows y·x ≈ −r: AᵀA, −Aᵀr, Σr² and the row count.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Normal {
    pub(super) a: DMatrix<f64>,
    pub(super) b: DVector<f64>,
    pub(super) sum_sq: f64,
    pub(super) rows: usize,
}

/// A ridge solution on a subset of the columns.
pub(super) struct Solution {
    /// The solution, scattered into the full size (0 on inactive columns).
    pub(super) x: DVector<f64>,
    /// The residual sum of squares it leaves.
    pub(super) after: f64,
    /// (A + Λ)⁻¹ on the active columns.
    pub(super) inverse: DMatrix<f64>,
    /// The active columns, ascending.
    pub(super) active: Vec<usize>,
}

impl Solution {
    /// [(A + Λ)⁻¹]_kk of full column k: its posterior variance over σ²/independent.
    pub(super) fn inverse_diagonal(&self, k: usize) -> f64 {
        self.active
            .binary_search(&k)
            .map_or(0.0, |i| self.inverse[(i, i)])
    }
}

impl Normal {
    /// No rows, `p` columns.
    pub(super) fn zeros(p: usize) -> Self {
        Self {
            a: DMatrix::zeros(p, p),
            b: DVector::zeros(p),
            sum_sq: 0.0,
            rows: 0,
        }
    }

    /// Adds the row `y` with residual `r`.
    pub(super) fn add_row(&mut self, y: &DMatrix<f64>, row: usize, r: f64) {
        let yr = y.row(row);
        self.a += yr.transpose() * yr;
        self.b -= yr.transpose() * r;
        self.sum_sq += r * r;
        self.rows += 1;
    }

    /// The sum of `parts` (of equal size; `None` without any).
    pub(super) fn sum(parts: &[Normal]) -> Option<Normal> {
        let (first, rest) = parts.split_first()?;
        let mut total = first.clone();
        for n in rest {
            total.a += &n.a;
            total.b += &n.b;
            total.sum_sq += n.sum_sq;
            total.rows += n.rows;
        }
        Some(total)
    }

    /// These rows without those of `part` (a subset of them).
    pub(super) fn without(&self, part: &Normal) -> Normal {
        Normal {
            a: &self.a - &part.a,
            b: &self.b - &part.b,
            sum_sq: self.sum_sq - part.sum_sq,
            rows: self.rows - part.rows,
        }
    }

    /// The residual sum of squares these rows are left with by the solution `x`.
    pub(super) fn cost(&self, x: &DVector<f64>) -> f64 {
        self.sum_sq - 2.0 * x.dot(&self.b) + (x.transpose() * &self.a * x)[0]
    }

    /// A on the columns `active`.
    pub(super) fn reduced(&self, active: &[usize]) -> DMatrix<f64> {
        let n = active.len();
        DMatrix::from_fn(n, n, |r, c| self.a[(active[r], active[c])])
    }

    /// The ridge solution on the columns `active` (ascending), column k weighted by
    /// `ridge[k]` (Λ = diag(ridge) on them).
    pub(super) fn solve(&self, active: &[usize], ridge: &[f64]) -> Option<Solution> {
        let n = active.len();
        let mut a = self.reduced(active);
        let b = DVector::from_fn(n, |r, _| self.b[active[r]]);
        let plain = a.clone();
        for (r, c) in active.iter().enumerate() {
            a[(r, r)] += ridge[*c];
        }
        let chol = a.cholesky()?;
        let xr = chol.solve(&b);
        let after = self.sum_sq - 2.0 * xr.dot(&b) + (xr.transpose() * &plain * &xr)[0];
        let mut x = DVector::zeros(self.a.nrows());
        for (r, c) in active.iter().enumerate() {
            x[*c] = xr[r];
        }
        Some(Solution {
            x,
            after: after.max(0.0),
            inverse: chol.inverse(),
            active: active.to_vec(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows split into two parts sum to the whole and the whole less a part is the other part
    /// (to 1e-12: the sums are in another order), and a solution's `after` is its `cost` on the
    /// same rows (to 1e-9 of Σr² = 14).
    #[test]
    fn parts_add_up_and_costs_agree() {
        let y = DMatrix::from_row_slice(3, 2, &[1.0, 0.5, -0.3, 2.0, 0.7, -1.1]);
        let r = [1.0, -2.0, 3.0];
        let (mut all, mut first, mut second) =
            (Normal::zeros(2), Normal::zeros(2), Normal::zeros(2));
        for (row, r) in r.iter().enumerate() {
            all.add_row(&y, row, *r);
            if row == 0 {
                first.add_row(&y, row, *r);
            } else {
                second.add_row(&y, row, *r);
            }
        }
        let sum = Normal::sum(&[first.clone(), second.clone()]).unwrap();
        assert!((&sum.a - &all.a).norm() < 1e-12 && (&sum.b - &all.b).norm() < 1e-12);
        assert!((sum.sum_sq - all.sum_sq).abs() < 1e-12 && sum.rows == all.rows);
        let rest = all.without(&first);
        assert!((&rest.a - &second.a).norm() < 1e-12 && rest.rows == 2);
        let s = all.solve(&[0, 1], &[0.1, 0.2]).unwrap();
        assert!(s.after.is_finite() && (s.after - all.cost(&s.x)).abs() < 1e-9);
    }
}
