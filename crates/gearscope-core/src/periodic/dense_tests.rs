//! Unit tests of `dense.rs` (its parent): closed forms only.
use super::*;

/// A diagonal block of a test matrix with eigenvalues known in closed form.
enum Block {
    Real(f64),
    /// [[r cos a, −r sin a], [r sin a, r cos a]]: eigenvalues r e^{±ia}.
    RotationScaling(f64, f64),
}

fn block_diagonal(blocks: &[Block]) -> Dense {
    let n = blocks
        .iter()
        .map(|b| match b {
            Block::Real(_) => 1,
            Block::RotationScaling(..) => 2,
        })
        .sum();
    let mut d = Dense::zeros(n, n);
    let mut at = 0;
    for block in blocks {
        match *block {
            Block::Real(x) => {
                d[(at, at)] = x;
                at += 1;
            }
            Block::RotationScaling(r, a) => {
                d[(at, at)] = r * a.cos();
                d[(at, at + 1)] = -r * a.sin();
                d[(at + 1, at)] = r * a.sin();
                d[(at + 1, at + 1)] = r * a.cos();
                at += 2;
            }
        }
    }
    d
}

/// I + u vᵀ and its inverse by Sherman–Morrison, I − u vᵀ / (1 + vᵀu): no code under test.
fn rank_one_pair(u: &[f64], v: &[f64]) -> (Dense, Dense) {
    let n = u.len();
    let denominator = 1.0 + dot(u, v);
    let mut s = Dense::identity(n);
    let mut s_inv = Dense::identity(n);
    for i in 0..n {
        for j in 0..n {
            s[(i, j)] += u[i] * v[j];
            s_inv[(i, j)] -= u[i] * v[j] / denominator;
        }
    }
    (s, s_inv)
}

/// A fixed dense, well-conditioned S = (I + u1 v1ᵀ)(I + u2 v2ᵀ) with its exact inverse.
fn similarity(n: usize) -> (Dense, Dense) {
    let f = |k: usize| k as f64;
    let u1: Vec<f64> = (0..n).map(|i| 0.3 * (f(i) + 1.0).sin()).collect();
    let v1: Vec<f64> = (0..n).map(|i| 0.4 * (2.0 * f(i) + 1.0).cos()).collect();
    let u2: Vec<f64> = (0..n).map(|i| 0.25 * (f(i) - 3.5) / 3.5).collect();
    let v2: Vec<f64> = (0..n).map(|i| 0.5 * (0.7 * f(i)).cos()).collect();
    let (s1, s1_inv) = rank_one_pair(&u1, &v1);
    let (s2, s2_inv) = rank_one_pair(&u2, &v2);
    let s = s1.mul(&s2);
    let s_inv = s2_inv.mul(&s1_inv);
    // The fixture itself: S·S⁻¹ = I.
    let mut defect = s.mul(&s_inv);
    for i in 0..n {
        defect[(i, i)] -= 1.0;
    }
    assert!(defect.max_abs() < 1e-14, "{}", defect.max_abs());
    (s, s_inv)
}

fn close(a: C64, b: C64, tolerance: f64) -> bool {
    (a - b).norm() <= tolerance
}

#[test]
fn rotation_scaling_eigenvalues_are_r_exp_plus_minus_i_a() {
    for &(r, angle) in &[(2.5, 0.9), (1e-3, 2.8), (7.0, 0.01)] {
        let a = block_diagonal(&[Block::RotationScaling(r, angle)]);
        let mu = eigenvalues(&a).unwrap();
        let expected = C64::from_polar(r, angle);
        assert_eq!(mu.len(), 2);
        assert!(close(mu[0], expected, 1e-14 * r), "{mu:?} vs {expected}");
        assert!(close(mu[1], expected.conj(), 1e-14 * r), "{mu:?}");
    }
}

#[test]
fn companion_matrix_eigenvalues_are_the_polynomial_roots() {
    // (x − 1)(x + 2)(x − 0.5)(x² + x + 1): roots 1, −2, 0.5, (−1 ± i√3)/2.
    let factors: [&[f64]; 4] = [&[-1.0, 1.0], &[2.0, 1.0], &[-0.5, 1.0], &[1.0, 1.0, 1.0]];
    let mut coefficients = vec![1.0]; // ascending powers
    for factor in factors {
        let mut product = vec![0.0; coefficients.len() + factor.len() - 1];
        for (i, a) in coefficients.iter().enumerate() {
            for (j, b) in factor.iter().enumerate() {
                product[i + j] += a * b;
            }
        }
        coefficients = product;
    }
    let n = coefficients.len() - 1;
    let mut companion = Dense::zeros(n, n);
    for j in 0..n {
        companion[(0, j)] = -coefficients[n - 1 - j] / coefficients[n];
    }
    for i in 1..n {
        companion[(i, i - 1)] = 1.0;
    }
    let mut computed = eigenvalues(&companion).unwrap();
    let half_sqrt3 = 0.75_f64.sqrt();
    let roots = [
        C64::new(1.0, 0.0),
        C64::new(-2.0, 0.0),
        C64::new(0.5, 0.0),
        C64::new(-0.5, half_sqrt3),
        C64::new(-0.5, -half_sqrt3),
    ];
    assert_eq!(computed.len(), roots.len());
    for root in roots {
        let nearest = (0..computed.len())
            .min_by(|&i, &j| {
                (computed[i] - root)
                    .norm()
                    .total_cmp(&(computed[j] - root).norm())
            })
            .unwrap();
        assert!(
            close(computed[nearest], root, 1e-10),
            "{root} vs {computed:?}"
        );
        computed.remove(nearest);
    }
}

#[test]
fn similar_block_diagonal_matrix_keeps_spread_eigenvalues_in_modulus_order() {
    let d = block_diagonal(&[
        Block::Real(-1e-6),
        Block::RotationScaling(0.5, 2.0),
        Block::Real(1e3),
        Block::Real(1e-2),
        Block::RotationScaling(10.0, 0.7),
        Block::Real(-3.0),
    ]);
    let (s, s_inv) = similarity(8);
    let a = s.mul(&d).mul(&s_inv);
    let mu = eigenvalues(&a).unwrap();
    let expected = [
        C64::new(1e3, 0.0),
        C64::from_polar(10.0, 0.7),
        C64::from_polar(10.0, -0.7),
        C64::new(-3.0, 0.0),
        C64::from_polar(0.5, 2.0),
        C64::from_polar(0.5, -2.0),
        C64::new(1e-2, 0.0),
        C64::new(-1e-6, 0.0),
    ];
    assert_eq!(mu.len(), expected.len());
    for (m, e) in mu.iter().zip(&expected) {
        assert!(close(*m, *e, 1e-8 * 1e3), "{m} vs {e} in {mu:?}");
    }
}

#[test]
fn eigenvalue_sum_is_the_trace_and_product_is_the_determinant() {
    // A = L·U with L unit lower triangular: det A = the product of U's diagonal.
    let n = 6;
    let u_diagonal = [2.0, -1.5, 0.7, 3.0, -0.4, 1.2];
    let mut l = Dense::identity(n);
    let mut u = Dense::zeros(n, n);
    for i in 0..n {
        u[(i, i)] = u_diagonal[i];
        for j in 0..n {
            if j < i {
                l[(i, j)] = 0.3 * ((7 * i + j) as f64).sin();
            } else if j > i {
                u[(i, j)] = 0.5 * ((i + 3 * j) as f64).cos();
            }
        }
    }
    let a = l.mul(&u);
    let determinant: f64 = u_diagonal.iter().product(); // 3.024
    let mu = eigenvalues(&a).unwrap();
    let sum: C64 = mu.iter().sum();
    let product: C64 = mu.iter().product();
    assert!(close(sum, C64::new(a.trace(), 0.0), 1e-12), "{sum}");
    assert!(
        close(product, C64::new(determinant, 0.0), 1e-11),
        "{product}"
    );
    let (sign, log_abs) = Lu::new(&a).unwrap().log_det();
    assert!((sign * log_abs.exp() - determinant).abs() < 1e-12 * determinant);
}

#[test]
fn triangular_and_badly_scaled_matrices_keep_their_eigenvalues() {
    // A triangular T deflates at once. G A G⁻¹, G = diag(1e-6, 1, 1e6) and A = S D S⁻¹ dense,
    // has entries from 1e-12 to 1e12: without balancing, the QR's rounding (≈ 1e-16 · 1e12)
    // would swamp the eigenvalue 1e-3.
    let t = Dense::from_rows(&[
        vec![4.0, 1.0, -2.0],
        vec![0.0, -0.5, 3.0],
        vec![0.0, 0.0, 1e-3],
    ]);
    let (s, s_inv) = similarity(3);
    let d = block_diagonal(&[Block::Real(1e-3), Block::Real(4.0), Block::Real(-0.5)]);
    let mut graded = s.mul(&d).mul(&s_inv);
    let grades = [1e-6, 1.0, 1e6];
    for i in 0..3 {
        for j in 0..3 {
            graded[(i, j)] *= grades[i] / grades[j];
        }
    }
    assert!(graded.max_abs() > 1e10);
    for a in [&t, &graded] {
        let mu = eigenvalues(a).unwrap();
        for (m, e) in mu.iter().zip([4.0, -0.5, 1e-3]) {
            assert!(close(*m, C64::new(e, 0.0), 1e-13), "{mu:?}");
        }
    }
}

#[test]
fn real_eigenvector_of_minus_one_satisfies_a_v_equals_minus_v() {
    // Monodromy-like: a multiplier −1 beside stable, unstable and complex ones.
    let d = block_diagonal(&[
        Block::Real(-1.0),
        Block::Real(0.3),
        Block::RotationScaling(0.8, 1.1),
        Block::Real(2.0),
        Block::Real(-0.05),
    ]);
    let (s, s_inv) = similarity(6);
    let a = s.mul(&d).mul(&s_inv);
    for (lambda, column) in [(-1.0, 0), (2.0, 4)] {
        let v = real_eigenvector(&a, lambda).unwrap();
        let av = a.mul_vec(&v);
        let residual: Vec<f64> = av.iter().zip(&v).map(|(x, y)| x - lambda * y).collect();
        assert!(norm2(&residual) < 1e-10, "{residual:?}");
        assert!((norm2(&v) - 1.0).abs() < 1e-14);
        // The eigenvector in closed form: S's column of that block.
        let exact = s.column(column);
        let cosine = dot(&v, &exact) / norm2(&exact);
        assert!((cosine.abs() - 1.0).abs() < 1e-12, "{cosine}");
    }
}

#[test]
fn lu_solves_a_diagonally_dominant_50_by_50_system() {
    let n = 50;
    let mut a = Dense::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = if i == j {
                60.0 + i as f64
            } else {
                ((1 + i + 2 * j) as f64).sin()
            };
        }
    }
    let x_exact: Vec<f64> = (0..n).map(|i| (0.3 * i as f64).cos()).collect();
    let b = a.mul_vec(&x_exact);
    let x = Lu::new(&a).unwrap().solve(&b);
    let error = x
        .iter()
        .zip(&x_exact)
        .fold(0.0, |m: f64, (p, q)| m.max((p - q).abs()));
    assert!(error < 1e-13, "{error}");
    let residual = a
        .mul_vec(&x)
        .iter()
        .zip(&b)
        .fold(0.0, |m: f64, (p, q)| m.max((p - q).abs()));
    let b_max = b.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
    assert!(residual < 1e-13 * b_max, "{residual} against {b_max}");
    // A row exchange alone: det = −1.
    let swap = Dense::from_rows(&[vec![0.0, 1.0], vec![1.0, 0.0]]);
    let (sign, log_abs) = Lu::new(&swap).unwrap().log_det();
    assert_eq!((sign, log_abs), (-1.0, 0.0));
}

#[test]
fn lu_refuses_singular_matrices() {
    // Row 3 = row 1 + row 2, exactly.
    let dependent = Dense::from_rows(&[
        vec![1.0, 2.0, 3.0],
        vec![4.0, 5.0, 6.0],
        vec![5.0, 7.0, 9.0],
    ]);
    for a in [dependent, Dense::zeros(3, 3)] {
        assert!(
            matches!(Lu::new(&a), Err(DenseError::Singular { .. })),
            "{a:?}"
        );
    }
}

#[test]
fn null_vector_spans_the_kernel_with_the_requested_orientation() {
    // Every row is orthogonal to k = (1, −2, 3, 1), and the rows are independent.
    let a = Dense::from_rows(&[
        vec![2.0, 1.0, 0.0, 0.0],
        vec![0.0, 3.0, 2.0, 0.0],
        vec![1.0, 0.0, 0.0, -1.0],
    ]);
    let k = [1.0, -2.0, 3.0, 1.0];
    let k_unit: Vec<f64> = k.iter().map(|x| x / 15.0_f64.sqrt()).collect();
    for (orient, sign) in [([0.0, 0.0, 0.0, 1.0], 1.0), ([0.0, 0.0, 0.0, -1.0], -1.0)] {
        let v = null_vector(&a, Some(&orient)).unwrap();
        assert!(a.mul_vec(&v).iter().all(|x| x.abs() < 1e-14), "{v:?}");
        assert!((norm2(&v) - 1.0).abs() < 1e-14);
        assert!(dot(&v, &orient) > 0.0);
        for (vi, ki) in v.iter().zip(&k_unit) {
            assert!((vi - sign * ki).abs() < 1e-14, "{v:?}");
        }
    }
    let rank_deficient = Dense::from_rows(&[vec![1.0, 2.0, 3.0], vec![2.0, 4.0, 6.0]]);
    assert!(matches!(
        null_vector(&rank_deficient, None),
        Err(DenseError::Singular { .. })
    ));
}

#[test]
fn non_finite_entries_are_refused() {
    let mut a = Dense::identity(3);
    a[(1, 2)] = f64::NAN;
    assert_eq!(eigenvalues(&a), Err(DenseError::NotFinite));
    assert!(matches!(Lu::new(&a), Err(DenseError::NotFinite)));
    assert_eq!(real_eigenvector(&a, -1.0), Err(DenseError::NotFinite));
    assert_eq!(
        real_eigenvector(&Dense::identity(2), f64::NAN),
        Err(DenseError::NotFinite)
    );
    let mut wide = Dense::zeros(2, 3);
    wide[(0, 0)] = f64::INFINITY;
    assert_eq!(null_vector(&wide, None), Err(DenseError::NotFinite));
}
