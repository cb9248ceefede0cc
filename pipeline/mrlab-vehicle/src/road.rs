//! Road profiles: ISO 8608 random roads (filtered white noise, eq. 8.4, and harmonic
//! superposition), correlated left/right tracks and wheelbase delay, and measured roads
//! (OpenCRG files, CSV profiles).

use std::path::Path;

use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, StandardNormal};
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use serde::{Deserialize, Serialize};

use crate::{Result, VehicleError};

/// Reference spatial frequency of ISO 8608 [cycles/m].
pub const N0: f64 = 0.1;
/// Lower cut-off spatial frequency of the filtered-white-noise road (He et al. 2008) [cycles/m].
pub const N00: f64 = 0.011;

/// ISO 8608 road classes with the geometric-mean displacement PSD Gd(n0) [m³] at n0 = 0.1 cycles/m.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
pub enum RoadClass {
    /// 16e-6 m³, very good.
    A,
    /// 64e-6 m³, good.
    B,
    /// 256e-6 m³, average.
    C,
    /// 1024e-6 m³, poor.
    D,
    /// 4096e-6 m³, very poor.
    E,
    /// 16384e-6 m³.
    F,
    /// 65536e-6 m³.
    G,
    /// 262144e-6 m³.
    H,
}

impl mrlab_core::Choice for RoadClass {
    const ALL: &'static [Self] = &[Self::A, Self::B, Self::C, Self::D, Self::E, Self::F, Self::G, Self::H];
    fn name(self) -> &'static str {
        ["A", "B", "C", "D", "E", "F", "G", "H"][self as usize]
    }
}

mrlab_core::choice_display_from_str!(RoadClass);

impl RoadClass {
    /// Parses `A`…`H`.
    ///
    /// # Errors
    /// Any other letter.
    pub fn parse(s: &str) -> Result<Self> {
        <Self as mrlab_core::Choice>::from_name(s)
            .ok_or_else(|| VehicleError::Settings(format!("road class '{s}': expected A to H")))
    }

    /// Gd(n0) [m³] (ISO 8608 geometric mean; each class is 4x the previous).
    pub fn gd_n0(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }

    /// Displacement PSD Gd(n) = Gd(n0) (n/n0)^-2 [m³].
    pub fn psd(self, n: f64) -> f64 {
        self.gd_n0() * (n / N0).powi(-2)
    }

    /// Letter.
    pub fn letter(self) -> char {
        (b'A' + self as u8) as char
    }
}

/// A longitudinal profile sampled every `dx_m` metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// Sample spacing [m].
    pub dx_m: f64,
    /// Heights [m].
    pub z_m: Vec<f64>,
}

impl Profile {
    /// Length [m].
    pub fn length_m(&self) -> f64 {
        self.dx_m * self.z_m.len().saturating_sub(1) as f64
    }

    /// Height at distance `x` (linear interpolation).
    pub fn at(&self, x_m: f64) -> f64 {
        crate::signal::interp(&self.z_m, self.dx_m, x_m)
    }

    /// Time series of height and vertical velocity at speed `u` [m/s], sampled every `dt` [s]
    /// for `n` samples, starting `offset_m` along the profile.
    pub fn to_time(&self, speed_m_s: f64, dt_s: f64, n: usize, offset_m: f64) -> (Vec<f64>, Vec<f64>) {
        let z: Vec<f64> = (0..n).map(|k| self.at(offset_m + speed_m_s * dt_s * k as f64)).collect();
        let mut v = vec![0.0; n];
        for k in 0..n {
            let a = z[k.saturating_sub(1)];
            let b = z[(k + 1).min(n - 1)];
            let span = ((k + 1).min(n - 1) - k.saturating_sub(1)) as f64 * dt_s;
            v[k] = if span > 0.0 { (b - a) / span } else { 0.0 };
        }
        (z, v)
    }
}

/// Harmonic superposition on the FFT grid: for `n_k = k / L` in `[n_lo, n_hi]`, amplitude
/// `sqrt(2 Gd(n_k) Δn)` and a uniformly random phase; summed by an inverse FFT. The profile's
/// PSD equals Gd(n) in the band (checked by Welch estimation in the tests).
pub fn harmonic(class: RoadClass, length_m: f64, dx_m: f64, n_lo: f64, n_hi: f64, seed: u64) -> Profile {
    let tracks = correlated_tracks(class, length_m, dx_m, n_lo, n_hi, &[0.0], 0.0, seed);
    tracks.into_iter().next().unwrap_or(Profile { dx_m, z_m: Vec::new() })
}

/// Parallel tracks at lateral positions `y_m` with the exponential coherence model
/// `γ(n, Δy) = exp(−ρ n |Δy|)` (ρ dimensionless; `ρ = 0` makes all tracks identical). Built,
/// per frequency, from one common random phase and one independent phase per track, mixed so
/// that track j has coherence `γ_j = exp(−ρ n |y_j − y_0|)` with the first track. Two other
/// tracks then have coherence `γ_j γ_k`, which is `exp(−ρ n |y_j − y_k|)` exactly when they
/// lie on opposite sides of the first track (the three-wheeler's `[0, l1, −l2]`, or any two
/// tracks with the first one between them); otherwise it is lower than the model. Every track
/// keeps the ISO PSD.
#[allow(clippy::too_many_arguments)]
pub fn correlated_tracks(
    class: RoadClass,
    length_m: f64,
    dx_m: f64,
    n_lo: f64,
    n_hi: f64,
    y_m: &[f64],
    rho: f64,
    seed: u64,
) -> Vec<Profile> {
    let n = ((length_m / dx_m).round() as usize).max(2).next_power_of_two();
    let big_l = n as f64 * dx_m;
    let dn = 1.0 / big_l;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut planner = FftPlanner::<f64>::new();
    let ifft = planner.plan_fft_inverse(n);
    let n_out = (length_m / dx_m).round() as usize + 1;
    // phases: common and per-track
    let kmax = n / 2;
    let common: Vec<f64> = (0..=kmax).map(|_| rng.random::<f64>() * std::f64::consts::TAU).collect();
    let own: Vec<Vec<f64>> =
        y_m.iter().map(|_| (0..=kmax).map(|_| rng.random::<f64>() * std::f64::consts::TAU).collect()).collect();
    y_m.iter()
        .enumerate()
        .map(|(t, y)| {
            let mut spec = vec![Complex::new(0.0, 0.0); n];
            for k in 1..kmax {
                let nk = k as f64 * dn;
                if nk < n_lo || nk > n_hi {
                    continue;
                }
                let amp = (2.0 * class.psd(nk) * dn).sqrt();
                let gamma = (-rho * nk * (y - y_m[0]).abs()).exp();
                // z_k = amp [γ e^{iφc} + sqrt(1-γ²) e^{iφt}]: E|z_k|² = amp² (the cross term has zero
                // mean over the random phases) and the coherence with the first track is γ
                let c = (Complex::from_polar(gamma, common[k])
                    + Complex::from_polar((1.0 - gamma * gamma).max(0.0).sqrt(), own[t][k]))
                    * amp;
                // cos(2π n x + φ) = Re(e^{iφ} e^{i2πnx}): place half amplitude at ±k
                spec[k] = c * 0.5;
                spec[n - k] = c.conj() * 0.5;
            }
            ifft.process(&mut spec);
            Profile { dx_m, z_m: spec.iter().take(n_out).map(|c| c.re).collect() }
        })
        .collect()
}

/// Filtered white noise in the time domain (eq. 8.4, He et al. 2008):
/// `ż_r + 2π n00 u z_r = 2π n0 sqrt(Gq(n0) u) w(t)`, discretised exactly (Ornstein-Uhlenbeck):
/// `z_{k+1} = φ z_k + σ ε_k`, `φ = e^{−a dt}`, `a = 2π n00 u`, stationary variance
/// `b²/(4a)` with `b = 2π n0 sqrt(Gq u)` (w of unit one-sided PSD), so that the one-sided
/// temporal PSD is `b² / (a² + (2πf)²)`, i.e. Gd(n) = Gd(n0)(n0/n)² for n ≫ n00.
/// Returns heights and their central-difference velocities (one-sided at the ends); the
/// simulators use the heights and the exact slope of their linear interpolation instead.
pub fn filtered_white_noise(class: RoadClass, speed_m_s: f64, dt_s: f64, n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let a = std::f64::consts::TAU * N00 * speed_m_s;
    let b = std::f64::consts::TAU * N0 * (class.gd_n0() * speed_m_s).sqrt();
    let phi = (-a * dt_s).exp();
    let var = b * b / (4.0 * a);
    let sigma = (var * (1.0 - phi * phi)).sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut z = Vec::with_capacity(n);
    let e0: f64 = StandardNormal.sample(&mut rng);
    let mut zk = var.sqrt() * e0;
    for _ in 0..n {
        z.push(zk);
        let e: f64 = StandardNormal.sample(&mut rng);
        zk = phi * zk + sigma * e;
    }
    let mut v = vec![0.0; n];
    for k in 0..n {
        let (i, j) = (k.saturating_sub(1), (k + 1).min(n - 1));
        v[k] = if j > i { (z[j] - z[i]) / ((j - i) as f64 * dt_s) } else { 0.0 };
    }
    (z, v)
}

/// A measured road from an OpenCRG file: heights on a (u, v) grid.
#[derive(Debug, Clone, PartialEq)]
pub struct CrgRoad {
    /// First u [m].
    pub u0_m: f64,
    /// u increment [m].
    pub du_m: f64,
    /// v of the first long section (right edge) [m].
    pub v0_m: f64,
    /// v increment [m].
    pub dv_m: f64,
    /// Heights `z[u][v]` [m] (NaN where undefined).
    pub z_m: Vec<Vec<f64>>,
}

impl CrgRoad {
    /// The longitudinal section nearest to lateral position `v` [m], as a profile (NaNs
    /// replaced by linear interpolation along u).
    ///
    /// # Errors
    /// `v` outside the road.
    pub fn track(&self, v_m: f64) -> Result<Profile> {
        let nv = self.z_m.first().map_or(0, Vec::len);
        let k = ((v_m - self.v0_m) / self.dv_m).round();
        if k < 0.0 || k as usize >= nv {
            return Err(VehicleError::Settings(format!(
                "v = {v_m} m is outside the CRG road ({} .. {} m)",
                self.v0_m,
                self.v0_m + self.dv_m * (nv as f64 - 1.0)
            )));
        }
        let mut z: Vec<f64> = self.z_m.iter().map(|r| r[k as usize]).collect();
        fill_nan(&mut z);
        Ok(Profile { dx_m: self.du_m, z_m: z })
    }
}

fn fill_nan(z: &mut [f64]) {
    let good: Vec<usize> = (0..z.len()).filter(|&i| z[i].is_finite()).collect();
    if good.is_empty() {
        return;
    }
    for i in 0..z.len() {
        if !z[i].is_finite() {
            let after = Some(good.partition_point(|&g| g <= i)).filter(|&p| p < good.len());
            z[i] = match after {
                Some(0) => z[good[0]],
                Some(p) => {
                    let (a, b) = (good[p - 1], good[p]);
                    z[a] + (z[b] - z[a]) * (i - a) as f64 / (b - a) as f64
                }
                None => z[good[good.len() - 1]],
            };
        }
    }
}

fn header_value(h: &str, key: &str) -> Option<f64> {
    h.lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == key).then(|| v.trim().parse::<f64>().ok()).flatten()
    })
}

/// Reads an OpenCRG file with binary (big-endian float32, `KRBI`) data: an ASCII header of
/// `$`-blocks, the `$KD_DEFINITION` block ending in a `$` line, a line of `$` padding, then per
/// u-step the reference-line angle followed by the heights of every long section.
///
/// # Errors
/// Missing header keys, an unsupported format, or a size that does not match the header.
pub fn read_crg(path: &Path) -> Result<CrgRoad> {
    let bytes = std::fs::read(path).map_err(|e| VehicleError::Io { path: path.display().to_string(), source: e })?;
    let bad = |m: &str| VehicleError::Format { path: path.display().to_string(), message: m.to_owned() };
    let kd = bytes.windows(14).position(|w| w == b"$KD_DEFINITION").ok_or_else(|| bad("no $KD_DEFINITION block"))?;
    // end of the definition block: a line holding only '$'
    let mut pos = kd;
    let mut end = None;
    while pos < bytes.len() {
        let nl = bytes[pos..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |p| pos + p);
        let line = &bytes[pos..nl];
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        if line == b"$" {
            end = Some(nl + 1);
            break;
        }
        pos = nl + 1;
    }
    let mut data = end.ok_or_else(|| bad("no '$' line ending the definition block"))?;
    // skip padding lines made of '$' only
    loop {
        let nl = bytes[data..].iter().position(|&b| b == b'\n').map_or(bytes.len(), |p| data + p);
        let line = &bytes[data..nl];
        if !line.is_empty() && line.iter().all(|&b| b == b'$' || b == b'\r') {
            data = nl + 1;
        } else {
            break;
        }
    }
    let header = String::from_utf8_lossy(&bytes[..data]);
    if !header.contains("#:KRBI") {
        return Err(bad("only the binary big-endian float32 layout (#:KRBI) is supported"));
    }
    let u0 = header_value(&header, "reference_line_start_u").ok_or_else(|| bad("no reference_line_start_u"))?;
    let u1 = header_value(&header, "reference_line_end_u").ok_or_else(|| bad("no reference_line_end_u"))?;
    let du = header_value(&header, "reference_line_increment").ok_or_else(|| bad("no reference_line_increment"))?;
    let v0 = header_value(&header, "long_section_v_right").ok_or_else(|| bad("no long_section_v_right"))?;
    let v1 = header_value(&header, "long_section_v_left").ok_or_else(|| bad("no long_section_v_left"))?;
    let dv = header_value(&header, "long_section_v_increment").ok_or_else(|| bad("no long_section_v_increment"))?;
    let nu = ((u1 - u0) / du).round() as usize + 1;
    let nv = ((v1 - v0) / dv).round() as usize + 1;
    let rec = nv + 1;
    let need = nu * rec * 4;
    if bytes.len() - data < need {
        return Err(bad(&format!("binary section holds {} bytes, the header needs {need}", bytes.len() - data)));
    }
    let f = |i: usize| -> f64 {
        let o = data + 4 * i;
        f32::from_be_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64
    };
    let z_m = (0..nu).map(|r| (0..nv).map(|c| f(r * rec + 1 + c)).collect()).collect();
    Ok(CrgRoad { u0_m: u0, du_m: du, v0_m: v0, dv_m: dv, z_m })
}

/// Reads a CSV profile: first column distance, further columns heights, with an optional
/// unit in each header cell (`distance (m)`, `left (mm)`; metres when absent); returns the
/// column names (unit removed) and profiles in metres. Lines starting with `#` are comments.
///
/// # Errors
/// Unreadable file, a header cell with a unit that is not a length, a row with the wrong
/// number of cells, a non-numeric or non-finite cell (named by line and column), fewer than
/// 3 rows, or a distance column that is not strictly increasing with uniform spacing.
pub fn read_profile_csv(path: &Path) -> Result<Vec<(String, Profile)>> {
    let t = crate::csvin::read(path, &|_| "m", "distance (m),height (m),...", 3)?;
    for c in 0..t.names.len() {
        t.require_unit(c, "m", "a length unit (m, mm, cm, µm)")?;
    }
    let dx = t.uniform_step(0, 1e-6)?;
    Ok(t.names.into_iter().zip(t.cols).skip(1).map(|(h, z)| (h, Profile { dx_m: dx, z_m: z })).collect())
}

/// Writes profiles sharing one spacing as CSV (`distance (m),<name> (m),...`) atomically.
///
/// # Errors
/// Tracks of different spacing or length, or an I/O failure.
pub fn write_profile_csv(path: &Path, tracks: &[(String, Profile)]) -> Result<()> {
    let Some((_, first)) = tracks.first() else {
        return Err(VehicleError::Settings("no tracks to write".into()));
    };
    if tracks.iter().any(|(_, t)| t.dx_m != first.dx_m || t.z_m.len() != first.z_m.len()) {
        return Err(VehicleError::Settings("tracks must share spacing and length".into()));
    }
    let mut out = String::from("distance (m)");
    for (name, _) in tracks {
        out.push_str(&format!(",{name} (m)"));
    }
    out.push('\n');
    for k in 0..first.z_m.len() {
        out.push_str(&format!("{}", first.dx_m * k as f64));
        for (_, t) in tracks {
            out.push_str(&format!(",{:e}", t.z_m[k]));
        }
        out.push('\n');
    }
    mrlab_core::write_atomic(path, out.as_bytes())
        .map_err(|e| VehicleError::Settings(format!("{}: {e}", path.display())))
}

/// Removes the linear trend of a measured profile.
pub fn detrended(p: &Profile) -> Profile {
    Profile { dx_m: p.dx_m, z_m: crate::signal::detrend(&p.z_m) }
}
