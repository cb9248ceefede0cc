//! The damper piston (thesis Fig. 6.2, Table 7.1): geometry, materials, and what a designer
//! reads off the field.
//!
//! Regions (painted in this order over the surrounding air): the fluid-filled cylinder bore
//! (chambers and gap), the cylinder wall (one or two layers), the piston core, the two flanges
//! (poles) and the coil window between them. The coil carries N I over its window; the flux
//! crosses the gap radially at the flanges.

use serde::Deserialize;

use crate::material::{BhCurve, Material};
use crate::mesh::{Mesh, MeshSettings, Rect};
use crate::solve::{Ends, FieldProblem, FieldSolution, SolveSettings};
use crate::{MU0, MagError, Result};

/// A material by name: `sae1018`, `mrf132dg`, `air`/`aluminium`/`copper`/`stainless`, a
/// relative permeability, or a user's B-H table.
#[derive(Debug, Clone, PartialEq)]
pub enum MaterialSpec {
    /// By name.
    Named(String),
    /// Constant μ_r.
    RelativePermeability(f64),
    /// A B-H table read from CSV (`{ bh_csv = "file.csv" }`, the path relative to the geometry
    /// file).
    Table(std::sync::Arc<TableMaterial>),
}

/// A B-H curve read from a user's table.
#[derive(Clone, PartialEq)]
pub struct TableMaterial {
    /// The file as named in the geometry.
    pub source: String,
    /// The curve.
    pub curve: BhCurve,
}

impl std::fmt::Debug for TableMaterial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // the points' digest, not the points: a sweep's spec names the table compactly
        write!(
            f,
            "TableMaterial({:?}, {} points, fnv1a {:016x})",
            self.source,
            self.curve.points().0.len(),
            self.curve.digest()
        )
    }
}

/// The wire a coil is wound with: its resistance per length and outer diameter (insulation
/// included), for the coil's resistance and whether its turns fit the window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Winding {
    /// Resistance per metre of wire [Ω/m].
    pub ohm_per_m: f64,
    /// Outer diameter of the insulated wire [m].
    pub wire_outer_diameter_m: f64,
}

impl Winding {
    /// Resistance [Ω] of `turns` turns whose mean turn has radius `mean_radius_m`.
    pub fn resistance_ohm(&self, turns: f64, mean_radius_m: f64) -> f64 {
        turns * 2.0 * std::f64::consts::PI * mean_radius_m * self.ohm_per_m
    }

    /// Window fill: the turns' square-packed area (one wire diameter squared each) over the
    /// window area `height_m × width_m`; at most 1 fits.
    pub fn window_fill(&self, turns: f64, height_m: f64, width_m: f64) -> f64 {
        let d = self.wire_outer_diameter_m;
        turns * d * d / (height_m * width_m)
    }
}

/// The piston geometry in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Piston {
    /// Piston radius [m].
    pub piston_radius_m: f64,
    /// Core radius (inside the coil window) [m].
    pub core_radius_m: f64,
    /// Piston length [m].
    pub piston_length_m: f64,
    /// Coil window length (piston length minus both flanges) [m].
    pub coil_length_m: f64,
    /// Radial gap [m].
    pub gap_m: f64,
    /// Coil turns.
    pub turns: f64,
    /// Cylinder wall layers from the bore outwards: (thickness [m], material).
    pub cylinder: Vec<(f64, MaterialSpec)>,
    /// Fluid chamber length on each side of the piston [m].
    pub chamber_length_m: f64,
    /// Piston material.
    pub piston_material: MaterialSpec,
    /// Fluid material.
    pub fluid_material: MaterialSpec,
}

/// |B| on a grid: `[j][i]` at (r_i, z_j) [T].
pub type FieldGrid = Vec<Vec<f64>>;

/// Field outputs of one solve.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Field {
    /// Coil current [A].
    pub current_a: f64,
    /// (z [m], |B| [T]) along the gap centreline, one value per element row.
    pub gap_profile: Vec<(f64, f64)>,
    /// Mean |B| over the two poles (flanges) on the gap centreline [T].
    pub gap_b_poles_t: f64,
    /// Mean |B| over the piston length on the gap centreline [T].
    pub gap_b_piston_t: f64,
    /// Flux crossing the gap over one pole [Wb].
    pub gap_flux_wb: f64,
    /// Flux through the core at the midplane [Wb].
    pub core_flux_wb: f64,
    /// 1 − gap flux / core flux.
    pub leakage: f64,
    /// Fraction of the core flux that returns outside the cylinder: the flux through the
    /// midplane disc out to the cylinder's outer radius over the core flux (2π ψ(R_o, 0) /
    /// 2π ψ(r_core, 0)); what magnetises parts near the damper.
    pub external_leakage: f64,
    /// Flux linkage / current [H].
    pub inductance_h: f64,
    /// Magnetic energy [J].
    pub energy_j: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Triangles.
    pub elements: usize,
    /// Largest |B| in the piston steel [T].
    pub b_max_steel_t: f64,
}

const AIR: usize = 0;
const FLUID: usize = 1;
const CORE: usize = 2;
const COIL: usize = 3;
const WALL0: usize = 4;

fn material(spec: &MaterialSpec, field: &str) -> Result<Material> {
    match spec {
        MaterialSpec::RelativePermeability(m) => {
            if m.is_finite() && *m >= 1.0 {
                Ok(Material::Linear { relative_permeability: *m })
            } else {
                Err(MagError::Config {
                    file: "<geometry>".into(),
                    field: field.into(),
                    message: format!("expected a relative permeability ≥ 1, found {m}"),
                })
            }
        }
        MaterialSpec::Table(t) => Ok(Material::Nonlinear(t.curve.clone())),
        MaterialSpec::Named(n) => match n.as_str() {
            "air" | "aluminium" | "aluminum" | "copper" | "stainless" => Ok(Material::VACUUM),
            "sae1018" => Ok(Material::Nonlinear(sae1018()?)),
            "mrf132dg" => Ok(Material::Nonlinear(mrf132dg()?)),
            other => Err(MagError::Config {
                file: "<geometry>".into(),
                field: field.into(),
                message: format!(
                    "unknown material '{other}' (expected sae1018, mrf132dg, air, aluminium, copper, stainless or a \
                        relative permeability)"
                ),
            }),
        },
    }
}

/// SAE 1018 steel: FEMM 4.2's library entry "1018 Steel" (D. Meeker), as shipped in
/// `datasets/materials/sae1018_femm.csv`.
///
/// # Errors
/// Never for the built-in table.
pub fn sae1018() -> Result<BhCurve> {
    let text = include_str!("../../../datasets/materials/sae1018_femm.csv");
    let (mut b, mut h) = (Vec::new(), Vec::new());
    for l in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let mut it = l.split(',');
        if let (Some(x), Some(y)) =
            (it.next().and_then(|v| v.trim().parse::<f64>().ok()), it.next().and_then(|v| v.trim().parse::<f64>().ok()))
        {
            b.push(x);
            h.push(y);
        }
    }
    BhCurve::new(&b, &h, "datasets/materials/sae1018_femm.csv")
}

/// MRF-132DG: Carlson's law at 32 % iron by volume ([`BhCurve::carlson`]), tabulated at 60
/// fields up to 2 MA/m.
///
/// # Errors
/// Never for the built-in law.
pub fn mrf132dg() -> Result<BhCurve> {
    BhCurve::carlson(0.32, 2.0e6, 60)
}

impl Piston {
    /// Checks the dimensions.
    ///
    /// # Errors
    /// [`MagError::Config`] naming the field.
    pub fn validate(&self, file: &str) -> Result<()> {
        let bad = |f: &str, m: String| Err(MagError::Config { file: file.into(), field: f.into(), message: m });
        // (field, value, factor to the file's unit, unit): messages quote what the user wrote
        for (f, v, to_user, unit) in [
            ("piston.piston_diameter_mm", self.piston_radius_m, 2e3, " mm"),
            ("piston.core_diameter_mm", self.core_radius_m, 2e3, " mm"),
            ("piston.piston_length_mm", self.piston_length_m, 1e3, " mm"),
            ("piston.coil_length_mm", self.coil_length_mm_m(), 1e3, " mm"),
            ("piston.gap_mm", self.gap_m, 1e3, " mm"),
            ("piston.turns", self.turns, 1.0, ""),
            ("cylinder.chamber_length_mm", self.chamber_length_m, 1e3, " mm"),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(f, format!("expected a positive value, found {}{unit}", v * to_user));
            }
        }
        if self.core_radius_m >= self.piston_radius_m {
            return bad(
                "piston.core_diameter_mm",
                "the core must be narrower than the piston (the coil window lies between them)".into(),
            );
        }
        if self.coil_length_m >= self.piston_length_m {
            return bad(
                "piston.coil_length_mm",
                "the coil window must be shorter than the piston (the flanges close it)".into(),
            );
        }
        if self.cylinder.is_empty() {
            return bad("cylinder.layers", "expected at least one cylinder layer".into());
        }
        for (k, (t, _)) in self.cylinder.iter().enumerate() {
            if !(t.is_finite() && *t > 0.0) {
                return bad(
                    &format!("cylinder.layers[{k}].thickness_mm"),
                    format!("expected a positive thickness, found {} mm", t * 1e3),
                );
            }
        }
        Ok(())
    }

    fn coil_length_mm_m(&self) -> f64 {
        self.coil_length_m
    }

    /// Bore radius.
    pub fn bore_radius_m(&self) -> f64 {
        self.piston_radius_m + self.gap_m
    }

    /// Outer radius of the cylinder.
    pub fn outer_radius_m(&self) -> f64 {
        self.bore_radius_m() + self.cylinder.iter().map(|c| c.0).sum::<f64>()
    }

    /// The rectangles and the problem (materials, current density at `current_a`).
    ///
    /// # Errors
    /// Unknown materials or a degenerate mesh.
    pub fn problem(&self, current_a: f64, mesh: &MeshSettings) -> Result<FieldProblem> {
        let (rp, rc, lp, lc, g) =
            (self.piston_radius_m, self.core_radius_m, self.piston_length_m, self.coil_length_m, self.gap_m);
        let rb = rp + g;
        let ro = self.outer_radius_m();
        let zc = lp / 2.0 + self.chamber_length_m;
        // the gap's centreline r = rp + g/2 is a mesh line (a fluid rectangle over the inner
        // half of the gap adds it), so the gap field is read along element edges
        let mut rects = vec![
            Rect { r0: 0.0, r1: rb, z0: -zc, z1: zc, region: FLUID },
            Rect { r0: rp, r1: rp + g / 2.0, z0: -zc, z1: zc, region: FLUID },
        ];
        let mut r = rb;
        for (k, (t, _)) in self.cylinder.iter().enumerate() {
            rects.push(Rect { r0: r, r1: r + t, z0: -zc, z1: zc, region: WALL0 + k });
            r += t;
        }
        rects.push(Rect { r0: 0.0, r1: rp, z0: -lp / 2.0, z1: lp / 2.0, region: CORE });
        rects.push(Rect { r0: rc, r1: rp, z0: -lc / 2.0, z1: lc / 2.0, region: COIL });
        let mut materials = vec![Material::VACUUM; WALL0 + self.cylinder.len()];
        materials[AIR] = Material::VACUUM;
        materials[FLUID] = material(&self.fluid_material, "materials.fluid")?;
        materials[CORE] = material(&self.piston_material, "materials.piston")?;
        materials[COIL] = Material::VACUUM;
        for (k, (_, m)) in self.cylinder.iter().enumerate() {
            materials[WALL0 + k] = material(m, &format!("cylinder.layers[{k}].material"))?;
        }
        let mut j = vec![0.0; materials.len()];
        j[COIL] = self.turns * current_a / ((rp - rc) * lc);
        // the air box: 4 outer radii out and beyond the cylinder ends
        let r_air = 5.0 * ro.max(lp);
        let z_air = zc + 4.0 * ro.max(lp);
        // fine spacing over the piston and 3 mm beyond its ends; the chambers and the air graded
        let zf = lp / 2.0 + 3e-3;
        let m = Mesh::build(r_air, -z_air, z_air, &rects, &MeshSettings { fine_box: (ro, -zf, zf), ..*mesh })?;
        Ok(FieldProblem { mesh: m, materials, current_density_a_m2: j, ends: Ends::Dirichlet })
    }

    /// Default mesh: at most gap/5 in the device (at least 5 elements across the gap, at most
    /// 0.4 mm), growing to 5 mm in the air. On the thesis piston the mean gap field at 0.4 A
    /// changes by 0.02 % from this mesh to one twice as fine.
    pub fn default_mesh(&self) -> MeshSettings {
        MeshSettings { h_fine_m: (self.gap_m / 5.0).min(0.4e-3), h_coarse_m: 5e-3, fine_box: (0.0, 0.0, 0.0), order: 1 }
    }

    /// Solves at a current and reads the field.
    ///
    /// # Errors
    /// Geometry, material or solver failures.
    pub fn field(&self, current_a: f64, mesh: &MeshSettings, s: &SolveSettings) -> Result<Field> {
        let p = self.problem(current_a, mesh)?;
        let sol = p.solve(s)?;
        Ok(self.read(&p, &sol, current_a))
    }

    /// Solves at several currents on one mesh, each Newton solve starting from the previous
    /// current's solution scaled to the new current (fewer iterations than from zero).
    ///
    /// # Errors
    /// As [`Piston::field`].
    pub fn fields(&self, currents_a: &[f64], mesh: &MeshSettings, s: &SolveSettings) -> Result<Vec<Field>> {
        let mut out = Vec::with_capacity(currents_a.len());
        let mut prev: Option<(f64, Vec<f64>)> = None;
        for &i in currents_a {
            let p = self.problem(i, mesh)?;
            let init = prev
                .as_ref()
                .filter(|(i0, _)| *i0 != 0.0)
                .map(|(i0, psi)| psi.iter().map(|v| v * i / i0).collect::<Vec<f64>>());
            let sol = p.solve_from(s, init.as_deref())?;
            out.push(self.read(&p, &sol, i));
            prev = Some((i, sol.psi));
        }
        Ok(out)
    }

    /// Solves at a current and also samples |B| on an n × n grid over the piston and cylinder
    /// (r from the axis to 2 mm beyond the cylinder, z over the piston ± 5 mm): (field, r [m],
    /// z [m], |B|[j][i] [T]).
    ///
    /// # Errors
    /// As [`Piston::field`].
    pub fn field_map(
        &self,
        current_a: f64,
        mesh: &MeshSettings,
        s: &SolveSettings,
        n: usize,
    ) -> Result<(Field, Vec<f64>, Vec<f64>, FieldGrid)> {
        let p = self.problem(current_a, mesh)?;
        let sol = p.solve(s)?;
        let f = self.read(&p, &sol, current_a);
        let m = &p.mesh;
        let n = n.max(2);
        let r_hi = self.outer_radius_m() + 2e-3;
        let z_hi = self.piston_length_m / 2.0 + 5e-3;
        let rs: Vec<f64> = (0..n).map(|k| r_hi * k as f64 / (n - 1) as f64).collect();
        let zs: Vec<f64> = (0..n).map(|k| -z_hi + 2.0 * z_hi * k as f64 / (n - 1) as f64).collect();
        let cell_b = |r: f64, z: f64| {
            let i = m.r.partition_point(|&x| x <= r).clamp(1, m.r.len() - 1) - 1;
            let j = m.z.partition_point(|&x| x <= z).clamp(1, m.z.len() - 1) - 1;
            let c = j * (m.r.len() - 1) + i;
            0.5 * (sol.b_abs(2 * c) + sol.b_abs(2 * c + 1))
        };
        let z: Vec<Vec<f64>> = zs.iter().map(|&zz| rs.iter().map(|&rr| cell_b(rr, zz)).collect()).collect();
        Ok((f, rs, zs, z))
    }

    fn read(&self, p: &FieldProblem, sol: &FieldSolution, current_a: f64) -> Field {
        let m = &p.mesh;
        let (rp, lp, lc) = (self.piston_radius_m, self.piston_length_m, self.coil_length_m);
        let r_mid = rp + self.gap_m / 2.0;
        // |B| on the gap centreline per z row: r_mid is a grid line (Piston::problem puts one
        // there), along which the finite-element field is integrated: on each side the triangle
        // whose edge lies on the line, |B| at three Gauss points of the edge (exact for first
        // order, where B is constant per element), the two sides averaged (B_z jumps across the
        // line where the permeability would; B_r, the gap's field, is continuous)
        let k =
            (1..m.r.len() - 1).min_by(|&a, &b| (m.r[a] - r_mid).abs().total_cmp(&(m.r[b] - r_mid).abs())).unwrap_or(1);
        let nr1 = m.r.len() - 1;
        let gauss =
            [(0.5 - 0.5 * (0.6f64).sqrt(), 5.0 / 18.0), (0.5, 8.0 / 18.0), (0.5 + 0.5 * (0.6f64).sqrt(), 5.0 / 18.0)];
        let babs = |e: usize, l: [f64; 3]| {
            let (br, bz) = p.field_at(&sol.psi, e, l);
            (br * br + bz * bz).sqrt()
        };
        let mut profile = Vec::new();
        for j in 0..m.z.len() - 1 {
            let zc = 0.5 * (m.z[j] + m.z[j + 1]);
            if zc.abs() > lp / 2.0 {
                continue;
            }
            // left cell (the line is its right edge) and right cell (its left edge); the diagonal
            // alternates with (i + j) as in Mesh::build
            let (il, ir) = (k - 1, k);
            let (cl, cr) = (j * nr1 + il, j * nr1 + ir);
            let left = |s: f64| {
                if (il + j) % 2 == 0 { babs(2 * cl, [0.0, 1.0 - s, s]) } else { babs(2 * cl + 1, [1.0 - s, s, 0.0]) }
            };
            let right = |s: f64| {
                if (ir + j) % 2 == 0 { babs(2 * cr + 1, [1.0 - s, 0.0, s]) } else { babs(2 * cr, [1.0 - s, 0.0, s]) }
            };
            let b = gauss.iter().map(|&(s, w)| w * 0.5 * (left(s) + right(s))).sum::<f64>();
            profile.push((zc, b, m.z[j + 1] - m.z[j]));
        }
        let mean = |pred: &dyn Fn(f64) -> bool| {
            let (s, w) = profile.iter().filter(|p| pred(p.0)).fold((0.0, 0.0), |a, p| (a.0 + p.1 * p.2, a.1 + p.2));
            if w > 0.0 { s / w } else { f64::NAN }
        };
        let poles = mean(&|z: f64| z.abs() >= lc / 2.0);
        let piston = mean(&|_| true);
        // ψ at grid nodes by (r, z)
        let psi_at = |r: f64, z: f64| {
            let i = m.r.iter().position(|&x| (x - r).abs() < 1e-12);
            let j = m.z.iter().position(|&x| (x - z).abs() < 1e-12);
            match (i, j) {
                (Some(i), Some(j)) => sol.psi[m.node(i, j)],
                _ => f64::NAN,
            }
        };
        let two_pi = 2.0 * std::f64::consts::PI;
        // flux across the gap over the upper pole: 2π (ψ(r, lc/2) − ψ(r, lp/2)) on the piston surface
        let gap_flux = (two_pi * (psi_at(rp, lc / 2.0) - psi_at(rp, lp / 2.0))).abs();
        let core_flux = (two_pi * psi_at(self.core_radius_m, 0.0)).abs();
        let outside = (two_pi * psi_at(self.outer_radius_m(), 0.0)).abs();
        // flux linkage: (N / A_coil) ∫_coil 2π ψ dA, from the source work: W_src = ½ I λ
        let inductance = if current_a != 0.0 { 2.0 * sol.source_work_j / (current_a * current_a) } else { f64::NAN };
        let b_max =
            m.region.iter().enumerate().filter(|(_, r)| **r == CORE).map(|(e, _)| sol.b_abs(e)).fold(0.0, f64::max);
        Field {
            current_a,
            gap_profile: profile.iter().map(|p| (p.0, p.1)).collect(),
            gap_b_poles_t: poles,
            gap_b_piston_t: piston,
            gap_flux_wb: gap_flux,
            core_flux_wb: core_flux,
            leakage: 1.0 - gap_flux / core_flux,
            external_leakage: outside / core_flux,
            inductance_h: inductance,
            energy_j: sol.energy_j,
            iterations: sol.iterations,
            elements: m.tris.len(),
            b_max_steel_t: b_max,
        }
    }

    /// The thesis's chapter-7 piston (Table 7.1: 30 mm piston, 16 mm core (7 mm core depth),
    /// 30 mm long, 26 mm coil window, 1 mm gap, 300 turns; cylinder 1 mm of steel with μ_r =
    /// 2000 (Table 7.2); SAE 1018 piston, MRF-132DG fluid).
    pub fn thesis_ch7() -> Self {
        Piston {
            piston_radius_m: 0.015,
            core_radius_m: 0.008,
            piston_length_m: 0.030,
            coil_length_m: 0.026,
            gap_m: 0.001,
            turns: 300.0,
            cylinder: vec![(0.001, MaterialSpec::RelativePermeability(2000.0))],
            chamber_length_m: 0.030,
            piston_material: MaterialSpec::Named("sae1018".into()),
            fluid_material: MaterialSpec::Named("mrf132dg".into()),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeometry {
    piston: RawPiston,
    cylinder: RawCylinder,
    materials: Option<RawMaterials>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPiston {
    piston_diameter_mm: f64,
    core_diameter_mm: f64,
    piston_length_mm: f64,
    coil_length_mm: f64,
    gap_mm: f64,
    turns: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCylinder {
    chamber_length_mm: Option<f64>,
    layers: Vec<RawLayer>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLayer {
    thickness_mm: f64,
    material: toml::Value,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterials {
    piston: Option<toml::Value>,
    fluid: Option<toml::Value>,
}

fn spec(v: &toml::Value, file: &str, field: &str) -> Result<MaterialSpec> {
    let expected = "expected a material name, a relative permeability or { bh_csv = \"table.csv\" }";
    match v {
        toml::Value::String(s) => Ok(MaterialSpec::Named(s.clone())),
        toml::Value::Float(f) => Ok(MaterialSpec::RelativePermeability(*f)),
        toml::Value::Integer(i) => Ok(MaterialSpec::RelativePermeability(*i as f64)),
        toml::Value::Table(t) => {
            let bad = |m: String| MagError::Config { file: file.into(), field: format!("{field}.bh_csv"), message: m };
            if let Some(k) = t.keys().find(|k| k.as_str() != "bh_csv") {
                return Err(MagError::Config {
                    file: file.into(),
                    field: format!("{field}.{k}"),
                    message: format!("unknown key: {expected}"),
                });
            }
            let name = t
                .get("bh_csv")
                .and_then(toml::Value::as_str)
                .ok_or_else(|| bad("expected a file name (a CSV of B [T], H [A/m])".into()))?;
            // relative to the geometry file's folder
            let path =
                std::path::Path::new(file).parent().map_or_else(|| std::path::PathBuf::from(name), |d| d.join(name));
            let curve = BhCurve::read_csv(&path).map_err(|e| match e {
                MagError::Io { path, source } => bad(format!("cannot read {path}: {source}")),
                // the table's own location (file:line:column), the geometry's field
                MagError::Config { file: at, message, .. } => {
                    MagError::Config { file: at, field: format!("{field}.bh_csv"), message }
                }
                other => other,
            })?;
            Ok(MaterialSpec::Table(std::sync::Arc::new(TableMaterial { source: name.to_owned(), curve })))
        }
        _ => Err(MagError::Config { file: file.into(), field: field.into(), message: expected.into() }),
    }
}

/// Reads a piston geometry TOML file.
///
/// # Errors
/// I/O or [`MagError::Config`].
pub fn read(path: &std::path::Path) -> Result<Piston> {
    let text =
        std::fs::read_to_string(path).map_err(|source| MagError::Io { path: path.display().to_string(), source })?;
    parse(&text, &path.display().to_string())
}

/// Parses a piston geometry TOML (lengths in mm):
///
/// ```toml
/// [piston]
/// piston_diameter_mm = 30
/// core_diameter_mm = 16
/// piston_length_mm = 30
/// coil_length_mm = 26
/// gap_mm = 1
/// turns = 300
/// [cylinder]
/// chamber_length_mm = 30
/// layers = [{ thickness_mm = 1, material = 2000 }]     # or "sae1018", "aluminium", ...
/// [materials]
/// piston = "sae1018"                    # or { bh_csv = "steel.csv" }: B [T], H [A/m]
/// fluid = "mrf132dg"
/// ```
///
/// # Errors
/// [`MagError::Config`] naming the field (syntax errors with line and column).
pub fn parse(text: &str, file: &str) -> Result<Piston> {
    let raw: RawGeometry = toml::from_str(text).map_err(|e| {
        let at = e.span().map(|s| {
            let before = &text[..s.start.min(text.len())];
            (before.matches('\n').count() + 1, before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1)
        });
        MagError::Config {
            file: at.map_or(file.to_owned(), |(l, c)| format!("{file}:{l}:{c}")),
            field: "(toml)".into(),
            message: e.message().to_owned(),
        }
    })?;
    let mm = 1e-3;
    let p = &raw.piston;
    let mats = raw.materials.as_ref();
    let cylinder = raw
        .cylinder
        .layers
        .iter()
        .enumerate()
        .map(|(k, l)| Ok((l.thickness_mm * mm, spec(&l.material, file, &format!("cylinder.layers[{k}].material"))?)))
        .collect::<Result<Vec<_>>>()?;
    let piston = Piston {
        piston_radius_m: p.piston_diameter_mm * mm / 2.0,
        core_radius_m: p.core_diameter_mm * mm / 2.0,
        piston_length_m: p.piston_length_mm * mm,
        coil_length_m: p.coil_length_mm * mm,
        gap_m: p.gap_mm * mm,
        turns: p.turns,
        cylinder,
        chamber_length_m: raw.cylinder.chamber_length_mm.unwrap_or(30.0) * mm,
        piston_material: mats
            .and_then(|m| m.piston.as_ref())
            .map_or(Ok(MaterialSpec::Named("sae1018".into())), |v| spec(v, file, "materials.piston"))?,
        fluid_material: mats
            .and_then(|m| m.fluid.as_ref())
            .map_or(Ok(MaterialSpec::Named("mrf132dg".into())), |v| spec(v, file, "materials.fluid"))?,
    };
    piston.validate(file)?;
    // materials resolve (unknown names are errors now, not at solve time)
    material(&piston.piston_material, "materials.piston").map_err(|e| rename(e, file))?;
    material(&piston.fluid_material, "materials.fluid").map_err(|e| rename(e, file))?;
    for (k, (_, m)) in piston.cylinder.iter().enumerate() {
        material(m, &format!("cylinder.layers[{k}].material")).map_err(|e| rename(e, file))?;
    }
    Ok(piston)
}

fn rename(e: MagError, file: &str) -> MagError {
    match e {
        MagError::Config { field, message, .. } => MagError::Config { file: file.into(), field, message },
        other => other,
    }
}

/// The gap flux density of an ideal magnetic circuit: infinitely permeable steel, no leakage,
/// two gaps in series at poles of equal area, so H = N I / (2 g) in the fluid and B = B_fluid(H)
/// (μ₀ H for a non-magnetic gap). An upper bound of the real circuit's gap field.
pub fn ideal_gap_b_t(turns: f64, current_a: f64, gap_m: f64, fluid: &Material) -> f64 {
    let h = turns * current_a / (2.0 * gap_m);
    match fluid {
        Material::Linear { relative_permeability } => MU0 * relative_permeability * h,
        Material::Nonlinear(c) => c.b_of_h(h),
    }
}

impl Piston {
    /// This piston with another coil and gap, as a design study varies them (thesis Table 6.5):
    /// the coil window `coil_length_m` long and `coil_depth_m` deep (core radius = piston radius
    /// − depth), flanges of `flange_m` on either side (piston length = window + 2 flanges), the
    /// piston radius kept and the bore widened by the gap; the cylinder wall unchanged.
    #[must_use]
    pub fn with_coil(&self, turns: f64, coil_length_m: f64, coil_depth_m: f64, gap_m: f64, flange_m: f64) -> Piston {
        let mut p = self.clone();
        p.core_radius_m = p.piston_radius_m - coil_depth_m;
        p.coil_length_m = coil_length_m;
        p.piston_length_m = coil_length_m + 2.0 * flange_m;
        p.gap_m = gap_m;
        p.turns = turns;
        p
    }

    /// The fluid's material.
    ///
    /// # Errors
    /// An unknown material name.
    pub fn fluid(&self) -> Result<Material> {
        material(&self.fluid_material, "materials.fluid")
    }
}
