//! Condition tables with polars: per-cycle and per-test results grouped, aggregated and joined
//! by condition, then stored as Parquet (through the same arrow-rs writer as every ingested test,
//! with units in the field metadata).
//!
//! A [`Frame`] is a polars `DataFrame` of text and `f64` columns with a unit per numeric column.
//! Every operation returns rows in a stable order (sorted by its keys): polars' hash group-by
//! does not keep order, and `make` must give identical outputs on every run.

use std::collections::BTreeMap;

use polars::prelude::*;

use crate::model::{Column, Quantity, Test, TestKind};
use crate::{IngestError, Result};

fn perr(e: PolarsError) -> IngestError {
    IngestError::Settings(format!("table operation: {e}"))
}

/// A table of text and numeric columns (units kept beside polars' frame).
#[derive(Debug, Clone)]
pub struct Frame {
    df: DataFrame,
    units: BTreeMap<String, String>,
}

impl Frame {
    /// Builds a frame; every column must have the same length.
    ///
    /// # Errors
    /// Columns of different lengths or duplicate names.
    pub fn new(text: Vec<(String, Vec<String>)>, num: Vec<(String, String, Vec<f64>)>) -> Result<Self> {
        let mut cols: Vec<polars::prelude::Column> = Vec::new();
        let mut units = BTreeMap::new();
        for (name, v) in text {
            cols.push(polars::prelude::Column::new(name.as_str().into(), v));
        }
        for (name, unit, v) in num {
            units.insert(name.clone(), unit);
            cols.push(polars::prelude::Column::new(name.as_str().into(), v));
        }
        let df = DataFrame::new_infer_height(cols).map_err(perr)?;
        Ok(Self { df, units })
    }

    /// Number of rows.
    pub fn height(&self) -> usize {
        self.df.height()
    }

    /// Column names in order.
    pub fn names(&self) -> Vec<String> {
        self.df.get_column_names().iter().map(|s| s.to_string()).collect()
    }

    /// Unit of a numeric column (`""` for text).
    pub fn unit(&self, name: &str) -> &str {
        self.units.get(name).map_or("", String::as_str)
    }

    /// A numeric column (nulls as `NaN`).
    ///
    /// # Errors
    /// No such numeric column.
    pub fn num(&self, name: &str) -> Result<Vec<f64>> {
        let c = self.df.column(name).map_err(perr)?;
        let ca = c.f64().map_err(perr)?;
        Ok(ca.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    }

    /// A text column.
    ///
    /// # Errors
    /// No such text column.
    pub fn text(&self, name: &str) -> Result<Vec<String>> {
        let c = self.df.column(name).map_err(perr)?;
        let ca = c.str().map_err(perr)?;
        Ok(ca.iter().map(|v| v.unwrap_or("").to_owned()).collect())
    }

    fn sorted(mut self, keys: &[&str]) -> Result<Self> {
        if !keys.is_empty() {
            self.df
                .sort_in_place(
                    keys.iter().map(|k| (*k).to_owned()).collect::<Vec<_>>(),
                    SortMultipleOptions::default().with_maintain_order(true),
                )
                .map_err(perr)?;
        }
        Ok(self)
    }

    /// Groups rows by `keys` and reduces each of `values` to its mean (`NAME_mean`) and sample
    /// standard deviation (`NAME_sd`); adds `n` (rows per group). Sorted by the keys.
    ///
    /// polars marks these eager aggregations deprecated in favour of its lazy engine; `lazy` adds
    /// the query planner and executors (and, with any file format, the cloud/TLS stack) to a
    /// build that aggregates a few hundred rows, so the eager API stays, pinned at 0.55.2.
    ///
    /// # Errors
    /// Unknown columns.
    #[allow(deprecated)]
    pub fn group_mean_sd(&self, keys: &[&str], values: &[&str]) -> Result<Self> {
        let keys_owned: Vec<String> = keys.iter().map(|k| (*k).to_owned()).collect();
        let sel: Vec<String> = values.iter().map(|k| (*k).to_owned()).collect();
        let mean = self.df.group_by(keys_owned.clone()).map_err(perr)?.select(sel.clone()).mean().map_err(perr)?;
        let sd = self.df.group_by(keys_owned.clone()).map_err(perr)?.select(sel.clone()).std(1).map_err(perr)?;
        let cnt = self.df.group_by(keys_owned.clone()).map_err(perr)?.select([sel[0].clone()]).count().map_err(perr)?;
        let on: Vec<String> = keys_owned.clone();
        let args = JoinArgs::new(JoinType::Inner);
        let joined = mean.join(&sd, on.clone(), on.clone(), args.clone(), None).map_err(perr)?;
        let mut joined = joined.join(&cnt, on.clone(), on, args, None).map_err(perr)?;
        // names: polars writes NAME_mean, NAME_agg_std (NAME_std in older releases), NAME_count
        let mut units = BTreeMap::new();
        for k in keys {
            if let Some(u) = self.units.get(*k) {
                units.insert((*k).to_owned(), u.clone());
            }
        }
        for v in values {
            let u = self.units.get(*v).cloned().unwrap_or_default();
            units.insert(format!("{v}_mean"), u.clone());
            for std_name in [format!("{v}_agg_std"), format!("{v}_std")] {
                if joined.column(&std_name).is_ok() {
                    joined.rename(&std_name, format!("{v}_sd").as_str().into()).map_err(perr)?;
                    break;
                }
            }
            units.insert(format!("{v}_sd"), u);
        }
        let cnt_name = format!("{}_count", sel[0]);
        if joined.column(&cnt_name).is_ok() {
            joined.rename(&cnt_name, "n".into()).map_err(perr)?;
        }
        let n = joined.column("n").map_err(perr)?.cast(&DataType::Float64).map_err(perr)?;
        joined.with_column(n).map_err(perr)?;
        units.insert("n".into(), "1".into());
        Self { df: joined, units }.sorted(keys)
    }

    /// Left join on `on`; columns of `other` keep their names (they must not clash).
    ///
    /// # Errors
    /// Unknown key columns.
    pub fn join_left(&self, other: &Self, on: &[&str]) -> Result<Self> {
        let on_v: Vec<String> = on.iter().map(|k| (*k).to_owned()).collect();
        let df = self.df.join(&other.df, on_v.clone(), on_v, JoinArgs::new(JoinType::Left), None).map_err(perr)?;
        let mut units = self.units.clone();
        units.extend(other.units.iter().map(|(k, v)| (k.clone(), v.clone())));
        Self { df, units }.sorted(on)
    }

    /// Rows where the numeric column `name` equals `value` (within a relative 1e-12).
    ///
    /// # Errors
    /// Unknown column.
    pub fn filter_eq(&self, name: &str, value: f64) -> Result<Self> {
        let v = self.num(name)?;
        let mask: BooleanChunked = v.iter().map(|x| (x - value).abs() <= 1e-12 * value.abs().max(1.0)).collect();
        let df = self.df.filter(&mask).map_err(perr)?;
        Ok(Self { df, units: self.units.clone() })
    }

    /// Only the named columns, in that order.
    ///
    /// # Errors
    /// Unknown column.
    pub fn select(&self, names: &[&str]) -> Result<Self> {
        let df = self.df.select(names.iter().map(|n| (*n).to_owned()).collect::<Vec<_>>()).map_err(perr)?;
        let units = self
            .units
            .iter()
            .filter(|(k, _)| names.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        Ok(Self { df, units })
    }

    /// Renames a column.
    ///
    /// # Errors
    /// Unknown column.
    pub fn rename(mut self, from: &str, to: &str) -> Result<Self> {
        self.df.rename(from, to.into()).map_err(perr)?;
        if let Some(u) = self.units.remove(from) {
            self.units.insert(to.to_owned(), u);
        }
        Ok(self)
    }

    /// Adds (or replaces) a numeric column.
    ///
    /// # Errors
    /// Wrong length.
    pub fn with_num(mut self, name: &str, unit: &str, values: Vec<f64>) -> Result<Self> {
        self.df.with_column(polars::prelude::Column::new(name.into(), values)).map_err(perr)?;
        self.units.insert(name.to_owned(), unit.to_owned());
        Ok(self)
    }

    /// The frame as a [`Test`] of kind table (for [`crate::write_test`]): numeric columns with
    /// their units, text columns as text.
    ///
    /// # Errors
    /// A column of another type.
    pub fn to_test(&self, id: &str) -> Result<Test> {
        let mut columns = Vec::new();
        let mut text_columns = Vec::new();
        for name in self.names() {
            let c = self.df.column(&name).map_err(perr)?;
            if c.dtype() == &DataType::String {
                text_columns.push((name.clone(), self.text(&name)?));
            } else {
                let c = c.cast(&DataType::Float64).map_err(perr)?;
                let values: Vec<f64> = c.f64().map_err(perr)?.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
                let unit = self.unit(&name).to_owned();
                columns.push(Column {
                    name: name.clone(),
                    quantity: Quantity::Other,
                    unit: unit.clone(),
                    source_name: name.clone(),
                    source_unit: unit,
                    scale: 1.0,
                    offset: 0.0,
                    values,
                });
            }
        }
        let n = self.height();
        Ok(Test {
            id: id.to_owned(),
            kind: TestKind::Table,
            columns,
            text_columns,
            conditions: Default::default(),
            metadata: Vec::new(),
            scaling: Vec::new(),
            source_lines: (1, n),
        })
    }

    /// Rows as JSON objects (numbers and texts), in order.
    pub fn to_json(&self) -> serde_json::Value {
        let names = self.names();
        let mut rows = vec![serde_json::Map::new(); self.height()];
        for name in &names {
            if let Ok(t) = self.text(name) {
                for (r, v) in rows.iter_mut().zip(t) {
                    r.insert(name.clone(), serde_json::Value::String(v));
                }
            } else if let Ok(v) = self.num(name) {
                for (r, x) in rows.iter_mut().zip(v) {
                    r.insert(
                        name.clone(),
                        serde_json::Number::from_f64(x).map_or(serde_json::Value::Null, serde_json::Value::Number),
                    );
                }
            }
        }
        serde_json::Value::Array(rows.into_iter().map(serde_json::Value::Object).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn group_join_filter_are_ordered_and_exact() {
        let f = Frame::new(
            vec![("test".into(), vec!["b".into(), "a".into(), "a".into(), "b".into()])],
            vec![
                ("command".into(), "A".into(), vec![0.5, 0.0, 0.0, 0.5]),
                ("energy_j".into(), "J".into(), vec![3.0, 1.0, 2.0, 5.0]),
            ],
        )
        .expect("frame");
        let g = f.group_mean_sd(&["test", "command"], &["energy_j"]).expect("group");
        assert_eq!(g.text("test").expect("t"), vec!["a", "b"]);
        assert_eq!(g.num("energy_j_mean").expect("m"), vec![1.5, 4.0]);
        let sd = g.num("energy_j_sd").expect("sd");
        assert!((sd[0] - 0.5f64.sqrt()).abs() < 1e-15 && (sd[1] - 2.0f64.sqrt()).abs() < 1e-15);
        assert_eq!(g.num("n").expect("n"), vec![2.0, 2.0]);
        assert_eq!(g.unit("energy_j_mean"), "J");
        let off = g
            .filter_eq("command", 0.0)
            .expect("off")
            .select(&["test", "energy_j_mean"])
            .expect("sel")
            .rename("energy_j_mean", "off")
            .expect("rn");
        assert_eq!(off.height(), 1);
        let t = g.to_test("x").expect("test");
        assert_eq!(t.columns.len(), 4);
        assert_eq!(t.text_columns.len(), 1);
    }
}
