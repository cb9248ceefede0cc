//! Magnetic materials: linear (μ_r) or a monotone B-H curve.

use crate::{MU0, MagError, Result};

/// A B-H curve: H(B) by monotone cubic Hermite interpolation (Fritsch-Carlson slopes) through
/// the points, starting at the origin, and a straight line of slope 1/μ₀ in H beyond the last
/// point (the material is saturated: dB/dH = μ₀).
#[derive(Debug, Clone, PartialEq)]
pub struct BhCurve {
    b: Vec<f64>,
    h: Vec<f64>,
    /// dH/dB at the points
    m: Vec<f64>,
    /// w = ∫₀^B H db at the points (exact for the interpolant)
    w: Vec<f64>,
}

impl BhCurve {
    /// From points (B [T], H [A/m]); (0, 0) is added when absent.
    ///
    /// # Errors
    /// Fewer than 2 points, non-finite values, B or H not strictly increasing.
    pub fn new(b_t: &[f64], h_a_m: &[f64], name: &str) -> Result<Self> {
        let bad = |m: String| MagError::Config { file: name.into(), field: "B-H curve".into(), message: m };
        if b_t.len() != h_a_m.len() || b_t.len() < 2 {
            return Err(bad(format!(
                "expected at least 2 (B, H) pairs of equal length, found {} B and {} H",
                b_t.len(),
                h_a_m.len()
            )));
        }
        let mut b = b_t.to_vec();
        let mut h = h_a_m.to_vec();
        if b[0] != 0.0 || h[0] != 0.0 {
            b.insert(0, 0.0);
            h.insert(0, 0.0);
        }
        for k in 1..b.len() {
            if !(b[k].is_finite() && h[k].is_finite() && b[k] > b[k - 1] && h[k] > h[k - 1]) {
                return Err(bad(format!("point {k}: B and H must both increase (B = {}, H = {})", b[k], h[k])));
            }
            if let Some(m) = sub_vacuum(b[k], h[k]) {
                return Err(bad(format!(
                    "point {k}: B = {} T at H = {} A/m is μ_r = {m:.4} < 1 (a ferromagnet or an MR fluid has B ≥ μ₀H)",
                    b[k], h[k]
                )));
            }
        }
        // Fritsch-Carlson: secants, harmonic-mean slopes at interior points, limited
        let n = b.len();
        let d: Vec<f64> = (0..n - 1).map(|k| (h[k + 1] - h[k]) / (b[k + 1] - b[k])).collect();
        let mut m = vec![0.0; n];
        m[0] = d[0];
        m[n - 1] = d[n - 2];
        for k in 1..n - 1 {
            m[k] = if d[k - 1] * d[k] <= 0.0 {
                0.0
            } else {
                let (w1, w2) =
                    (2.0 * (b[k + 1] - b[k]) + (b[k] - b[k - 1]), (b[k + 1] - b[k]) + 2.0 * (b[k] - b[k - 1]));
                (w1 + w2) / (w1 / d[k - 1] + w2 / d[k])
            };
        }
        let mut c = Self { b, h, m, w: Vec::new() };
        let mut w = vec![0.0; n];
        for k in 0..n - 1 {
            w[k + 1] = w[k] + c.segment_energy(k, 1.0);
        }
        c.w = w;
        Ok(c)
    }

    /// Carlson's empirical law for carbonyl-iron MR fluids,
    /// B = 1.91 φ^1.133 (1 − e^(−10.97 μ₀ H)) + μ₀ H (J. D. Carlson, Int. J. Mod. Phys. B 19
    /// (2005) 1463), tabulated at `points` fields up to `h_max`.
    ///
    /// # Errors
    /// A volume fraction outside (0, 0.6).
    pub fn carlson(phi: f64, h_max_a_m: f64, points: usize) -> Result<Self> {
        if !(phi > 0.0 && phi < 0.6) {
            return Err(MagError::Config {
                file: "<built-in>".into(),
                field: "volume_fraction".into(),
                message: format!("expected 0 < φ < 0.6, found {phi}"),
            });
        }
        let js = 1.91 * phi.powf(1.133);
        let (bs, hs): (Vec<f64>, Vec<f64>) = (1..=points.max(2))
            .map(|k| {
                // denser at low field, where the curve bends
                let t = k as f64 / points.max(2) as f64;
                let h = h_max_a_m * t * t;
                (js * (1.0 - (-10.97 * MU0 * h).exp()) + MU0 * h, h)
            })
            .unzip();
        Self::new(&bs, &hs, "Carlson MR fluid")
    }

    /// Parses a B-H table: two comma-separated columns, B [T] then H [A/m], one point per line;
    /// lines starting with `#` are comments and a first line that is not numeric is the header.
    /// The origin is added when absent.
    ///
    /// # Errors
    /// [`MagError::Config`] naming `name:line:column` and what was expected: a cell that is not
    /// a number, a line without two columns, B or H not increasing, B < μ₀H (μ_r < 1).
    pub fn parse_csv(text: &str, name: &str) -> Result<Self> {
        let bad = |at: String, m: String| MagError::Config { file: at, field: "B-H table".into(), message: m };
        let (mut b, mut h) = (Vec::new(), Vec::new());
        let mut header_seen = false;
        let mut prev: Option<(f64, f64, usize)> = None;
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let l = raw.trim_end_matches('\r');
            if l.trim().is_empty() || l.trim_start().starts_with('#') {
                continue;
            }
            let cells: Vec<&str> = l.split(',').collect();
            let numeric = cells.first().is_some_and(|c| c.trim().parse::<f64>().is_ok());
            if !numeric && !header_seen && b.is_empty() {
                header_seen = true;
                if cells.len() != 2 {
                    return Err(bad(
                        format!("{name}:{line}:1"),
                        format!("expected a header of two columns (B [T], H [A/m]), found {} columns", cells.len()),
                    ));
                }
                continue;
            }
            if cells.len() != 2 {
                return Err(bad(
                    format!("{name}:{line}:1"),
                    format!("expected two columns, B [T] and H [A/m], found {}", cells.len()),
                ));
            }
            let mut v = [0.0; 2];
            let mut col = 1;
            for (c, cell) in cells.iter().enumerate() {
                v[c] = cell.trim().parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| {
                    bad(
                        format!("{name}:{line}:{col}"),
                        format!(
                            "expected a finite number ({}), found '{}'",
                            if c == 0 { "B in T" } else { "H in A/m" },
                            cell.trim()
                        ),
                    )
                })?;
                col += cell.chars().count() + 1;
            }
            let (bv, hv) = (v[0], v[1]);
            if bv < 0.0 || hv < 0.0 {
                return Err(bad(
                    format!("{name}:{line}:1"),
                    format!("expected B ≥ 0 and H ≥ 0 (the first quadrant of the curve), found B = {bv}, H = {hv}"),
                ));
            }
            if let Some((pb, ph, pl)) = prev
                && !(bv > pb && hv > ph)
            {
                return Err(bad(
                    format!("{name}:{line}:1"),
                    format!(
                        "B and H must both increase: B = {bv} T, H = {hv} A/m after B = {pb} T, H = {ph} A/m on line \
                            {pl} (a B-H curve is monotonic)"
                    ),
                ));
            }
            if let Some(m) = sub_vacuum(bv, hv) {
                return Err(bad(
                    format!("{name}:{line}:1"),
                    format!(
                        "B = {bv} T at H = {hv} A/m is μ_r = {m:.4} < 1: not a magnetic material (a ferromagnet or an \
                            MR fluid has B ≥ μ₀H)"
                    ),
                ));
            }
            prev = Some((bv, hv, line));
            b.push(bv);
            h.push(hv);
        }
        if b.iter().filter(|&&x| x > 0.0).count() < 2 {
            return Err(bad(name.into(), "expected at least two points with B > 0".into()));
        }
        Self::new(&b, &h, name)
    }

    /// Reads a B-H table file ([`BhCurve::parse_csv`]).
    ///
    /// # Errors
    /// I/O, or as [`BhCurve::parse_csv`].
    pub fn read_csv(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| MagError::Io { path: path.display().to_string(), source })?;
        Self::parse_csv(&text, &path.display().to_string())
    }

    /// The curve sampled at `n` + 1 flux densities evenly spaced from 0 to `b_max_t`: (B [T],
    /// H [A/m]), the dense table another code interpolates to solve with the same material.
    pub fn sample(&self, b_max_t: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        let n = n.max(1);
        (0..=n)
            .map(|k| {
                let b = b_max_t * k as f64 / n as f64;
                (b, self.h_and_slope(b).0)
            })
            .unzip()
    }

    /// A 64-bit FNV-1a digest of the points (what identifies a user's table in a sweep's spec).
    pub fn digest(&self) -> u64 {
        let mut x: u64 = 0xcbf2_9ce4_8422_2325;
        for v in self.b.iter().chain(&self.h) {
            for byte in v.to_bits().to_le_bytes() {
                x ^= u64::from(byte);
                x = x.wrapping_mul(0x0100_0000_01b3);
            }
        }
        x
    }

    /// The points (without the added origin if it was absent).
    pub fn points(&self) -> (&[f64], &[f64]) {
        (&self.b, &self.h)
    }

    /// H(B) and dH/dB.
    pub fn h_and_slope(&self, b_t: f64) -> (f64, f64) {
        let b = b_t.abs();
        let n = self.b.len();
        if b >= self.b[n - 1] {
            return (self.h[n - 1] + (b - self.b[n - 1]) / MU0, 1.0 / MU0);
        }
        let k = self.b.partition_point(|&x| x <= b).clamp(1, n - 1) - 1;
        let dx = self.b[k + 1] - self.b[k];
        let t = (b - self.b[k]) / dx;
        let (h00, h10, h01, h11) = (
            2.0 * t.powi(3) - 3.0 * t * t + 1.0,
            t.powi(3) - 2.0 * t * t + t,
            -2.0 * t.powi(3) + 3.0 * t * t,
            t.powi(3) - t * t,
        );
        let h = h00 * self.h[k] + h10 * dx * self.m[k] + h01 * self.h[k + 1] + h11 * dx * self.m[k + 1];
        let (d00, d10, d01, d11) =
            (6.0 * t * t - 6.0 * t, 3.0 * t * t - 4.0 * t + 1.0, -6.0 * t * t + 6.0 * t, 3.0 * t * t - 2.0 * t);
        let dh = (d00 * self.h[k] + d01 * self.h[k + 1]) / dx + d10 * self.m[k] + d11 * self.m[k + 1];
        (h, dh.max(1e-12))
    }

    /// ∫ H db over the first fraction `t` of segment k of the Hermite interpolant.
    fn segment_energy(&self, k: usize, t: f64) -> f64 {
        let dx = self.b[k + 1] - self.b[k];
        let (p00, p10, p01, p11) = (
            t.powi(4) / 2.0 - t.powi(3) + t,
            t.powi(4) / 4.0 - 2.0 * t.powi(3) / 3.0 + t * t / 2.0,
            -t.powi(4) / 2.0 + t.powi(3),
            t.powi(4) / 4.0 - t.powi(3) / 3.0,
        );
        dx * (p00 * self.h[k] + p10 * dx * self.m[k] + p01 * self.h[k + 1] + p11 * dx * self.m[k + 1])
    }

    /// w(B) = ∫₀^B H db, exact for the Hermite interpolant (and the saturated line beyond):
    /// the sums at the points are kept, so one evaluation is a binary search and one segment.
    pub fn energy_density(&self, b_t: f64) -> f64 {
        let b = b_t.abs();
        let n = self.b.len();
        if b >= self.b[n - 1] {
            let db = b - self.b[n - 1];
            return self.w[n - 1] + self.h[n - 1] * db + db * db / (2.0 * MU0);
        }
        let k = self.b.partition_point(|&x| x <= b).clamp(1, n - 1) - 1;
        self.w[k] + self.segment_energy(k, (b - self.b[k]) / (self.b[k + 1] - self.b[k]))
    }

    /// B(H) by inverting H(B) (bisection on the monotone curve).
    pub fn b_of_h(&self, h_a_m: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, self.b[self.b.len() - 1] + MU0 * h_a_m.abs() + 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.h_and_slope(mid).0 < h_a_m.abs() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi) * h_a_m.signum()
    }
}

/// μ_r = B/(μ₀H) when it is below 1 (beyond a relative 1e-9 for rounding), else None.
fn sub_vacuum(b: f64, h: f64) -> Option<f64> {
    (h > 0.0 && b < MU0 * h * (1.0 - 1e-9)).then(|| b / (MU0 * h))
}

/// A material of the model.
#[derive(Debug, Clone, PartialEq)]
pub enum Material {
    /// Constant relative permeability.
    Linear {
        /// μ_r.
        relative_permeability: f64,
    },
    /// A B-H curve.
    Nonlinear(BhCurve),
}

impl Material {
    /// Air, copper, aluminium, non-magnetic steel: μ_r = 1.
    pub const VACUUM: Material = Material::Linear { relative_permeability: 1.0 };

    /// Reluctivity ν = H/B and dν/dB at flux density magnitude `b` [T].
    pub fn nu(&self, b_t: f64) -> (f64, f64) {
        match self {
            Material::Linear { relative_permeability } => (1.0 / (MU0 * relative_permeability), 0.0),
            Material::Nonlinear(c) => {
                let b = b_t.abs();
                if b < 1e-9 {
                    let (_, s) = c.h_and_slope(0.0);
                    return (s, 0.0);
                }
                let (h, dh) = c.h_and_slope(b);
                (h / b, (dh * b - h) / (b * b))
            }
        }
    }

    /// True for a B-H curve.
    pub fn is_nonlinear(&self) -> bool {
        matches!(self, Material::Nonlinear(_))
    }
}
