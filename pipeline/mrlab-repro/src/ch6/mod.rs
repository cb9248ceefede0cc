//! Chapter 6: magnetostatics of the damper piston, the design of experiments of Table 6.5,
//! its response surfaces, screening and multi-objective optimisation, and the damping force.
//!
//! The thesis used ANSYS (magnetostatics, DesignXplorer's CCD, screening and MOGA) and
//! Design-Expert (ANOVA). mrlab solves every design point with its own axisymmetric FEM
//! (`mrlab-magnetics`), fits the response surfaces with `mrlab-doe`, runs the screening and
//! NSGA-II (`mrlab-optim`) on them, re-checks every candidate on the solver, and computes the
//! damping force with chapter 7's exact gap-flow solver (`mrlab-flow`).

mod doe;
mod force;
mod optim;
mod peer;
mod variants;

use mrlab_core::Progress;
use mrlab_magnetics::mesh::MeshSettings;
use mrlab_magnetics::piston::{Field, Piston, Winding};
use mrlab_magnetics::solve::SolveSettings;
use serde::Deserialize;

use crate::chapter::Chapter;
use crate::{ChapterOutput, Context, ReproError, Result};

/// Currents of section 6.6.1 [A] (0.1-1 A in steps of 0.1 A, section 6.3).
pub(crate) const CURRENTS_A: [f64; 10] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

/// `datasets/params/ch6/study.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StudySettings {
    pub geometry: GeometryRule,
    pub coil: Coil,
    pub force: ForceSettings,
    pub optimisation: OptimSettings,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GeometryRule {
    pub flange_mm: f64,
    pub mesh_gap_fraction: f64,
    pub mesh_max_mm: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Coil {
    pub ohm_per_m: f64,
    pub wire_outer_diameter_mm: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ForceSettings {
    pub velocities_mm_s: Vec<f64>,
    pub currents_a: Vec<f64>,
    pub rod_diameter_mm: f64,
    pub viscosity_pa_s: f64,
    pub density_kg_m3: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OptimSettings {
    pub seed: u64,
    pub screening_samples: usize,
    pub nsga2_population: usize,
    pub nsga2_evaluations: usize,
}

/// One design point in SI (the factors of Table 6.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Point {
    pub current_a: f64,
    pub turns: f64,
    pub coil_height_m: f64,
    pub coil_width_m: f64,
    pub gap_m: f64,
}

impl Point {
    /// From the thesis's factor letters (Tables 6.6-6.9): A turns, B coil height [mm], C coil
    /// width [mm], D gap [mm], E current [A].
    pub fn from_lettered(x: &[f64]) -> Self {
        Point {
            turns: x[0],
            coil_height_m: x[1] * 1e-3,
            coil_width_m: x[2] * 1e-3,
            gap_m: x[3] * 1e-3,
            current_a: x[4],
        }
    }
}

/// Factor names in letter order.
pub(crate) const FACTORS: [&str; 5] =
    ["No. of turns", "coil height [mm]", "coil width [mm]", "flow gap [mm]", "current [A]"];

/// The chapter's inputs: the three pistons and the study settings.
pub(crate) struct Inputs {
    /// Models 1, 2 and 3 (Table 6.1).
    pub models: [Piston; 3],
    pub study: StudySettings,
}

impl Inputs {
    /// The piston of `model` (index 0-2) at a design point: the coil window `coil_height` long
    /// and `coil_width` deep, flanges of the rule's thickness, the gap widening the bore.
    pub fn piston_at(&self, model: usize, p: &Point) -> Piston {
        self.models[model].with_coil(
            p.turns,
            p.coil_height_m,
            p.coil_width_m,
            p.gap_m,
            self.study.geometry.flange_mm * 1e-3,
        )
    }

    /// The mesh rule of study.toml for a piston.
    pub fn mesh(&self, p: &Piston) -> MeshSettings {
        let mut m = p.default_mesh();
        m.h_fine_m = (p.gap_m * self.study.geometry.mesh_gap_fraction).min(self.study.geometry.mesh_max_mm * 1e-3);
        m
    }

    /// Solves `model` at a design point.
    pub fn solve(&self, model: usize, p: &Point) -> Result<Field> {
        let pis = self.piston_at(model, p);
        pis.validate("<design point>").map_err(ReproError::from)?;
        pis.field(p.current_a, &self.mesh(&pis), &SolveSettings::default()).map_err(ReproError::from)
    }

    /// The coil's wire (study.toml `[coil]`).
    pub fn winding(&self) -> Winding {
        Winding {
            ohm_per_m: self.study.coil.ohm_per_m,
            wire_outer_diameter_m: self.study.coil.wire_outer_diameter_mm * 1e-3,
        }
    }

    /// Coil resistance [Ω] of a design point (mean turn at the window's mid-radius).
    pub fn coil_resistance_ohm(&self, p: &Point) -> f64 {
        self.winding().resistance_ohm(p.turns, self.models[0].piston_radius_m - p.coil_width_m / 2.0)
    }

    /// Window fill of a design point (≤ 1 fits).
    pub fn window_fill(&self, p: &Point) -> f64 {
        self.winding().window_fill(p.turns, p.coil_height_m, p.coil_width_m)
    }
}

pub(crate) use crate::chapter::par_map;

fn inputs(ch: &mut Chapter<'_>) -> Result<Inputs> {
    let files = ch.dataset_files("params.ch6")?;
    let find = |name: &str| files.iter().find(|p| p.file_name().is_some_and(|n| n.to_string_lossy() == name)).cloned();
    let mut models = Vec::new();
    for m in ["model1.toml", "model2.toml", "model3.toml"] {
        let f = find(m).ok_or_else(|| ch.ctx.missing("params.ch6", format!("no {m}")))?;
        models.push(mrlab_magnetics::piston::read(&f).map_err(ReproError::from)?);
    }
    let sf = find("study.toml").ok_or_else(|| ch.ctx.missing("params.ch6", "no study.toml"))?;
    let text = std::fs::read_to_string(&sf)
        .map_err(|e| ReproError::Dataset { id: "params.ch6".into(), message: format!("{}: {e}", sf.display()) })?;
    let study: StudySettings = toml::from_str(&text).map_err(|e| ReproError::Dataset {
        id: "params.ch6".into(),
        message: format!("{}: {}", sf.display(), e.message()),
    })?;
    let g = &study.geometry;
    if !(g.flange_mm > 0.0 && g.mesh_gap_fraction > 0.0 && g.mesh_gap_fraction <= 0.5 && g.mesh_max_mm > 0.0) {
        return Err(ReproError::Dataset {
            id: "params.ch6".into(),
            message: format!(
                "{}: [geometry] needs flange_mm > 0, 0 < mesh_gap_fraction ≤ 0.5, mesh_max_mm > 0",
                sf.display()
            ),
        });
    }
    let [m1, m2, m3]: [Piston; 3] = models
        .try_into()
        .map_err(|_| ReproError::Dataset { id: "params.ch6".into(), message: "three models expected".into() })?;
    Ok(Inputs { models: [m1, m2, m3], study })
}

/// Builds chapter 6.
///
/// # Errors
/// Missing or malformed shipped datasets, or solver failures.
pub(crate) fn build(ctx: &Context, progress: &mut dyn Progress) -> Result<ChapterOutput> {
    let claims = crate::chapter_claims(ctx, 6)?;
    let mut ch = Chapter::new(ctx, 6, claims);
    let inp = inputs(&mut ch)?;
    progress.start("chapter 6: three cylinder variants", None);
    let base = variants::section(&mut ch, &inp)?;
    progress.finish();
    progress.start("chapter 6: the GetDP comparison", None);
    peer::section(&mut ch)?;
    progress.finish();
    progress.start("chapter 6: design of experiments (54 solves)", None);
    let surfaces = doe::section(&mut ch, &inp)?;
    progress.finish();
    progress.start("chapter 6: screening and NSGA-II", None);
    let best = optim::section(&mut ch, &inp, &surfaces)?;
    progress.finish();
    progress.start("chapter 6: damping force", None);
    force::section(&mut ch, &inp, &base, &best)?;
    progress.finish();
    Ok(ch.finish(
        "Geometric optimisation of the MR damper",
        "Chapter 6: magnetostatics of the piston, design of experiments and optimisation",
        "Reproduction of thesis sections 6.3-6.6 with mrlab's own axisymmetric FEM instead of ANSYS, Design-Expert and \
            DesignXplorer",
        "Chapter 6 computes the flux density in the gap of the chapter-5 damper for three cylinders (aluminium, \
            SA1018, SA1018 + aluminium; Table 6.1), runs a 27-point central composite design over turns, coil height, \
            coil width, gap and current (Table 6.5), fits response surfaces with ANOVA (Tables 6.6-6.9), searches them \
            by screening and a multi-objective genetic algorithm (Tables 6.10-6.15), and computes the damping force \
            against velocity. mrlab solves every point with its own finite-element solver, refits the thesis's printed \
            run table as a consistency check, re-checks every optimised candidate (the thesis's and its own) on the \
            solver, and computes the force with chapter 7's exact gap-flow solution.",
        "Every compared number of chapter 6 beyond the headline claims.",
    ))
}
