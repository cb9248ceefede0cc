//! The axisymmetric magnetostatic problem in the flux function ψ = r A_φ.
//!
//! B_r = −(1/r) ∂ψ/∂z, B_z = (1/r) ∂ψ/∂r; the flux through the circle of radius r at height z is
//! 2π ψ(r, z). The energy functional Π(ψ) = ∫ w(|B|) r dA − ∫ J ψ dA (w(B) = ∫₀^B H db; the
//! common factor 2π dropped) is convex for monotone B-H curves; its stationarity is the weak
//! form ∫ ν/r ∇ψ·∇v dA = ∫ J v dA. First-order triangles with the 1/r weight at the element
//! centroid, or second-order (6-node) triangles with a degree-4 quadrature (ν taken at every
//! quadrature point); ψ = 0 on the axis and on the outer boundary (or a natural condition at the
//! two ends, for the test problems). Newton's method with the consistent tangent and
//! backtracking on Π; Picard (frozen reluctivity) when Newton stalls. The linear systems are
//! solved by faer's sparse Cholesky factorisation (fill-reducing AMD ordering, supernodal),
//! its symbolic part computed once per mesh.

use crate::material::Material;
use crate::mesh::Mesh;
use crate::{MU0, MagError, Result};

/// Boundary condition at the two z ends of the domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ends {
    /// ψ = 0 (flux parallel to the boundary).
    Dirichlet,
    /// ∂ψ/∂n = 0 (flux normal to the boundary: an infinitely long device).
    Neumann,
}

/// A problem: the mesh, a material and an azimuthal current density [A/m²] per region.
#[derive(Debug, Clone)]
pub struct FieldProblem {
    /// The mesh.
    pub mesh: Mesh,
    /// Material of each region.
    pub materials: Vec<Material>,
    /// Current density of each region.
    pub current_density_a_m2: Vec<f64>,
    /// Condition at the z ends.
    pub ends: Ends,
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveSettings {
    /// Relative residual tolerance (against the source vector's norm).
    pub tolerance: f64,
    /// Newton iterations at most.
    pub max_iterations: usize,
}

impl Default for SolveSettings {
    fn default() -> Self {
        Self { tolerance: 1e-9, max_iterations: 60 }
    }
}

/// A solution.
#[derive(Debug, Clone)]
pub struct FieldSolution {
    /// ψ at the nodes [Wb/rad].
    pub psi: Vec<f64>,
    /// (B_r, B_z) per triangle [T].
    pub b: Vec<(f64, f64)>,
    /// Newton iterations (0 for a linear problem: one solve).
    pub iterations: usize,
    /// Magnetic energy 2π ∫ w(B) r dA [J].
    pub energy_j: f64,
    /// Work of the sources ½ 2π ∫ J ψ dA [J] (equals the energy for linear materials).
    pub source_work_j: f64,
}

struct Geo {
    area: f64,
    rc: f64,
    /// gradients of the barycentric coordinates
    grad: Triple,
    /// radius of each quadrature point
    rq: Vec<f64>,
}

/// The quadrature of one element order: barycentric points and weights (summing to 1).
struct Rule {
    points: Vec<[f64; 3]>,
    weights: Vec<f64>,
}

fn rule(order: usize) -> Rule {
    if order == 1 {
        // the centroid (∇φ is constant; the 1/r weight taken at the centroid)
        return Rule { points: vec![[1.0 / 3.0; 3]], weights: vec![1.0] };
    }
    // Dunavant's 6-point rule, exact for polynomials of degree 4 (∇φ·∇φ of quadratic
    // elements is of degree 2, and the 1/r weight is smooth inside an element)
    let (a1, b1, w1) = (0.445_948_490_915_965, 0.108_103_018_168_070, 0.223_381_589_678_011);
    let (a2, b2, w2) = (0.091_576_213_509_771, 0.816_847_572_980_459, 0.109_951_743_655_322);
    Rule {
        points: vec![[a1, a1, b1], [a1, b1, a1], [b1, a1, a1], [a2, a2, b2], [a2, b2, a2], [b2, a2, a2]],
        weights: vec![w1, w1, w1, w2, w2, w2],
    }
}

/// Gradients of the element's shape functions at barycentric point `l`, given the gradients
/// `g` of the barycentric coordinates: first order φ_i = L_i; second order φ_i = L_i (2 L_i −
/// 1) at the vertices and φ = 4 L_i L_j at the midpoints of edges (0,1), (1,2), (2,0).
fn shape_grads(order: usize, l: &[f64; 3], g: &[(f64, f64); 3], out: &mut [(f64, f64)]) {
    if order == 1 {
        out[..3].copy_from_slice(g);
        return;
    }
    for i in 0..3 {
        let c = 4.0 * l[i] - 1.0;
        out[i] = (c * g[i].0, c * g[i].1);
    }
    for (k, (i, j)) in [(0, 1), (1, 2), (2, 0)].into_iter().enumerate() {
        out[3 + k] = (4.0 * (l[i] * g[j].0 + l[j] * g[i].0), 4.0 * (l[i] * g[j].1 + l[j] * g[i].1));
    }
}

/// Three (r, z) pairs: a triangle's vertices, or the gradients of its barycentric coordinates.
type Triple = [(f64, f64); 3];

/// Vertex coordinates, doubled signed area and the gradients of the barycentric coordinates of
/// triangle `e`.
fn triangle(mesh: &Mesh, e: usize) -> (Triple, f64, Triple) {
    let t = &mesh.tris[e];
    let p = [mesh.coords(t[0]), mesh.coords(t[1]), mesh.coords(t[2])];
    let area2 = (p[1].0 - p[0].0) * (p[2].1 - p[0].1) - (p[2].0 - p[0].0) * (p[1].1 - p[0].1);
    let mut grad = [(0.0, 0.0); 3];
    for k in 0..3 {
        let (j, l) = ((k + 1) % 3, (k + 2) % 3);
        grad[k] = ((p[j].1 - p[l].1) / area2, (p[l].0 - p[j].0) / area2);
    }
    (p, area2, grad)
}

fn geometry(mesh: &Mesh, rule: &Rule) -> Vec<Geo> {
    (0..mesh.tris.len())
        .map(|e| {
            let (p, area2, grad) = triangle(mesh, e);
            let rc = (p[0].0 + p[1].0 + p[2].0) / 3.0;
            // the one-point rule's point is the centroid itself
            let rq = if rule.points.len() == 1 {
                vec![rc]
            } else {
                rule.points.iter().map(|l| l[0] * p[0].0 + l[1] * p[1].0 + l[2] * p[2].0).collect()
            };
            Geo { area: 0.5 * area2.abs(), rc, grad, rq }
        })
        .collect()
}

/// The stiffness matrix's sparsity, fixed for a mesh: the (row ≥ column) entries of every
/// element in element order, the symbolic Cholesky factor (fill-reducing ordering) computed once
/// and reused by every Newton step.
struct Pattern {
    symbolic: faer::sparse::SymbolicSparseColMat<usize>,
    argsort: faer::sparse::Argsort<usize>,
    llt: faer::sparse::linalg::solvers::SymbolicLlt<usize>,
}

impl Pattern {
    fn new(n: usize, pairs: &[faer::sparse::Pair<usize, usize>]) -> Result<Self> {
        let (symbolic, argsort) = faer::sparse::SymbolicSparseColMat::try_new_from_indices(n, n, pairs)
            .map_err(|e| MagError::Solve(format!("sparse pattern: {e:?}")))?;
        let llt = faer::sparse::linalg::solvers::SymbolicLlt::try_new(symbolic.as_ref(), faer::Side::Lower)
            .map_err(|e| MagError::Solve(format!("symbolic Cholesky: {e:?}")))?;
        Ok(Self { symbolic, argsort, llt })
    }

    /// Factors the matrix with these values (in the order of the pairs) and solves for `b`.
    fn solve(&self, values: &[f64], b: &mut [f64]) -> Result<()> {
        use faer::linalg::solvers::SolveCore;
        let a = faer::sparse::SparseColMat::new_from_argsort(self.symbolic.clone(), &self.argsort, values)
            .map_err(|e| MagError::Solve(format!("sparse matrix: {e:?}")))?;
        let llt =
            faer::sparse::linalg::solvers::Llt::try_new_with_symbolic(self.llt.clone(), a.as_ref(), faer::Side::Lower)
                .map_err(|e| MagError::Solve(format!("matrix not positive definite ({e:?})")))?;
        let n = b.len();
        let mut rhs = faer::MatMut::from_column_major_slice_mut(b, n, 1);
        llt.solve_in_place_with_conj(faer::Conj::No, rhs.as_mut());
        Ok(())
    }
}

/// w(B) = ∫₀^B H db for a material.
fn energy_density(m: &Material, b: f64) -> f64 {
    match m {
        Material::Linear { relative_permeability } => b * b / (2.0 * MU0 * relative_permeability),
        Material::Nonlinear(c) => c.energy_density(b),
    }
}

impl FieldProblem {
    fn fixed(&self) -> Vec<bool> {
        let m = &self.mesh;
        (0..m.nodes())
            .map(|n| {
                let (r, _) = m.coords(n);
                let (outer, bottom, top) = m.boundary(n);
                r == 0.0 || outer || (self.ends == Ends::Dirichlet && (bottom || top))
            })
            .collect()
    }

    fn check(&self) -> Result<()> {
        let nreg = self.mesh.region.iter().copied().max().unwrap_or(0) + 1;
        if self.materials.len() < nreg || self.current_density_a_m2.len() < nreg {
            return Err(MagError::Solve(format!(
                "{} regions in the mesh, {} materials, {} current densities",
                nreg,
                self.materials.len(),
                self.current_density_a_m2.len()
            )));
        }
        Ok(())
    }

    /// Solves the problem.
    ///
    /// # Errors
    /// Inconsistent regions, a singular matrix, or no convergence.
    pub fn solve(&self, s: &SolveSettings) -> Result<FieldSolution> {
        self.solve_from(s, None)
    }

    /// Solves the problem starting Newton from `initial` (ψ at the nodes, e.g. the solution at
    /// a nearby current on the same mesh); boundary values are kept at zero.
    ///
    /// # Errors
    /// As [`FieldProblem::solve`]; an initial vector of the wrong length.
    pub fn solve_from(&self, s: &SolveSettings, initial: Option<&[f64]>) -> Result<FieldSolution> {
        self.check()?;
        let mesh = &self.mesh;
        let order = mesh.order;
        let nl = if order == 2 { 6 } else { 3 };
        let q = rule(order);
        let geo = geometry(mesh, &q);
        let fixed = self.fixed();
        let nn = mesh.nodes();
        let ne = mesh.tris.len();
        let mut map = vec![usize::MAX; nn];
        let mut nf = 0;
        for n in 0..nn {
            if !fixed[n] {
                map[n] = nf;
                nf += 1;
            }
        }
        let nodes: Vec<[usize; 6]> = (0..ne)
            .map(|e| {
                let mut v = [usize::MAX; 6];
                v[..3].copy_from_slice(&mesh.tris[e]);
                if order == 2 {
                    v[3..].copy_from_slice(&mesh.mids[e]);
                }
                v
            })
            .collect();
        // shape-function gradients at every quadrature point of every element
        let nq = q.weights.len();
        let mut sg = vec![(0.0, 0.0); ne * nq * nl];
        for e in 0..ne {
            for (k, l) in q.points.iter().enumerate() {
                let o = (e * nq + k) * nl;
                shape_grads(order, l, &geo[e].grad, &mut sg[o..o + nl]);
            }
        }
        let sgrad = |e: usize, k: usize| &sg[(e * nq + k) * nl..(e * nq + k + 1) * nl];
        // source ∫ J φ_a dA: first order area/3 per vertex; second order 0 at the vertices and
        // area/3 at the midpoints
        let load = |a: usize| if order == 2 { if a < 3 { 0.0 } else { 1.0 / 3.0 } } else { 1.0 / 3.0 };
        let mut f = vec![0.0; nf];
        for e in 0..ne {
            let j = self.current_density_a_m2[mesh.region[e]];
            if j != 0.0 {
                for a in 0..nl {
                    let n = nodes[e][a];
                    if map[n] != usize::MAX {
                        f[map[n]] += j * geo[e].area * load(a);
                    }
                }
            }
        }
        let fnorm = f.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
        let nonlinear = self.materials.iter().any(Material::is_nonlinear);
        let mut psi = vec![0.0; nn];
        if let Some(init) = initial {
            if init.len() != nn {
                return Err(MagError::Solve(format!("initial solution has {} values for {nn} nodes", init.len())));
            }
            for n in 0..nn {
                if map[n] != usize::MAX {
                    psi[n] = init[n];
                }
            }
        }
        // the matrix pattern: element by element, the local pairs (a, b) of free nodes whose
        // global row ≥ column, listed once; the values are assembled in the same order
        let kept: Vec<Vec<(u8, u8)>> = nodes
            .iter()
            .map(|nd| {
                let mut v = Vec::with_capacity(nl * (nl + 1) / 2);
                for a in 0..nl {
                    for b in 0..nl {
                        let (ia, ib) = (map[nd[a]], map[nd[b]]);
                        if ia != usize::MAX && ib != usize::MAX && ia >= ib && (ia > ib || a == b) {
                            v.push((a as u8, b as u8));
                        }
                    }
                }
                v
            })
            .collect();
        let pairs: Vec<faer::sparse::Pair<usize, usize>> = kept
            .iter()
            .zip(&nodes)
            .flat_map(|(k, nd)| {
                k.iter().map(|&(a, b)| faer::sparse::Pair::new(map[nd[a as usize]], map[nd[b as usize]]))
            })
            .collect();
        let pattern = Pattern::new(nf, &pairs)?;
        drop(pairs);
        let grad_psi = |psi: &[f64], e: usize, k: usize| {
            let g = sgrad(e, k);
            (0..nl).fold((0.0, 0.0), |acc, a| {
                let p = psi[nodes[e][a]];
                (acc.0 + p * g[a].0, acc.1 + p * g[a].1)
            })
        };
        let source = |psi: &[f64], e: usize| {
            let j = self.current_density_a_m2[mesh.region[e]];
            if j == 0.0 { 0.0 } else { j * geo[e].area * (0..nl).map(|a| load(a) * psi[nodes[e][a]]).sum::<f64>() }
        };
        let functional = |psi: &[f64]| {
            let mut p = 0.0;
            for e in 0..ne {
                let m = &self.materials[mesh.region[e]];
                for k in 0..nq {
                    let (gr, gz) = grad_psi(psi, e, k);
                    let rq = geo[e].rq[k];
                    p += q.weights[k] * geo[e].area * rq * energy_density(m, (gr * gr + gz * gz).sqrt() / rq);
                }
                p -= source(psi, e);
            }
            p
        };
        // residual and (tangent or secant) matrix values at psi, in the order of the pattern
        let assemble = |psi: &[f64], tangent: bool| -> (Vec<f64>, Vec<f64>) {
            let mut vals = Vec::with_capacity(ne * nl * (nl + 1) / 2);
            let mut r: Vec<f64> = f.iter().map(|v| -v).collect();
            let mut ke = [[0.0f64; 6]; 6];
            for e in 0..ne {
                let ge = &geo[e];
                let mat = &self.materials[mesh.region[e]];
                ke.fill([0.0; 6]);
                for k in 0..nq {
                    let g = sgrad(e, k);
                    let (gr, gz) = grad_psi(psi, e, k);
                    let rq = ge.rq[k];
                    let gn = (gr * gr + gz * gz).sqrt();
                    let (nu, dnu) = mat.nu(gn / rq);
                    let c = q.weights[k] * ge.area / rq;
                    let t = if tangent && gn > 0.0 && dnu != 0.0 { c * dnu / (gn * rq) } else { 0.0 };
                    for a in 0..nl {
                        let ga = g[a];
                        let pa = ga.0 * gr + ga.1 * gz;
                        let ia = map[nodes[e][a]];
                        if ia != usize::MAX {
                            r[ia] += c * nu * pa;
                        }
                        for b in 0..=a {
                            let gb = g[b];
                            let mut v = c * nu * (ga.0 * gb.0 + ga.1 * gb.1);
                            if t != 0.0 {
                                v += t * pa * (gb.0 * gr + gb.1 * gz);
                            }
                            ke[a][b] += v;
                        }
                    }
                }
                // ke holds the lower triangle (b ≤ a)
                vals.extend(
                    kept[e]
                        .iter()
                        .map(|&(a, b)| if a >= b { ke[a as usize][b as usize] } else { ke[b as usize][a as usize] }),
                );
            }
            (vals, r)
        };
        let mut iterations = 0;
        let mut use_tangent = true;
        loop {
            let (vals, r) = assemble(&psi, use_tangent);
            let rn = r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if iterations > 0 && rn <= s.tolerance * fnorm {
                break;
            }
            if !nonlinear && iterations == 1 {
                break;
            }
            if iterations >= s.max_iterations {
                return Err(MagError::Solve(format!(
                    "Newton did not converge in {} iterations (residual {:.3e} of the source)",
                    s.max_iterations,
                    rn / fnorm
                )));
            }
            let mut d: Vec<f64> = r.iter().map(|v| -v).collect();
            pattern.solve(&vals, &mut d)?;
            iterations += 1;
            if !nonlinear {
                for n in 0..nn {
                    if map[n] != usize::MAX {
                        psi[n] += d[map[n]];
                    }
                }
                continue;
            }
            // backtracking on the convex functional
            let p0 = functional(&psi);
            let mut lam = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let mut trial = psi.clone();
                for n in 0..nn {
                    if map[n] != usize::MAX {
                        trial[n] += lam * d[map[n]];
                    }
                }
                if functional(&trial) <= p0 + 1e-14 * p0.abs() {
                    psi = trial;
                    accepted = true;
                    break;
                }
                lam *= 0.5;
            }
            if !accepted {
                if use_tangent {
                    // Newton stalled: continue with Picard (frozen reluctivity), always a descent
                    use_tangent = false;
                    continue;
                }
                break;
            }
            let step = d.iter().fold(0.0f64, |a, v| a.max(v.abs())) * lam;
            let scale = psi.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(1e-300);
            if step <= 1e-13 * scale {
                break;
            }
        }
        // B per element at the centroid; energy by the element quadrature
        let centre = [1.0 / 3.0; 3];
        let mut b = Vec::with_capacity(ne);
        let mut energy = 0.0;
        let mut work = 0.0;
        let two_pi = 2.0 * std::f64::consts::PI;
        let mut gc = [(0.0, 0.0); 6];
        for e in 0..ne {
            shape_grads(order, &centre, &geo[e].grad, &mut gc[..nl]);
            let (gr, gz) = (0..nl)
                .fold((0.0, 0.0), |acc, a| (acc.0 + psi[nodes[e][a]] * gc[a].0, acc.1 + psi[nodes[e][a]] * gc[a].1));
            let rc = geo[e].rc;
            b.push((-gz / rc, gr / rc));
            let m = &self.materials[mesh.region[e]];
            for k in 0..nq {
                let (gr, gz) = grad_psi(&psi, e, k);
                let rq = geo[e].rq[k];
                energy += two_pi * q.weights[k] * geo[e].area * rq * energy_density(m, (gr * gr + gz * gz).sqrt() / rq);
            }
            work += 0.5 * two_pi * source(&psi, e);
        }
        Ok(FieldSolution { psi, b, iterations, energy_j: energy, source_work_j: work })
    }
}

impl FieldProblem {
    /// (B_r, B_z) [T] of a solution `psi` inside triangle `e` at barycentric coordinates `l`
    /// (weights of the triangle's vertices in [`Mesh::tris`] order): the gradient of the
    /// element's shape functions there, divided by the radius. For first order this is the
    /// element's constant field; for second order it varies linearly.
    pub fn field_at(&self, psi: &[f64], e: usize, l: [f64; 3]) -> (f64, f64) {
        let m = &self.mesh;
        let (p, _, g) = triangle(m, e);
        let nl = if m.order == 2 { 6 } else { 3 };
        let mut sg = [(0.0, 0.0); 6];
        shape_grads(m.order, &l, &g, &mut sg[..nl]);
        let nodes = m.element_nodes(e);
        let (gr, gz) =
            (0..nl).fold((0.0, 0.0), |acc, a| (acc.0 + psi[nodes[a]] * sg[a].0, acc.1 + psi[nodes[a]] * sg[a].1));
        let r = l[0] * p[0].0 + l[1] * p[1].0 + l[2] * p[2].0;
        (-gz / r, gr / r)
    }
}

impl FieldSolution {
    /// |B| in triangle `e`.
    pub fn b_abs(&self, e: usize) -> f64 {
        let (a, b) = self.b[e];
        (a * a + b * b).sqrt()
    }
}
