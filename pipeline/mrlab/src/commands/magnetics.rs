//! `mrlab magnetics solve`.

use mrlab_magnetics::piston::Piston;
use mrlab_magnetics::solve::SolveSettings;

use super::Global;
use crate::cli::MagneticsSolveArgs;
use crate::output::{BadInput, Failure, print_json};

fn bad(msg: impl Into<String>) -> Failure {
    Failure::bad_input(BadInput(msg.into()))
}

pub fn solve(a: MagneticsSolveArgs, g: &mut Global) -> Result<(), Failure> {
    let piston = if a.geometry == "thesis-ch7" {
        Piston::thesis_ch7()
    } else {
        let p = std::path::Path::new(&a.geometry);
        if !p.exists() {
            return Err(bad(format!("--geometry {}: neither thesis-ch7 nor an existing TOML file", a.geometry)));
        }
        mrlab_magnetics::piston::read(p).map_err(anyhow::Error::from)?
    };
    for &i in &a.current {
        if !(i.is_finite() && i.abs() <= 100.0) {
            return Err(bad(format!("--current {i}: expected a finite current up to 100 A")));
        }
    }
    let mut mesh = piston.default_mesh();
    if let Some(h) = a.h_mm {
        if !(h.is_finite() && h > 0.0 && h * 1e-3 <= piston.gap_m) {
            return Err(bad(format!("--h-mm {h}: expected a positive size no larger than the gap ({} mm)", piston.gap_m * 1e3)));
        }
        mesh.h_fine_m = h * 1e-3;
    }
    let s = SolveSettings::default();
    let mut out = Vec::new();
    let n = a.current.len();
    for (k, &i) in a.current.iter().enumerate() {
        let f = if k + 1 == n && a.map.is_some() {
            let (f, rs, zs, z) = piston.field_map(i, &mesh, &s, 121).map_err(anyhow::Error::from)?;
            let hm = mrlab_repro::field_map_figure(&format!("|B| at {i} A"), &rs, &zs, z);
            let png = hm.png().map_err(anyhow::Error::from)?;
            if let Some(p) = &a.map {
                mrlab_core::write_atomic(p, &png).map_err(anyhow::Error::from)?;
            }
            f
        } else {
            piston.field(i, &mesh, &s).map_err(anyhow::Error::from)?
        };
        out.push(f);
    }
    if g.json {
        let rows: Vec<serde_json::Value> = out
            .iter()
            .map(|f| {
                serde_json::json!({
                    "current_a": f.current_a,
                    "gap_b_poles_t": f.gap_b_poles_t,
                    "gap_b_piston_t": f.gap_b_piston_t,
                    "yield_stress_poles_pa": mrlab_flow::fluid::eq_7_2_pa(f.gap_b_poles_t),
                    "gap_flux_wb": f.gap_flux_wb,
                    "core_flux_wb": f.core_flux_wb,
                    "leakage": f.leakage,
                    "external_leakage": f.external_leakage,
                    "inductance_h": f.inductance_h,
                    "energy_j": f.energy_j,
                    "b_max_steel_t": f.b_max_steel_t,
                    "newton_iterations": f.iterations,
                    "elements": f.elements,
                    "gap_profile": f.gap_profile,
                })
            })
            .collect();
        print_json(&serde_json::json!({"geometry": a.geometry, "results": rows, "map": a.map.as_ref().map(|p| p.display().to_string())}))?;
    } else {
        let fm = |v: f64| mrlab_report::fmt_sig(v, 4);
        println!("{}: {} turns, gap {} mm, {} elements", a.geometry, piston.turns, piston.gap_m * 1e3, out.first().map_or(0, |f| f.elements));
        println!("{:>8} {:>12} {:>12} {:>12} {:>12} {:>9} {:>9} {:>12} {:>6}", "I [A]", "B poles [T]", "B piston [T]", "tau_y [Pa]", "flux [Wb]", "leakage", "outside", "L [H]", "Newton");
        for f in &out {
            println!(
                "{:>8} {:>12} {:>12} {:>12} {:>12} {:>9} {:>9} {:>12} {:>6}",
                fm(f.current_a),
                fm(f.gap_b_poles_t),
                fm(f.gap_b_piston_t),
                fm(mrlab_flow::fluid::eq_7_2_pa(f.gap_b_poles_t)),
                fm(f.gap_flux_wb),
                fm(f.leakage),
                fm(f.external_leakage),
                fm(f.inductance_h),
                f.iterations
            );
        }
        if let Some(p) = &a.map {
            println!("field map: {}", p.display());
        }
    }
    Ok(())
}
