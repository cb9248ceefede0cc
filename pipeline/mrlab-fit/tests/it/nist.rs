//! NIST StRD nonlinear regression: certified parameters and standard deviations must be
//! reproduced to at least 6 significant digits (log relative error >= 6) from both NIST
//! starting points. Jacobians are analytic.

use mrlab_fit::{LmSettings, Problem, levenberg_marquardt};
use mrlab_refdata::nist::{Dataset, lre};
use nalgebra::DMatrix;

fn data(name: &str) -> Option<Dataset> {
    let p = mrlab_refdata::shared::path(&format!("nist-strd/{name}.dat"), "NIST nonlinear")?;
    Some(Dataset::read(&p).expect("NIST file"))
}

struct Nist<F, J> {
    x: Vec<f64>,
    y: Vec<f64>,
    n: usize,
    f: F,
    df: J,
}

impl<F: Fn(&[f64], f64) -> f64, J: Fn(&[f64], f64, &mut [f64])> Problem for Nist<F, J> {
    fn n_params(&self) -> usize {
        self.n
    }
    fn n_residuals(&self) -> usize {
        self.x.len()
    }
    fn residuals(&self, p: &[f64], r: &mut [f64]) {
        for i in 0..self.x.len() {
            r[i] = (self.f)(p, self.x[i]) - self.y[i];
        }
    }
    fn jacobian(&self, p: &[f64], j: &mut DMatrix<f64>) {
        let mut row = vec![0.0; self.n];
        for i in 0..self.x.len() {
            (self.df)(p, self.x[i], &mut row);
            for k in 0..self.n {
                j[(i, k)] = row[k];
            }
        }
    }
}

fn check(d: &Dataset, prob: &impl Problem) {
    assert_eq!(d.params.len(), prob.n_params(), "{}: certified parameters parsed", d.name);
    assert!(d.rss.is_some() && d.residual_sd.is_some());
    for start in 0..2 {
        let p0: Vec<f64> =
            d.params.iter().map(|c| if start == 0 { c.starts.unwrap().0 } else { c.starts.unwrap().1 }).collect();
        let rep = levenberg_marquardt(prob, &p0, &LmSettings::new(p0.len()), &mut ()).expect("fit");
        let min_lre = d
            .params
            .iter()
            .enumerate()
            .map(|(k, c)| lre(rep.params[k], c.value).min(lre(rep.std_errors[k], c.sd)))
            .fold(15.0, f64::min);
        eprintln!(
            "{} start {}: minimum LRE over parameters and standard deviations {min_lre:.1} ({} iterations)",
            d.name,
            start + 1,
            rep.iterations
        );
        for (k, c) in d.params.iter().enumerate() {
            let l = lre(rep.params[k], c.value);
            assert!(
                l >= 6.0,
                "{} start {} {}: {} vs certified {} (LRE {l:.1})",
                d.name,
                start + 1,
                c.name,
                rep.params[k],
                c.value
            );
            let l = lre(rep.std_errors[k], c.sd);
            assert!(
                l >= 6.0,
                "{} start {} sd({}): {} vs certified {} (LRE {l:.1})",
                d.name,
                start + 1,
                c.name,
                rep.std_errors[k],
                c.sd
            );
        }
        assert!(lre(rep.ssr, d.rss.unwrap()) >= 6.0, "{} RSS {} vs {}", d.name, rep.ssr, d.rss.unwrap());
        assert!(lre(rep.residual_sd, d.residual_sd.unwrap()) >= 6.0);
    }
}

#[test]
fn misra1a() {
    let Some(d) = data("Misra1a") else { return };
    let prob = Nist {
        y: d.column(0),
        x: d.column(1),
        n: 2,
        f: |p: &[f64], x: f64| p[0] * (1.0 - (-p[1] * x).exp()),
        df: |p: &[f64], x: f64, g: &mut [f64]| {
            g[0] = 1.0 - (-p[1] * x).exp();
            g[1] = p[0] * x * (-p[1] * x).exp();
        },
    };
    check(&d, &prob);
}

#[test]
fn chwirut2() {
    let Some(d) = data("Chwirut2") else { return };
    let prob = Nist {
        y: d.column(0),
        x: d.column(1),
        n: 3,
        f: |p: &[f64], x: f64| (-p[0] * x).exp() / (p[1] + p[2] * x),
        df: |p: &[f64], x: f64, g: &mut [f64]| {
            let e = (-p[0] * x).exp();
            let den = p[1] + p[2] * x;
            g[0] = -x * e / den;
            g[1] = -e / (den * den);
            g[2] = -x * e / (den * den);
        },
    };
    check(&d, &prob);
}

#[test]
fn thurber() {
    let Some(d) = data("Thurber") else { return };
    let prob = Nist {
        y: d.column(0),
        x: d.column(1),
        n: 7,
        f: |p: &[f64], x: f64| {
            (p[0] + p[1] * x + p[2] * x * x + p[3] * x.powi(3)) / (1.0 + p[4] * x + p[5] * x * x + p[6] * x.powi(3))
        },
        df: |p: &[f64], x: f64, g: &mut [f64]| {
            let num = p[0] + p[1] * x + p[2] * x * x + p[3] * x.powi(3);
            let den = 1.0 + p[4] * x + p[5] * x * x + p[6] * x.powi(3);
            let xs = [1.0, x, x * x, x.powi(3)];
            for k in 0..4 {
                g[k] = xs[k] / den;
            }
            for k in 0..3 {
                g[4 + k] = -num * xs[k + 1] / (den * den);
            }
        },
    };
    check(&d, &prob);
}
