//! `mrlab magnetics solve`.

use mrlab_core::Progress as _;
use mrlab_magnetics::piston::Piston;
use mrlab_magnetics::solve::SolveSettings;

use super::Global;
use crate::cli::MagneticsSolveArgs;
use crate::output::{BadInput, Failure, print_json};

fn bad(msg: impl Into<String>) -> Failure {
    Failure::bad_input(BadInput(msg.into()))
}

pub fn solve(a: MagneticsSolveArgs, g: &mut Global) -> Result<(), Failure> {
    let piston = super::piston_arg("--geometry", &a.geometry)?;
    for &i in &a.current {
        if !(i.is_finite() && i.abs() <= 100.0) {
            return Err(bad(format!("--current {i}: expected a finite current up to 100 A")));
        }
    }
    let mut mesh = piston.default_mesh();
    if let Some(h) = a.h_mm {
        if !(h.is_finite() && h > 0.0 && h * 1e-3 <= piston.gap_m) {
            return Err(bad(format!(
                "--h-mm {h}: expected a positive size no larger than the gap ({} mm)",
                piston.gap_m * 1e3
            )));
        }
        mesh.h_fine_m = h * 1e-3;
    }
    mesh.order = usize::from(a.order);
    let s = SolveSettings::default();
    let mut out = Vec::new();
    let n = a.current.len();
    for (k, &i) in a.current.iter().enumerate() {
        let f = if k + 1 == n && a.map.is_some() {
            let (f, rs, zs, z) =
                piston.field_map(i, &mesh, &s, 121).map_err(|e| anyhow::Error::from(e.in_file(&a.geometry)))?;
            let hm = mrlab_report::plot::Heatmap::field_map(&format!("|B| at {i} A"), &rs, &zs, z);
            let png = hm.png().map_err(anyhow::Error::from)?;
            if let Some(p) = &a.map {
                mrlab_core::write_atomic(p, &png).map_err(anyhow::Error::from)?;
            }
            f
        } else {
            piston.field(i, &mesh, &s).map_err(|e| anyhow::Error::from(e.in_file(&a.geometry)))?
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
        print_json(
            &serde_json::json!({"geometry": a.geometry, "results": rows, "map": a.map.as_ref().map(|p| p.display().to_string())}),
        )?;
    } else {
        let fm = |v: f64| mrlab_report::fmt_sig(v, 4);
        println!(
            "{}: {} turns, gap {} mm, {} elements",
            a.geometry,
            piston.turns,
            piston.gap_m * 1e3,
            out.first().map_or(0, |f| f.elements)
        );
        println!(
            "{:>8} {:>12} {:>12} {:>12} {:>12} {:>9} {:>9} {:>12} {:>6}",
            "I [A]", "B poles [T]", "B piston [T]", "tau_y [Pa]", "flux [Wb]", "leakage", "outside", "L [H]", "Newton"
        );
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

/// The design columns `mrlab magnetics sweep` reads (name, what it sets).
const DESIGN_COLUMNS: [&str; 6] = ["turns", "coil_length_mm", "coil_depth_mm", "gap_mm", "flange_mm", "current_a"];

/// `mrlab magnetics sweep`: one solve per design row, the rows sharded by number.
pub fn sweep(a: crate::cli::MagneticsSweepArgs, g: &mut Global) -> Result<(), Failure> {
    use mrlab_core::shard::{ShardFile, ShardRecord};
    let base = super::piston_arg("--geometry", &a.geometry)?;
    if !(a.mesh_gap_fraction > 0.0 && a.mesh_gap_fraction <= 1.0 && a.mesh_max_mm > 0.0 && a.mesh_max_mm.is_finite()) {
        return Err(bad("--mesh-gap-fraction must lie in (0, 1] and --mesh-max-mm be positive"));
    }
    if a.shard.is_some() && a.csv.is_some() {
        return Err(bad(
            "--csv needs the whole design: merge the shards first (mrlab merge part-*.json --out all.json --csv \
                all.csv)",
        ));
    }
    // a missing or unreadable design is bad input (exit 2)
    let t = mrlab_ingest::read_raw_table(&a.design).map_err(Failure::bad_input)?;
    let d = a.design.display();
    if !t.names.iter().any(|n| n == "current_a") {
        return Err(bad(format!("{d}: no current_a column (columns: {})", t.names.join(", "))));
    }
    // every run: its geometry and current, checked before any solve
    let mut runs: Vec<(Piston, f64, std::collections::BTreeMap<String, serde_json::Value>)> = Vec::new();
    for (r, row) in t.cells.iter().enumerate() {
        let line = t.lines.get(r).copied().unwrap_or(r + 2);
        let mut vals = std::collections::BTreeMap::new();
        let mut carried = std::collections::BTreeMap::new();
        for (c, name) in t.names.iter().enumerate() {
            if DESIGN_COLUMNS.contains(&name.as_str()) {
                let v = row.get(c).copied().flatten().filter(|v| v.is_finite()).ok_or_else(|| {
                    bad(format!(
                        "{d}:{line}:{}: {name}: expected a number, found '{}'",
                        c + 1,
                        t.text.get(r).and_then(|x| x.get(c)).map_or("", String::as_str)
                    ))
                })?;
                vals.insert(name.as_str(), v);
                carried.insert(name.clone(), serde_json::json!(v));
            } else {
                let text = t.text.get(r).and_then(|x| x.get(c)).cloned().unwrap_or_default();
                carried.insert(
                    name.clone(),
                    row.get(c).copied().flatten().map_or(serde_json::json!(text), |v| serde_json::json!(v)),
                );
            }
        }
        let get = |k: &str, default: f64| vals.get(k).copied().unwrap_or(default);
        let flange_default = 0.5 * (base.piston_length_m - base.coil_length_m) * 1e3;
        let p = base.with_coil(
            get("turns", base.turns),
            get("coil_length_mm", base.coil_length_m * 1e3) * 1e-3,
            get("coil_depth_mm", (base.piston_radius_m - base.core_radius_m) * 1e3) * 1e-3,
            get("gap_mm", base.gap_m * 1e3) * 1e-3,
            get("flange_mm", flange_default) * 1e-3,
        );
        let i = get("current_a", 0.0);
        if !(i.abs() <= 100.0) {
            return Err(bad(format!("{d}:{line}: current_a {i}: expected a current up to 100 A")));
        }
        p.validate(&format!("{d}:{line}")).map_err(anyhow::Error::from)?;
        runs.push((p, i, carried));
    }
    if runs.is_empty() {
        return Err(bad(format!("{d}: the design has no runs")));
    }
    let shard = super::shard_arg(a.shard.as_deref())?;
    let units = shard.units(runs.len()).map_err(anyhow::Error::from)?;
    let design_sha = mrlab_core::sha256_file(&a.design).map_err(anyhow::Error::from)?;
    let spec = serde_json::json!({"geometry": a.geometry, "piston": format!("{base:?}"), "design": d.to_string(), "design_sha256": design_sha, "mesh_gap_fraction": a.mesh_gap_fraction, "mesh_max_mm": a.mesh_max_mm, "order": a.order});
    let mut columns: Vec<String> = t.names.clone();
    columns.extend(
        [
            "gap_b_poles_t",
            "gap_b_piston_t",
            "yield_stress_poles_pa",
            "gap_flux_wb",
            "core_flux_wb",
            "leakage",
            "external_leakage",
            "inductance_h",
            "energy_j",
            "b_max_steel_t",
            "newton_iterations",
            "elements",
        ]
        .map(String::from),
    );
    let mut file = ShardFile::new("magnetics-design", spec, runs.len(), shard, columns);
    let s = SolveSettings::default();
    g.progress.start(&format!("solving (shard {}/{})", shard.index, shard.count), Some(units.len() as u64));
    // one solve per core, placed by run number (results do not depend on the thread count)
    let results = std::sync::Mutex::new(Vec::new());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let threads = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get).min(units.len());
    std::thread::scope(|sc| {
        for _ in 0..threads {
            sc.spawn(|| {
                loop {
                    let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&u) = units.get(k) else { break };
                    let (p, i, _) = &runs[u];
                    let mut mesh = p.default_mesh();
                    mesh.h_fine_m = (p.gap_m * a.mesh_gap_fraction).min(a.mesh_max_mm * 1e-3);
                    mesh.order = usize::from(a.order);
                    let r = p.field(*i, &mesh, &s);
                    if let Ok(mut v) = results.lock() {
                        v.push((u, r));
                    }
                }
            });
        }
    });
    let mut results = results.into_inner().map_err(|_| anyhow::anyhow!("a solver thread panicked"))?;
    g.progress.finish();
    results.sort_by_key(|(u, _)| *u);
    for (u, r) in results {
        let f = r.map_err(|e| anyhow::Error::from(e.in_file(&format!("{} (design run {})", a.geometry, u + 1))))?;
        let mut row = runs[u].2.clone();
        for (k, v) in [
            ("gap_b_poles_t", serde_json::json!(f.gap_b_poles_t)),
            ("gap_b_piston_t", serde_json::json!(f.gap_b_piston_t)),
            ("yield_stress_poles_pa", serde_json::json!(mrlab_flow::fluid::eq_7_2_pa(f.gap_b_poles_t))),
            ("gap_flux_wb", serde_json::json!(f.gap_flux_wb)),
            ("core_flux_wb", serde_json::json!(f.core_flux_wb)),
            ("leakage", serde_json::json!(f.leakage)),
            ("external_leakage", serde_json::json!(f.external_leakage)),
            ("inductance_h", serde_json::json!(f.inductance_h)),
            ("energy_j", serde_json::json!(f.energy_j)),
            ("b_max_steel_t", serde_json::json!(f.b_max_steel_t)),
            ("newton_iterations", serde_json::json!(f.iterations)),
            ("elements", serde_json::json!(f.elements)),
        ] {
            row.insert(k.to_owned(), v);
        }
        file.records.push(ShardRecord { unit: u, row, detail: serde_json::json!({"gap_profile": f.gap_profile}) });
    }
    super::merge::write(&file, &a.out, a.csv.as_deref())?;
    if g.json {
        print_json(
            &serde_json::json!({"out": a.out, "csv": a.csv, "kind": file.kind, "shard": [shard.index, shard.count], "runs": runs.len(), "records": file.records.len()}),
        )?;
    } else {
        println!(
            "shard {}/{}: {} of {} design runs solved → {}",
            shard.index,
            shard.count,
            file.records.len(),
            runs.len(),
            a.out.display()
        );
        for r in &file.records {
            println!(
                "  run {:>3}: B poles {} T",
                r.unit + 1,
                r.row
                    .get("gap_b_poles_t")
                    .and_then(serde_json::Value::as_f64)
                    .map_or_else(|| "-".into(), |v| mrlab_report::fmt_sig(v, 4))
            );
        }
    }
    Ok(())
}

/// `mrlab magnetics bh-table`: a material's curve as a dense table.
pub fn bh_table(a: crate::cli::MagneticsBhTableArgs, g: &mut Global) -> Result<(), Failure> {
    use mrlab_magnetics::material::BhCurve;
    if !(a.b_max.is_finite() && a.b_max > 0.0 && a.b_max <= 10.0) {
        return Err(bad(format!("--b-max {}: expected a flux density in (0, 10] T", a.b_max)));
    }
    if !(2..=1_000_000).contains(&a.points) {
        return Err(bad(format!("--points {}: expected 2 to 1000000 intervals", a.points)));
    }
    let (curve, source) = match a.material.as_str() {
        "sae1018" => (
            mrlab_magnetics::piston::sae1018().map_err(anyhow::Error::from)?,
            "FEMM 4.2 library, 1018 Steel (datasets/materials/sae1018_femm.csv)".to_owned(),
        ),
        "mrf132dg" => (
            mrlab_magnetics::piston::mrf132dg().map_err(anyhow::Error::from)?,
            "Carlson's law, phi = 0.32 (mrlab's MRF-132DG)".to_owned(),
        ),
        path => {
            let p = std::path::Path::new(path);
            if !p.is_file() {
                return Err(bad(format!(
                    "--material {path}: expected sae1018, mrf132dg or a B-H table CSV (no such file)"
                )));
            }
            (
                BhCurve::read_csv(p).map_err(|e| Failure::bad_input(BadInput(e.to_string())))?,
                format!("B-H table {path}"),
            )
        }
    };
    let (b, h) = curve.sample(a.b_max, a.points);
    let mut text = format!(
        "# {source}: H(B) by mrlab's monotone cubic Hermite interpolant (Fritsch-Carlson), saturated at mu0 beyond the \
            last point; {} intervals to {} T\nB_T,H_A_per_m\n",
        a.points, a.b_max
    );
    for (x, y) in b.iter().zip(&h) {
        text.push_str(&format!("{x:.9e},{y:.12e}\n"));
    }
    mrlab_core::write_atomic(&a.out, text.as_bytes()).map_err(anyhow::Error::from)?;
    if g.json {
        print_json(
            &serde_json::json!({"material": a.material, "out": a.out, "rows": b.len(), "b_max_t": a.b_max, "h_at_b_max_a_m": h.last()}),
        )?;
    } else {
        println!(
            "{}: {} rows to {} T (H = {} A/m) → {}",
            a.material,
            b.len(),
            a.b_max,
            mrlab_report::fmt_sig(h.last().copied().unwrap_or(0.0), 4),
            a.out.display()
        );
    }
    Ok(())
}
