//! Iron circuits: a pot core with an air gap against its reluctance model, the thesis piston,
//! and Newton on saturating steel.

use mrlab_magnetics::MU0;
use mrlab_magnetics::material::Material;
use mrlab_magnetics::mesh::{Mesh, MeshSettings, Rect};
use mrlab_magnetics::piston::{Piston, ideal_gap_b_t};
use mrlab_magnetics::solve::{Ends, FieldProblem, SolveSettings};

/// A pot core (centre post radius a, shell, top and bottom plates, μ_r = 10⁵) with an air gap g
/// across the centre post. The reluctance model with infinitely permeable iron gives
/// B = μ₀ N I / g in the gap; fringing around a gap of g/a = 0.02 lowers the centre value by
/// less than 2 %, and leakage is nil at μ_r = 10⁵.
#[test]
fn pot_core_gap_against_reluctance_model() {
    let (a, g, ni) = (0.01, 0.0002, 200.0);
    let (ri, ro, h) = (0.02, 0.025, 0.03); // window from a to ri, shell ri..ro, window height h
    let t = 0.005; // plate thickness
    let rects = [
        Rect { r0: 0.0, r1: ro, z0: -h / 2.0 - t, z1: h / 2.0 + t, region: 1 },
        Rect { r0: a, r1: ri, z0: -h / 2.0, z1: h / 2.0, region: 2 },
        Rect { r0: 0.0, r1: a, z0: -g / 2.0, z1: g / 2.0, region: 0 },
    ];
    let mesh = Mesh::build(
        0.12,
        -0.12,
        0.12,
        &rects,
        &MeshSettings { h_fine_m: 2.5e-4, h_coarse_m: 0.01, fine_box: (ro, -h / 2.0 - t, h / 2.0 + t), order: 1 },
    )
    .unwrap();
    let j = ni / ((ri - a) * h);
    let p = FieldProblem {
        mesh,
        materials: vec![Material::VACUUM, Material::Linear { relative_permeability: 1e5 }, Material::VACUUM],
        current_density_a_m2: vec![0.0, 0.0, j],
        ends: Ends::Dirichlet,
    };
    let s = p.solve(&SolveSettings::default()).unwrap();
    let m = &p.mesh;
    // mean B_z in the gap within r = 5 mm, from the flux through that circle at the gap's face
    let i = m.r.iter().position(|&x| (x - 0.005).abs() < 1e-9).unwrap_or_else(|| m.r.partition_point(|&x| x < 0.005));
    let jz = m.z.iter().position(|&x| (x - g / 2.0).abs() < 1e-12).unwrap();
    let r = m.r[i];
    let bz = (2.0 * s.psi[m.node(i, jz)] / (r * r)).abs();
    let ideal = MU0 * ni / g;
    assert!(bz < ideal && bz > 0.98 * ideal, "{bz} vs ideal {ideal}");
}

/// The thesis's chapter-7 piston: the field rises with current below the ideal-circuit value
/// B_fluid(N I / (2g)) (steel reluctance and leakage lower it), the gap flux is at most the core flux,
/// and Newton converges on the saturating steel and fluid.
#[test]
fn thesis_piston_field_is_physical() {
    let p = Piston::thesis_ch7();
    let mesh = p.default_mesh();
    let mut last = 0.0;
    for i in [0.1, 0.3, 0.5] {
        let f = p.field(i, &mesh, &SolveSettings::default()).unwrap();
        assert!(f.gap_b_poles_t > last, "{i} A: {} T", f.gap_b_poles_t);
        assert!(
            f.gap_b_poles_t < ideal_gap_b_t(p.turns, i, p.gap_m, &p.fluid().unwrap()),
            "{i} A: {} T above the ideal circuit",
            f.gap_b_poles_t
        );
        assert!(f.leakage > 0.0 && f.leakage < 1.0, "leakage {}", f.leakage);
        assert!(f.iterations >= 1 && f.iterations < 40);
        last = f.gap_b_poles_t;
    }
}

/// A geometry naming a B-H table by file: the FEMM table as `{ bh_csv = ... }` gives the
/// built-in `sae1018` field exactly (the same points, the same interpolant); a missing table
/// or an unknown key names the field.
#[test]
fn geometry_reads_user_bh_tables() {
    let dir = std::env::temp_dir().join(format!("mrlab-bh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let femm = concat!(env!("CARGO_MANIFEST_DIR"), "/../../datasets/materials/sae1018_femm.csv");
    std::fs::copy(femm, dir.join("steel.csv")).unwrap();
    let geo = |piston: &str| {
        format!(
            "[piston]\npiston_diameter_mm = 30\ncore_diameter_mm = 16\npiston_length_mm = 30\ncoil_length_mm = \
                26\ngap_mm = 1\nturns = 300\n[cylinder]\nlayers = [{{ thickness_mm = 1, material = 2000 \
                }}]\n[materials]\npiston = {piston}\nfluid = \"mrf132dg\"\n"
        )
    };
    let f = dir.join("g.toml");
    std::fs::write(&f, geo("{ bh_csv = \"steel.csv\" }")).unwrap();
    let p = mrlab_magnetics::piston::read(&f).unwrap();
    let mut mesh = p.default_mesh();
    mesh.h_fine_m = 0.4e-3;
    let s = SolveSettings::default();
    let a = p.field(0.4, &mesh, &s).unwrap();
    std::fs::write(&f, geo("\"sae1018\"")).unwrap();
    let b = mrlab_magnetics::piston::read(&f).unwrap().field(0.4, &mesh, &s).unwrap();
    assert_eq!(a.gap_b_poles_t.to_bits(), b.gap_b_poles_t.to_bits());
    std::fs::write(&f, geo("{ bh_csv = \"none.csv\" }")).unwrap();
    let e = mrlab_magnetics::piston::read(&f).unwrap_err().to_string();
    assert!(e.contains("materials.piston.bh_csv") && e.contains("none.csv"), "{e}");
    std::fs::write(&f, geo("{ bh = \"steel.csv\" }")).unwrap();
    let e = mrlab_magnetics::piston::read(&f).unwrap_err().to_string();
    assert!(e.contains("materials.piston.bh") && e.contains("unknown key"), "{e}");
    std::fs::write(dir.join("steel.csv"), "B,H\n0.5,100\n0.4,200\n").unwrap();
    std::fs::write(&f, geo("{ bh_csv = \"steel.csv\" }")).unwrap();
    let e = mrlab_magnetics::piston::read(&f).unwrap_err().to_string();
    assert!(e.contains("steel.csv:3:1") && e.contains("materials.piston.bh_csv"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Second-order elements on the thesis piston: energy equals the source work for a linear
/// case (Galerkin orthogonality, to round-off), and the gap field converges faster than with
/// first order: the change from 0.4 to 0.2 mm is at most half of first order's.
#[test]
fn second_order_piston_is_consistent_and_converges_faster() {
    let mut p = Piston::thesis_ch7();
    let s = SolveSettings::default();
    let at = |p: &Piston, h: f64, order: usize| {
        let mut m = p.default_mesh();
        m.h_fine_m = h;
        m.order = order;
        p.field(0.4, &m, &s).unwrap()
    };
    let (a1, b1) = (at(&p, 0.4e-3, 1).gap_b_poles_t, at(&p, 0.2e-3, 1).gap_b_poles_t);
    let (a2, b2) = (at(&p, 0.4e-3, 2).gap_b_poles_t, at(&p, 0.2e-3, 2).gap_b_poles_t);
    let (d1, d2) = (((a1 - b1) / b1).abs(), ((a2 - b2) / b2).abs());
    eprintln!("P1 change {d1:.2e}, P2 change {d2:.2e}; P1 {b1}, P2 {b2}");
    assert!(d2 < 0.5 * d1, "P1 change {d1}, P2 change {d2}");
    assert!(((b2 - b1) / b1).abs() < 5e-3, "{b1} vs {b2}");
    use mrlab_magnetics::piston::MaterialSpec;
    p.piston_material = MaterialSpec::RelativePermeability(1000.0);
    p.fluid_material = MaterialSpec::RelativePermeability(5.0);
    let mut m = p.default_mesh();
    m.order = 2;
    let pr = p.problem(0.4, &m).unwrap();
    let sol = pr.solve(&s).unwrap();
    assert!(
        ((sol.energy_j - sol.source_work_j) / sol.energy_j).abs() < 1e-9,
        "{} vs {}",
        sol.energy_j,
        sol.source_work_j
    );
}

/// The share of the core flux returning outside the cylinder, checked by flux conservation
/// instead of by ψ: the return flux through the midplane beyond the cylinder, integrated from
/// the element fields B_z (as a probe would measure them) over the annulus out to the domain
/// boundary, equals what `external_leakage` reads from ψ at the cylinder's outer radius
/// (ψ = 0 at the boundary: the net flux through the whole midplane is zero). The element fields
/// sit half a cell above the midplane (where ∂B_z/∂z = 0 by symmetry) and the cells grow to 5 mm
/// only beyond r ≈ 50 mm: (Δr/r)²/12 ≈ 0.1 %, so the bound is 0.2 %; a steel
/// wall keeps the flux in (less than the aluminium wall), and a wall of μ_r 1 equals aluminium.
#[test]
fn external_leakage_by_flux_conservation() {
    use mrlab_magnetics::piston::MaterialSpec;
    let s = SolveSettings::default();
    let mut shares = Vec::new();
    for wall in [
        MaterialSpec::RelativePermeability(2000.0),
        MaterialSpec::Named("aluminium".into()),
        MaterialSpec::RelativePermeability(1.0),
    ] {
        let mut p = Piston::thesis_ch7();
        p.cylinder = vec![(0.001, wall)];
        let mut m = p.default_mesh();
        m.h_fine_m = 0.25e-3;
        let f = p.field(0.4, &m, &s).unwrap();
        let pr = p.problem(0.4, &m).unwrap();
        let sol = pr.solve(&s).unwrap();
        let mesh = &pr.mesh;
        let j0 = mesh.z.iter().position(|&z| z == 0.0).unwrap();
        let ro = p.outer_radius_m();
        let mut returned = 0.0;
        for i in 0..mesh.r.len() - 1 {
            if mesh.r[i] < ro - 1e-12 {
                continue;
            }
            let c = j0 * (mesh.r.len() - 1) + i;
            let bz = 0.5 * (sol.b[2 * c].1 + sol.b[2 * c + 1].1);
            returned += bz * std::f64::consts::PI * (mesh.r[i + 1].powi(2) - mesh.r[i].powi(2));
        }
        let share = returned.abs() / f.core_flux_wb;
        eprintln!("external leakage {} by ψ, {share} by the return flux", f.external_leakage);
        assert!((share / f.external_leakage - 1.0).abs() < 2e-3, "{share} vs {}", f.external_leakage);
        shares.push(f.external_leakage);
    }
    assert!(shares[0] < shares[1], "{shares:?}");
    assert_eq!(shares[1].to_bits(), shares[2].to_bits());
}

/// A winding's resistance is the wire's ρ L / A over the length of its turns, and square
/// packing fills a window of n × m wire diameters with exactly n·m turns.
#[test]
fn winding_resistance_and_window_fill_follow_the_wire() {
    use mrlab_magnetics::piston::Winding;
    // 30 AWG copper: bare diameter 0.2546 mm, ρ = 1.724e-8 Ω·m at 20 °C (IEC 60028)
    let bare_m: f64 = 0.2546e-3;
    let ohm_per_m = 1.724e-8 / (std::f64::consts::PI * bare_m * bare_m / 4.0);
    assert!((ohm_per_m - 0.3386).abs() < 0.001, "30 AWG: {ohm_per_m} Ω/m (study.toml: 0.3386)");
    let w = Winding { ohm_per_m, wire_outer_diameter_m: 0.287e-3 };
    // 500 turns on a 10 mm mean radius: 31.4 m of wire
    let length_m = 500.0 * 2.0 * std::f64::consts::PI * 0.010;
    assert!(
        (w.resistance_ohm(500.0, 0.010) - 1.724e-8 * length_m / (std::f64::consts::PI * bare_m * bare_m / 4.0)).abs()
            < 1e-12
    );
    let d = w.wire_outer_diameter_m;
    assert!((w.window_fill(40.0 * 25.0, 40.0 * d, 25.0 * d) - 1.0).abs() < 1e-12);
    assert!(w.window_fill(40.0 * 25.0 + 1.0, 40.0 * d, 25.0 * d) > 1.0, "one turn more does not fit");
}
