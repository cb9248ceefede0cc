//! Bounded Levenberg-Marquardt with Marquardt scaling and inference statistics.

use nalgebra::{DMatrix, DVector};
use statrs::distribution::{ContinuousCDF as _, StudentsT};

use mrlab_core::{Cost, IterState, Observe};

use crate::{FitError, Result};

/// A least-squares problem: residuals `r(p)` and optionally their Jacobian.
pub trait Problem {
    /// Number of parameters.
    fn n_params(&self) -> usize;
    /// Number of residuals.
    fn n_residuals(&self) -> usize;
    /// Fills `r` with the residuals at `p`.
    fn residuals(&self, p: &[f64], r: &mut [f64]);
    /// Fills `j` (`n_residuals x n_params`) with `∂r_i/∂p_k`. The default uses central
    /// differences with step `h_k = eps^(1/3) * max(|p_k|, 1e-3)`.
    fn jacobian(&self, p: &[f64], j: &mut DMatrix<f64>) {
        numeric_jacobian(self, p, j);
    }
}

/// Central-difference Jacobian.
pub fn numeric_jacobian<P: Problem + ?Sized>(prob: &P, p: &[f64], j: &mut DMatrix<f64>) {
    let m = prob.n_residuals();
    let mut pp = p.to_vec();
    let mut rp = vec![0.0; m];
    let mut rm = vec![0.0; m];
    for k in 0..p.len() {
        central_column(prob, &mut pp, k, &mut rp, &mut rm);
        for i in 0..m {
            j[(i, k)] = rp[i];
        }
    }
}

/// Column `k` of the central-difference Jacobian at `pp` (restored on return), left in `rp`.
fn central_column<P: Problem + ?Sized>(prob: &P, pp: &mut [f64], k: usize, rp: &mut [f64], rm: &mut [f64]) {
    let pk = pp[k];
    let h = f64::EPSILON.cbrt() * pk.abs().max(1e-3);
    pp[k] = pk + h;
    prob.residuals(pp, rp);
    pp[k] = pk - h;
    prob.residuals(pp, rm);
    pp[k] = pk;
    for (a, b) in rp.iter_mut().zip(rm.iter()) {
        *a = (*a - b) / (2.0 * h);
    }
}

/// [`numeric_jacobian`] with its columns computed on every core: the same steps and arithmetic,
/// so the same matrix bit for bit, in about 1 / cores of the time when a residual evaluation is
/// expensive (a damper simulation). A worker that panics is re-run on the calling thread, so the
/// panic surfaces there as it would serially.
pub fn parallel_numeric_jacobian<P: Problem + Sync + ?Sized>(prob: &P, p: &[f64], j: &mut DMatrix<f64>) {
    let m = prob.n_residuals();
    let cols = mrlab_core::par::par_map(
        p.len(),
        |k| {
            let (mut pp, mut rp, mut rm) = (p.to_vec(), vec![0.0; m], vec![0.0; m]);
            central_column(prob, &mut pp, k, &mut rp, &mut rm);
            rp
        },
        &mut mrlab_core::NullProgress,
    );
    match cols {
        Ok(cols) => {
            for (k, c) in cols.iter().enumerate() {
                for i in 0..m {
                    j[(i, k)] = c[i];
                }
            }
        }
        Err(_) => numeric_jacobian(prob, p, j),
    }
}

/// Settings of [`levenberg_marquardt`].
#[derive(Debug, Clone, PartialEq)]
pub struct LmSettings {
    /// Maximum number of iterations.
    pub max_iter: usize,
    /// Stop when the relative reduction of the sum of squares is below this.
    pub ftol: f64,
    /// Stop when the relative step is below this.
    pub xtol: f64,
    /// Stop when the scaled gradient is below this.
    pub gtol: f64,
    /// Lower bounds (`-inf` for none).
    pub lower: Vec<f64>,
    /// Upper bounds (`+inf` for none).
    pub upper: Vec<f64>,
    /// Confidence level of the reported intervals.
    pub confidence: f64,
}

impl LmSettings {
    /// Unbounded settings with tight tolerances.
    pub fn new(n_params: usize) -> Self {
        Self {
            max_iter: 2000,
            ftol: 1e-15,
            xtol: 1e-15,
            gtol: 1e-15,
            lower: vec![f64::NEG_INFINITY; n_params],
            upper: vec![f64::INFINITY; n_params],
            confidence: 0.95,
        }
    }

    /// Sets bounds.
    pub fn with_bounds(mut self, lower: Vec<f64>, upper: Vec<f64>) -> Self {
        self.lower = lower;
        self.upper = upper;
        self
    }
}

/// Why the iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// Relative reduction of the sum of squares below `ftol`.
    SmallReduction,
    /// Relative step below `xtol`.
    SmallStep,
    /// Gradient below `gtol`.
    SmallGradient,
    /// Residuals are zero.
    ExactFit,
    /// `max_iter` reached.
    MaxIterations,
}

/// A least-squares [`Problem`] seen as a scalar [`Cost`] (its sum of squares), so a global
/// optimiser (PSO, differential evolution) can search the very problem that
/// [`levenberg_marquardt`] then refines.
#[derive(Debug, Clone, Copy)]
pub struct SumOfSquares<'a, P: ?Sized>(pub &'a P);

impl<P: Problem + ?Sized> Cost for SumOfSquares<'_, P> {
    fn cost(&self, p: &[f64]) -> f64 {
        let mut r = vec![0.0; self.0.n_residuals()];
        self.0.residuals(p, &mut r);
        let s = ssq(&r);
        if s.is_finite() { s } else { f64::INFINITY }
    }
}

/// Result of a fit, with inference statistics from the Jacobian at the solution.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FitReport {
    /// Estimated parameters.
    pub params: Vec<f64>,
    /// Standard errors (`NaN` for parameters fixed at a bound).
    pub std_errors: Vec<f64>,
    /// Confidence intervals `(lo, hi)` at `confidence`.
    pub intervals: Vec<(f64, f64)>,
    /// Covariance matrix (row-major, `n x n`), `s² (JᵀJ)⁻¹`.
    pub covariance: Vec<Vec<f64>>,
    /// Residual sum of squares.
    pub ssr: f64,
    /// Residual degrees of freedom (`m - n_free`).
    pub dof: usize,
    /// Residual standard deviation `sqrt(ssr / dof)`.
    pub residual_sd: f64,
    /// Parameters that ended on a bound.
    pub at_bound: Vec<bool>,
    /// Iterations used.
    pub iterations: usize,
    /// Why it stopped.
    pub termination: Termination,
    /// Confidence level of `intervals`.
    pub confidence: f64,
}

fn ssq(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Minimises `Σ r_i(p)²` from `p0` within bounds.
///
/// Each step solves the damped system `[J; sqrt(λ) D] δ = [-r; 0]` by QR (no normal equations),
/// with Marquardt's scaling `D = diag(JᵀJ)` (kept monotone, as in MINPACK) and Nielsen's update of
/// `λ`. Steps are projected onto the bounds. After convergence a Gauss-Newton polish runs while
/// it lowers the sum of squares. Covariance is `s² (JᵀJ)⁻¹` over the free parameters (via the
/// SVD of `J`), intervals use Student's t with `m - n_free` degrees of freedom.
///
/// # Errors
/// [`FitError::Dimensions`] for inconsistent sizes, [`FitError::NonFinite`] when the residuals
/// are not finite at the start, [`FitError::TooFewPoints`] when `m <= n`.
pub fn levenberg_marquardt<P: Problem + ?Sized>(
    prob: &P,
    p0: &[f64],
    s: &LmSettings,
    obs: &mut dyn Observe,
) -> Result<FitReport> {
    let n = prob.n_params();
    let m = prob.n_residuals();
    if p0.len() != n || s.lower.len() != n || s.upper.len() != n {
        return Err(FitError::Dimensions(format!(
            "{n} parameters, {} start values, {} / {} bounds",
            p0.len(),
            s.lower.len(),
            s.upper.len()
        )));
    }
    if m <= n {
        return Err(FitError::TooFewPoints { points: m, params: n });
    }
    let clamp = |p: &mut [f64]| {
        for k in 0..n {
            p[k] = p[k].clamp(s.lower[k], s.upper[k]);
        }
    };
    let mut p = p0.to_vec();
    clamp(&mut p);
    let mut r = vec![0.0; m];
    prob.residuals(&p, &mut r);
    // residual vectors evaluated outside the Jacobians, and Jacobians (a numerical one costs
    // 2n residual vectors more; the observer is told both)
    let mut evaluations = 1usize;
    let mut jacobians = 1usize;
    if r.iter().any(|v| !v.is_finite()) {
        return Err(FitError::NonFinite { at: p.clone() });
    }
    let mut f = ssq(&r);
    let mut j = DMatrix::zeros(m, n);
    prob.jacobian(&p, &mut j);
    let mut d = vec![0.0f64; n];
    let mut lambda = -1.0;
    let mut nu = 2.0;
    let mut iter = 0;
    let mut p_new = vec![0.0; n];
    let mut r_new = vec![0.0; m];
    let termination;
    loop {
        if f == 0.0 {
            termination = Termination::ExactFit;
            break;
        }
        if iter >= s.max_iter {
            termination = Termination::MaxIterations;
            break;
        }
        iter += 1;
        // scaling and gradient
        for k in 0..n {
            let c = j.column(k).norm_squared();
            d[k] = d[k].max(c).max(1e-300);
        }
        let rv = DVector::from_column_slice(&r);
        let g = j.transpose() * &rv;
        let gmax = (0..n).map(|k| (g[k] / (d[k].sqrt() * f.sqrt())).abs()).fold(0.0, f64::max);
        if gmax <= s.gtol {
            termination = Termination::SmallGradient;
            break;
        }
        if lambda < 0.0 {
            lambda = 1e-3;
        }
        // damped step by QR of the augmented matrix
        let mut a = DMatrix::zeros(m + n, n);
        a.view_mut((0, 0), (m, n)).copy_from(&j);
        for k in 0..n {
            a[(m + k, k)] = (lambda * d[k]).sqrt();
        }
        let mut b = DVector::zeros(m + n);
        for i in 0..m {
            b[i] = -r[i];
        }
        let Some(delta) = lstsq(&a, &b) else {
            lambda *= nu;
            nu *= 2.0;
            continue;
        };
        for k in 0..n {
            p_new[k] = p[k] + delta[k];
        }
        clamp(&mut p_new);
        let step: Vec<f64> = (0..n).map(|k| p_new[k] - p[k]).collect();
        prob.residuals(&p_new, &mut r_new);
        evaluations += 1;
        let f_new = if r_new.iter().all(|v| v.is_finite()) { ssq(&r_new) } else { f64::INFINITY };
        // predicted reduction of the linearised model for the (projected) step
        let sv = DVector::from_column_slice(&step);
        let jd = &j * &sv;
        let pred = f - (&rv + &jd).norm_squared();
        let rho = if pred > 0.0 { (f - f_new) / pred } else { -1.0 };
        let step_norm = sv.norm();
        let p_norm = p.iter().map(|v| v * v).sum::<f64>().sqrt();
        if f_new < f {
            let rel = (f - f_new) / f;
            p.copy_from_slice(&p_new);
            r.copy_from_slice(&r_new);
            f = f_new;
            prob.jacobian(&p, &mut j);
            jacobians += 1;
            lambda *= (1.0 / 3.0f64).max(1.0 - (2.0 * rho - 1.0).powi(3));
            nu = 2.0;
            obs.observe(&IterState {
                solver: "lm",
                iter,
                cost: f,
                best: &p,
                evaluations,
                detail: &[("lambda", lambda), ("jacobians", jacobians as f64)],
            });
            if rel <= s.ftol && pred / f.max(f64::MIN_POSITIVE) <= s.ftol {
                termination = Termination::SmallReduction;
                break;
            }
            if step_norm <= s.xtol * (p_norm + s.xtol) {
                termination = Termination::SmallStep;
                break;
            }
        } else {
            if step_norm <= s.xtol * (p_norm + s.xtol) {
                termination = Termination::SmallStep;
                break;
            }
            lambda *= nu;
            nu *= 2.0;
            if !lambda.is_finite() || lambda > 1e300 {
                termination = Termination::SmallStep;
                break;
            }
        }
    }
    // Gauss-Newton polish on the free parameters
    for _ in 0..20 {
        let free: Vec<usize> = (0..n).filter(|&k| !(p[k] <= s.lower[k] || p[k] >= s.upper[k])).collect();
        if free.is_empty() {
            break;
        }
        let jf = DMatrix::from_fn(m, free.len(), |i, c| j[(i, free[c])]);
        let b = DVector::from_iterator(m, r.iter().map(|v| -v));
        let Some(delta) = lstsq(&jf, &b) else { break };
        p_new.copy_from_slice(&p);
        for (c, &k) in free.iter().enumerate() {
            p_new[k] += delta[c];
        }
        clamp(&mut p_new);
        prob.residuals(&p_new, &mut r_new);
        let f_new = ssq(&r_new);
        if !(f_new < f) {
            break;
        }
        let gain = (f - f_new) / f;
        p.copy_from_slice(&p_new);
        r.copy_from_slice(&r_new);
        f = f_new;
        prob.jacobian(&p, &mut j);
        if gain <= 1e-15 {
            break;
        }
    }
    Ok(inference(&p, &j, f, m, s, iter, termination))
}

/// Least squares `min ‖A x − b‖` by Householder QR; `None` when `A` is rank deficient.
pub(crate) fn lstsq(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    let n = a.ncols();
    let qr = a.clone().qr();
    let qtb = qr.q().transpose() * b;
    let r = qr.r();
    let rmax = (0..n).map(|k| r[(k, k)].abs()).fold(0.0, f64::max);
    if (0..n).any(|k| r[(k, k)].abs() <= rmax * 1e-15) {
        return None;
    }
    r.solve_upper_triangular(&qtb.rows(0, n).into_owned())
}

fn inference(
    p: &[f64],
    j: &DMatrix<f64>,
    ssr: f64,
    m: usize,
    s: &LmSettings,
    iterations: usize,
    termination: Termination,
) -> FitReport {
    let n = p.len();
    let at_bound: Vec<bool> = (0..n).map(|k| p[k] <= s.lower[k] || p[k] >= s.upper[k]).collect();
    let free: Vec<usize> = (0..n).filter(|&k| !at_bound[k]).collect();
    let dof = m - free.len();
    let s2 = if dof > 0 { ssr / dof as f64 } else { f64::NAN };
    let mut cov = vec![vec![f64::NAN; n]; n];
    if !free.is_empty() {
        let jf = DMatrix::from_fn(m, free.len(), |i, c| j[(i, free[c])]);
        // (JᵀJ)⁻¹ = V Σ⁻² Vᵀ from the SVD of J (stable for ill-conditioned problems)
        let svd = jf.svd(false, true);
        if let Some(vt) = svd.v_t {
            let smax = svd.singular_values.max();
            let k = free.len();
            let mut inv = DMatrix::zeros(k, k);
            for a in 0..k {
                for b in 0..k {
                    let mut acc = 0.0;
                    for q in 0..k {
                        let sv = svd.singular_values[q];
                        if sv > smax * 1e-14 {
                            acc += vt[(q, a)] * vt[(q, b)] / (sv * sv);
                        }
                    }
                    inv[(a, b)] = acc * s2;
                }
            }
            for (a, &ka) in free.iter().enumerate() {
                for (b, &kb) in free.iter().enumerate() {
                    cov[ka][kb] = inv[(a, b)];
                }
            }
        }
    }
    let std_errors: Vec<f64> = (0..n).map(|k| cov[k][k].sqrt()).collect();
    let t = if dof > 0 {
        StudentsT::new(0.0, 1.0, dof as f64).map(|d| d.inverse_cdf(0.5 + s.confidence / 2.0)).unwrap_or(f64::NAN)
    } else {
        f64::NAN
    };
    let intervals = (0..n).map(|k| (p[k] - t * std_errors[k], p[k] + t * std_errors[k])).collect();
    FitReport {
        params: p.to_vec(),
        std_errors,
        intervals,
        covariance: cov,
        ssr,
        dof,
        residual_sd: s2.sqrt(),
        at_bound,
        iterations,
        termination,
        confidence: s.confidence,
    }
}
