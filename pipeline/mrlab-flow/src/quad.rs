//! Adaptive Gauss-Kronrod (7-15) quadrature, for the Herschel-Bulkley pieces whose integrand
//! has a square-root-like edge at a yield surface.

const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_728,
];
const WG: [f64; 4] =
    [0.129_484_966_168_869_7, 0.279_705_391_489_276_7, 0.381_830_050_505_118_9, 0.417_959_183_673_469_4];

fn gk15(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let fc = f(c);
    let mut k = WGK[7] * fc;
    let mut g = WG[3] * fc;
    for j in 0..7 {
        let x = h * XGK[j];
        let s = f(c - x) + f(c + x);
        k += WGK[j] * s;
        if j % 2 == 1 {
            g += WG[j / 2] * s;
        }
    }
    (k * h, ((k - g) * h).abs())
}

/// ∫_a^b f, adaptive bisection until each panel's Kronrod-Gauss difference is below its share of
/// `tol` (absolute), or below 10⁻¹² of the whole integral's first estimate, at most 12 levels
/// deep (4096 panels): the cost stays bounded however the integrand behaves.
pub(crate) fn integrate(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64) -> f64 {
    fn rec(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64, depth: u32) -> f64 {
        let (v, e) = gk15(f, a, b);
        if e <= tol || depth == 0 {
            return v;
        }
        let m = 0.5 * (a + b);
        rec(f, a, m, tol / 2.0, depth - 1) + rec(f, m, b, tol / 2.0, depth - 1)
    }
    if b <= a {
        return 0.0;
    }
    let (first, _) = gk15(f, a, b);
    let tol = tol.max(1e-12 * first.abs()).max(f64::MIN_POSITIVE);
    rec(f, a, b, tol, 12)
}

/// ∫_a^b f where f may have a square-root-like edge at one end (a yield surface, where a
/// Herschel-Bulkley rate (|τ| − τ_y)^(1/n) starts): the substitution x = e + (o − e) t⁴ from
/// that end e to the other o smooths the edge (the integrand gains a factor t³), so the
/// Gauss-Kronrod panels converge quickly. `edge_at_a` says which end it is.
pub(crate) fn integrate_edge(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64, tol: f64, edge_at_a: bool) -> f64 {
    if b <= a {
        return 0.0;
    }
    let (e, o) = if edge_at_a { (a, b) } else { (b, a) };
    let len = o - e; // signed
    let mut g = |t: f64| {
        let t3 = t * t * t;
        f(e + len * t3 * t) * 4.0 * t3 * len
    };
    let v = integrate(&mut g, 0.0, 1.0, tol);
    // ∫_e^o = ∫_0^1 ...; ∫_a^b = v when e = a, and −(−v) when e = b (len < 0 flips it back)
    if edge_at_a { v } else { -v }
}
