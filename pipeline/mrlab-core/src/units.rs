//! Unit strings from instrument exports and table headers, converted to SI.
//!
//! Every stage computes in SI base units (`Pa`, `1/s`, `Pa·s`, `m`, `N`, `A`, `T`, `A/m`, `s`,
//! `K`...). Conversion happens only at the edges: [`parse_unit`] turns a unit as written in a file
//! (`[mPa·s]`, `(1/s)`, `kA/m`, `°C`, `mm`) into a [`UnitConversion`] that maps a value to SI.

use crate::{CoreError, Result};

/// A linear conversion `si = value * factor + offset` from a source unit to its SI unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitConversion {
    /// The SI unit the value is converted to (canonical spelling).
    pub si_unit: &'static str,
    /// Multiplicative factor.
    pub factor: f64,
    /// Additive offset (only non-zero for temperature scales).
    pub offset: f64,
}

impl UnitConversion {
    /// Converts one value.
    #[inline]
    pub fn to_si(&self, value: f64) -> f64 {
        value * self.factor + self.offset
    }

    /// True when the conversion is the identity.
    pub fn is_identity(&self) -> bool {
        self.factor == 1.0 && self.offset == 0.0
    }
}

const EXPECTED: &str = "kg, H/m, vol%, wt%, Pa, kPa, MPa, mPa, 1/s, Pa·s, mPa·s, s, ms, min, h, m, cm, mm, µm, N, kN, mN, N·m, mN·m, \
µN·m, A, mA, T, mT, A/m, kA/m, Hz, rad/s, °C, K, %, ‰, m/s, mm/s, m/s², g, V, mV, deg, rad, -, 1";

/// Parses a unit as written in a file header or units row.
///
/// Surrounding brackets or parentheses are removed; `·`, `.`, `*` and spaces are all accepted as the
/// product sign; `u`, `µ` (micro sign) and `μ` (Greek mu) are all accepted as the micro prefix.
/// An empty unit or `-` means dimensionless.
///
/// # Errors
/// [`CoreError::UnknownUnit`] when the unit is not in the table above.
///
/// ```
/// let u = mrlab_core::units::parse_unit("[mPa·s]").unwrap();
/// assert_eq!(u.si_unit, "Pa·s");
/// assert!((u.to_si(340.0) - 0.34).abs() < 1e-12);
/// ```
pub fn parse_unit(raw: &str) -> Result<UnitConversion> {
    let s = normalise(raw);
    let (si_unit, factor, offset) = match s.as_str() {
        "" | "-" | "1" | "—" => ("1", 1.0, 0.0),
        "%" | "vol%" | "vol.%" | "wt%" | "wt.%" | "v/v%" => ("1", 0.01, 0.0),
        "‰" => ("1", 0.001, 0.0),
        // stress / pressure
        "pa" => ("Pa", 1.0, 0.0),
        "kpa" => ("Pa", 1e3, 0.0),
        "mpa" if raw_has_capital_m(raw) => ("Pa", 1e6, 0.0),
        "mpa" => ("Pa", 1e-3, 0.0),
        "bar" => ("Pa", 1e5, 0.0),
        // shear rate, frequency
        "1/s" | "s^-1" | "s-1" | "/s" => ("1/s", 1.0, 0.0),
        "hz" => ("Hz", 1.0, 0.0),
        "rad/s" => ("rad/s", 1.0, 0.0),
        // viscosity
        "pa·s" => ("Pa·s", 1.0, 0.0),
        "mpa·s" if raw_has_capital_m(raw) => ("Pa·s", 1e6, 0.0),
        "mpa·s" | "cp" => ("Pa·s", 1e-3, 0.0),
        // time
        "s" | "sec" => ("s", 1.0, 0.0),
        "ms" => ("s", 1e-3, 0.0),
        "min" => ("s", 60.0, 0.0),
        "h" => ("s", 3600.0, 0.0),
        // length
        "m" => ("m", 1.0, 0.0),
        "cm" => ("m", 1e-2, 0.0),
        "mm" => ("m", 1e-3, 0.0),
        "µm" => ("m", 1e-6, 0.0),
        // velocity, acceleration
        "m/s" => ("m/s", 1.0, 0.0),
        "mm/s" => ("m/s", 1e-3, 0.0),
        "cm/s" => ("m/s", 1e-2, 0.0),
        "m/s²" | "m/s^2" | "m/s2" => ("m/s²", 1.0, 0.0),
        "g" => ("m/s²", 9.806_65, 0.0),
        // force, torque
        "n" => ("N", 1.0, 0.0),
        "kn" => ("N", 1e3, 0.0),
        "mn" if raw_has_capital_m(raw) => ("N", 1e6, 0.0),
        "mn" => ("N", 1e-3, 0.0),
        "n·m" => ("N·m", 1.0, 0.0),
        "nm" if raw.trim().trim_start_matches(['[', '(']).starts_with('N') => ("N·m", 1.0, 0.0),
        "mn·m" => ("N·m", 1e-3, 0.0),
        "µn·m" | "µnm" => ("N·m", 1e-6, 0.0),
        "mnm" if raw.trim().trim_start_matches(['[', '(']).starts_with("mN") => ("N·m", 1e-3, 0.0),
        // mass, permeability
        "kg" => ("kg", 1.0, 0.0),
        "h/m" => ("H/m", 1.0, 0.0),
        // electromagnetic
        "a" => ("A", 1.0, 0.0),
        "ma" => ("A", 1e-3, 0.0),
        "t" => ("T", 1.0, 0.0),
        "mt" => ("T", 1e-3, 0.0),
        "a/m" => ("A/m", 1.0, 0.0),
        "ka/m" => ("A/m", 1e3, 0.0),
        "v" => ("V", 1.0, 0.0),
        "mv" => ("V", 1e-3, 0.0),
        // temperature
        "°c" | "degc" | "deg c" | "c" => ("K", 1.0, 273.15),
        "k" => ("K", 1.0, 0.0),
        // angle
        "rad" => ("rad", 1.0, 0.0),
        "mrad" => ("rad", 1e-3, 0.0),
        "deg" | "°" => ("rad", std::f64::consts::PI / 180.0, 0.0),
        _ => return Err(CoreError::UnknownUnit { unit: raw.trim().to_owned(), expected: EXPECTED }),
    };
    Ok(UnitConversion { si_unit, factor, offset })
}

/// `MPa` (mega) versus `mPa` (milli) differ only by case; everything else is case-insensitive.
fn raw_has_capital_m(raw: &str) -> bool {
    raw.trim().trim_start_matches(['[', '(']).starts_with('M')
}

fn normalise(raw: &str) -> String {
    let mut t = raw.trim();
    if (t.starts_with('[') && t.ends_with(']')) || (t.starts_with('(') && t.ends_with(')')) {
        t = &t[1..t.len() - 1];
    }
    let mut out = String::with_capacity(t.len());
    let mut prev_alpha = false;
    for (i, c) in t.trim().chars().enumerate() {
        let c = match c {
            'μ' | 'µ' => 'µ',
            'u' if i == 0 && t.trim().len() > 1 => 'µ',
            '·' | '*' | '⋅' => '·',
            '.' | ' ' if prev_alpha => '·',
            c => c.to_ascii_lowercase(),
        };
        prev_alpha = c.is_alphabetic();
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn common_spellings_convert_exactly() {
        let cases: &[(&str, &str, f64)] = &[
            ("[Pa]", "Pa", 1.0),
            ("(1/s)", "1/s", 1.0),
            ("[mPa·s]", "Pa·s", 1e-3),
            ("mPa.s", "Pa·s", 1e-3),
            ("Pa s", "Pa·s", 1.0),
            ("[MPa]", "Pa", 1e6),
            ("[mPa]", "Pa", 1e-3),
            ("kA/m", "A/m", 1e3),
            ("[µN·m]", "N·m", 1e-6),
            ("uN.m", "N·m", 1e-6),
            ("[mm]", "m", 1e-3),
            ("mm/s", "m/s", 1e-3),
            ("[%]", "1", 0.01),
            ("[mT]", "T", 1e-3),
            ("[A]", "A", 1.0),
            ("N", "N", 1.0),
        ];
        for (raw, si, f) in cases {
            let u = parse_unit(raw).unwrap_or_else(|e| panic!("{raw}: {e}"));
            assert_eq!(u.si_unit, *si, "{raw}");
            assert_eq!(u.factor, *f, "{raw}");
        }
        let c = parse_unit("[°C]").unwrap();
        assert_eq!(c.to_si(25.0), 298.15);
    }

    #[test]
    fn unknown_unit_is_an_error_naming_it() {
        let e = parse_unit("[furlong]").unwrap_err().to_string();
        assert!(e.contains("furlong") && e.contains("expected"), "{e}");
    }
}
