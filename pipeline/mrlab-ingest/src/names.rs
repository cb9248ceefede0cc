//! Test conditions encoded in file names, e.g. `10mm1Hz0x25A.txt` (amplitude 10 mm, frequency
//! 1 Hz, current 0.25 A; an `x` stands for the decimal point) or `ME5mm3Hz.txt`.

use crate::model::Conditions;

/// Conditions found in a file stem. Unrecognised text is ignored.
///
/// ```
/// let c = mrlab_ingest::conditions_from_name("25mm0x1Hz0x75A");
/// assert_eq!(c.amplitude_m, Some(0.025));
/// assert_eq!(c.frequency_hz, Some(0.1));
/// assert_eq!(c.current_a, Some(0.75));
/// ```
pub fn conditions_from_name(stem: &str) -> Conditions {
    let mut c = Conditions::default();
    let b = stem.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if !b[i].is_ascii_digit()
            || (i > 0 && (b[i - 1].is_ascii_digit() || b[i - 1] == b'x' || b[i - 1] == b'.' || b[i - 1] == b'p'))
        {
            i += 1;
            continue;
        }
        // number: digits, optionally [x.p] digits
        let start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            i += 1;
        }
        if i + 1 < b.len() && matches!(b[i], b'x' | b'.' | b'p') && b[i + 1].is_ascii_digit() {
            i += 1;
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
        }
        let num: String = stem[start..i].chars().map(|ch| if matches!(ch, 'x' | 'p') { '.' } else { ch }).collect();
        let Ok(v) = num.parse::<f64>() else { continue };
        let rest = &stem[i..];
        let unit_end = rest.find(|ch: char| !ch.is_ascii_alphabetic()).unwrap_or(rest.len());
        let unit = &rest[..unit_end];
        // the unit token may run into the next word ("3HzRun"); match on prefixes
        if unit.starts_with("mm") {
            c.amplitude_m = Some(v * 1e-3);
            i += 2;
        } else if unit.starts_with("Hz") || unit.starts_with("hz") {
            c.frequency_hz = Some(v);
            i += 2;
        } else if unit.starts_with("mA") {
            c.current_a = Some(v * 1e-3);
            i += 2;
        } else if unit.starts_with('A') {
            c.current_a = Some(v);
            i += 1;
        }
    }
    c
}

/// A particle volume fraction written in a sample name: `25 vol%`, `30vol%`, `35 Vol.-%`
/// (returned as a fraction, 0.25).
pub fn volume_fraction_from_text(s: &str) -> Option<f64> {
    let lower = s.to_lowercase();
    let pos = lower.find("vol")?;
    let before = lower[..pos].trim_end();
    // The first byte after the last character that is not part of the number (a character, not
    // a byte: the name may hold any UTF-8 before the number).
    let start = before
        .char_indices()
        .rev()
        .find(|&(_, c)| !(c.is_ascii_digit() || c == '.' || c == ','))
        .map_or(0, |(i, c)| i + c.len_utf8());
    let num = before[start..].replace(',', ".");
    num.parse::<f64>().ok().filter(|v| *v > 0.0 && *v < 100.0).map(|v| v / 100.0)
}

/// A temperature written in a test or result name: `Viscosity Curve-35C`, `LO80C`,
/// `sweep 10C-cooling`, `25 °C` (returned in K). The number must end at `C`/`°C` followed by a
/// non-letter (so `10Cu` or `CNF` do not count).
pub fn temperature_from_text(s: &str) -> Option<f64> {
    let c: Vec<char> = s.chars().collect();
    let mut i = 0;
    while i < c.len() {
        if !c[i].is_ascii_digit() || (i > 0 && (c[i - 1].is_ascii_digit() || c[i - 1] == '.' || c[i - 1] == ',')) {
            i += 1;
            continue;
        }
        let start = i;
        while i < c.len()
            && (c[i].is_ascii_digit()
                || ((c[i] == '.' || c[i] == ',') && c.get(i + 1).is_some_and(char::is_ascii_digit)))
        {
            i += 1;
        }
        let num: String = c[start..i].iter().map(|&ch| if ch == ',' { '.' } else { ch }).collect();
        let mut j = i;
        while j < c.len() && c[j] == ' ' {
            j += 1;
        }
        if j < c.len() && c[j] == '°' {
            j += 1;
        }
        if j < c.len()
            && c[j] == 'C'
            && c.get(j + 1).is_none_or(|n| !n.is_alphabetic())
            && let Ok(v) = num.parse::<f64>()
            && (-150.0..=600.0).contains(&v)
        {
            return Some(v + 273.15);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn volume_fraction_in_sample_names() {
        assert_eq!(volume_fraction_from_text("S1 CIP 25 vol% silicone oil"), Some(0.25));
        assert_eq!(volume_fraction_from_text("MRF 32,5Vol.-%"), Some(0.325));
        assert_eq!(volume_fraction_from_text("no fraction"), None);
        // a multi-byte character right before the number (found by the fuzz test: a byte
        // offset + 1 was not a character boundary)
        assert_eq!(volume_fraction_from_text("s3 cip\u{5b20}35 vol"), Some(0.35));
        assert_eq!(volume_fraction_from_text("Probe µ30 Vol.-%"), Some(0.30));
        assert_eq!(volume_fraction_from_text("\u{2d20}vol"), None);
    }

    #[test]
    fn temperatures_in_test_names() {
        let k = |s: &str| temperature_from_text(s).map(|t| ((t - 273.15) * 100.0).round() / 100.0);
        assert_eq!(k("Steady State Viscosity Curve-35C"), Some(35.0));
        assert_eq!(k("Steady State Viscosity Curve-LO80C"), Some(80.0));
        assert_eq!(k("Frequency sweep 10C-cooling"), Some(10.0));
        assert_eq!(k("HC1_stressrelaxation_20C_10"), Some(20.0));
        assert_eq!(k("ramp at 25,5 °C"), Some(25.5));
        assert_eq!(k("cnf(0.3%), mc(1.2%)"), None);
        assert_eq!(k("10Cu alloy"), None);
    }

    #[test]
    fn quiroz_names() {
        let c = conditions_from_name("10mm1Hz0x25A");
        assert_eq!((c.amplitude_m, c.frequency_hz, c.current_a), (Some(0.01), Some(1.0), Some(0.25)));
        let c = conditions_from_name("2mm5Hz1A");
        assert_eq!((c.amplitude_m, c.frequency_hz, c.current_a), (Some(0.002), Some(5.0), Some(1.0)));
        let c = conditions_from_name("ME5mm3Hz");
        assert_eq!((c.amplitude_m, c.frequency_hz, c.current_a), (Some(0.005), Some(3.0), None));
        let c = conditions_from_name("25mm0x5Hz0A");
        assert_eq!((c.amplitude_m, c.frequency_hz, c.current_a), (Some(0.025), Some(0.5), Some(0.0)));
    }
}
