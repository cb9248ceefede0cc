//! Fast paths for the numbers that dominate rig records (`-2.9924`, `39800`).
//!
//! [`parse_decimal`] handles `[-+]digits[.digits]` with at most 15 significant digits by
//! Clinger's fast path: the digits form an integer `m < 2^53` and the value is `m / 10^k` with
//! `k <= 22`, both exactly representable, so the single IEEE division is correctly rounded and
//! the result is bit-identical to `str::parse::<f64>`. Anything else returns `None` and the
//! caller falls back to a general parser.

const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// `10^k` for `k <= 22` (exact in f64), `None` beyond.
#[inline]
pub(crate) fn pow10(k: usize) -> Option<f64> {
    POW10.get(k).copied()
}

/// Parses a plain decimal exactly, or returns `None` (exponents, >15 digits, anything odd).
#[inline]
pub(crate) fn parse_decimal(b: &[u8]) -> Option<f64> {
    let (neg, digits) = match b.first()? {
        b'-' => (true, &b[1..]),
        b'+' => (false, &b[1..]),
        _ => (false, b),
    };
    if digits.is_empty() {
        return None;
    }
    let mut m: u64 = 0;
    let mut n_digits = 0u32;
    let mut frac = 0usize;
    let mut seen_dot = false;
    let mut any = false;
    for &c in digits {
        match c {
            b'0'..=b'9' => {
                if m != 0 || c != b'0' {
                    n_digits += 1;
                }
                m = m * 10 + u64::from(c - b'0');
                any = true;
                if seen_dot {
                    frac += 1;
                }
            }
            b'.' if !seen_dot => seen_dot = true,
            _ => return None,
        }
        if n_digits > 15 {
            return None;
        }
    }
    if !any || frac > 22 {
        return None;
    }
    let v = m as f64 / POW10[frac];
    Some(if neg { -v } else { v })
}

/// Parses an unsigned integer of at most 19 digits.
#[inline]
pub(crate) fn parse_uint(b: &[u8]) -> Option<u64> {
    if b.is_empty() || b.len() > 19 {
        return None;
    }
    let mut v: u64 = 0;
    for &c in b {
        if !c.is_ascii_digit() {
            return None;
        }
        v = v * 10 + u64::from(c - b'0');
    }
    Some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bit_identical_to_std_on_edge_cases() {
        for s in [
            "0",
            "-0",
            "0.0",
            "1",
            "-2.9924",
            "0.0443",
            "980.665",
            "123456789012345",
            "0.000000000000001",
            "+3.5",
            "1.",
            ".5",
            "-.5",
            "9007199254740991",
        ] {
            if let Some(v) = parse_decimal(s.as_bytes()) {
                assert_eq!(v.to_bits(), s.parse::<f64>().unwrap().to_bits(), "{s}");
            }
        }
        for bad in ["", "-", ".", "1e5", "1.2.3", "abc", "1,5", "nan", "inf", "1234567890123456"] {
            assert!(parse_decimal(bad.as_bytes()).is_none(), "{bad}");
        }
        assert_eq!(parse_uint(b"39800"), Some(39800));
        assert_eq!(parse_uint(b"-1"), None);
    }

    #[test]
    fn bit_identical_to_std_on_a_million_random_decimals() {
        // deterministic LCG over sign, integer part, fraction length
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..1_000_000 {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            let digits = (x >> 60) as usize % 15 + 1;
            let frac = (x >> 50) as usize % (digits + 1);
            let mut m = (x >> 8) % 10u64.pow(digits as u32);
            if m == 0 {
                m = 1;
            }
            let s = format!("{}{}", if x & 1 == 1 { "-" } else { "" }, m);
            let s = if frac > 0 && frac < s.trim_start_matches('-').len() {
                let cut = s.len() - frac;
                format!("{}.{}", &s[..cut], &s[cut..])
            } else {
                s
            };
            let want = s.parse::<f64>().unwrap();
            if let Some(v) = parse_decimal(s.as_bytes()) {
                assert_eq!(v.to_bits(), want.to_bits(), "{s}");
            }
        }
    }
}
