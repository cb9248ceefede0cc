//! Linear least squares with sign constraints: the weighted solve the damper identification
//! runs at every evaluation (variable projection over the parameters in which the force is
//! linear), and the active-set quadratic program behind it.

use nalgebra::{DMatrix, DVector};

/// Weighted least squares by the normal equations on unit-norm columns, subject to linear
/// sign constraints `C θ ≥ 0` (rows over the `nc` unknowns; empty for none): minimises
/// `Σᵢ wᵢ² (rowᵢ·θ − targetᵢ)²`, with `rows` the `m × nc` design matrix row by row. `None` for
/// empty or non-finite input or a failed factorisation. Unconstrained
/// problems are solved by SVD with a relative singular-value cut-off (collinear columns get the
/// minimum-norm solution); constrained ones by a primal active-set method on the small normal
/// system.
pub fn weighted_lstsq_signed(
    rows: &[f64],
    target: &[f64],
    w: &[f64],
    nc: usize,
    constraints: &[Vec<f64>],
) -> Option<Vec<f64>> {
    let m = target.len();
    if m == 0 || rows.len() != m * nc || rows.iter().any(|v| !v.is_finite()) || target.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let mut scale = vec![0.0f64; nc];
    for i in 0..m {
        for c in 0..nc {
            scale[c] += (w[i] * rows[i * nc + c]).powi(2);
        }
    }
    let scale: Vec<f64> = scale.iter().map(|s| if *s > 0.0 { s.sqrt() } else { 1.0 }).collect();
    let mut ata = DMatrix::<f64>::zeros(nc, nc);
    let mut atb = DVector::<f64>::zeros(nc);
    for i in 0..m {
        let wi2 = w[i] * w[i];
        let row = &rows[i * nc..(i + 1) * nc];
        for a in 0..nc {
            let ra = row[a] / scale[a];
            atb[a] += wi2 * ra * target[i];
            for b in a..nc {
                ata[(a, b)] += wi2 * ra * row[b] / scale[b];
            }
        }
    }
    for a in 0..nc {
        for b in 0..a {
            ata[(a, b)] = ata[(b, a)];
        }
    }
    let svd = ata.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let free = svd.solve(&atb, smax * 1e-13).ok()?;
    // constraints in scaled coordinates
    let cs: Vec<DVector<f64>> =
        constraints.iter().map(|c| DVector::from_iterator(nc, (0..nc).map(|k| c[k] / scale[k]))).collect();
    let feasible = |x: &DVector<f64>| cs.iter().all(|c| c.dot(x) >= -1e-12 * c.norm() * x.norm().max(1e-300));
    let mut sol = if cs.is_empty() || feasible(&free) { free } else { active_set_qp(&ata, &atb, &cs, smax)? };
    // a bound on one unknown (a stiffness, the rig mass) holds exactly: a round-off of −1e-11 at
    // an active bound is a zero, not a negative stiffness
    for c in &cs {
        let mut nz = c.iter().enumerate().filter(|(_, v)| **v != 0.0);
        if let (Some((k, &v)), None) = (nz.next(), nz.next())
            && v * sol[k] < 0.0
        {
            sol[k] = 0.0;
        }
    }
    Some((0..nc).map(|c| sol[c] / scale[c]).collect())
}

/// `min ½ xᵀHx − gᵀx` subject to `cᵢ·x ≥ 0` (homogeneous, so `x = 0` is feasible), by the
/// primal active-set method (Nocedal & Wright, Algorithm 16.3). `H` is positive semi-definite
/// and may be singular (a quadratic law on two commands): each equality-constrained step is the
/// minimum-norm solution of its KKT system (SVD, relative cut-off 1e-13, as the unconstrained
/// solve), so a direction the data do not see takes no step instead of one amplified from
/// round-off. The constraint rows are rescaled to the size of `H` (a homogeneous constraint
/// means the same at any positive scale), which keeps the KKT system balanced.
pub fn active_set_qp(h: &DMatrix<f64>, g: &DVector<f64>, cs: &[DVector<f64>], smax: f64) -> Option<DVector<f64>> {
    let n = g.len();
    let hr = h.clone();
    let cs: Vec<DVector<f64>> =
        cs.iter().map(|c| if c.norm() > 0.0 { c * (smax.max(1e-300) / c.norm()) } else { c.clone() }).collect();
    let mut x = DVector::<f64>::zeros(n);
    let mut work: Vec<usize> = Vec::new();
    for _ in 0..(10 * (n + cs.len()) + 20) {
        // equality-constrained step: [H Cᵀ; C 0] [p; -λ] = [g - Hx; 0]
        let k = work.len();
        let mut kkt = DMatrix::<f64>::zeros(n + k, n + k);
        kkt.view_mut((0, 0), (n, n)).copy_from(&hr);
        for (r, &i) in work.iter().enumerate() {
            for c in 0..n {
                kkt[(n + r, c)] = cs[i][c];
                kkt[(c, n + r)] = cs[i][c];
            }
        }
        let mut rhs = DVector::<f64>::zeros(n + k);
        let grad = &g.clone() - &hr * &x;
        rhs.rows_mut(0, n).copy_from(&grad);
        let svd = kkt.svd(true, true);
        let kmax = svd.singular_values.max();
        let sol = svd.solve(&rhs, 1e-13 * kmax.max(1e-300)).ok()?;
        let p = sol.rows(0, n).into_owned();
        if p.norm() <= 1e-12 * (x.norm() + 1e-300) + 1e-300 {
            // multipliers: λ = -sol[n..]
            let mut most_neg = None;
            let mut worst = 0.0;
            for (r, _) in work.iter().enumerate() {
                let lam = -sol[n + r];
                if lam < worst {
                    worst = lam;
                    most_neg = Some(r);
                }
            }
            match most_neg {
                None => return Some(x),
                Some(r) => {
                    work.remove(r);
                }
            }
        } else {
            let mut alpha = 1.0;
            let mut block = None;
            for (i, c) in cs.iter().enumerate() {
                if work.contains(&i) {
                    continue;
                }
                let cp = c.dot(&p);
                if cp < 0.0 {
                    let a = -c.dot(&x) / cp;
                    if a < alpha {
                        alpha = a.max(0.0);
                        block = Some(i);
                    }
                }
            }
            x += alpha * &p;
            if let Some(i) = block {
                work.push(i);
            }
        }
    }
    Some(x)
}
