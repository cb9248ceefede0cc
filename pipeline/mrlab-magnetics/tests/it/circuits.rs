//! Iron circuits: a pot core with an air gap against its reluctance model, the thesis piston,
//! and Newton on saturating steel.

use mrlab_magnetics::MU0;
use mrlab_magnetics::material::Material;
use mrlab_magnetics::mesh::{Mesh, MeshSettings, Rect};
use mrlab_magnetics::piston::{Piston, ideal_gap_b_t};
use mrlab_magnetics::solve::{Ends, Problem, SolveSettings};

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
    let mesh = Mesh::build(0.12, -0.12, 0.12, &rects, &MeshSettings { h_fine_m: 2.5e-4, h_coarse_m: 0.01, fine_box: (ro, -h / 2.0 - t, h / 2.0 + t) }).unwrap();
    let j = ni / ((ri - a) * h);
    let p = Problem { mesh, materials: vec![Material::VACUUM, Material::Linear { relative_permeability: 1e5 }, Material::VACUUM], current_density_a_m2: vec![0.0, 0.0, j], ends: Ends::Dirichlet };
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
        assert!(f.gap_b_poles_t < ideal_gap_b_t(p.turns, i, p.gap_m, &p.fluid().unwrap()), "{i} A: {} T above the ideal circuit", f.gap_b_poles_t);
        assert!(f.leakage > 0.0 && f.leakage < 1.0, "leakage {}", f.leakage);
        assert!(f.iterations >= 1 && f.iterations < 40);
        last = f.gap_b_poles_t;
    }
}
