//! The damper cycle: energy conservation, the power balance at every instant, the Bingham
//! yield-force limit, stroke symmetry without gas and the Newtonian closed form.

use mrlab_flow::config::preset;
use mrlab_flow::damper::{Damper, Excitation, Mode, SimSettings};

const PI: f64 = std::f64::consts::PI;

fn no_losses(mut d: Damper) -> Damper {
    d.effects.inertia = false;
    d.effects.minor_loss_coefficient = 0.0;
    d
}

/// Without inertia and entry/exit losses the work done on the rod over a cycle is the viscous
/// dissipation in the gap (the gas spring is conservative): ∮ F dx = ∫ D dt. Tolerance 1e-4:
/// both are trapezoid sums over the same 400 samples per cycle, whose errors differ at second
/// order in the step.
#[test]
fn cycle_energy_is_dissipation() {
    for m in Mode::ALL {
        let d = no_losses(preset(m).unwrap());
        for (f, i) in [(1.0, 0.1), (3.0, 0.4)] {
            let s = d
                .simulate(&Excitation { amplitude_m: 0.005, frequency_hz: f, current_a: i }, &SimSettings::default())
                .unwrap();
            let e = (s.energy_per_cycle_j - s.dissipated_per_cycle_j).abs() / s.dissipated_per_cycle_j;
            assert!(
                e < 1e-4,
                "{m:?} {f} Hz {i} A: E = {} J, ∫D dt = {} J",
                s.energy_per_cycle_j,
                s.dissipated_per_cycle_j
            );
        }
    }
}

/// The quasi-steady power balance at every instant: (F − F_gas) v = D (the rod's power goes
/// into the gap flow and nowhere else). This checks the sign and size of every force term (the
/// pressure on both piston faces, the wall shear on the piston) independently of the cycle.
/// Tolerance 1e-7: the nested root solves stop at 10⁻¹³ of their scales, and near the yield
/// force F v and D are differences of nearly equal terms.
#[test]
fn instantaneous_power_balance() {
    for m in Mode::ALL {
        let d = no_losses(preset(m).unwrap());
        for v in [-0.3, -0.05, 0.002, 0.12] {
            let s = d.instant(0.3, 0.001, v, 0.0).unwrap();
            let p = (s.force_n - s.gas_force_n) * v;
            assert!(
                (p - s.dissipation_w).abs() <= 1e-7 * s.dissipation_w.abs().max(1e-12),
                "{m:?} v = {v}: F v = {p} W, D = {} W",
                s.dissipation_w
            );
        }
    }
}

/// As the velocity vanishes the mixed and flow dampers' force tends to the yield force. A plug
/// that fills the annulus has τ = −τ_y at one wall and +τ_y at the other, which with
/// τ = −G r/2 + C/r gives the yield gradient 2 τ_y / h exactly, whatever the curvature. Mixed:
/// that pressure on the piston's rebound face plus τ_y on the piston wall; flow: the channel
/// walls belong to the piston, so the pressure acts on the whole bore minus the rod.
/// Tolerance 1e-3: at v = 10⁻⁷ m/s the viscous excess is far smaller.
#[test]
fn yield_force_limit() {
    for m in [Mode::Mixed, Mode::Flow] {
        let d = no_losses(preset(m).unwrap());
        let g = d.geometry;
        let (_, _, ty) = d.active_law(0.4);
        let s = d.instant(0.4, 0.0, 1e-7, 0.0).unwrap();
        let top = match m {
            Mode::Mixed => PI * (g.gap_inner_radius_m.powi(2) - g.rod_radius_m.powi(2)),
            _ => PI * (g.bore_radius_m.powi(2) - g.rod_radius_m.powi(2)),
        };
        let wall = if m == Mode::Mixed { ty * 2.0 * PI * g.gap_inner_radius_m * g.gap_length_m } else { 0.0 };
        let fy = 2.0 * ty * g.active_length_m / g.gap_m * top + wall;
        let f = s.force_n - s.gas_force_n;
        assert!(((f - fy) / fy).abs() < 1e-3, "{m:?}: {f} N vs {fy} N");
    }
}

/// With the accumulator at ambient pressure (and a large gas volume) the two strokes are
/// mirror images: peak rebound = peak compression. The accumulator's precharge on the rod area
/// is the whole asymmetry.
#[test]
fn symmetric_without_gas() {
    let mut d = preset(Mode::Mixed).unwrap();
    d.accumulator.precharge_pa = d.ambient_pa;
    d.accumulator.gas_volume_m3 = 1.0;
    let s = d
        .simulate(&Excitation { amplitude_m: 0.005, frequency_hz: 2.0, current_a: 0.4 }, &SimSettings::default())
        .unwrap();
    assert!(
        (s.peak_rebound_n - s.peak_compression_n).abs() < 1e-6 * s.peak_rebound_n,
        "{} vs {}",
        s.peak_rebound_n,
        s.peak_compression_n
    );
    let g = preset(Mode::Mixed).unwrap();
    let s2 = g
        .simulate(&Excitation { amplitude_m: 0.005, frequency_hz: 2.0, current_a: 0.4 }, &SimSettings::default())
        .unwrap();
    let gas = 2.0 * (g.accumulator.precharge_pa - g.ambient_pa) * g.rod_area_m2();
    // the polytropic pressure change over the stroke moves the difference by < 2 %
    assert!(((s2.peak_compression_n - s2.peak_rebound_n) / gas - 1.0).abs() < 0.02);
}

/// A flow-mode damper with a Newtonian fluid against the closed-form annular Poiseuille
/// pressure drop: Δp = 8 μ L Q / (π [R⁴ − r⁴ − (R² − r²)²/ln(R/r)]), F = Δp (A_bore − A_rod) plus the
/// gas force.
#[test]
fn newtonian_flow_mode_closed_form() {
    let mut d = no_losses(preset(Mode::Flow).unwrap());
    d.fluid.field.yield_poly_pa = vec![0.0];
    let g = d.geometry;
    let v = 0.08;
    let s = d.instant(0.2, 0.0, v, 0.0).unwrap();
    let (ri, ro) = (g.gap_inner_radius_m, g.gap_inner_radius_m + g.gap_m);
    let q = d.displaced_area_m2() * v;
    let mu = d.viscosity_pa_s();
    let dp =
        8.0 * mu * g.gap_length_m * q / (PI * (ro.powi(4) - ri.powi(4) - (ro * ro - ri * ri).powi(2) / (ro / ri).ln()));
    assert!(((s.dp_pa - dp) / dp).abs() < 1e-9, "{} vs {dp}", s.dp_pa);
    // the channel walls' shear carries Δp on the channel area: F = Δp (A_bore − A_rod)
    let area = d.displaced_area_m2();
    assert!(((s.force_n - s.gas_force_n - dp * area) / (dp * area)).abs() < 1e-9);
}
