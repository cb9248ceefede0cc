//! Response transforms and the Box-Cox analysis.

use serde::{Deserialize, Serialize};

use crate::{DoeError, Result, t_q};

/// A response transform.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Transform {
    /// y.
    None,
    /// log10 y.
    Log10,
    /// ln y.
    Ln,
    /// √y.
    Sqrt,
    /// 1/y.
    Inverse,
    /// y^λ.
    Power(f64),
    /// (y^λ − 1)/λ (ln y at λ = 0).
    BoxCox(f64),
}

impl std::str::FromStr for Transform {
    type Err = String;

    /// Parses `none`, `log10` (or `log`), `ln`, `sqrt`, `inverse`, `power:L`, `boxcox:L`.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let s = s.trim();
        let (k, v) = s.split_once(':').map_or((s, None), |(a, b)| (a, Some(b)));
        let num = || {
            v.and_then(|x| x.trim().parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("transform '{s}': expected a finite number after ':'"))
        };
        Ok(match k.to_ascii_lowercase().as_str() {
            "none" => Self::None,
            "log10" | "log" => Self::Log10,
            "ln" => Self::Ln,
            "sqrt" => Self::Sqrt,
            "inverse" => Self::Inverse,
            "power" => Self::Power(num()?),
            "boxcox" | "box-cox" => Self::BoxCox(num()?),
            _ => {
                return Err(format!(
                    "unknown transform '{s}': expected none, log10, ln, sqrt, inverse, power:L or boxcox:L"
                ));
            }
        })
    }
}

impl Transform {
    /// Applies the transform.
    ///
    /// # Errors
    /// Non-positive values for log, power and Box-Cox; negative for sqrt; zero for inverse.
    pub fn apply(self, y: &[f64]) -> Result<Vec<f64>> {
        let need_pos = matches!(self, Self::Log10 | Self::Ln | Self::BoxCox(_) | Self::Power(_));
        if need_pos && y.iter().any(|v| *v <= 0.0) {
            return Err(DoeError::Data(format!("{self:?} needs positive responses")));
        }
        if matches!(self, Self::Sqrt) && y.iter().any(|v| *v < 0.0) {
            return Err(DoeError::Data("sqrt needs non-negative responses".into()));
        }
        Ok(y.iter()
            .map(|&v| match self {
                Self::None => v,
                Self::Log10 => v.log10(),
                Self::Ln => v.ln(),
                Self::Sqrt => v.sqrt(),
                Self::Inverse => 1.0 / v,
                Self::Power(l) => v.powf(l),
                Self::BoxCox(l) => {
                    if l.abs() < 1e-12 {
                        v.ln()
                    } else {
                        (v.powf(l) - 1.0) / l
                    }
                }
            })
            .collect())
    }

    /// Back-transform of a transformed value.
    pub fn inverse(self, z: f64) -> f64 {
        match self {
            Self::None => z,
            Self::Log10 => 10f64.powf(z),
            Self::Ln => z.exp(),
            Self::Sqrt => z * z,
            Self::Inverse => 1.0 / z,
            Self::Power(l) => z.powf(1.0 / l),
            Self::BoxCox(l) => {
                if l.abs() < 1e-12 {
                    z.exp()
                } else {
                    (l * z + 1.0).powf(1.0 / l)
                }
            }
        }
    }

    /// Display name.
    pub fn name(self) -> String {
        match self {
            Self::None => "none".into(),
            Self::Log10 => "log10".into(),
            Self::Ln => "ln".into(),
            Self::Sqrt => "square root".into(),
            Self::Inverse => "inverse".into(),
            Self::Power(l) => format!("power {l}"),
            Self::BoxCox(l) => format!("Box-Cox λ = {l}"),
        }
    }
}

/// Box-Cox analysis over a λ grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoxCox {
    /// λ grid.
    pub lambdas: Vec<f64>,
    /// ln(SSE(λ)) of the normalised transform `(y^λ − 1)/(λ ẏ^(λ−1))`.
    pub ln_sse: Vec<f64>,
    /// λ minimising SSE.
    pub best: f64,
    /// 95 % interval: λ with SSE ≤ SSE_min (1 + t²/df).
    pub ci95: (f64, f64),
    /// Suggested standard transform (the simplest λ in {−1, −0.5, 0, 0.5, 1, 2} inside the interval, nearest the optimum).
    pub suggested: f64,
    /// Set when the optimum lies on the edge of the searched range: the true optimum may lie
    /// outside it, so the interval is open and no transform is suggested (`suggested` is then
    /// the edge value, kept for the profile plot only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
}

impl BoxCox {
    /// The transform to suggest: none when the optimum is on the searched range's edge.
    pub fn suggestion(&self) -> Option<f64> {
        self.warning.is_none().then_some(self.suggested)
    }
}

/// Box-Cox analysis: for each λ the normalised transform is fitted with `sse_of` (which fits
/// the model and returns its residual SS); the interval follows Box & Cox via
/// `SSE* = SSE_min (1 + t²_{0.025,df}/df)` (Montgomery, *Design and Analysis of Experiments*).
///
/// # Errors
/// Non-positive responses, or failures of `sse_of`.
pub fn box_cox(y: &[f64], df_resid: usize, mut sse_of: impl FnMut(&[f64]) -> Result<f64>) -> Result<BoxCox> {
    if y.iter().any(|v| *v <= 0.0) {
        return Err(DoeError::Data("Box-Cox needs positive responses".into()));
    }
    let gm = (y.iter().map(|v| v.ln()).sum::<f64>() / y.len() as f64).exp();
    let lambdas: Vec<f64> = (0..=120).map(|i| -3.0 + i as f64 * 0.05).collect();
    let mut sse = Vec::with_capacity(lambdas.len());
    for &l in &lambdas {
        let z: Vec<f64> = if l.abs() < 1e-12 {
            y.iter().map(|v| gm * v.ln()).collect()
        } else {
            y.iter().map(|v| (v.powf(l) - 1.0) / (l * gm.powf(l - 1.0))).collect()
        };
        sse.push(sse_of(&z)?);
    }
    let (imin, &smin) =
        sse.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).ok_or_else(|| DoeError::Data("empty grid".into()))?;
    let t = t_q(0.95, df_resid as f64);
    let limit = smin * (1.0 + t * t / df_resid as f64);
    let inside: Vec<f64> = lambdas.iter().zip(&sse).filter(|(_, s)| **s <= limit).map(|(l, _)| *l).collect();
    let ci95 = (inside.first().copied().unwrap_or(f64::NAN), inside.last().copied().unwrap_or(f64::NAN));
    let best = lambdas[imin];
    let suggested = [1.0, 0.0, 0.5, -0.5, -1.0, 2.0]
        .iter()
        .copied()
        .filter(|s| *s >= ci95.0 - 1e-9 && *s <= ci95.1 + 1e-9)
        .min_by(|a, b| (a - best).abs().total_cmp(&(b - best).abs()))
        .unwrap_or(best);
    let (lo, hi) = (lambdas[0], lambdas[lambdas.len() - 1]);
    let warning = (imin == 0 || imin + 1 == lambdas.len()).then(|| {
        format!(
            "Box-Cox: the optimum λ = {best:.2} is on the edge of the searched range {lo}…{hi}; the \
            response may need a transform outside it (or none helps): no transform suggested"
        )
    });
    Ok(BoxCox { lambdas, ln_sse: sse.iter().map(|s| s.ln()).collect(), best, ci95, suggested, warning })
}
