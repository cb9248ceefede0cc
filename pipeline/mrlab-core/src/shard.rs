//! Sweeps split into shards that run as independent jobs (a cluster scheduler's job array) and
//! merge back to what one machine computes.
//!
//! A sweep is a list of units of work numbered 0..n in a fixed order; shard `i/n` (1-based)
//! takes the units whose number is ≡ i − 1 (mod n), so any split merges to the same records
//! (the units are placed by number, not by who computed them). A shard writes a [`ShardFile`]:
//! its kind, the sweep's specification (and its SHA-256, so shards of different sweeps never
//! merge), the shard numbers it holds, and one [`ShardRecord`] per unit. [`merge`] checks that
//! the parts belong together and orders the records by unit number.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::{CoreError, Result};

/// A shard `i/n` (1-based): the units whose number ≡ i − 1 (mod n).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based shard number.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

fn settings(m: String) -> CoreError {
    CoreError::Shard(m)
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Self = Self { index: 1, count: 1 };

    /// Parses `i/n` with 1 ≤ i ≤ n.
    ///
    /// # Errors
    /// Anything else.
    pub fn parse(s: &str) -> Result<Self> {
        let bad = || settings(format!("shard '{s}': expected i/n with 1 <= i <= n, e.g. 2/8"));
        let (a, b) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = a.trim().parse().map_err(|_| bad())?;
        let count: usize = b.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// The shard of a Slurm job-array task: `SLURM_ARRAY_TASK_ID` counted from
    /// `SLURM_ARRAY_TASK_MIN` (arrays may start at 0 or 1), out of `SLURM_ARRAY_TASK_COUNT`.
    /// The caller reads the variables (the library reads no environment).
    ///
    /// # Errors
    /// A variable missing or not a number, or an id outside the array.
    pub fn from_slurm(task_id: Option<&str>, task_min: Option<&str>, task_count: Option<&str>) -> Result<Self> {
        let num = |name: &str, v: Option<&str>| -> Result<usize> {
            let v = v.ok_or_else(|| {
                settings(format!("--shard slurm: {name} is not set (run inside a Slurm job array: sbatch --array=1-N)"))
            })?;
            v.trim().parse().map_err(|_| settings(format!("--shard slurm: {name}='{v}' is not a number")))
        };
        let id = num("SLURM_ARRAY_TASK_ID", task_id)?;
        let count = num("SLURM_ARRAY_TASK_COUNT", task_count)?;
        let min = match task_min {
            Some(m) => num("SLURM_ARRAY_TASK_MIN", Some(m))?,
            None => 1,
        };
        if count == 0 || id < min || id - min >= count {
            return Err(settings(format!(
                "--shard slurm: task {id} is outside an array of {count} tasks starting at {min}"
            )));
        }
        Ok(Self { index: id - min + 1, count })
    }

    /// `i/n`, or `slurm` resolved from the given variable lookup (the binary passes the
    /// environment).
    ///
    /// # Errors
    /// As [`Shard::parse`] and [`Shard::from_slurm`].
    pub fn resolve(spec: &str, var: &dyn Fn(&str) -> Option<String>) -> Result<Self> {
        if spec.trim() == "slurm" {
            Self::from_slurm(
                var("SLURM_ARRAY_TASK_ID").as_deref(),
                var("SLURM_ARRAY_TASK_MIN").as_deref(),
                var("SLURM_ARRAY_TASK_COUNT").as_deref(),
            )
        } else {
            Self::parse(spec)
        }
    }

    /// Whether unit number `unit` (0-based) belongs to this shard.
    #[must_use]
    pub fn holds(&self, unit: usize) -> bool {
        unit % self.count == self.index - 1
    }

    /// The unit numbers of a sweep of `n` units this shard holds.
    ///
    /// # Errors
    /// The shard holds none (more shards than units).
    pub fn units(&self, n: usize) -> Result<Vec<usize>> {
        let v: Vec<usize> = (0..n).filter(|&u| self.holds(u)).collect();
        if v.is_empty() {
            return Err(settings(format!(
                "shard {}/{} holds no work: the sweep has {n} units; use at most {n} shards",
                self.index, self.count
            )));
        }
        Ok(v)
    }
}

/// One unit of work's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardRecord {
    /// The unit's number in the sweep (0-based).
    pub unit: usize,
    /// Flat scalar results (one CSV row: names → numbers or strings).
    pub row: BTreeMap<String, serde_json::Value>,
    /// Everything else the unit produced (estimates, profiles, warnings).
    pub detail: serde_json::Value,
}

/// A shard's results, or a merged sweep's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardFile {
    /// What was swept (`fit-damper-per-test`, `magnetics-design`).
    pub kind: String,
    /// The sweep's specification (inputs with their hashes, settings).
    pub spec: serde_json::Value,
    /// SHA-256 of the specification's JSON text.
    pub spec_sha256: String,
    /// Units in the whole sweep.
    pub units: usize,
    /// Shards held (1-based) out of `shard_count`.
    pub shards: Vec<usize>,
    /// Number of shards the sweep was split into.
    pub shard_count: usize,
    /// Column order of the rows (the first record's keys in the sweep's own order).
    pub columns: Vec<String>,
    /// One record per unit held, by unit number.
    pub records: Vec<ShardRecord>,
}

impl ShardFile {
    /// An empty shard file of a sweep.
    #[must_use]
    pub fn new(kind: &str, spec: serde_json::Value, units: usize, shard: Shard, columns: Vec<String>) -> Self {
        let spec_sha256 = crate::sha256_hex(spec.to_string().as_bytes());
        Self {
            kind: kind.to_owned(),
            spec,
            spec_sha256,
            units,
            shards: vec![shard.index],
            shard_count: shard.count,
            columns,
            records: Vec::new(),
        }
    }

    /// Whether every shard (and so every unit) is present.
    #[must_use]
    pub fn is_complete(&self) -> bool {
        self.shards.len() == self.shard_count && self.records.len() == self.units
    }

    /// Reads a shard file.
    ///
    /// # Errors
    /// Unreadable file or not a shard file.
    /// Reads a shard file and checks it ([`ShardFile::validate`]).
    pub fn read(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| CoreError::io("reading", path, e))?;
        let f: Self = serde_json::from_str(&text).map_err(|e| CoreError::Json {
            path: path.to_path_buf(),
            message: format!("not a mrlab shard file (line {}, column {}): {e}", e.line(), e.column()),
        })?;
        f.validate().map_err(|message| CoreError::Json { path: path.to_path_buf(), message })?;
        Ok(f)
    }

    /// Checks a shard file read back: the shards it holds exist in its split, its specification
    /// still hashes to `spec_sha256` (an edited spec would merge with the wrong sweep), and it
    /// holds exactly the units of its shards, each once.
    ///
    /// # Errors
    /// What is wrong, naming the field.
    pub fn validate(&self) -> std::result::Result<(), String> {
        if self.shard_count == 0 {
            return Err("field 'shard_count': expected at least 1, found 0".into());
        }
        if self.shards.is_empty() {
            return Err("field 'shards': expected the shards this file holds, found none".into());
        }
        let mut seen = std::collections::BTreeSet::new();
        for &s in &self.shards {
            if s == 0 || s > self.shard_count {
                return Err(format!(
                    "field 'shards': shard {s}/{} does not exist (shards are 1..={})",
                    self.shard_count, self.shard_count
                ));
            }
            if !seen.insert(s) {
                return Err(format!("field 'shards': shard {s}/{} is listed twice", self.shard_count));
            }
        }
        let sha = crate::sha256_hex(self.spec.to_string().as_bytes());
        if sha != self.spec_sha256 {
            return Err(format!(
                "field 'spec_sha256': the specification hashes to {sha}, not {}: the spec was edited after the shard \
                    was written",
                self.spec_sha256
            ));
        }
        let mut units = std::collections::BTreeSet::new();
        for r in &self.records {
            let shard = Shard { index: r.unit % self.shard_count + 1, count: self.shard_count };
            if r.unit >= self.units || !self.shards.contains(&shard.index) {
                return Err(format!(
                    "field 'records': unit {} is not a unit of shards {:?} of a {}-unit sweep",
                    r.unit, self.shards, self.units
                ));
            }
            if !units.insert(r.unit) {
                return Err(format!("field 'records': unit {} appears twice", r.unit));
            }
        }
        // the units the shards hold, counted without listing them
        let held: usize =
            self.shards.iter().map(|&s| if s > self.units { 0 } else { (self.units - s) / self.shard_count + 1 }).sum();
        if held != self.records.len() {
            return Err(format!(
                "field 'records': shards {:?} of {} hold {held} units, found {} records",
                self.shards,
                self.shard_count,
                self.records.len()
            ));
        }
        Ok(())
    }

    /// The rows as CSV (`unit`, then [`ShardFile::columns`], then any other key), numbers in Rust's
    /// shortest round-trip form so the table reproduces the JSON bit for bit.
    #[must_use]
    pub fn to_csv(&self) -> String {
        // the declared columns first, then any other key a record has (sorted)
        let mut cols = self.columns.clone();
        let extra: std::collections::BTreeSet<&String> =
            self.records.iter().flat_map(|r| r.row.keys()).filter(|k| !self.columns.contains(k)).collect();
        cols.extend(extra.into_iter().cloned());
        let mut out = String::from("unit");
        for c in &cols {
            out.push(',');
            out.push_str(&csv_field(c));
        }
        out.push('\n');
        for r in &self.records {
            out.push_str(&r.unit.to_string());
            for c in &cols {
                out.push(',');
                match r.row.get(c) {
                    Some(serde_json::Value::String(s)) => out.push_str(&csv_field(s)),
                    Some(serde_json::Value::Null) | None => {}
                    Some(v) => out.push_str(&v.to_string()),
                }
            }
            out.push('\n');
        }
        out
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_owned() }
}

/// Merges shard files of one sweep: same kind, same specification, same shard count, no shard
/// twice; the records ordered by unit number. An incomplete set is an error unless
/// `allow_partial`.
///
/// # Errors
/// No parts, parts of different sweeps, a duplicate shard or unit, or a missing shard.
pub fn merge(parts: &[ShardFile], allow_partial: bool) -> Result<ShardFile> {
    let Some(first) = parts.first() else { return Err(settings("nothing to merge".into())) };
    let mut out = ShardFile { shards: Vec::new(), records: Vec::new(), ..first.clone() };
    for p in parts {
        if p.kind != first.kind {
            return Err(settings(format!("cannot merge a {} shard with a {} shard", p.kind, first.kind)));
        }
        if p.spec_sha256 != first.spec_sha256 || p.shard_count != first.shard_count || p.units != first.units {
            return Err(settings(
                "cannot merge shards of different sweeps (inputs, settings or shard count differ)".into(),
            ));
        }
        for &s in &p.shards {
            if out.shards.contains(&s) {
                return Err(settings(format!("shard {s}/{} appears twice", p.shard_count)));
            }
            out.shards.push(s);
        }
        out.records.extend(p.records.iter().cloned());
    }
    out.shards.sort_unstable();
    out.records.sort_by_key(|r| r.unit);
    if out.records.windows(2).any(|w| w[0].unit == w[1].unit) {
        return Err(settings("a unit of work appears in two shards".into()));
    }
    if !allow_partial && !out.is_complete() {
        let missing: Vec<String> = (1..=out.shard_count)
            .filter(|s| !out.shards.contains(s))
            .map(|s| format!("{s}/{}", out.shard_count))
            .collect();
        if missing.is_empty() {
            return Err(settings(format!(
                "incomplete sweep: every one of the {} shards is present but they hold {} of its {} units (a shard \
                    file lost records?)",
                out.shard_count,
                out.records.len(),
                out.units
            )));
        }
        return Err(settings(format!(
            "incomplete sweep: shards {} missing ({} of {} units present); pass --allow-partial to merge what is there",
            missing.join(", "),
            out.records.len(),
            out.units
        )));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(shard: Shard, n: usize) -> ShardFile {
        let mut f = ShardFile::new("test", serde_json::json!({"n": n}), n, shard, vec!["x".into(), "name".into()]);
        for u in shard.units(n).expect("units") {
            let row = [
                ("x".to_owned(), serde_json::json!(u as f64 * 0.1)),
                ("name".to_owned(), serde_json::json!(format!("u,{u}"))),
            ]
            .into_iter()
            .collect();
            f.records.push(ShardRecord { unit: u, row, detail: serde_json::Value::Null });
        }
        f
    }

    #[test]
    fn any_split_merges_to_the_whole() {
        let whole = part(Shard::ALL, 10);
        for n in [1, 2, 3, 7, 10] {
            let parts: Vec<ShardFile> = (1..=n).rev().map(|i| part(Shard { index: i, count: n }, 10)).collect();
            let m = merge(&parts, false).expect("merge");
            assert_eq!(m.records, whole.records, "{n} shards");
            assert_eq!(m.to_csv(), whole.to_csv());
        }
        assert!(whole.to_csv().starts_with("unit,x,name\n0,0.0,\"u,0\"\n1,0.1,"), "{}", whole.to_csv());
    }

    #[test]
    fn edited_shard_files_are_refused_naming_the_field() {
        let good = part(Shard { index: 2, count: 3 }, 10);
        assert_eq!(good.validate(), Ok(()));
        type Edit = fn(&mut ShardFile);
        let cases: [(&str, Edit, &str); 6] = [
            ("shard 3/2", |f| (f.shards, f.shard_count) = (vec![3], 2), "shard 3/2 does not exist"),
            ("edited spec", |f| f.spec = serde_json::json!({"n": 11}), "field 'spec_sha256'"),
            ("a record dropped", |f| _ = f.records.pop(), "hold 3 units, found 2 records"),
            ("a unit of another shard", |f| f.records[0].unit = 0, "unit 0 is not a unit of shards [2]"),
            ("a unit twice", |f| f.records[1].unit = f.records[0].unit, "appears twice"),
            ("1e18 units", |f| f.units = 1_000_000_000_000_000_000, "found 3 records"),
        ];
        for (name, edit, expect) in cases {
            let mut f = good.clone();
            edit(&mut f);
            let e = f.validate().expect_err(name);
            assert!(e.contains(expect), "{name}: {e}");
        }
    }

    #[test]
    fn wrong_sets_are_refused() {
        let a = part(Shard { index: 1, count: 3 }, 10);
        let b = part(Shard { index: 2, count: 3 }, 10);
        assert!(merge(&[a.clone(), a.clone()], false).unwrap_err().to_string().contains("twice"));
        let e = merge(&[a.clone(), b.clone()], false).unwrap_err().to_string();
        assert!(e.contains("3/3 missing"), "{e}");
        assert_eq!(merge(&[a.clone(), b], true).expect("partial").records.len(), 7);
        let other = part(Shard { index: 2, count: 3 }, 11);
        assert!(merge(&[a.clone(), other], false).unwrap_err().to_string().contains("different sweeps"));
        let mut k = part(Shard { index: 3, count: 3 }, 10);
        k.kind = "other".into();
        assert!(merge(&[a, k], false).is_err());
        assert!(Shard { index: 11, count: 11 }.units(10).is_err());
    }

    #[test]
    fn shard_specs_parse() {
        assert_eq!(Shard::parse("2/8").expect("ok"), Shard { index: 2, count: 8 });
        for bad in ["0/3", "4/3", "x", "1/0", "2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let env = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("0".to_owned()),
            "SLURM_ARRAY_TASK_MIN" => Some("0".to_owned()),
            "SLURM_ARRAY_TASK_COUNT" => Some("4".to_owned()),
            _ => None,
        };
        assert_eq!(Shard::resolve("slurm", &env).expect("slurm"), Shard { index: 1, count: 4 });
        assert!(Shard::resolve("slurm", &|_| None).unwrap_err().to_string().contains("SLURM_ARRAY_TASK_ID is not set"));
    }
}
