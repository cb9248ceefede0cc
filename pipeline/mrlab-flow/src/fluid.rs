//! Constitutive laws of the MR fluid and its field-dependent yield stress.
//!
//! A fully developed gap flow knows its stress exactly (from the momentum balance), so every law
//! is used in its inverse form: the shear rate γ̇(τ) a stress produces. The piecewise-linear laws
//! (Newtonian, Bingham, bi-viscous) expose their pieces, which the exact solver integrates in
//! closed form.

use crate::{FlowError, Result};

/// A generalised Newtonian fluid law at one field strength. Stresses in Pa, viscosities in Pa·s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// τ = μ γ̇.
    Newtonian {
        /// Viscosity.
        viscosity_pa_s: f64,
    },
    /// Rigid below the yield stress, τ = τ_y sgn γ̇ + μ_p γ̇ above.
    Bingham {
        /// Yield stress τ_y.
        yield_stress_pa: f64,
        /// Plastic viscosity μ_p.
        plastic_viscosity_pa_s: f64,
    },
    /// τ = (τ_y + K |γ̇|ⁿ) sgn γ̇ above the yield stress, rigid below.
    HerschelBulkley {
        /// Yield stress τ_y.
        yield_stress_pa: f64,
        /// Consistency K [Pa·sⁿ].
        consistency_pa_sn: f64,
        /// Flow index n.
        flow_index: f64,
    },
    /// Eq. 7.6: a very viscous pre-yield branch τ = μ_pre γ̇ up to the critical shear rate
    /// γ̇_c = τ_y / (μ_pre − μ_p), then τ = τ_y sgn γ̇ + μ_p γ̇ (continuous at γ̇_c). This is also
    /// OpenFOAM's Herschel-Bulkley model with n = 1 and its viscosity cap ν₀ = μ_pre / ρ.
    BiViscous {
        /// Yield stress τ_y (the intercept of the post-yield line).
        yield_stress_pa: f64,
        /// Post-yield (plastic) viscosity μ_p.
        plastic_viscosity_pa_s: f64,
        /// Pre-yield viscosity μ_pre (> μ_p).
        pre_yield_viscosity_pa_s: f64,
    },
}

/// One piece of a law between two stress levels: γ̇ = a τ + b (affine), or the
/// Herschel-Bulkley branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Piece {
    /// γ̇ = a τ + b.
    Affine { a: f64, b: f64 },
    /// γ̇ = s ((|τ| − τ_y)/K)^(1/n), s = sgn τ.
    Power { tau_y: f64, k: f64, n: f64 },
}

impl Piece {
    pub(crate) fn rate(&self, tau: f64) -> f64 {
        match *self {
            Piece::Affine { a, b } => a * tau + b,
            Piece::Power { tau_y, k, n } => {
                let e = (tau.abs() - tau_y).max(0.0) / k;
                tau.signum() * e.powf(1.0 / n)
            }
        }
    }
}

/// The yield-stress laws a user may put in place of a damper file's (`mrlab flow simulate
/// --law`): the law's shape; its parameters come from the damper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LawKind {
    /// [`Law::Bingham`].
    Bingham,
    /// [`Law::HerschelBulkley`] (needs a flow index).
    HerschelBulkley,
    /// [`Law::BiViscous`] (a pre-yield viscosity ratio).
    BiViscous,
}

impl mrlab_core::Choice for LawKind {
    const ALL: &'static [Self] = &[Self::Bingham, Self::HerschelBulkley, Self::BiViscous];
    fn name(self) -> &'static str {
        match self {
            Self::Bingham => "bingham",
            Self::HerschelBulkley => "herschel-bulkley",
            Self::BiViscous => "bi-viscous",
        }
    }
    fn aliases(self) -> &'static [&'static str] {
        match self {
            Self::Bingham => &[],
            Self::HerschelBulkley => &["hb"],
            Self::BiViscous => &["biviscous"],
        }
    }
    fn about(self) -> &'static str {
        match self {
            Self::Bingham => "τ = τ_y + μ_p γ̇",
            Self::HerschelBulkley => "τ = τ_y + K γ̇ⁿ (with --flow-index)",
            Self::BiViscous => "a pre-yield viscosity below τ_y (with --pre-yield-ratio)",
        }
    }
}

mrlab_core::choice_display_from_str!(LawKind);

impl Law {
    /// Checks the parameters (finite, positive viscosities, non-negative yield stress).
    ///
    /// # Errors
    /// [`FlowError::Config`] naming the parameter.
    pub fn validate(&self, file: &str, field: &str) -> Result<()> {
        let bad = |what: &str, msg: &str| {
            Err(FlowError::Config { file: file.into(), field: format!("{field}.{what}"), message: msg.into() })
        };
        // physical ranges, not only signs: a viscosity of 1e308 Pa s is no fluid and overflows
        // the gap solvers (bitumen is about 1e8 Pa s at room temperature, glass far above)
        let pos = |v: f64| v.is_finite() && v > 0.0 && v <= MAX_VISCOSITY_PA_S;
        let nonneg = |v: f64| v.is_finite() && (0.0..=MAX_YIELD_STRESS_PA).contains(&v);
        match *self {
            Law::Newtonian { viscosity_pa_s } => {
                if !pos(viscosity_pa_s) {
                    return bad("viscosity_pa_s", "expected a positive viscosity of at most 1e6 Pa s");
                }
            }
            Law::Bingham { yield_stress_pa, plastic_viscosity_pa_s } => {
                if !nonneg(yield_stress_pa) {
                    return bad("yield_stress_pa", "expected a non-negative yield stress of at most 1e7 Pa");
                }
                if !pos(plastic_viscosity_pa_s) {
                    return bad("viscosity_pa_s", "expected a positive plastic viscosity of at most 1e6 Pa s");
                }
            }
            Law::HerschelBulkley { yield_stress_pa, consistency_pa_sn, flow_index } => {
                if !nonneg(yield_stress_pa) {
                    return bad("yield_stress_pa", "expected a non-negative yield stress of at most 1e7 Pa");
                }
                if !pos(consistency_pa_sn) {
                    return bad("consistency_pa_sn", "expected a positive consistency of at most 1e6 Pa sⁿ");
                }
                if !(flow_index.is_finite() && (0.1..=3.0).contains(&flow_index)) {
                    return bad("flow_index", "expected a flow index between 0.1 and 3");
                }
            }
            Law::BiViscous { yield_stress_pa, plastic_viscosity_pa_s, pre_yield_viscosity_pa_s } => {
                if !nonneg(yield_stress_pa) {
                    return bad("yield_stress_pa", "expected a non-negative yield stress of at most 1e7 Pa");
                }
                if !pos(plastic_viscosity_pa_s) {
                    return bad("viscosity_pa_s", "expected a positive plastic viscosity of at most 1e6 Pa s");
                }
                if !(pre_yield_viscosity_pa_s.is_finite()
                    && pre_yield_viscosity_pa_s > plastic_viscosity_pa_s
                    && pre_yield_viscosity_pa_s <= 1e6 * MAX_VISCOSITY_PA_S)
                {
                    return bad(
                        "pre_yield_viscosity_ratio",
                        "expected a pre-yield viscosity above the plastic viscosity and at most 1e12 Pa s",
                    );
                }
            }
        }
        Ok(())
    }

    /// The yield stress (0 for a Newtonian fluid).
    pub fn yield_stress_pa(&self) -> f64 {
        match *self {
            Law::Newtonian { .. } => 0.0,
            Law::Bingham { yield_stress_pa, .. }
            | Law::HerschelBulkley { yield_stress_pa, .. }
            | Law::BiViscous { yield_stress_pa, .. } => yield_stress_pa,
        }
    }

    /// The stress levels |τ| where the law changes piece.
    pub(crate) fn breakpoints(&self) -> Vec<f64> {
        match *self {
            Law::Newtonian { .. } => Vec::new(),
            Law::Bingham { yield_stress_pa, .. } | Law::HerschelBulkley { yield_stress_pa, .. } => {
                if yield_stress_pa > 0.0 { vec![yield_stress_pa] } else { Vec::new() }
            }
            Law::BiViscous { .. } => {
                let tc = self.critical_stress_pa();
                if tc > 0.0 { vec![tc] } else { Vec::new() }
            }
        }
    }

    /// Bi-viscous: the stress at the critical shear rate, τ_c = τ_y μ_pre / (μ_pre − μ_p).
    /// Bingham and Herschel-Bulkley: τ_y.
    pub fn critical_stress_pa(&self) -> f64 {
        match *self {
            Law::BiViscous { yield_stress_pa, plastic_viscosity_pa_s, pre_yield_viscosity_pa_s } => {
                yield_stress_pa * pre_yield_viscosity_pa_s / (pre_yield_viscosity_pa_s - plastic_viscosity_pa_s)
            }
            _ => self.yield_stress_pa(),
        }
    }

    /// The piece that holds at stress `tau` (chosen by its value, away from breakpoints).
    pub(crate) fn piece(&self, tau: f64) -> Piece {
        let s = tau.signum();
        match *self {
            Law::Newtonian { viscosity_pa_s } => Piece::Affine { a: 1.0 / viscosity_pa_s, b: 0.0 },
            Law::Bingham { yield_stress_pa, plastic_viscosity_pa_s } => {
                if tau.abs() <= yield_stress_pa && yield_stress_pa > 0.0 {
                    Piece::Affine { a: 0.0, b: 0.0 }
                } else {
                    Piece::Affine { a: 1.0 / plastic_viscosity_pa_s, b: -s * yield_stress_pa / plastic_viscosity_pa_s }
                }
            }
            Law::HerschelBulkley { yield_stress_pa, consistency_pa_sn, flow_index } => {
                if tau.abs() <= yield_stress_pa && yield_stress_pa > 0.0 {
                    Piece::Affine { a: 0.0, b: 0.0 }
                } else if (flow_index - 1.0).abs() < 1e-12 {
                    Piece::Affine { a: 1.0 / consistency_pa_sn, b: -s * yield_stress_pa / consistency_pa_sn }
                } else {
                    Piece::Power { tau_y: yield_stress_pa, k: consistency_pa_sn, n: flow_index }
                }
            }
            Law::BiViscous { yield_stress_pa, plastic_viscosity_pa_s, pre_yield_viscosity_pa_s } => {
                if tau.abs() <= self.critical_stress_pa() {
                    Piece::Affine { a: 1.0 / pre_yield_viscosity_pa_s, b: 0.0 }
                } else {
                    Piece::Affine { a: 1.0 / plastic_viscosity_pa_s, b: -s * yield_stress_pa / plastic_viscosity_pa_s }
                }
            }
        }
    }

    /// The shear rate γ̇(τ) a stress produces (signed; 0 inside a rigid plug).
    pub fn shear_rate(&self, tau_pa: f64) -> f64 {
        self.piece(tau_pa).rate(tau_pa)
    }

    /// The stress τ(γ̇) at a shear rate (signed); for the rigid laws at γ̇ = 0 the stress is
    /// indeterminate in [−τ_y, τ_y] and 0 is returned.
    pub fn stress(&self, rate_1_s: f64) -> f64 {
        let s = rate_1_s.signum();
        let g = rate_1_s.abs();
        if g == 0.0 {
            return 0.0;
        }
        match *self {
            Law::Newtonian { viscosity_pa_s } => viscosity_pa_s * rate_1_s,
            Law::Bingham { yield_stress_pa, plastic_viscosity_pa_s } => {
                s * (yield_stress_pa + plastic_viscosity_pa_s * g)
            }
            Law::HerschelBulkley { yield_stress_pa, consistency_pa_sn, flow_index } => {
                s * (yield_stress_pa + consistency_pa_sn * g.powf(flow_index))
            }
            Law::BiViscous { yield_stress_pa, plastic_viscosity_pa_s, pre_yield_viscosity_pa_s } => {
                let gc = yield_stress_pa / (pre_yield_viscosity_pa_s - plastic_viscosity_pa_s);
                if g <= gc {
                    pre_yield_viscosity_pa_s * rate_1_s
                } else {
                    s * (yield_stress_pa + plastic_viscosity_pa_s * g)
                }
            }
        }
    }

    /// The same law with a new yield stress (the field changes τ_y only).
    #[must_use]
    pub fn with_yield_stress(&self, tau_y_pa: f64) -> Law {
        match *self {
            Law::Newtonian { .. } => *self,
            Law::Bingham { plastic_viscosity_pa_s, .. } => {
                Law::Bingham { yield_stress_pa: tau_y_pa, plastic_viscosity_pa_s }
            }
            Law::HerschelBulkley { consistency_pa_sn, flow_index, .. } => {
                Law::HerschelBulkley { yield_stress_pa: tau_y_pa, consistency_pa_sn, flow_index }
            }
            Law::BiViscous { plastic_viscosity_pa_s, pre_yield_viscosity_pa_s, .. } => {
                Law::BiViscous { yield_stress_pa: tau_y_pa, plastic_viscosity_pa_s, pre_yield_viscosity_pa_s }
            }
        }
    }

    /// The off-state (no-field) law: the same viscous part, no yield stress.
    #[must_use]
    pub fn off_state(&self) -> Law {
        match *self {
            Law::Newtonian { .. } => *self,
            Law::Bingham { plastic_viscosity_pa_s, .. } | Law::BiViscous { plastic_viscosity_pa_s, .. } => {
                Law::Newtonian { viscosity_pa_s: plastic_viscosity_pa_s }
            }
            Law::HerschelBulkley { consistency_pa_sn, flow_index, .. } => {
                if (flow_index - 1.0).abs() < 1e-12 {
                    Law::Newtonian { viscosity_pa_s: consistency_pa_sn }
                } else {
                    Law::HerschelBulkley { yield_stress_pa: 0.0, consistency_pa_sn, flow_index }
                }
            }
        }
    }

    /// Regularised apparent viscosity μ(γ̇) for the finite-volume solver: Papanastasiou's
    /// exponential regularisation τ_y (1 − e^(−m γ̇)) / γ̇ for the yield term (m in s), the exact
    /// law for the Newtonian and bi-viscous fluids (already regular).
    pub fn apparent_viscosity(&self, rate_abs_1_s: f64, m_s: f64) -> f64 {
        let g = rate_abs_1_s.max(0.0);
        let yield_term =
            |ty: f64| if g * m_s < 1e-8 { ty * m_s * (1.0 - 0.5 * g * m_s) } else { ty * (1.0 - (-m_s * g).exp()) / g };
        match *self {
            Law::Newtonian { viscosity_pa_s } => viscosity_pa_s,
            Law::Bingham { yield_stress_pa, plastic_viscosity_pa_s } => {
                plastic_viscosity_pa_s + yield_term(yield_stress_pa)
            }
            Law::HerschelBulkley { yield_stress_pa, consistency_pa_sn, flow_index } => {
                consistency_pa_sn * g.max(1e-9).powf(flow_index - 1.0) + yield_term(yield_stress_pa)
            }
            Law::BiViscous { pre_yield_viscosity_pa_s, .. } => {
                if g == 0.0 {
                    pre_yield_viscosity_pa_s
                } else {
                    self.stress(g) / g
                }
            }
        }
    }

    /// d|τ|/d|γ̇| of the regularised law (for Newton's method in the finite-volume solver).
    pub fn tangent_viscosity(&self, rate_abs_1_s: f64, m_s: f64) -> f64 {
        let g = rate_abs_1_s.max(0.0);
        let dyield = |ty: f64| ty * m_s * (-m_s * g).exp();
        match *self {
            Law::Newtonian { viscosity_pa_s } => viscosity_pa_s,
            Law::Bingham { yield_stress_pa, plastic_viscosity_pa_s } => {
                plastic_viscosity_pa_s + dyield(yield_stress_pa)
            }
            Law::HerschelBulkley { yield_stress_pa, consistency_pa_sn, flow_index } => {
                consistency_pa_sn * flow_index * g.max(1e-9).powf(flow_index - 1.0) + dyield(yield_stress_pa)
            }
            Law::BiViscous { yield_stress_pa, plastic_viscosity_pa_s, pre_yield_viscosity_pa_s } => {
                let gc = yield_stress_pa / (pre_yield_viscosity_pa_s - plastic_viscosity_pa_s);
                if g <= gc { pre_yield_viscosity_pa_s } else { plastic_viscosity_pa_s }
            }
        }
    }
}

/// The field-dependent yield stress: the flux density in the gap against coil current (a
/// table, interpolated piecewise-linearly, through the origin below its first point) and τ_y(B)
/// as a polynomial (eq. 7.2: τ_y [kPa] = 39.7 B⁴ − 132.4 B³ + 119.1 B² + 10.3 B + 0.1).
#[derive(Debug, Clone, PartialEq)]
pub struct FieldYield {
    /// Coil currents of the table [A], increasing.
    pub current_a: Vec<f64>,
    /// Mean flux density in the active gap at those currents [T].
    pub flux_density_t: Vec<f64>,
    /// τ_y(B) coefficients in Pa, ascending powers of B [T].
    pub yield_poly_pa: Vec<f64>,
}

/// Eq. 7.2 in Pa (ascending powers of B in T).
pub const EQ_7_2_PA: [f64; 5] = [100.0, 10_300.0, 119_100.0, -132_400.0, 39_700.0];

/// τ_y(B) of eq. 7.2 (= eq. 6.5) [Pa] at flux density `b_t` [T].
pub fn eq_7_2_pa(b_t: f64) -> f64 {
    poly(&EQ_7_2_PA, b_t)
}

/// Σ c_k x^k (Horner).
fn poly(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

/// The largest viscosity (plastic viscosity, consistency) a fluid law may have [Pa s].
pub const MAX_VISCOSITY_PA_S: f64 = 1e6;

/// The largest yield stress a field law may give over its table (10 MPa: a hundred times what
/// the strongest MR fluids reach).
pub const MAX_YIELD_STRESS_PA: f64 = 1e7;

impl FieldYield {
    /// Checks the table (same lengths, at least two points, increasing currents, finite values).
    ///
    /// # Errors
    /// [`FlowError::Config`] naming the field.
    pub fn validate(&self, file: &str) -> Result<()> {
        let bad = |f: &str, m: String| {
            Err(FlowError::Config { file: file.into(), field: format!("fluid.field.{f}"), message: m })
        };
        if self.current_a.len() < 2 {
            return bad("current_a", format!("expected at least 2 currents, found {}", self.current_a.len()));
        }
        if self.current_a.len() != self.flux_density_t.len() {
            return bad(
                "flux_density_t",
                format!(
                    "expected {} values (one per current), found {}",
                    self.current_a.len(),
                    self.flux_density_t.len()
                ),
            );
        }
        if self.current_a.windows(2).any(|w| !(w[1] > w[0]))
            || self.current_a.iter().any(|c| !c.is_finite() || *c < 0.0)
        {
            return bad("current_a", "expected non-negative currents in increasing order".into());
        }
        if self.flux_density_t.iter().any(|b| !b.is_finite() || *b < 0.0) {
            return bad("flux_density_t", "expected non-negative flux densities".into());
        }
        if self.yield_poly_pa.is_empty() || self.yield_poly_pa.iter().any(|c| !c.is_finite()) {
            return bad("yield_polynomial_pa", "expected finite polynomial coefficients".into());
        }
        // the law over the table's flux densities must be a yield stress some fluid has
        let b_max = self.flux_density_t.iter().copied().fold(0.0, f64::max);
        for k in 0..=64 {
            let b = b_max * f64::from(k) / 64.0;
            let tau = self.yield_of_flux_pa(b);
            if !(tau.is_finite() && tau.abs() <= MAX_YIELD_STRESS_PA) {
                return bad(
                    "yield_polynomial_pa",
                    format!(
                        "τ_y reaches {tau:.3e} Pa at B = {b:.3} T: expected at most {MAX_YIELD_STRESS_PA:.0e} Pa (MR fluids reach about 1e5 Pa); \
                         check the coefficients' units (Pa, ascending powers of B in T)"
                    ),
                );
            }
        }
        Ok(())
    }

    /// The current range the table covers.
    pub fn current_range_a(&self) -> (f64, f64) {
        (self.current_a.first().copied().unwrap_or(0.0), self.current_a.last().copied().unwrap_or(0.0))
    }

    /// B(I): piecewise-linear in the table, linear to the origin below its first point and
    /// extrapolated along the last segment above it (the caller warns outside the range).
    pub fn flux_density_t(&self, current_a: f64) -> f64 {
        let (c, b) = (&self.current_a, &self.flux_density_t);
        let n = c.len();
        if n == 0 {
            return 0.0;
        }
        if current_a <= c[0] {
            return if c[0] > 0.0 { b[0] * (current_a / c[0]).max(0.0) } else { b[0] };
        }
        let k = c.partition_point(|&x| x < current_a).clamp(1, n - 1);
        let t = (current_a - c[k - 1]) / (c[k] - c[k - 1]);
        b[k - 1] + t * (b[k] - b[k - 1])
    }

    /// τ_y(B) from the polynomial [Pa].
    pub fn yield_of_flux_pa(&self, b_t: f64) -> f64 {
        poly(&self.yield_poly_pa, b_t)
    }

    /// τ_y(B(I)) [Pa].
    pub fn yield_stress_pa(&self, current_a: f64) -> f64 {
        self.yield_of_flux_pa(self.flux_density_t(current_a)).max(0.0)
    }
}
