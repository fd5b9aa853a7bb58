//! Constant-velocity Kalman filter, state `[x, y, vx, vy]` (the pedestrian model of thesis
//! 4.2.1, eq. 4.14–4.15, with a white-acceleration process noise).

use folla_types::Vec2;
use nalgebra::{Matrix2, Matrix4, Vector4};

/// Filter state and covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantVelocityKf {
    /// `[x, y, vx, vy]`, m and m/s.
    pub x: Vector4<f64>,
    /// Covariance of `x`.
    pub p: Matrix4<f64>,
}

/// The innovation of a measurement against the prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Innovation {
    /// z − H x, m.
    pub residual: Vec2,
    /// S = H P Hᵀ + R.
    pub covariance: Matrix2<f64>,
}

impl Innovation {
    /// Squared Mahalanobis distance νᵀ S⁻¹ ν (infinite if S is singular).
    pub fn mahalanobis2(&self) -> f64 {
        match self.covariance.try_inverse() {
            Some(s_inv) => (self.residual.transpose() * s_inv * self.residual)[(0, 0)],
            None => f64::INFINITY,
        }
    }
}

impl ConstantVelocityKf {
    /// A filter at `position` with zero velocity, position variance `pos_var` (m²) and velocity
    /// variance `vel_var` ((m/s)²).
    pub fn new(position: Vec2, pos_var: f64, vel_var: f64) -> Self {
        Self {
            x: Vector4::new(position.x, position.y, 0.0, 0.0),
            p: Matrix4::from_diagonal(&Vector4::new(pos_var, pos_var, vel_var, vel_var)),
        }
    }

    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x[0], self.x[1])
    }

    pub fn velocity(&self) -> Vec2 {
        Vec2::new(self.x[2], self.x[3])
    }

    /// Predicts `dt` seconds ahead: x ← F x, P ← F P Fᵀ + Q, with F the constant-velocity
    /// transition (eq. 4.15 with τ = dt) and Q the discretised white acceleration of spectral
    /// density `q` (m²/s³): `q·[[dt³/3, dt²/2], [dt²/2, dt]]` per axis.
    pub fn predict(&mut self, dt: f64, q: f64) {
        if dt <= 0.0 {
            return;
        }
        let mut f = Matrix4::identity();
        f[(0, 2)] = dt;
        f[(1, 3)] = dt;
        let (q11, q12, q22) = (q * dt.powi(3) / 3.0, q * dt * dt / 2.0, q * dt);
        #[rustfmt::skip]
        let qm = Matrix4::new(
            q11, 0.0, q12, 0.0,
            0.0, q11, 0.0, q12,
            q12, 0.0, q22, 0.0,
            0.0, q12, 0.0, q22,
        );
        self.x = f * self.x; // eq. 4.15
        self.p = f * self.p * f.transpose() + qm;
    }

    /// The innovation of a position measurement `z` with variance `r` (m²) per axis.
    pub fn innovation(&self, z: Vec2, r: f64) -> Innovation {
        let s = self.p.fixed_view::<2, 2>(0, 0).into_owned() + Matrix2::identity() * r;
        Innovation {
            residual: z - self.position(),
            covariance: s,
        }
    }

    /// Corrects with a position measurement `z` of variance `r` per axis (Joseph form, so P
    /// stays symmetric positive definite). Returns false, leaving the state alone, if S is
    /// singular.
    pub fn update(&mut self, z: Vec2, r: f64) -> bool {
        let inn = self.innovation(z, r);
        let Some(s_inv) = inn.covariance.try_inverse() else {
            return false;
        };
        // H = [I₂ 0]: P Hᵀ is the first two columns of P.
        let pht = self.p.fixed_view::<4, 2>(0, 0).into_owned();
        let k = pht * s_inv;
        self.x += k * inn.residual;
        let mut i_kh = Matrix4::identity();
        i_kh.fixed_view_mut::<4, 2>(0, 0)
            .copy_from(&(Matrix4::identity().fixed_view::<4, 2>(0, 0) - k));
        let krk = k * k.transpose() * r;
        self.p = i_kh * self.p * i_kh.transpose() + krk;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn predict_moves_at_constant_velocity_and_grows_uncertainty() {
        let mut kf = ConstantVelocityKf::new(Vec2::new(1.0, 2.0), 0.01, 1.0);
        kf.x[2] = 0.5;
        kf.x[3] = -1.0;
        let p0 = kf.p;
        kf.predict(2.0, 0.1);
        assert!((kf.position() - Vec2::new(2.0, 0.0)).norm() < 1e-12);
        // Position variance: 0.01 + dt²·1 + q dt³/3.
        assert!((kf.p[(0, 0)] - (0.01 + 4.0 + 0.1 * 8.0 / 3.0)).abs() < 1e-12);
        assert!(kf.p[(2, 2)] > p0[(2, 2)]);
    }

    #[test]
    fn updates_converge_to_the_true_velocity() {
        let mut kf = ConstantVelocityKf::new(Vec2::zeros(), 0.0025, 1.0);
        let v = Vec2::new(0.4, -0.2);
        for k in 1..=30 {
            kf.predict(1.0 / 15.0, 0.1);
            assert!(kf.update(v * (k as f64 / 15.0), 0.0025));
        }
        assert!((kf.velocity() - v).norm() < 1e-3, "{:?}", kf.velocity());
        let p = kf.p;
        assert!((p - p.transpose()).norm() < 1e-12);
        assert!(p.symmetric_eigen().eigenvalues.iter().all(|&e| e > 0.0));
    }

    #[test]
    fn mahalanobis_of_a_unit_innovation() {
        let kf = ConstantVelocityKf::new(Vec2::zeros(), 0.5, 1.0);
        let inn = kf.innovation(Vec2::new(1.0, 0.0), 0.5);
        assert!((inn.mahalanobis2() - 1.0).abs() < 1e-12);
    }
}
