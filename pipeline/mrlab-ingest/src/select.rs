//! Selecting tests by condition: `--where 'current_a >= 0.5 && frequency_hz == 2'`.
//!
//! Grammar (whitespace free between tokens):
//!
//! ```text
//! expr    := and ( '||' and )*
//! and     := not ( '&&' not )*
//! not     := '!' not | '(' expr ')' | compare
//! compare := FIELD OP VALUE
//! OP      := '==' | '!=' | '<' | '<=' | '>' | '>='
//! VALUE   := number | "text" | 'text'
//! ```
//!
//! Fields are the conditions of the index in SI units (`current_a`, `frequency_hz`,
//! `amplitude_m`, `gap_m`, `field`, `shear_rate_1_s`, `temperature_k`, `volume_fraction`), the
//! same in common lab units (`amplitude_mm`, `gap_mm`, `temperature_c`, `volume_pct`), and the
//! text fields `id`, `kind`, `sample`. A comparison with a condition the test does not have is
//! false. Numbers compare equal within a relative 1e-9 (so `frequency_hz == 0.1` matches a
//! frequency parsed from `0x1Hz`).

use crate::model::{Conditions, TestKind};
use crate::{IngestError, Result};

/// Numeric fields and how to read them from conditions.
const NUMERIC: [&str; 12] = [
    "current_a",
    "frequency_hz",
    "amplitude_m",
    "amplitude_mm",
    "gap_m",
    "gap_mm",
    "field",
    "shear_rate_1_s",
    "temperature_k",
    "temperature_c",
    "volume_fraction",
    "volume_pct",
];
/// Text fields.
const TEXT: [&str; 3] = ["id", "kind", "sample"];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

#[derive(Debug, Clone, PartialEq)]
enum Value {
    Num(f64),
    Text(String),
}

#[derive(Debug, Clone, PartialEq)]
enum Node {
    Or(Box<Node>, Box<Node>),
    And(Box<Node>, Box<Node>),
    Not(Box<Node>),
    Cmp(String, Op, Value),
}

/// A parsed selection expression.
#[derive(Debug, Clone, PartialEq)]
pub struct Filter {
    text: String,
    root: Node,
}

/// What a filter sees of a test.
#[derive(Debug, Clone, Copy)]
pub struct Subject<'a> {
    /// Test id.
    pub id: &'a str,
    /// Kind.
    pub kind: TestKind,
    /// Conditions.
    pub conditions: &'a Conditions,
}

impl Filter {
    /// Parses an expression.
    ///
    /// # Errors
    /// [`IngestError::Settings`] naming the character position, what was expected and what was
    /// found (an unknown field lists the known ones).
    pub fn parse(text: &str) -> Result<Self> {
        let toks = lex(text)?;
        if toks.len() > MAX_TOKENS {
            return Err(IngestError::Settings(format!(
                "--where: expected at most {MAX_TOKENS} tokens (fields, values, operators), found {}; split the \
                    selection",
                toks.len()
            )));
        }
        let mut p = Parser { toks: &toks, pos: 0, text, depth: 0 };
        let root = p.expr()?;
        if p.pos < toks.len() {
            return Err(p.err("'&&', '||' or the end of the expression"));
        }
        Ok(Self { text: text.to_owned(), root })
    }

    /// The expression as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// True when the test satisfies the expression.
    pub fn matches(&self, s: &Subject<'_>) -> bool {
        eval(&self.root, s)
    }
}

fn numeric(field: &str, c: &Conditions) -> Option<f64> {
    match field {
        "current_a" => c.current_a,
        "frequency_hz" => c.frequency_hz,
        "amplitude_m" => c.amplitude_m,
        "amplitude_mm" => c.amplitude_m.map(|v| v * 1e3),
        "gap_m" => c.gap_m,
        "gap_mm" => c.gap_m.map(|v| v * 1e3),
        "field" => c.field,
        "shear_rate_1_s" => c.shear_rate_1_s,
        "temperature_k" => c.temperature_k,
        "temperature_c" => c.temperature_k.map(|v| v - 273.15),
        "volume_fraction" => c.volume_fraction,
        "volume_pct" => c.volume_fraction.map(|v| v * 100.0),
        _ => None,
    }
}

fn kind_name(k: TestKind) -> &'static str {
    match k {
        TestKind::FlowCurve => "flow_curve",
        TestKind::CurrentSweep => "current_sweep",
        TestKind::Oscillation => "oscillation",
        TestKind::AmplitudeSweep => "amplitude_sweep",
        TestKind::FrequencySweep => "frequency_sweep",
        TestKind::Relaxation => "relaxation",
        TestKind::DamperRig => "damper_rig",
        TestKind::Table => "table",
    }
}

fn eval(n: &Node, s: &Subject<'_>) -> bool {
    match n {
        Node::Or(a, b) => eval(a, s) || eval(b, s),
        Node::And(a, b) => eval(a, s) && eval(b, s),
        Node::Not(a) => !eval(a, s),
        Node::Cmp(field, op, value) => {
            let ord = match value {
                Value::Num(v) => {
                    let Some(x) = numeric(field, s.conditions) else { return false };
                    let tol = 1e-9 * x.abs().max(v.abs());
                    if (x - v).abs() <= tol { std::cmp::Ordering::Equal } else { x.total_cmp(v) }
                }
                Value::Text(t) => {
                    let x = match field.as_str() {
                        "id" => s.id.to_owned(),
                        "kind" => kind_name(s.kind).to_owned(),
                        "sample" => match &s.conditions.sample {
                            Some(v) => v.clone(),
                            None => return false,
                        },
                        _ => return false,
                    };
                    x.as_str().cmp(t.as_str())
                }
            };
            match op {
                Op::Eq => ord.is_eq(),
                Op::Ne => ord.is_ne(),
                Op::Lt => ord.is_lt(),
                Op::Le => ord.is_le(),
                Op::Gt => ord.is_gt(),
                Op::Ge => ord.is_ge(),
            }
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Num(f64),
    Text(String),
    Op(Op),
    And,
    Or,
    Not,
    Open,
    Close,
}

fn bad(text: &str, at: usize, expected: &str, found: &str) -> IngestError {
    IngestError::Settings(format!("--where '{text}': at character {}: expected {expected}, found {found}", at + 1))
}

fn lex(text: &str) -> Result<Vec<(usize, Tok)>> {
    let b: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let two: String = b[i..(i + 2).min(b.len())].iter().collect();
        let tok = match two.as_str() {
            "&&" => Some(Tok::And),
            "||" => Some(Tok::Or),
            "==" => Some(Tok::Op(Op::Eq)),
            "!=" => Some(Tok::Op(Op::Ne)),
            "<=" => Some(Tok::Op(Op::Le)),
            ">=" => Some(Tok::Op(Op::Ge)),
            _ => None,
        };
        if let Some(t) = tok {
            out.push((start, t));
            i += 2;
            continue;
        }
        match c {
            '<' => out.push((start, Tok::Op(Op::Lt))),
            '>' => out.push((start, Tok::Op(Op::Gt))),
            '!' => out.push((start, Tok::Not)),
            '(' => out.push((start, Tok::Open)),
            ')' => out.push((start, Tok::Close)),
            '"' | '\'' => {
                let q = c;
                let mut s = String::new();
                i += 1;
                while i < b.len() && b[i] != q {
                    s.push(b[i]);
                    i += 1;
                }
                if i >= b.len() {
                    return Err(bad(text, start, &format!("a closing {q}"), "the end of the expression"));
                }
                out.push((start, Tok::Text(s)));
            }
            c if c.is_ascii_digit() || c == '.' || c == '-' || c == '+' => {
                let mut j = i + 1;
                while j < b.len()
                    && (b[j].is_ascii_alphanumeric()
                        || b[j] == '.'
                        || (matches!(b[j], '-' | '+') && matches!(b[j - 1], 'e' | 'E')))
                {
                    j += 1;
                }
                let s: String = b[i..j].iter().collect();
                let v: f64 = s.parse().map_err(|_| bad(text, start, "a number", &format!("'{s}'")))?;
                out.push((start, Tok::Num(v)));
                i = j;
                continue;
            }
            c if c.is_ascii_alphabetic() || c == '_' => {
                let mut j = i + 1;
                while j < b.len() && (b[j].is_ascii_alphanumeric() || b[j] == '_') {
                    j += 1;
                }
                out.push((start, Tok::Ident(b[i..j].iter().collect())));
                i = j;
                continue;
            }
            other => return Err(bad(text, start, "a field, an operator or a value", &format!("'{other}'"))),
        }
        i += 1;
    }
    Ok(out)
}

struct Parser<'t> {
    toks: &'t [(usize, Tok)],
    pos: usize,
    text: &'t str,
    depth: usize,
}

/// Deepest nesting of `!` and parentheses an expression may have (the parser and the evaluator
/// recurse once per level).
pub const MAX_DEPTH: usize = 64;
/// Most tokens an expression may have (`a || b || ...` chains are evaluated recursively).
pub const MAX_TOKENS: usize = 4096;

impl Parser<'_> {
    fn at(&self) -> usize {
        self.toks.get(self.pos).map_or(self.text.chars().count(), |t| t.0)
    }
    fn found(&self) -> String {
        match self.toks.get(self.pos) {
            None => "the end of the expression".into(),
            Some((_, t)) => match t {
                Tok::Ident(s) => format!("'{s}'"),
                Tok::Num(v) => format!("{v}"),
                Tok::Text(s) => format!("\"{s}\""),
                Tok::Op(_) => "an operator".into(),
                Tok::And => "'&&'".into(),
                Tok::Or => "'||'".into(),
                Tok::Not => "'!'".into(),
                Tok::Open => "'('".into(),
                Tok::Close => "')'".into(),
            },
        }
    }
    fn err(&self, expected: &str) -> IngestError {
        bad(self.text, self.at(), expected, &self.found())
    }
    fn expr(&mut self) -> Result<Node> {
        let mut l = self.and()?;
        while matches!(self.toks.get(self.pos), Some((_, Tok::Or))) {
            self.pos += 1;
            let r = self.and()?;
            l = Node::Or(Box::new(l), Box::new(r));
        }
        Ok(l)
    }
    fn and(&mut self) -> Result<Node> {
        let mut l = self.not()?;
        while matches!(self.toks.get(self.pos), Some((_, Tok::And))) {
            self.pos += 1;
            let r = self.not()?;
            l = Node::And(Box::new(l), Box::new(r));
        }
        Ok(l)
    }
    fn not(&mut self) -> Result<Node> {
        if !matches!(self.toks.get(self.pos), Some((_, Tok::Not | Tok::Open))) {
            return self.compare();
        }
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(IngestError::Settings(format!(
                "--where: at character {}: expected at most {MAX_DEPTH} nested '!' or '(', found more",
                self.at() + 1
            )));
        }
        let r = self.not_inner();
        self.depth -= 1;
        r
    }
    fn not_inner(&mut self) -> Result<Node> {
        match self.toks.get(self.pos) {
            Some((_, Tok::Not)) => {
                self.pos += 1;
                Ok(Node::Not(Box::new(self.not()?)))
            }
            Some((_, Tok::Open)) => {
                self.pos += 1;
                let e = self.expr()?;
                if !matches!(self.toks.get(self.pos), Some((_, Tok::Close))) {
                    return Err(self.err("')'"));
                }
                self.pos += 1;
                Ok(e)
            }
            _ => self.compare(),
        }
    }
    fn compare(&mut self) -> Result<Node> {
        let Some((_, Tok::Ident(field))) = self.toks.get(self.pos).cloned() else {
            return Err(self.err("a field name"));
        };
        let is_num = NUMERIC.contains(&field.as_str());
        if !is_num && !TEXT.contains(&field.as_str()) {
            return Err(IngestError::Settings(format!(
                "--where '{}': unknown field '{field}': expected one of {}, {}",
                self.text,
                NUMERIC.join(", "),
                TEXT.join(", ")
            )));
        }
        self.pos += 1;
        let Some((_, Tok::Op(op))) = self.toks.get(self.pos).cloned() else {
            return Err(self.err("a comparison (==, !=, <, <=, >, >=)"));
        };
        self.pos += 1;
        let value = match self.toks.get(self.pos).cloned() {
            Some((_, Tok::Num(v))) if is_num => Value::Num(v),
            Some((_, Tok::Text(s))) if !is_num => Value::Text(s),
            Some((_, Tok::Ident(s))) if !is_num => Value::Text(s),
            _ => return Err(self.err(if is_num { "a number" } else { "a quoted text" })),
        };
        self.pos += 1;
        Ok(Node::Cmp(field, op, value))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cond(i: f64, f: f64, a_mm: f64) -> Conditions {
        Conditions {
            current_a: Some(i),
            frequency_hz: Some(f),
            amplitude_m: Some(a_mm * 1e-3),
            ..Conditions::default()
        }
    }

    #[test]
    fn deep_or_long_expressions_are_refused_not_overflowed() {
        // 10 000 nested parentheses and 100 000 '!' overflowed the parser's stack (issue 23)
        let deep = format!("{}current_a > 0{}", "(".repeat(10_000), ")".repeat(10_000));
        assert!(Filter::parse(&deep).unwrap_err().to_string().contains("expected at most 4096 tokens"));
        let nots = format!("{}current_a > 0", "!".repeat(100_000));
        assert!(Filter::parse(&nots).unwrap_err().to_string().contains("expected at most 4096 tokens"));
        // within the token budget, nesting is bounded on its own
        let nested = format!("{}current_a > 0{}", "(".repeat(100), ")".repeat(100));
        assert!(
            Filter::parse(&nested).unwrap_err().to_string().contains("at character 65: expected at most 64 nested")
        );
        let long = vec!["current_a > 0"; 2000].join(" || ");
        assert!(Filter::parse(&long).unwrap_err().to_string().contains("at most 4096 tokens"));
        // the limits leave room for every real selection
        let ok = format!("{}current_a > 0{}", "!(".repeat(32), ")".repeat(32));
        assert!(Filter::parse(&ok).is_ok());
        assert!(Filter::parse(&vec!["current_a > 0"; 1000].join(" || ")).is_ok());
    }

    #[test]
    fn selects_by_condition() {
        let f = Filter::parse("current_a >= 0.5 && frequency_hz == 2").expect("parse");
        let m = |c: &Conditions| f.matches(&Subject { id: "t", kind: TestKind::DamperRig, conditions: c });
        assert!(m(&cond(0.5, 2.0, 10.0)));
        assert!(m(&cond(1.0, 2.0, 10.0)));
        assert!(!m(&cond(0.25, 2.0, 10.0)));
        assert!(!m(&cond(1.0, 1.0, 10.0)));
        let g = Filter::parse("!(amplitude_mm < 10) || id == \"x\"").expect("parse");
        assert!(g.matches(&Subject { id: "t", kind: TestKind::DamperRig, conditions: &cond(0.0, 1.0, 25.0) }));
        assert!(g.matches(&Subject { id: "x", kind: TestKind::DamperRig, conditions: &cond(0.0, 1.0, 2.0) }));
        assert!(!g.matches(&Subject { id: "t", kind: TestKind::DamperRig, conditions: &cond(0.0, 1.0, 2.0) }));
        // 0.1 parsed from 0x1Hz matches within the relative tolerance
        let h = Filter::parse("frequency_hz == 0.1").expect("parse");
        assert!(h.matches(&Subject {
            id: "t",
            kind: TestKind::DamperRig,
            conditions: &cond(0.0, 0.30000000000000004 / 3.0, 1.0)
        }));
        // a missing condition never matches
        assert!(!h.matches(&Subject { id: "t", kind: TestKind::DamperRig, conditions: &Conditions::default() }));
    }

    #[test]
    fn errors_say_where_and_what() {
        let e = Filter::parse("current_a >= ").expect_err("incomplete").to_string();
        assert!(e.contains("character 14") && e.contains("expected a number"), "{e}");
        let e = Filter::parse("curent_a > 1").expect_err("unknown").to_string();
        assert!(e.contains("unknown field 'curent_a'") && e.contains("current_a"), "{e}");
        let e = Filter::parse("(current_a > 1").expect_err("paren").to_string();
        assert!(e.contains("expected ')'"), "{e}");
    }
}
