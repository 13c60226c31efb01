//! Small dense linear algebra for periodic orbits: the Newton corrections of shooting, the
//! Floquet multipliers of a monodromy matrix and the tangent of pseudo-arclength continuation.
//! The matrices are small (2–8 rows typically, a few hundred at most), so plain O(n³) loops on
//! one row-major array are the right tool; no external linear-algebra crate is needed.
//!
//! Methods:
//! - [`Lu`]: Gaussian elimination with partial (row) pivoting, P·A = L·U, kept for several
//!   right-hand sides. A pivot with |pivot| ≤ 1e-14 · max|a_ij| makes the matrix singular to
//!   working precision ([`DenseError::Singular`]); a zero matrix is singular. The determinant
//!   comes as (sign, ln|det|) because a monodromy of a strongly unstable orbit can grow by e^100.
//! - [`eigenvalues`]: the EISPACK route for a real non-symmetric matrix (as `balanc`, `orthes`,
//!   `hqr`; Smith et al., EISPACK Guide, 1976; Press et al., Numerical Recipes, 2007), after
//!   scaling the largest entry near 1 by a power of two (so that no product over- or underflows):
//!   1. balancing (Parlett & Reinsch, 1969): a diagonal similarity by powers of two (exact in
//!      floating point) that makes the row and column norms comparable, which is what keeps
//!      the small multipliers of a stiff monodromy accurate;
//!   2. reduction to upper Hessenberg form by Householder reflections (orthogonal, stable);
//!   3. Francis' implicit double-shift QR on the Hessenberg matrix, deflating at negligible
//!      subdiagonal entries, with exceptional shifts after 10 and 20 iterations and at most 30
//!      iterations per eigenvalue ([`DenseError::NoConvergence`] beyond that, never an endless
//!      loop). Each deflated 1×1 block is a real eigenvalue, each 2×2 block a real or a complex
//!      conjugate pair.
//!
//!   They are returned sorted by modulus, largest first; a complex pair stays adjacent, the
//!   member with positive imaginary part first.
//! - [`real_eigenvector`]: inverse iteration on A / max(max|a_ij|, |λ|) with the shift
//!   λ + 1e-10 (relative), a pivot below machine precision being replaced by ±ε as EISPACK
//!   `invit` does, until the direction stops changing: the vector that switches onto the
//!   period-2k branch at a period doubling (λ = −1).
//! - [`null_vector`]: the kernel of an n × (n+1) matrix of full row rank by Householder QR of its
//!   transpose, Aᵀ = Q·R: the last column of Q is orthogonal to every row of A.
//!
//! Every function refuses a matrix with a NaN or infinite entry ([`DenseError::NotFinite`]).
//! Dimension mismatches between arguments are programming errors and panic.

use rustfft::num_complex::Complex64 as C64;

/// A pivot with |pivot| ≤ this · max|a_ij| makes a matrix singular to working precision.
const SINGULAR_RELATIVE_PIVOT: f64 = 1e-14;
/// The most QR iterations spent on one eigenvalue.
const MAX_QR_ITERATIONS: usize = 30;
/// Inverse iteration: the shift's distance from λ, relative to the matrix's scale.
const INVERSE_ITERATION_SHIFT: f64 = 1e-10;
/// Inverse iteration stops when no component of the unit vector changes by more than this.
const INVERSE_ITERATION_TOLERANCE: f64 = 1e-11;
/// The most inverse iterations.
const MAX_INVERSE_ITERATIONS: usize = 30;

/// Row-major dense matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Dense {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl Dense {
    /// The rows × cols zero matrix.
    pub fn zeros(rows: usize, cols: usize) -> Dense {
        Dense {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// The n × n identity.
    pub fn identity(n: usize) -> Dense {
        let mut m = Dense::zeros(n, n);
        for i in 0..n {
            m[(i, i)] = 1.0;
        }
        m
    }

    /// A matrix from its rows (no rows: the 0 × 0 matrix).
    ///
    /// # Panics
    /// When the rows differ in length (internal use only).
    pub fn from_rows(rows: &[Vec<f64>]) -> Dense {
        let cols = rows.first().map_or(0, Vec::len);
        let mut data = Vec::with_capacity(rows.len() * cols);
        for row in rows {
            assert_eq!(row.len(), cols, "Dense::from_rows: ragged rows");
            data.extend_from_slice(row);
        }
        Dense {
            rows: rows.len(),
            cols,
            data,
        }
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Entry (i, j), as `self[(i, j)]`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self[(i, j)]
    }

    /// Sets entry (i, j), as `self[(i, j)] = x`.
    pub fn set(&mut self, i: usize, j: usize, x: f64) {
        self[(i, j)] = x;
    }

    /// Column j as a vector.
    pub fn column(&self, j: usize) -> Vec<f64> {
        (0..self.rows).map(|i| self[(i, j)]).collect()
    }

    /// Replaces column j by x (x has one entry per row).
    pub fn set_column(&mut self, j: usize, x: &[f64]) {
        assert_eq!(x.len(), self.rows, "Dense::set_column: length mismatch");
        for (i, &xi) in x.iter().enumerate() {
            self[(i, j)] = xi;
        }
    }

    /// The product self · other.
    pub fn mul(&self, other: &Dense) -> Dense {
        assert_eq!(self.cols, other.rows, "Dense::mul: dimension mismatch");
        let mut out = Dense::zeros(self.rows, other.cols);
        for i in 0..self.rows {
            for k in 0..self.cols {
                let a_ik = self[(i, k)];
                if a_ik == 0.0 {
                    continue;
                }
                let row = &other.data[k * other.cols..(k + 1) * other.cols];
                let out_row = &mut out.data[i * other.cols..(i + 1) * other.cols];
                for (o, &b) in out_row.iter_mut().zip(row) {
                    *o += a_ik * b;
                }
            }
        }
        out
    }

    /// The product self · x.
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        assert_eq!(x.len(), self.cols, "Dense::mul_vec: dimension mismatch");
        (0..self.rows)
            .map(|i| dot(&self.data[i * self.cols..(i + 1) * self.cols], x))
            .collect()
    }

    /// The transpose.
    pub fn transpose(&self) -> Dense {
        let mut t = Dense::zeros(self.cols, self.rows);
        for i in 0..self.rows {
            for j in 0..self.cols {
                t[(j, i)] = self[(i, j)];
            }
        }
        t
    }

    /// The sum of the diagonal entries.
    pub fn trace(&self) -> f64 {
        (0..self.rows.min(self.cols)).map(|i| self[(i, i)]).sum()
    }

    /// The largest |a_ij| (0 for an empty matrix; NaN entries are ignored).
    pub fn max_abs(&self) -> f64 {
        self.data.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
    }

    fn swap_rows(&mut self, a: usize, b: usize) {
        if a != b {
            for j in 0..self.cols {
                self.data.swap(a * self.cols + j, b * self.cols + j);
            }
        }
    }

    fn all_finite(&self) -> Result<(), DenseError> {
        if self.data.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(DenseError::NotFinite)
        }
    }
}

impl std::ops::Index<(usize, usize)> for Dense {
    type Output = f64;
    fn index(&self, (i, j): (usize, usize)) -> &f64 {
        assert!(i < self.rows && j < self.cols, "Dense index out of range");
        &self.data[i * self.cols + j]
    }
}

impl std::ops::IndexMut<(usize, usize)> for Dense {
    fn index_mut(&mut self, (i, j): (usize, usize)) -> &mut f64 {
        assert!(i < self.rows && j < self.cols, "Dense index out of range");
        &mut self.data[i * self.cols + j]
    }
}

/// Why a dense computation gave no answer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DenseError {
    /// A pivot (LU) or a diagonal entry of R (QR) is negligible against the largest entry.
    #[error("the matrix is singular to working precision (pivot {pivot:e} against a scale of {scale:e})")]
    Singular { pivot: f64, scale: f64 },
    /// The QR iteration (or the inverse iteration, index 0) did not settle.
    #[error(
        "the QR iteration did not converge for eigenvalue {index} after {iterations} iterations"
    )]
    NoConvergence { index: usize, iterations: usize },
    /// A NaN or infinite entry (or, for `eigenvalues`, an overflow near f64::MAX).
    #[error("a matrix entry is not finite")]
    NotFinite,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The Euclidean norm, scaled so that neither huge nor tiny entries overflow or underflow.
fn norm2(x: &[f64]) -> f64 {
    let largest = x.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
    if largest == 0.0 {
        return 0.0;
    }
    largest * x.iter().map(|v| (v / largest).powi(2)).sum::<f64>().sqrt()
}

/// x · 2^exponent, in two factors so that each stays representable (|exponent| ≤ 2100).
fn times_power_of_two(x: f64, exponent: i32) -> f64 {
    let half = exponent / 2;
    x * 2f64.powi(half) * 2f64.powi(exponent - half)
}

/// A vector's sign made deterministic: its largest-magnitude component positive.
fn largest_component_positive(v: &mut [f64]) {
    let largest = v
        .iter()
        .copied()
        .fold(0.0, |m: f64, x| if x.abs() > m.abs() { x } else { m });
    if largest < 0.0 {
        v.iter_mut().for_each(|x| *x = -*x);
    }
}

/// What elimination does with a pivot that is too small.
#[derive(Clone, Copy)]
enum TinyPivot {
    /// Refuse the matrix as singular.
    Refuse,
    /// Replace a pivot below `floor` in magnitude by ±floor (inverse iteration, where the
    /// shifted matrix is singular on purpose).
    Replace { floor: f64 },
}

/// LU with partial pivoting, reusable for several right-hand sides.
#[derive(Debug, Clone)]
pub struct Lu {
    /// L below the diagonal (its unit diagonal implied) and U on and above it, of P·A.
    factors: Dense,
    /// Row k of P·A is row `permutation[k]` of A.
    permutation: Vec<usize>,
    /// The determinant of P: ±1.
    permutation_sign: f64,
}

impl Lu {
    /// Factors a square matrix.
    ///
    /// # Panics
    /// When `a` is not square (a programming error).
    pub fn new(a: &Dense) -> Result<Lu, DenseError> {
        Lu::factor(a, TinyPivot::Refuse)
    }

    fn factor(a: &Dense, tiny_pivot: TinyPivot) -> Result<Lu, DenseError> {
        assert_eq!(a.rows, a.cols, "Lu::new: the matrix is not square");
        a.all_finite()?;
        let n = a.rows;
        let scale = a.max_abs();
        let mut lu = a.clone();
        let mut permutation: Vec<usize> = (0..n).collect();
        let mut permutation_sign = 1.0;
        for k in 0..n {
            let mut pivot_row = k;
            for i in k + 1..n {
                if lu[(i, k)].abs() > lu[(pivot_row, k)].abs() {
                    pivot_row = i;
                }
            }
            if pivot_row != k {
                lu.swap_rows(k, pivot_row);
                permutation.swap(k, pivot_row);
                permutation_sign = -permutation_sign;
            }
            let pivot = lu[(k, k)];
            match tiny_pivot {
                TinyPivot::Refuse => {
                    if pivot.abs() <= SINGULAR_RELATIVE_PIVOT * scale {
                        return Err(DenseError::Singular { pivot, scale });
                    }
                }
                TinyPivot::Replace { floor } => {
                    if pivot.abs() < floor {
                        lu[(k, k)] = if pivot < 0.0 { -floor } else { floor };
                    }
                }
            }
            let pivot = lu[(k, k)];
            for i in k + 1..n {
                let multiplier = lu[(i, k)] / pivot;
                lu[(i, k)] = multiplier;
                if multiplier != 0.0 {
                    for j in k + 1..n {
                        let u_kj = lu[(k, j)];
                        lu[(i, j)] -= multiplier * u_kj;
                    }
                }
            }
        }
        Ok(Lu {
            factors: lu,
            permutation,
            permutation_sign,
        })
    }

    /// The solution x of A·x = b.
    ///
    /// # Panics
    /// When b's length is not the matrix's order (a programming error).
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let n = self.factors.rows;
        assert_eq!(b.len(), n, "Lu::solve: right-hand side of the wrong length");
        let mut x: Vec<f64> = self.permutation.iter().map(|&p| b[p]).collect();
        for i in 0..n {
            let mut s = x[i];
            for j in 0..i {
                s -= self.factors[(i, j)] * x[j];
            }
            x[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = x[i];
            for j in i + 1..n {
                s -= self.factors[(i, j)] * x[j];
            }
            x[i] = s / self.factors[(i, i)];
        }
        x
    }

    /// (sign, ln|det|): determinant without overflow.
    pub fn log_det(&self) -> (f64, f64) {
        let mut sign = self.permutation_sign;
        let mut log_abs = 0.0;
        for i in 0..self.factors.rows {
            let u_ii = self.factors[(i, i)];
            if u_ii < 0.0 {
                sign = -sign;
            }
            log_abs += u_ii.abs().ln();
        }
        (sign, log_abs)
    }
}

/// Parlett–Reinsch balancing in place: row i scaled by 1/f and column i by f, f a power of two,
/// until every row and its column have comparable 1-norms.
fn balance(a: &mut Dense) {
    const RADIX: f64 = 2.0;
    let n = a.rows;
    // Each accepted scaling lowers the matrix's norm by at least 5 %, so this ends; the cap is a
    // guard only.
    for _sweep in 0..1000 {
        let mut done = true;
        for i in 0..n {
            let mut column_norm = 0.0;
            let mut row_norm = 0.0;
            for j in 0..n {
                if j != i {
                    column_norm += a[(j, i)].abs();
                    row_norm += a[(i, j)].abs();
                }
            }
            if column_norm == 0.0 || row_norm == 0.0 {
                continue;
            }
            let total = column_norm + row_norm;
            let mut f = 1.0;
            let mut c = column_norm;
            let low = row_norm / RADIX;
            while c < low {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            let high = row_norm * RADIX;
            while c > high {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + row_norm) / f < 0.95 * total {
                done = false;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if done {
            return;
        }
    }
}

/// Householder reduction to upper Hessenberg form in place (entries below the subdiagonal set
/// to zero); the similarity is orthogonal, so the eigenvalues are unchanged.
fn reduce_to_hessenberg(h: &mut Dense) {
    let n = h.rows;
    let mut reflector = vec![0.0; n];
    for m in 1..n.saturating_sub(1) {
        let scale: f64 = (m..n).map(|i| h[(i, m - 1)].abs()).sum();
        if scale == 0.0 {
            continue;
        }
        let mut norm_sq = 0.0;
        for i in m..n {
            reflector[i] = h[(i, m - 1)] / scale;
            norm_sq += reflector[i] * reflector[i];
        }
        let g = if reflector[m] > 0.0 {
            -norm_sq.sqrt()
        } else {
            norm_sq.sqrt()
        };
        // u = x − g e_m and H = I − u uᵀ / (uᵀu / 2), uᵀu / 2 = |x|² − x_m g.
        let half_u_sq = norm_sq - reflector[m] * g;
        reflector[m] -= g;
        for j in m..n {
            let f = (m..n).map(|i| reflector[i] * h[(i, j)]).sum::<f64>() / half_u_sq;
            for i in m..n {
                h[(i, j)] -= f * reflector[i];
            }
        }
        for i in 0..n {
            let f = (m..n).map(|j| reflector[j] * h[(i, j)]).sum::<f64>() / half_u_sq;
            for j in m..n {
                h[(i, j)] -= f * reflector[j];
            }
        }
        h[(m, m - 1)] = scale * g;
        for i in m + 1..n {
            h[(i, m - 1)] = 0.0;
        }
    }
}

/// A real eigenvalue or a complex pair re ± i·im (im > 0), sorted as one item.
#[derive(Clone, Copy)]
enum Root {
    Real(f64),
    Pair { re: f64, im: f64 },
}

impl Root {
    fn modulus(self) -> f64 {
        match self {
            Root::Real(x) => x.abs(),
            Root::Pair { re, im } => re.hypot(im),
        }
    }
    fn real_part(self) -> f64 {
        match self {
            Root::Real(x) | Root::Pair { re: x, .. } => x,
        }
    }
}

/// Francis double-shift QR on an upper Hessenberg matrix (destroyed), as EISPACK `hqr`.
fn hessenberg_qr(h: &mut Dense) -> Result<Vec<Root>, DenseError> {
    let n = h.rows;
    let mut roots = Vec::with_capacity(n);
    let mut norm = 0.0;
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            norm += h[(i, j)].abs();
        }
    }
    // The exceptional shifts are subtracted from the whole active block: their sum goes back on.
    let mut shift_total = 0.0;
    let mut iterations = 0;
    // The active block is rows and columns ..=last.
    let mut end = n;
    while end > 0 {
        let last = end - 1;
        // The lowest l whose subdiagonal entry h[l][l−1] is negligible (0 if none).
        let mut l = last;
        while l > 0 {
            let mut s = h[(l - 1, l - 1)].abs() + h[(l, l)].abs();
            if s == 0.0 {
                s = norm;
            }
            if h[(l, l - 1)].abs() <= f64::EPSILON * s {
                h[(l, l - 1)] = 0.0;
                break;
            }
            l -= 1;
        }
        let mut x = h[(last, last)];
        if l == last {
            roots.push(Root::Real(x + shift_total));
            end -= 1;
            iterations = 0;
            continue;
        }
        let mut y = h[(last - 1, last - 1)];
        let mut w = h[(last, last - 1)] * h[(last - 1, last)];
        if l + 1 == last {
            // A 2×2 block: its eigenvalues in closed form.
            let p = 0.5 * (y - x);
            let q = p * p + w;
            let root = q.abs().sqrt();
            let centre = x + shift_total;
            if q >= 0.0 {
                let z = p + if p >= 0.0 { root } else { -root };
                let first = centre + z;
                let second = if z != 0.0 { centre - w / z } else { first };
                roots.push(Root::Real(first));
                roots.push(Root::Real(second));
            } else {
                roots.push(Root::Pair {
                    re: centre + p,
                    im: root,
                });
            }
            end -= 2;
            iterations = 0;
            continue;
        }
        if iterations == MAX_QR_ITERATIONS {
            return Err(DenseError::NoConvergence {
                index: last,
                iterations,
            });
        }
        if iterations == 10 || iterations == 20 {
            // Exceptional shift, which breaks the cycles that the standard shift can fall into.
            shift_total += x;
            for i in 0..=last {
                h[(i, i)] -= x;
            }
            let s = h[(last, last - 1)].abs() + h[(last - 1, last - 2)].abs();
            x = 0.75 * s;
            y = x;
            w = -0.4375 * s * s;
        }
        iterations += 1;
        // Look for two consecutive small subdiagonal entries: the double step starts at m.
        let mut m = last - 2;
        let (mut p, mut q, mut r);
        loop {
            let z = h[(m, m)];
            let rr = x - z;
            let ss = y - z;
            p = (rr * ss - w) / h[(m + 1, m)] + h[(m, m + 1)];
            q = h[(m + 1, m + 1)] - z - rr - ss;
            r = h[(m + 2, m + 1)];
            let s = p.abs() + q.abs() + r.abs();
            p /= s;
            q /= s;
            r /= s;
            if m == l {
                break;
            }
            let u = h[(m, m - 1)].abs() * (q.abs() + r.abs());
            let v = p.abs() * (h[(m - 1, m - 1)].abs() + z.abs() + h[(m + 1, m + 1)].abs());
            if u <= f64::EPSILON * v {
                break;
            }
            m -= 1;
        }
        for i in m..last - 1 {
            h[(i + 2, i)] = 0.0;
            if i != m {
                h[(i + 2, i - 1)] = 0.0;
            }
        }
        // The double QR step: chase the bulge down with 3×3 Householder reflections.
        for k in m..last {
            if k != m {
                p = h[(k, k - 1)];
                q = h[(k + 1, k - 1)];
                r = if k + 1 != last {
                    h[(k + 2, k - 1)]
                } else {
                    0.0
                };
                x = p.abs() + q.abs() + r.abs();
                if x != 0.0 {
                    p /= x;
                    q /= x;
                    r /= x;
                }
            }
            let length = (p * p + q * q + r * r).sqrt();
            let s = if p >= 0.0 { length } else { -length };
            if s == 0.0 {
                continue;
            }
            if k == m {
                if l != m {
                    h[(k, k - 1)] = -h[(k, k - 1)];
                }
            } else {
                h[(k, k - 1)] = -s * x;
            }
            p += s;
            x = p / s;
            y = q / s;
            let z = r / s;
            q /= p;
            r /= p;
            for j in k..=last {
                let mut t = h[(k, j)] + q * h[(k + 1, j)];
                if k + 1 != last {
                    t += r * h[(k + 2, j)];
                    h[(k + 2, j)] -= t * z;
                }
                h[(k + 1, j)] -= t * y;
                h[(k, j)] -= t * x;
            }
            for i in l..=last.min(k + 3) {
                let mut t = x * h[(i, k)] + y * h[(i, k + 1)];
                if k + 1 != last {
                    t += z * h[(i, k + 2)];
                    h[(i, k + 2)] -= t * r;
                }
                h[(i, k + 1)] -= t * q;
                h[(i, k)] -= t;
            }
        }
    }
    Ok(roots)
}

/// Eigenvalues of a real square matrix: balancing (Parlett–Reinsch), Householder reduction to
/// Hessenberg form, Francis double-shift QR (as EISPACK hqr / Numerical Recipes). Sorted by
/// modulus, largest first; complex pairs adjacent (positive imaginary part first).
///
/// # Panics
/// When `a` is not square (a programming error).
pub fn eigenvalues(a: &Dense) -> Result<Vec<C64>, DenseError> {
    assert_eq!(a.rows, a.cols, "eigenvalues: the matrix is not square");
    a.all_finite()?;
    // The shifts multiply entries together: bring the largest near 1 by a power of two (exact)
    // so that neither overflow nor underflow spoils them, and scale the eigenvalues back.
    let max_abs = a.max_abs();
    let exponent = if max_abs > 0.0 {
        max_abs.log2().round() as i32
    } else {
        0
    };
    let mut h = a.clone();
    h.data
        .iter_mut()
        .for_each(|x| *x = times_power_of_two(*x, -exponent));
    balance(&mut h);
    reduce_to_hessenberg(&mut h);
    let mut roots = hessenberg_qr(&mut h)?;
    roots.sort_by(|a, b| {
        b.modulus()
            .total_cmp(&a.modulus())
            .then(b.real_part().total_cmp(&a.real_part()))
    });
    let mut out = Vec::with_capacity(a.rows);
    for root in roots {
        match root {
            Root::Real(x) => out.push(C64::new(times_power_of_two(x, exponent), 0.0)),
            Root::Pair { re, im } => {
                let (re, im) = (
                    times_power_of_two(re, exponent),
                    times_power_of_two(im, exponent),
                );
                out.push(C64::new(re, im));
                out.push(C64::new(re, -im));
            }
        }
    }
    // Only an overflow inside the iteration (entries near f64::MAX) can get here.
    if out.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        Ok(out)
    } else {
        Err(DenseError::NotFinite)
    }
}

/// A unit eigenvector of a real eigenvalue `lambda` by inverse iteration (shift lambda + tiny
/// perturbation), for branch switching at a period doubling (lambda = -1).
///
/// It is the eigenvector of the eigenvalue nearest `lambda`, with its largest-magnitude
/// component positive. [`DenseError::NoConvergence`] (index 0) when the direction has not
/// settled after 30 iterations: a complex pair, or two eigenvalues equally near `lambda`.
///
/// # Panics
/// When `a` is not square (a programming error).
pub fn real_eigenvector(a: &Dense, lambda: f64) -> Result<Vec<f64>, DenseError> {
    assert_eq!(a.rows, a.cols, "real_eigenvector: the matrix is not square");
    a.all_finite()?;
    if !lambda.is_finite() {
        return Err(DenseError::NotFinite);
    }
    let n = a.rows;
    if n == 0 {
        return Ok(Vec::new());
    }
    // Work on A / scale so that the shift and the pivot floor are relative to 1.
    let raw_scale = a.max_abs().max(lambda.abs());
    let scale = if raw_scale > 0.0 { raw_scale } else { 1.0 };
    let shift = lambda / scale + INVERSE_ITERATION_SHIFT;
    let mut shifted = a.clone();
    for x in shifted.data.iter_mut() {
        *x /= scale;
    }
    for i in 0..n {
        shifted[(i, i)] -= shift;
    }
    let lu = Lu::factor(
        &shifted,
        TinyPivot::Replace {
            floor: f64::EPSILON,
        },
    )?;
    // A fixed start with no special structure (not orthogonal to any simple eigenvector in
    // practice); rounding supplies any missing component.
    let mut v: Vec<f64> = (0..n)
        .map(|i| 1.0 + ((i as f64 + 1.0) * 0.618_034).fract())
        .collect();
    let start_norm = norm2(&v);
    v.iter_mut().for_each(|x| *x /= start_norm);
    let mut previous_change = f64::INFINITY;
    for iteration in 1..=MAX_INVERSE_ITERATIONS {
        let mut x = lu.solve(&v);
        let size = norm2(&x);
        if !(size.is_finite() && size > 0.0) {
            return Err(DenseError::NotFinite);
        }
        let orientation = if dot(&x, &v) < 0.0 { -1.0 } else { 1.0 };
        x.iter_mut().for_each(|xi| *xi *= orientation / size);
        let change = x
            .iter()
            .zip(&v)
            .fold(0.0, |m: f64, (a, b)| m.max((a - b).abs()));
        v = x;
        // Settled, or stagnating at the rounding level of a non-normal matrix.
        let stagnated = iteration >= 3 && change <= 1e-8 && change > 0.5 * previous_change;
        if change <= INVERSE_ITERATION_TOLERANCE || stagnated {
            largest_component_positive(&mut v);
            return Ok(v);
        }
        previous_change = change;
    }
    Err(DenseError::NoConvergence {
        index: 0,
        iterations: MAX_INVERSE_ITERATIONS,
    })
}

/// The unit vector spanning the kernel of an n × (n+1) matrix of full row rank (the tangent of
/// a solution curve), by Householder QR of its transpose; sign chosen so that its dot product with
/// `orient` is positive when `orient` is given.
///
/// Without `orient` its largest-magnitude component is positive. [`DenseError::Singular`] when
/// a diagonal entry of R is ≤ 1e-14 · max|a_ij| (rank below n).
///
/// # Panics
/// When `a` is not n × (n+1), or `orient` has not n+1 entries (programming errors).
pub fn null_vector(a: &Dense, orient: Option<&[f64]>) -> Result<Vec<f64>, DenseError> {
    let n = a.rows;
    assert_eq!(a.cols, n + 1, "null_vector: the matrix is not n × (n+1)");
    a.all_finite()?;
    if let Some(o) = orient {
        assert_eq!(
            o.len(),
            n + 1,
            "null_vector: orientation of the wrong length"
        );
        if !o.iter().all(|x| x.is_finite()) {
            return Err(DenseError::NotFinite);
        }
    }
    let scale = a.max_abs();
    // The kernel of A is that of A / scale, whose entries are at most 1 (no overflow).
    // r = Aᵀ / scale, (n+1) × n, is reduced to R by the reflections H_k = I − u_k u_kᵀ / half_k,
    // half_k = u_kᵀu_k / 2.
    let mut r = a.transpose();
    if scale > 0.0 {
        r.data.iter_mut().for_each(|x| *x /= scale);
    }
    let mut reflections: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n);
    for k in 0..n {
        let column: Vec<f64> = (k..=n).map(|i| r[(i, k)]).collect();
        let length = norm2(&column);
        if length <= SINGULAR_RELATIVE_PIVOT {
            return Err(DenseError::Singular {
                pivot: length * scale,
                scale,
            });
        }
        // R_kk = alpha, of the sign opposite to x_k so that u = x − alpha e_k does not cancel.
        let alpha = if column[0] > 0.0 { -length } else { length };
        let mut u = column;
        u[0] -= alpha;
        // uᵀu / 2 = length² − alpha·x_k = length·(length + |x_k|) = length·|u_0| (> 0).
        let half = length * u[0].abs();
        for j in k..n {
            let f = (k..=n).map(|i| u[i - k] * r[(i, j)]).sum::<f64>() / half;
            for i in k..=n {
                r[(i, j)] -= f * u[i - k];
            }
        }
        reflections.push((u, half));
    }
    // The last column of Q = H_0 H_1 … H_{n−1}: apply them to e_n, the last one first.
    let mut v = vec![0.0; n + 1];
    v[n] = 1.0;
    for (k, (u, half)) in reflections.iter().enumerate().rev() {
        let f = (k..=n).map(|i| u[i - k] * v[i]).sum::<f64>() / half;
        for i in k..=n {
            v[i] -= f * u[i - k];
        }
    }
    let size = norm2(&v);
    v.iter_mut().for_each(|x| *x /= size);
    match orient {
        Some(o) => {
            if dot(&v, o) < 0.0 {
                v.iter_mut().for_each(|x| *x = -*x);
            }
        }
        None => largest_component_positive(&mut v),
    }
    Ok(v)
}

#[cfg(test)]
#[path = "dense_tests.rs"]
mod tests;
