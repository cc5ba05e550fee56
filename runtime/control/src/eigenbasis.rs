//! The task-aligned eigenbasis Q (paper §2, Eqs. 3–6).
//!
//! Convention (settled here, the paper's Eq. 3 and Eq. 6 disagree): the COLUMNS of `Q` are the
//! principal axes `Q_1, Q_2, Q_3`, so a parameter matrix is `Σ = Q Λ Qᵀ` (then `Σ·Q_i = λ_i·Q_i`),
//! a world vector decomposes as `F = Q F'`, i.e. `F' = Qᵀ F`, as in Eq. (6).

use nalgebra::{Matrix3, Vector3};

/// |cos| between `Q_3` and the tool z-axis above which the cross product of Eq. (5) is treated as
/// singular and the tool x-axis (then y) is used instead. At 0.99 the angle is 8.1°, and the
/// fallback cross product still has norm ≥ 0.14 on the x or y axis, far from rounding trouble.
pub const PARALLEL_COS: f64 = 0.99;

/// Builds Q from the desired force and the end-effector rotation. Paper Eqs. (4)–(5).
///
/// `Q_3 = F_d/‖F_d‖`, `Q_1 = normalize(Q_3 × V_tool,z)`, `Q_2 = Q_3 × Q_1`. When
/// `|Q_3·V_tool,z| > PARALLEL_COS` the tool x-axis replaces `V_tool,z`, and the tool y-axis if
/// x is parallel too (only possible for a non-orthonormal `r_ee`). When `F_d = 0` (or not
/// finite), `Q = R_EE`.
pub fn task_basis(f_d: &Vector3<f64>, r_ee: &Matrix3<f64>) -> Matrix3<f64> {
    let n = f_d.norm();
    if !(n > 0.0 && n.is_finite()) {
        return *r_ee;
    }
    let q3 = f_d / n;
    let mut reference = r_ee.column(2).into_owned();
    for axis in [0usize, 1] {
        if (q3.dot(&reference) / reference.norm().max(f64::MIN_POSITIVE)).abs() <= PARALLEL_COS {
            break;
        }
        reference = r_ee.column(axis).into_owned();
    }
    let vb = q3.cross(&reference);
    let q1 = vb / vb.norm();
    let q2 = q3.cross(&q1);
    Matrix3::from_columns(&[q1, q2, q3])
}

/// `Σ = Q Λ Qᵀ` for `Λ = diag(lambda)`. Paper Eq. (3).
pub fn compose(q: &Matrix3<f64>, lambda: &Vector3<f64>) -> Matrix3<f64> {
    q * Matrix3::from_diagonal(lambda) * q.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rot(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
        *nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix()
    }

    #[test]
    fn basis_is_orthonormal_right_handed_and_aligned_with_f_d() {
        let r = rot(Vector3::new(0.3, -0.2, 1.0), 0.7);
        let f = Vector3::new(1.0, 2.0, -0.5);
        let q = task_basis(&f, &r);
        assert!((q.transpose() * q - Matrix3::identity()).norm() < 1e-12);
        assert!((q.determinant() - 1.0).abs() < 1e-12);
        assert!((q.column(2) - f / f.norm()).norm() < 1e-12);
        // Q1 ⟂ tool z, Eq. (5).
        assert!(q.column(0).dot(&r.column(2)).abs() < 1e-12);
    }

    #[test]
    fn hand_computed_basis() {
        // F_d along world x, tool = world: Q3 = x, Q1 = x × z = -y, Q2 = x × (-y) = -z.
        let q = task_basis(&Vector3::new(5.0, 0.0, 0.0), &Matrix3::identity());
        let expect = Matrix3::from_columns(&[-Vector3::y(), -Vector3::z(), Vector3::x()]);
        assert!((q - expect).norm() < 1e-15);
    }

    #[test]
    fn parallel_uses_tool_x_and_zero_force_uses_r_ee() {
        let r = rot(Vector3::new(1.0, 1.0, 0.0), 0.3);
        let q = task_basis(&(-20.0 * r.column(2)), &r);
        assert!((q.column(2) + r.column(2)).norm() < 1e-12);
        assert!(q.iter().all(|v| v.is_finite()));
        assert!((q.transpose() * q - Matrix3::identity()).norm() < 1e-12);
        // Q1 = Q3 × x_tool = -z × x = -y.
        assert!((q.column(0) + r.column(1)).norm() < 1e-12);
        assert_eq!(task_basis(&Vector3::zeros(), &r), r);
    }

    #[test]
    fn eigen_decomposition_convention() {
        let q = task_basis(&Vector3::new(0.2, -1.0, 0.4), &rot(Vector3::new(0.0, 1.0, 1.0), 1.1));
        let l = Vector3::new(3.0, 4.0, 7.5);
        let s = compose(&q, &l);
        for i in 0..3 {
            assert!((s * q.column(i) - l[i] * q.column(i)).norm() < 1e-12, "Σ·Q_i = λ_i·Q_i");
        }
        assert!((s - s.transpose()).norm() < 1e-12);
        let f = Vector3::new(1.0, -2.0, 3.0);
        let fp = q.transpose() * f;
        assert!((q * fp - f).norm() < 1e-12, "F = Q F'");
    }
}
