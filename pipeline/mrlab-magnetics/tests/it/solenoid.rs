//! Solenoids in air: closed-form fields.

use mrlab_magnetics::MU0;
use mrlab_magnetics::material::Material;
use mrlab_magnetics::mesh::{Mesh, MeshSettings, Rect};
use mrlab_magnetics::solve::{Ends, FieldProblem, SolveSettings};

/// An infinitely long thick solenoid (r1 < r < r2, current density J) inside a domain of radius
/// R with ψ = 0 on the axis and at R: the field is axial, B_in inside, B_in − μ₀ J (r − r1) in
/// the winding, and a uniform return field B_out outside (ψ(R) = 0 means zero net flux). The
/// exact flux function ψ(r) = ∫₀^r B_z r' dr'.
fn exact_psi(r: f64, r1: f64, r2: f64, big_r: f64, mu0j: f64) -> f64 {
    // unknowns B_in, B_out: B_in − B_out = μ₀J(r2 − r1); total flux 0
    // flux = B_in r1²/2 + ∫_{r1}^{r2} (B_out + μ₀J(r2 − s)) s ds + B_out (R² − r2²)/2 = 0
    let coil = |b_out: f64| {
        b_out * (r2 * r2 - r1 * r1) / 2.0 + mu0j * (r2 * (r2 * r2 - r1 * r1) / 2.0 - (r2.powi(3) - r1.powi(3)) / 3.0)
    };
    // linear in B_out: B_in = B_out + μ₀J w
    let w = r2 - r1;
    let a = r1 * r1 / 2.0 + (r2 * r2 - r1 * r1) / 2.0 + (big_r * big_r - r2 * r2) / 2.0;
    let c = mu0j * w * r1 * r1 / 2.0 + coil(0.0);
    let b_out = -c / a;
    let b_in = b_out + mu0j * w;
    if r <= r1 {
        b_in * r * r / 2.0
    } else if r <= r2 {
        b_in * r1 * r1 / 2.0
            + b_out * (r * r - r1 * r1) / 2.0
            + mu0j * (r2 * (r * r - r1 * r1) / 2.0 - (r.powi(3) - r1.powi(3)) / 3.0)
    } else {
        exact_psi(r2, r1, r2, big_r, mu0j) + b_out * (r * r - r2 * r2) / 2.0
    }
}

fn long_solenoid(h: f64, order: usize) -> (f64, f64) {
    let (r1, r2, big_r, j) = (0.01, 0.012, 0.04, 1.0e6);
    let rects = [Rect { r0: r1, r1: r2, z0: -1.0, z1: 1.0, region: 1 }];
    let mesh = Mesh::build(
        big_r,
        -0.004,
        0.004,
        &rects,
        &MeshSettings { h_fine_m: h, h_coarse_m: h, fine_box: (big_r, -0.004, 0.004), order },
    )
    .unwrap();
    let p = FieldProblem {
        mesh,
        materials: vec![Material::VACUUM, Material::VACUUM],
        current_density_a_m2: vec![0.0, j],
        ends: Ends::Neumann,
    };
    let s = p.solve(&SolveSettings::default()).unwrap();
    let m = &p.mesh;
    let mut err: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for n in 0..m.nodes() {
        let (r, _) = m.coords(n);
        let e = exact_psi(r, r1, r2, big_r, MU0 * j);
        err = err.max((s.psi[n] - e).abs());
        scale = scale.max(e.abs());
    }
    // B_z inside from the flux through the circle r = 5 mm: B = 2ψ/r² (uniform field)
    let b_in = 2.0 * exact_psi(1e-3, r1, r2, big_r, MU0 * j) / 1e-6;
    let i = m.r.iter().position(|&x| (x - 0.005).abs() < 1e-9).unwrap();
    let bz = 2.0 * s.psi[m.node(i, 0)] / (0.005 * 0.005);
    ((err / scale), ((bz - b_in) / b_in).abs())
}

/// The long solenoid at 1, 0.5 and 0.25 mm with elements of `order`: the flux-function errors,
/// the observed orders between successive meshes, each asserted inside `orders`, and the field
/// inside the bore asserted within `b_tol`.
fn convergence(order: usize, orders: std::ops::Range<f64>, b_tol: f64) -> Vec<f64> {
    let mut errs = Vec::new();
    for h in [1e-3, 5e-4, 2.5e-4] {
        let (e, eb) = long_solenoid(h, order);
        assert!(eb < b_tol, "order {order}, h {h}: B inside off by {eb}");
        errs.push(e);
    }
    let observed: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("order {order}: observed orders {observed:?}, errors {errs:?}");
    for o in &observed {
        assert!(orders.contains(o), "order {order}: observed orders {observed:?}, errors {errs:?}");
    }
    errs
}

#[test]
fn long_solenoid_converges_at_second_order() {
    // inside the bore the field is uniform and P1 represents ψ = B r²/2 up to O(h²)
    let errs = convergence(1, 1.7..2.3, 1e-2);
    assert!(errs[2] < 1e-3, "{errs:?}");
}

#[test]
fn long_solenoid_second_order_elements_converge_at_third_order() {
    // quadratic elements hold ψ = B r²/2 of the bore and the return field exactly; the cubic
    // term of the winding leaves an O(h³) error (a Galerkin method with exact stiffness would
    // give h³ in the maximum norm; the 1/r weight is integrated by a degree-4 rule)
    let errs = convergence(2, 2.7..3.3, 1e-4);
    // and below first order on a mesh four times as fine
    let (e1, _) = long_solenoid(2.5e-4, 1);
    assert!(errs[0] < e1, "P2 at 1 mm {} vs P1 at 0.25 mm {e1}", errs[0]);
}

/// The centre field of a thick finite solenoid (inner radius a1, outer a2, length L, current
/// density J): B = μ₀ J (L/2) ln[(a2 + √(a2² + L²/4)) / (a1 + √(a1² + L²/4))]. The FEM domain is
/// truncated at ψ = 0 about 12 coil sizes away (a dipole's far field falls as 1/d³: < 0.1 %).
#[test]
fn finite_solenoid_centre_field() {
    let (a1, a2, l, j) = (0.01, 0.015, 0.04, 2.0e6);
    let rects = [Rect { r0: a1, r1: a2, z0: -l / 2.0, z1: l / 2.0, region: 1 }];
    let mesh = Mesh::build(
        0.3,
        -0.3,
        0.3,
        &rects,
        &MeshSettings { h_fine_m: 5e-4, h_coarse_m: 0.02, fine_box: (0.02, -0.025, 0.025), order: 1 },
    )
    .unwrap();
    let p = FieldProblem {
        mesh,
        materials: vec![Material::VACUUM, Material::VACUUM],
        current_density_a_m2: vec![0.0, j],
        ends: Ends::Dirichlet,
    };
    let s = p.solve(&SolveSettings::default()).unwrap();
    let m = &p.mesh;
    let half = l / 2.0;
    let exact = MU0 * j * half * ((a2 + (a2 * a2 + half * half).sqrt()) / (a1 + (a1 * a1 + half * half).sqrt())).ln();
    // B_z at the centre from ψ at the node nearest (r = 2 mm, z = 0): B_z ≈ 2ψ/r² (uniform there to O(r²/L²))
    let i = m.r.iter().position(|&x| (x - 2e-3).abs() < 1e-9).unwrap_or_else(|| m.r.partition_point(|&x| x < 2e-3));
    let jz = m.z.iter().position(|&x| x.abs() < 1e-12).unwrap();
    let r = m.r[i];
    let bz = 2.0 * s.psi[m.node(i, jz)] / (r * r);
    assert!(((bz - exact) / exact).abs() < 5e-3, "{bz} vs {exact}");
    // energy = ½ λ I: the Galerkin solution satisfies it to round-off (linear materials)
    assert!(((s.energy_j - s.source_work_j) / s.energy_j).abs() < 1e-9, "{} vs {}", s.energy_j, s.source_work_j);
}
