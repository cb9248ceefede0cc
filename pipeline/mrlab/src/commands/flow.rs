//! `mrlab flow simulate`.

use std::fmt::Write as _;

use mrlab_flow::damper::{Damper, Excitation, Mode, SimSettings};
use mrlab_flow::fluid::{Law, LawKind};

use super::Global;
use crate::cli::FlowSimulateArgs;
use crate::output::{BadInput, Failure, print_json};

fn bad(msg: impl Into<String>) -> Failure {
    Failure::bad_input(BadInput(msg.into()))
}

fn damper_of(a: &FlowSimulateArgs) -> Result<Damper, Failure> {
    let mut d = match a.damper.parse::<Mode>() {
        Ok(m) => mrlab_flow::config::preset(m).map_err(anyhow::Error::from)?,
        Err(_) => {
            let p = std::path::Path::new(&a.damper);
            if !p.exists() {
                return Err(bad(format!(
                    "--damper {}: neither shear, flow, mixed nor an existing TOML file",
                    a.damper
                )));
            }
            mrlab_flow::config::read(p).map_err(anyhow::Error::from)?
        }
    };
    let visc = d.viscosity_pa_s();
    if let Some(l) = a.law {
        d.fluid.law = match l {
            LawKind::Bingham => Law::Bingham { yield_stress_pa: 0.0, plastic_viscosity_pa_s: visc },
            LawKind::HerschelBulkley => {
                // the damper file's own index, when it already is a Herschel-Bulkley fluid
                let file_n = match d.fluid.law {
                    Law::HerschelBulkley { flow_index, .. } => Some(flow_index),
                    _ => None,
                };
                let n = a.flow_index.or(file_n).ok_or_else(|| {
                    bad("--law herschel-bulkley needs --flow-index N (with n = 1 it is --law bingham)")
                })?;
                Law::HerschelBulkley { yield_stress_pa: 0.0, consistency_pa_sn: visc, flow_index: n }
            }
            LawKind::BiViscous => Law::BiViscous {
                yield_stress_pa: 0.0,
                plastic_viscosity_pa_s: visc,
                pre_yield_viscosity_pa_s: visc
                    * a.pre_yield_ratio.unwrap_or(mrlab_flow::config::DEFAULT_PRE_YIELD_RATIO),
            },
        };
    }
    if a.flow_index.is_some() && !matches!(d.fluid.law, Law::HerschelBulkley { .. }) {
        return Err(bad("--flow-index needs --law herschel-bulkley"));
    }
    if a.pre_yield_ratio.is_some() && !matches!(d.fluid.law, Law::BiViscous { .. }) {
        return Err(bad("--pre-yield-ratio needs --law bi-viscous"));
    }
    d.fluid.law.validate("--law", "fluid").map_err(anyhow::Error::from)?;
    Ok(d)
}

pub fn simulate(a: FlowSimulateArgs, g: &mut Global) -> Result<(), Failure> {
    for (name, v, ok) in [
        ("--current", a.current, a.current.is_finite() && a.current >= 0.0),
        ("--frequency", a.frequency, a.frequency.is_finite() && a.frequency > 0.0),
        ("--amplitude-mm", a.amplitude_mm, a.amplitude_mm.is_finite() && a.amplitude_mm > 0.0),
    ] {
        if !ok {
            return Err(bad(format!(
                "{name} {v}: expected a {} number",
                if name == "--current" { "non-negative" } else { "positive" }
            )));
        }
    }
    if a.cycles == 0 || a.cycles > 1000 {
        return Err(bad(format!("--cycles {}: expected 1 to 1000", a.cycles)));
    }
    if a.steps < 8 || a.steps > 100_000 {
        return Err(bad(format!("--steps {}: expected 8 to 100000 samples per cycle", a.steps)));
    }
    if a.cycles * a.steps > 1_000_000 {
        return Err(bad(format!(
            "--cycles {} × --steps {} = {} instants: at most 1 000 000 (each solves the gap flow; the model is \
                quasi-steady, so every cycle is the same)",
            a.cycles,
            a.steps,
            a.cycles * a.steps
        )));
    }
    let mut d = damper_of(&a)?;
    let mut field_note = None;
    if let Some(gname) = &a.field_from {
        let piston = super::piston_arg("--field-from", gname)?;
        if (piston.gap_m - d.geometry.gap_m).abs() > 1e-9 {
            eprintln!(
                "warning: the geometry's gap ({} mm) differs from the damper's ({} mm)",
                piston.gap_m * 1e3,
                d.geometry.gap_m * 1e3
            );
        }
        let mut currents = d.fluid.field.current_a.clone();
        if !currents.iter().any(|c| (c - a.current).abs() < 1e-12) {
            currents.push(a.current);
        }
        currents.retain(|c| *c > 0.0);
        currents.sort_by(f64::total_cmp);
        let fields = piston
            .fields(&currents, &piston.default_mesh(), &mrlab_magnetics::solve::SolveSettings::default())
            .map_err(anyhow::Error::from)?;
        d.fluid.field.current_a = currents;
        d.fluid.field.flux_density_t = fields.iter().map(|f| f.gap_b_poles_t).collect();
        d.geometry.active_length_m = (piston.piston_length_m - piston.coil_length_m).min(d.geometry.gap_length_m);
        field_note = Some(format!(
            "flux density from the magnetostatic solver ({gname}): {} T at {} A over the poles; active length = the \
                two poles, {} mm",
            mrlab_report::fmt_sig(d.fluid.field.flux_density_t(a.current), 4),
            a.current,
            mrlab_report::fmt_sig(d.geometry.active_length_m * 1e3, 3)
        ));
    }
    let exc = Excitation { amplitude_m: a.amplitude_mm * 1e-3, frequency_hz: a.frequency, current_a: a.current };
    let sim =
        d.simulate(&exc, &SimSettings { cycles: a.cycles, steps_per_cycle: a.steps }).map_err(anyhow::Error::from)?;
    if let Some(out) = &a.out {
        let mut csv = String::from(
            "time_s,displacement_m,velocity_m_s,force_n,pressure_difference_pa,compression_pressure_pa,rebound_pressure_pa,gap_velocity_m_s,gap_force_n,inertia_force_n,minor_loss_force_n,gas_force_n,dissipation_w\n",
        );
        for s in &sim.samples {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                s.t_s,
                s.x_m,
                s.v_m_s,
                s.force_n,
                s.dp_pa,
                s.p_compression_pa,
                s.p_rebound_pa,
                s.gap_velocity_m_s,
                s.gap_force_n,
                s.inertia_force_n,
                s.minor_loss_force_n,
                s.gas_force_n,
                s.dissipation_w
            );
        }
        mrlab_core::write_atomic(out, csv.as_bytes()).map_err(anyhow::Error::from)?;
    }
    for w in &sim.warnings {
        eprintln!("warning: {w}");
    }
    if g.json {
        let summary = serde_json::json!({
            "damper": d.name,
            "mode": d.mode.name(),
            "current_a": sim.current_a,
            "frequency_hz": sim.frequency_hz,
            "amplitude_m": sim.amplitude_m,
            "flux_density_t": sim.flux_density_t,
            "yield_stress_pa": sim.yield_stress_pa,
            "peak_rebound_force_n": sim.peak_rebound_n,
            "peak_compression_force_n": sim.peak_compression_n,
            "energy_per_cycle_j": sim.energy_per_cycle_j,
            "ceq_n_s_m": sim.ceq_n_s_m,
            "min_chamber_pressure_pa": sim.min_pressure_pa,
            "reynolds_max": sim.reynolds_max,
            "womersley": sim.womersley,
            "warnings": sim.warnings,
            "trace_csv": a.out.as_ref().map(|p| p.display().to_string()),
            "field_source": field_note.clone().unwrap_or_else(|| "the damper file's B(I) table".into()),
            "active_length_m": d.geometry.active_length_m,
        });
        print_json(&summary)?;
    } else {
        let f = |v: f64| mrlab_report::fmt_sig(v, 4);
        println!(
            "{} ({} mode), {} A, {} Hz, X = {} mm",
            d.name,
            d.mode.name(),
            sim.current_a,
            sim.frequency_hz,
            a.amplitude_mm
        );
        println!(
            "  flux density {} T, yield stress {} Pa ({})",
            f(sim.flux_density_t),
            f(sim.yield_stress_pa),
            d.fluid.name
        );
        if let Some(n) = &field_note {
            println!("  {n}");
        }
        println!("  peak force: rebound {} N, compression {} N", f(sim.peak_rebound_n), f(sim.peak_compression_n));
        println!("  energy per cycle {} J, C_eq {} N·s/m", f(sim.energy_per_cycle_j), f(sim.ceq_n_s_m));
        println!(
            "  lowest chamber pressure {} kPa (absolute); gap Reynolds number ≤ {}, Womersley number {}",
            f(sim.min_pressure_pa / 1e3),
            f(sim.reynolds_max),
            f(sim.womersley)
        );
        if let Some(o) = &a.out {
            println!("  time series: {}", o.display());
        }
    }
    Ok(())
}
