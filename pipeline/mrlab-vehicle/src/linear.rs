//! Exact references for the linear passive (and ideal active-skyhook) quarter car: frequency response to a harmonic road
//! and stationary covariance under white-noise road velocity (Lyapunov equation).

use nalgebra::{DMatrix, DVector};
use rustfft::num_complex::Complex;

use crate::quarter::QuarterCar;
use crate::{Result, VehicleError};

/// Complex displacement transmissibilities `(X1/Z, X2/Z)` of the passive quarter car at
/// `f_hz`, from
/// `(K1 + jωC1 − ω²M1) X1 − (K1 + jωC1) X2 = 0` and
/// `−(K1 + jωC1) X1 + (K1 + K2 + jω(C1 + C2) − ω²M2) X2 = (K2 + jωC2) Z`.
pub fn transmissibility(car: &QuarterCar, f_hz: f64) -> (Complex<f64>, Complex<f64>) {
    let w = std::f64::consts::TAU * f_hz;
    let j = Complex::new(0.0, 1.0);
    let ks = Complex::new(car.k_s_n_m, 0.0) + j * w * car.c_s_n_s_m;
    let a11 = ks - w * w * car.m_s_kg;
    let a22 = ks + car.k_t_n_m + j * w * car.c_t_n_s_m - w * w * car.m_u_kg;
    let rhs = Complex::new(car.k_t_n_m, 0.0) + j * w * car.c_t_n_s_m;
    let det = a11 * a22 - ks * ks;
    let x1 = ks * rhs / det;
    let x2 = a11 * rhs / det;
    (x1, x2)
}

/// State matrix `A` and input vector `B` of the passive quarter car with states
/// `[x1 − x2, x2 − z_r, ẋ1, ẋ2]` and input `ż_r`.
pub fn state_space(car: &QuarterCar) -> (DMatrix<f64>, DVector<f64>) {
    state_space_sky(car, 0.0)
}

/// The same with the ideal active skyhook force `F_d = C1 (ẋ1 − ẋ2) + c_sky ẋ1`.
pub fn state_space_sky(car: &QuarterCar, c_sky: f64) -> (DMatrix<f64>, DVector<f64>) {
    let (m1, m2, k1, k2, c1, c2) = (car.m_s_kg, car.m_u_kg, car.k_s_n_m, car.k_t_n_m, car.c_s_n_s_m, car.c_t_n_s_m);
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        0.0, 0.0, 1.0, -1.0,
        0.0, 0.0, 0.0, 1.0,
        -k1 / m1, 0.0, -(c1 + c_sky) / m1, c1 / m1,
        k1 / m2, -k2 / m2, (c1 + c_sky) / m2, -(c1 + c2) / m2,
    ]);
    let b = DVector::from_row_slice(&[0.0, -1.0, 0.0, c2 / m2]);
    (a, b)
}

/// Solves `A P + P Aᵀ + Q = 0` for the stationary covariance `P` by the Kronecker form
/// `(I ⊗ A + A ⊗ I) vec P = −vec Q`.
///
/// # Errors
/// `A` not square, `Q` of another size, or a singular Kronecker matrix (`A` not Hurwitz).
pub fn lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    if a.ncols() != n || q.shape() != (n, n) {
        return Err(VehicleError::Settings("lyapunov: A must be square and Q the same size".into()));
    }
    let id = DMatrix::<f64>::identity(n, n);
    let k = id.kronecker(a) + a.kronecker(&id);
    let rhs = DVector::from_iterator(n * n, q.iter().map(|v| -v));
    let x = k
        .lu()
        .solve(&rhs)
        .ok_or_else(|| VehicleError::Settings("lyapunov: singular system (A is not stable)".into()))?;
    let p = DMatrix::from_column_slice(n, n, x.as_slice());
    Ok((&p + p.transpose()) * 0.5)
}

/// Stationary RMS responses of the passive quarter car to a white-noise road velocity of
/// two-sided intensity `q` [m²/s] (`E[ż_r(t) ż_r(s)] = q δ(t − s)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WhiteNoiseRms {
    /// RMS suspension travel [m].
    pub travel_m: f64,
    /// RMS tyre deflection x2 − z_r (road holding) [m].
    pub road_holding_m: f64,
    /// RMS sprung velocity [m/s].
    pub body_velocity_m_s: f64,
    /// RMS sprung acceleration [m/s²].
    pub body_acc_m_s2: f64,
}

/// Exact stationary RMS values under white-noise road velocity.
///
/// # Errors
/// See [`lyapunov`].
pub fn white_noise_rms(car: &QuarterCar, q: f64) -> Result<WhiteNoiseRms> {
    white_noise_rms_sky(car, 0.0, q)
}

/// Exact stationary RMS values of the active-skyhook car (`c_sky = 0`: the passive car).
///
/// # Errors
/// See [`lyapunov`].
pub fn white_noise_rms_sky(car: &QuarterCar, c_sky: f64, q: f64) -> Result<WhiteNoiseRms> {
    let (a, b) = state_space_sky(car, c_sky);
    let p = lyapunov(&a, &(&b * b.transpose() * q))?;
    let c = DVector::from_row_slice(&[
        -car.k_s_n_m / car.m_s_kg,
        0.0,
        -(car.c_s_n_s_m + c_sky) / car.m_s_kg,
        car.c_s_n_s_m / car.m_s_kg,
    ]);
    let var_a = (c.transpose() * &p * &c)[(0, 0)];
    Ok(WhiteNoiseRms {
        travel_m: p[(0, 0)].sqrt(),
        road_holding_m: p[(1, 1)].sqrt(),
        body_velocity_m_s: p[(2, 2)].sqrt(),
        body_acc_m_s2: var_a.sqrt(),
    })
}
