//! The in-memory form of one ingested test: typed columns in SI units plus conditions.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// What kind of measurement a test is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum TestKind {
    /// Shear stress vs shear rate at one field level.
    FlowCurve,
    /// Shear stress vs coil current (or field) at one shear rate.
    CurrentSweep,
    /// Oscillatory test (G', G'') that is neither sweep below.
    Oscillation,
    /// Oscillatory amplitude (strain or stress) sweep at one frequency.
    AmplitudeSweep,
    /// Oscillatory frequency sweep at one amplitude.
    FrequencySweep,
    /// Step strain / stress relaxation.
    Relaxation,
    /// Damper rig force/displacement record.
    DamperRig,
    /// Any other table.
    Table,
}

/// A physical quantity a column holds, with its SI unit and canonical column name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord, Hash)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Time [s].
    Time,
    /// Shear rate [1/s].
    ShearRate,
    /// Shear stress [Pa].
    ShearStress,
    /// Viscosity [Pa·s].
    Viscosity,
    /// Coil current [A].
    Current,
    /// Voltage (driver command) [V].
    Voltage,
    /// Magnetic flux density [T].
    FluxDensity,
    /// Magnetic field strength [A/m].
    FieldStrength,
    /// Torque [N·m].
    Torque,
    /// Normal force [N].
    NormalForce,
    /// Measuring gap [m].
    Gap,
    /// Temperature [K].
    Temperature,
    /// Displacement [m].
    Displacement,
    /// Velocity [m/s].
    Velocity,
    /// Force [N].
    Force,
    /// Storage modulus [Pa].
    StorageModulus,
    /// Loss modulus [Pa].
    LossModulus,
    /// Frequency [Hz].
    Frequency,
    /// Angular frequency [rad/s].
    AngularFrequency,
    /// Relaxation modulus G(t) [Pa].
    RelaxationModulus,
    /// Shear strain [1].
    Strain,
    /// Row counter.
    PointNumber,
    /// Unrecognised quantity (kept under its own name).
    Other,
}

impl Quantity {
    /// Canonical column-name stem (the SI unit is appended: `shear_stress_Pa`).
    pub fn stem(self) -> &'static str {
        match self {
            Self::Time => "time",
            Self::ShearRate => "shear_rate",
            Self::ShearStress => "shear_stress",
            Self::Viscosity => "viscosity",
            Self::Current => "current",
            Self::Voltage => "voltage",
            Self::FluxDensity => "flux_density",
            Self::FieldStrength => "field_strength",
            Self::Torque => "torque",
            Self::NormalForce => "normal_force",
            Self::Gap => "gap",
            Self::Temperature => "temperature",
            Self::Displacement => "displacement",
            Self::Velocity => "velocity",
            Self::Force => "force",
            Self::StorageModulus => "storage_modulus",
            Self::LossModulus => "loss_modulus",
            Self::Frequency => "frequency",
            Self::AngularFrequency => "angular_frequency",
            Self::RelaxationModulus => "relaxation_modulus",
            Self::Strain => "strain",
            Self::PointNumber => "point",
            Self::Other => "value",
        }
    }

    /// The SI unit (canonical spelling) the quantity is stored in.
    pub fn si_unit(self) -> &'static str {
        match self {
            Self::Time => "s",
            Self::ShearRate => "1/s",
            Self::ShearStress | Self::StorageModulus | Self::LossModulus | Self::RelaxationModulus => "Pa",
            Self::Viscosity => "Pa·s",
            Self::Current => "A",
            Self::Voltage => "V",
            Self::FluxDensity => "T",
            Self::FieldStrength => "A/m",
            Self::Torque => "N·m",
            Self::NormalForce | Self::Force => "N",
            Self::Gap | Self::Displacement => "m",
            Self::Temperature => "K",
            Self::Velocity => "m/s",
            Self::Frequency => "Hz",
            Self::AngularFrequency => "rad/s",
            Self::Strain | Self::PointNumber | Self::Other => "1",
        }
    }

    /// Recognises a column by its (unit-stripped) header name, in English, German or French.
    pub fn from_header(name: &str) -> Self {
        let n = name.trim().to_lowercase().replace(['_', '-'], " ");
        let has = |w: &str| n.contains(w);
        if n == "point no."
            || n == "point"
            || n == "number"
            || n == "no."
            || n == "no"
            || n == "meas. pts."
            || n.starts_with("messpunkt")
            || n.starts_with("point no")
            || n == "n°"
            || has("sample number") && !has("paper")
        {
            Self::PointNumber
        } else if has("complex viscosity")
            || has("komplexe viskosität")
            || has("viscosité complexe")
            || has("viscosidad compleja")
            || has("viscosità complessa")
            || has("loss factor")
            || has("damping factor")
            || has("verlustfaktor")
            || has("facteur de perte")
        {
            // complex viscosity |η*| and tan δ are not the steady-shear quantities
            Self::Other
        } else if has("shear rate")
            || has("scherrate")
            || has("vitesse de cisaillement")
            || has("gradient de cisaillement")
            || has("velocidad de cizall")
            || has("velocità di taglio")
            || has("gradiente di taglio")
            || n == "gamma dot"
        {
            Self::ShearRate
        } else if has("shear stress")
            || has("schubspannung")
            || has("contrainte de cisaillement")
            || has("esfuerzo cortante")
            || has("esfuerzo de cizall")
            || has("tensión de cizall")
            || has("sforzo di taglio")
            || has("sollecitazione di taglio")
        {
            Self::ShearStress
        } else if has("storage modulus")
            || has("speichermodul")
            || has("module de conservation")
            || has("module de stockage")
            || has("módulo de almacenamiento")
            || has("modulo di conservazione")
            || has("modulo conservativo")
        {
            Self::StorageModulus
        } else if has("loss modulus")
            || has("verlustmodul")
            || has("module de perte")
            || has("módulo de pérdida")
            || has("modulo di perdita")
            || has("modulo dissipativo")
        {
            Self::LossModulus
        } else if has("relaxation modulus")
            || has("relaxationsmodul")
            || has("module de relaxation")
            || has("módulo de relajación")
            || has("modulo di rilassamento")
        {
            Self::RelaxationModulus
        } else if has("angular frequency")
            || has("kreisfrequenz")
            || has("fréquence angulaire")
            || has("frecuencia angular")
            || has("frequenza angolare")
        {
            Self::AngularFrequency
        } else if has("viscosity") || has("viskosität") || has("viscosité") || has("viscosidad") || has("viscosità")
        {
            Self::Viscosity
        } else if has("flux density") || has("flussdichte") || has("induction") {
            Self::FluxDensity
        } else if has("field strength") || has("feldstärke") || has("champ magnétique") {
            Self::FieldStrength
        } else if has("current") || has("strom") || has("courant") || has("corriente") || has("corrente") {
            Self::Current
        } else if has("voltage") || has("spannung") {
            Self::Voltage
        } else if has("normal force") || has("normalkraft") || has("force normale") {
            Self::NormalForce
        } else if has("torque") || has("drehmoment") || has("couple") {
            Self::Torque
        } else if has("temperature") || has("temperatur") || has("température") {
            Self::Temperature
        } else if has("gap") || has("spalt") || has("entrefer") {
            Self::Gap
        } else if has("displacement") || has("position") || has("weg") || has("déplacement") {
            Self::Displacement
        } else if has("velocity") || has("geschwindigkeit") || has("vitesse") {
            Self::Velocity
        } else if has("force") || has("kraft") || has("load") {
            Self::Force
        } else if has("frequency") || has("frequenz") || has("fréquence") || has("frecuencia") || has("frequenza") {
            Self::Frequency
        } else if has("strain") || has("deformation") || has("déformation") || has("deformación") || has("deformazione")
        {
            Self::Strain
        } else if has("time") || has("zeit") || has("temps") || has("tiempo") || has("tempo") {
            Self::Time
        } else {
            Self::Other
        }
    }
}

/// A numeric column in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Column {
    /// Canonical name with unit suffix (`shear_stress_Pa`).
    pub name: String,
    /// Quantity.
    pub quantity: Quantity,
    /// SI unit of `values`.
    pub unit: String,
    /// Header as it appeared in the source.
    pub source_name: String,
    /// Unit as it appeared in the source.
    pub source_unit: String,
    /// Conversion applied: `si = source * scale + offset` (after any channel scaling).
    pub scale: f64,
    /// Offset of the conversion.
    pub offset: f64,
    /// Values; `NaN` marks an empty cell (padding of a partial row).
    pub values: Vec<f64>,
}

/// Test conditions detected from metadata, file names, constant columns or user labels.
/// All in SI units; `None` when unknown.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Conditions {
    /// Coil current [A].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub current_a: Option<f64>,
    /// Excitation frequency [Hz].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// Displacement amplitude [m].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplitude_m: Option<f64>,
    /// Measuring gap [m].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gap_m: Option<f64>,
    /// Magnetic field strength [A/m] or a field-level code when no unit is given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field: Option<f64>,
    /// Shear rate of a current sweep [1/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shear_rate_1_s: Option<f64>,
    /// Temperature [K].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub temperature_k: Option<f64>,
    /// Particle volume fraction [1] (from `vol%` columns or names).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volume_fraction: Option<f64>,
    /// Sample name.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample: Option<String>,
    /// Other named conditions (constant columns of a generic table), sorted by name.
    #[serde(skip_serializing_if = "BTreeMap::is_empty", default)]
    pub other: BTreeMap<String, String>,
}

/// One ingested test.
#[derive(Debug, Clone, PartialEq)]
pub struct Test {
    /// Stable id, unique within an ingest output directory.
    pub id: String,
    /// Kind of measurement.
    pub kind: TestKind,
    /// Numeric columns, all of equal length.
    pub columns: Vec<Column>,
    /// Text columns (name, values), e.g. sample labels in a table.
    pub text_columns: Vec<(String, Vec<String>)>,
    /// Detected conditions.
    pub conditions: Conditions,
    /// Metadata lines of the source (`key: value`), in file order.
    pub metadata: Vec<(String, String)>,
    /// Description of the scaling applied (channel factors, unit conversions).
    pub scaling: Vec<String>,
    /// First and last source line of this test (1-based).
    pub source_lines: (usize, usize),
}

impl Test {
    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.columns
            .first()
            .map(|c| c.values.len())
            .or_else(|| self.text_columns.first().map(|c| c.1.len()))
            .unwrap_or(0)
    }

    /// The first column holding `q`.
    pub fn column(&self, q: Quantity) -> Option<&Column> {
        self.columns.iter().find(|c| c.quantity == q)
    }

    /// Whether the test holds a value of `q`: a column of it with at least one finite value
    /// (RheoCompass writes the oscillation columns of a rotational result empty, and an empty
    /// column says nothing).
    pub fn holds(&self, q: Quantity) -> bool {
        self.column(q).is_some_and(|c| c.values.iter().any(|v| v.is_finite()))
    }
}

/// Builds a unique canonical column name from a quantity, falling back to the sanitised header.
pub(crate) fn canonical_name(q: Quantity, source_name: &str, si_unit: &str, taken: &[String]) -> String {
    let unit = sanitize_unit(si_unit);
    let stem = if q == Quantity::Other { sanitize(source_name) } else { q.stem().to_owned() };
    let base = if unit == "1" || unit.is_empty() { stem } else { format!("{stem}_{unit}") };
    let mut name = base.clone();
    let mut k = 2;
    while taken.contains(&name) {
        name = format!("{base}_{k}");
        k += 1;
    }
    name
}

/// `1/s` -> `1_s`, `Pa·s` -> `Pa_s`, `m/s²` -> `m_s2`.
pub(crate) fn sanitize_unit(u: &str) -> String {
    u.replace(['/', '·'], "_").replace('²', "2")
}

/// Lower-case identifier from free text.
pub(crate) fn sanitize(s: &str) -> String {
    let mut out = String::new();
    for c in s.trim().chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') && !out.is_empty() {
            out.push('_');
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    if out.is_empty() { "column".to_owned() } else { out }
}

/// Splits `Shear Rate (1/s)` / `Shear Stress [Pa]` into name and unit.
pub(crate) fn split_header_unit(h: &str) -> (String, Option<String>) {
    let t = h.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if t.ends_with(close)
            && let Some(i) = t.rfind(open)
        {
            return (t[..i].trim().to_owned(), Some(t[i + 1..t.len() - 1].trim().to_owned()));
        }
    }
    (t.to_owned(), None)
}

/// Identifier from a file stem or label, keeping case: `[A-Za-z0-9._-]`, other runs become `_`.
pub(crate) fn sanitize_id(s: &str) -> String {
    let mut out = String::new();
    for c in s.trim().chars() {
        if c.is_ascii_alphanumeric() || matches!(c, '.' | '-') {
            out.push(c);
        } else if !out.ends_with('_') && !out.is_empty() {
            out.push('_');
        }
    }
    let out = out.trim_end_matches('_').to_owned();
    if out.is_empty() { "test".to_owned() } else { out }
}
