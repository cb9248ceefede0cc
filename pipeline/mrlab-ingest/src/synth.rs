//! Reconstructed rheometer exports (`mrlab synth rheometer`), in the
//! RheoCompass format ingest reads.
//!
//! The thesis's raw MCR 302 current sweeps are not published, only the 4th-order polynomials
//! fitted to them (Table 4.5). To exercise the whole pipeline on instrument-format files, mrlab
//! regenerates RheoCompass-style exports from those polynomials: 21 currents 0-2 A at a shear
//! rate of 1 1/s, with measurement noise `σ = 0.5 Pa + 1.5 % of τ` (torque resolution of a
//! PP20 plate plus sample-to-sample scatter), seeded. Every file says in its metadata that it is
//! **reconstructed from published fits**, not measured.

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution as _, Normal};

/// One Table 4.5 row.
#[derive(Debug, Clone, PartialEq)]
pub struct PolyRow {
    /// Particle volume fraction [%].
    pub sample_pct: f64,
    /// Plate gap [mm].
    pub gap_mm: f64,
    /// Coefficients a0..a4 (τ_y in Pa, I in A).
    pub a: [f64; 5],
    /// Note on how the row was read (empty when as printed).
    pub note: String,
}

impl PolyRow {
    /// τ_y(I) [Pa].
    pub fn eval(&self, i: f64) -> f64 {
        self.a.iter().rev().fold(0.0, |acc, c| acc * i + c)
    }
}

/// Reads `table_4_5_tau_polynomials.csv` as printed, then returns the rows used for the
/// reconstruction. The printed 30 % / 0.5 mm row has a4 = 36830.635 (τ_y(2 A) = 592 kPa, a
/// hundred times the other samples) and repeats the 25 % / 0.5 mm row in every other
/// coefficient; it is reconstructed with the 25 % / 0.5 mm polynomial and flagged.
///
/// # Errors
/// Unreadable or malformed table.
pub fn table_4_5(path: &std::path::Path) -> Result<Vec<PolyRow>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (i, l) in text.lines().enumerate().skip(1) {
        if l.starts_with('#') || l.trim().is_empty() {
            continue;
        }
        let f: Vec<f64> = l
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{}:{}: {e}", path.display(), i + 1))?;
        if f.len() != 7 {
            return Err(format!("{}:{}: expected 7 fields", path.display(), i + 1));
        }
        rows.push(PolyRow { sample_pct: f[0], gap_mm: f[1], a: [f[6], f[5], f[4], f[3], f[2]], note: String::new() });
    }
    Ok(rows)
}

/// The rows used to generate data, with the documented repair of the 30 % / 0.5 mm row.
pub fn reconstruction_rows(printed: &[PolyRow]) -> Vec<PolyRow> {
    let mut out = printed.to_vec();
    let donor = printed.iter().find(|r| r.sample_pct == 25.0 && r.gap_mm == 0.5).cloned();
    for r in &mut out {
        if r.sample_pct == 30.0
            && r.gap_mm == 0.5
            && r.a[4] > 10_000.0
            && let Some(d) = &donor
        {
            r.a = d.a;
            r.note = "printed a4 = 36830.635 gives τ_y(2 A) = 592 kPa; the row otherwise repeats 25 %/0.5 mm, whose \
                polynomial is used"
                .into();
        }
    }
    out
}

/// Noise standard deviation [Pa] at a stress τ.
pub fn noise_sd(tau: f64) -> f64 {
    0.5 + 0.015 * tau.abs()
}

/// Currents of a sweep [A].
pub fn currents() -> Vec<f64> {
    (0..=20).map(|k| k as f64 * 0.1).collect()
}

/// Writes one RheoCompass-style export (UTF-16LE with BOM, tab separated, CRLF). Returns the
/// bytes.
pub fn export(row: &PolyRow, seed: u64) -> Vec<u8> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let radius_m: f64 = 0.010;
    let mut s = String::new();
    let name = format!(
        "S{} CIP {} vol% silicone oil",
        match row.sample_pct as i32 {
            25 => 1,
            30 => 2,
            _ => 3,
        },
        row.sample_pct
    );
    s.push_str("Project:\tmrlab reconstruction of thesis chapter 4\r\n");
    s.push_str(&format!("Test:\tMRD current sweep {} vol% {} mm\r\n", row.sample_pct, row.gap_mm));
    s.push_str("Result:\tRECONSTRUCTED FROM PUBLISHED FITS (thesis Table 4.5), not measured data\r\n");
    s.push_str(&format!("Sample:\t{name}\r\n"));
    s.push_str("Measuring System:\tPP20/MRD/TI/P2; [d=20 mm]\r\n");
    s.push_str("Accessories:\tPS-MRD/70/1T\r\n");
    s.push_str("Test Type:\tRotational\r\n");
    s.push_str(&format!(
        "Reconstruction:\tseed {seed}; noise sd = 0.5 Pa + 1.5 % of tau{}\r\n",
        if row.note.is_empty() { String::new() } else { format!("; {}", row.note) }
    ));
    s.push_str("\r\n");
    let cur = currents();
    s.push_str(&format!("Interval and data points:\t1\t{}\r\n", cur.len()));
    s.push_str(
        "Interval data:\tPoint No.\tTime\tShear Rate\tShear \
        Stress\tViscosity\tCurrent\tTorque\tGap\tTemperature\tStatus\r\n",
    );
    s.push_str("\t\t[s]\t[1/s]\t[Pa]\t[Pa·s]\t[A]\t[µN·m]\t[mm]\t[°C]\t[]\r\n");
    for (k, &i) in cur.iter().enumerate() {
        let tau0 = row.eval(i);
        let noise = Normal::new(0.0, noise_sd(tau0)).map_or(0.0, |d| d.sample(&mut rng));
        let tau = tau0 + noise;
        let torque_unm = tau * std::f64::consts::PI * radius_m.powi(3) / 2.0 * 1e6;
        s.push_str(&format!(
            "\t{}\t{}\t1\t{:.2}\t{:.2}\t{:.3}\t{:.2}\t{}\t25\tDy_auto\r\n",
            k + 1,
            10 * (k + 1),
            tau,
            tau,
            i,
            torque_unm,
            row.gap_mm
        ));
    }
    let mut bytes = vec![0xFF, 0xFE];
    for u in s.encode_utf16() {
        bytes.extend_from_slice(&u.to_le_bytes());
    }
    bytes
}

/// File name of a reconstructed export: `cs_25pct_0p25mm.txt`.
pub fn file_name(row: &PolyRow) -> String {
    format!("cs_{}pct_{}mm.txt", row.sample_pct, format!("{}", row.gap_mm).replace('.', "p"))
}

/// Generates all nine exports: `(file name, bytes)`. Seeds are `base_seed + index`.
pub fn all_exports(rows: &[PolyRow], base_seed: u64) -> Vec<(String, Vec<u8>)> {
    rows.iter().enumerate().map(|(k, r)| (file_name(r), export(r, base_seed + k as u64))).collect()
}
