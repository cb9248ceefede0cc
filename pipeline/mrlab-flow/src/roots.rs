//! Bracketed scalar root finding (Brent's method) for monotone functions.

/// Finds x in [a, b] with f(x) = 0, given f(a) and f(b) of opposite sign (or one zero), to an
/// absolute tolerance `xtol` on x. Brent's method: inverse quadratic interpolation, secant and
/// bisection, never leaving the bracket.
pub(crate) fn brent(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64, xtol: f64, max_iter: usize) -> Option<f64> {
    let mut fa = f(a);
    let mut fb = f(b);
    if !(fa.is_finite() && fb.is_finite()) {
        return None;
    }
    if fa == 0.0 {
        return Some(a);
    }
    if fb == 0.0 {
        return Some(b);
    }
    if fa.signum() == fb.signum() {
        return None;
    }
    if fa.abs() < fb.abs() {
        std::mem::swap(&mut a, &mut b);
        std::mem::swap(&mut fa, &mut fb);
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut mflag = true;
    for _ in 0..max_iter {
        if fb == 0.0 || (b - a).abs() <= xtol {
            return Some(b);
        }
        let mut s = if fa != fc && fb != fc {
            a * fb * fc / ((fa - fb) * (fa - fc))
                + b * fa * fc / ((fb - fa) * (fb - fc))
                + c * fa * fb / ((fc - fa) * (fc - fb))
        } else {
            b - fb * (b - a) / (fb - fa)
        };
        let q = (3.0 * a + b) / 4.0;
        let out = !((s > q.min(b)) && (s < q.max(b)));
        let slow1 = mflag && (s - b).abs() >= (b - c).abs() / 2.0;
        let slow2 = !mflag && (s - b).abs() >= (c - d).abs() / 2.0;
        let tiny1 = mflag && (b - c).abs() < xtol;
        let tiny2 = !mflag && (c - d).abs() < xtol;
        if out || slow1 || slow2 || tiny1 || tiny2 || !s.is_finite() {
            s = (a + b) / 2.0;
            mflag = true;
        } else {
            mflag = false;
        }
        let fs = f(s);
        if !fs.is_finite() {
            return None;
        }
        d = c;
        c = b;
        fc = fb;
        if fa.signum() == fs.signum() {
            a = s;
            fa = fs;
        } else {
            b = s;
            fb = fs;
        }
        if fa.abs() < fb.abs() {
            std::mem::swap(&mut a, &mut b);
            std::mem::swap(&mut fa, &mut fb);
        }
    }
    Some(b)
}

/// Expands [x0 − w, x0 + w] (doubling w) until a monotone non-decreasing f changes sign, then
/// solves f(x) = 0 by [`brent`].
pub(crate) fn solve_monotone(mut f: impl FnMut(f64) -> f64, x0: f64, w0: f64, xtol: f64) -> Option<f64> {
    let mut w = w0.abs().max(f64::MIN_POSITIVE);
    let f0 = f(x0);
    if f0 == 0.0 {
        return Some(x0);
    }
    for _ in 0..200 {
        let (lo, hi) = if f0 > 0.0 { (x0 - w, x0) } else { (x0, x0 + w) };
        let (flo, fhi) = (f(lo), f(hi));
        if flo <= 0.0 && fhi >= 0.0 {
            return brent(&mut f, lo, hi, xtol, 300);
        }
        w *= 2.0;
    }
    None
}
