//! Readers of the FLL and `.fis` text our exporters write, back into a neutral description of
//! each fuzzy system, so that tests can check an export against the IR.
//!
//! They read what [`super::fll`] and [`super::fis`] write (and files laid out the same way), not
//! every feature of either format: only `Triangle` / `trimf` terms, two-input AND rules.

use thiserror::Error;

use crate::ir::Triangle;

/// A linguistic variable as read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadVariable {
    /// Variable name.
    pub name: String,
    /// Lower end of the range.
    pub lo: f64,
    /// Upper end of the range.
    pub hi: f64,
    /// Terms in file order: name and triangle.
    pub terms: Vec<(String, Triangle)>,
}

/// One fuzzy system (one map) as read from a file.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadSystem {
    /// `Engine:` (FLL) or `Name=` of `[System]` (FIS).
    pub name: String,
    /// The inputs in file order.
    pub inputs: Vec<ReadVariable>,
    /// The output (exactly one).
    pub output: ReadVariable,
    /// Rules as term names: `(input 0 term, input 1 term, output term)`, in file order.
    pub rules: Vec<(String, String, String)>,
    /// FLL only: `lock-range` of each input, in file order.
    pub lock_range: Vec<bool>,
    /// FLL only: the resolution of the `Centroid` defuzzifier.
    pub resolution: Option<u32>,
    /// FLL only: the output's `default`.
    pub default: Option<f64>,
}

/// Why a file could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ReadError {
    /// A line that does not parse.
    #[error("line {line}: {message}")]
    Syntax {
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A system that lacks a part (an output, a name, ...).
    #[error("system `{system}`: {message}")]
    Incomplete {
        /// The system's name, or `?`.
        system: String,
        /// What is missing.
        message: String,
    },
}

fn syntax(line: usize, message: impl Into<String>) -> ReadError {
    ReadError::Syntax { line, message: message.into() }
}

fn number(line: usize, s: &str) -> Result<f64, ReadError> {
    s.trim().parse().map_err(|_| syntax(line, format!("`{s}` is not a number")))
}

fn triangle(line: usize, parts: &[&str]) -> Result<Triangle, ReadError> {
    match parts {
        [a, b, c] => Ok(Triangle { a: number(line, a)?, b: number(line, b)?, c: number(line, c)? }),
        _ => Err(syntax(line, "a triangle needs three numbers")),
    }
}

fn range(line: usize, s: &str) -> Result<(f64, f64), ReadError> {
    match s.split_whitespace().collect::<Vec<_>>()[..] {
        [lo, hi] => Ok((number(line, lo)?, number(line, hi)?)),
        _ => Err(syntax(line, "a range needs two numbers")),
    }
}

/// A system under construction.
#[derive(Default)]
struct Partial {
    name: String,
    inputs: Vec<ReadVariable>,
    output: Option<ReadVariable>,
    rules: Vec<(String, String, String)>,
    lock_range: Vec<bool>,
    resolution: Option<u32>,
    default: Option<f64>,
}

impl Partial {
    fn finish(self) -> Result<ReadSystem, ReadError> {
        let incomplete =
            |message: &str| ReadError::Incomplete { system: self.name.clone(), message: message.into() };
        let output = self.output.clone().ok_or_else(|| incomplete("no output variable"))?;
        if self.inputs.len() != 2 {
            return Err(incomplete("not two input variables"));
        }
        Ok(ReadSystem {
            name: self.name,
            inputs: self.inputs,
            output,
            rules: self.rules,
            lock_range: self.lock_range,
            resolution: self.resolution,
            default: self.default,
        })
    }

    /// The variable the next `range`/`term` line belongs to.
    fn current(&mut self, in_output: bool) -> Option<&mut ReadVariable> {
        if in_output {
            self.output.as_mut()
        } else {
            self.inputs.last_mut()
        }
    }
}

fn variable(name: &str) -> ReadVariable {
    ReadVariable { name: name.to_owned(), lo: f64::NAN, hi: f64::NAN, terms: Vec::new() }
}

/// Reads every `Engine` of an FLL text.
pub fn read_fll(text: &str) -> Result<Vec<ReadSystem>, ReadError> {
    let mut systems = Vec::new();
    let mut cur: Option<Partial> = None;
    // Which block the indented lines belong to: 0 input, 1 output, 2 rule block.
    let mut block = 3;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.split('#').next().unwrap_or("").trim();
        if l.is_empty() {
            continue;
        }
        let (key, value) = l.split_once(':').ok_or_else(|| syntax(line, "expected `key: value`"))?;
        let value = value.trim();
        if key == "Engine" {
            if let Some(p) = cur.take() {
                systems.push(p.finish()?);
            }
            cur = Some(Partial { name: value.to_owned(), ..Partial::default() });
            block = 3;
            continue;
        }
        let p = cur.as_mut().ok_or_else(|| syntax(line, "expected `Engine:` first"))?;
        match key {
            "InputVariable" => {
                p.inputs.push(variable(value));
                block = 0;
            }
            "OutputVariable" => {
                if p.output.is_some() {
                    return Err(syntax(line, "a second output variable"));
                }
                p.output = Some(variable(value));
                block = 1;
            }
            "RuleBlock" => block = 2,
            "range" => {
                let (lo, hi) = range(line, value)?;
                let v = p.current(block == 1).ok_or_else(|| syntax(line, "`range` outside a variable"))?;
                (v.lo, v.hi) = (lo, hi);
            }
            "term" => {
                let parts: Vec<&str> = value.split_whitespace().collect();
                let [name, "Triangle", rest @ ..] = &parts[..] else {
                    return Err(syntax(line, "expected `term: NAME Triangle a b c`"));
                };
                let t = triangle(line, rest)?;
                let v = p.current(block == 1).ok_or_else(|| syntax(line, "`term` outside a variable"))?;
                v.terms.push(((*name).to_owned(), t));
            }
            "lock-range" if block == 0 => {
                p.lock_range.push(value.parse().map_err(|_| syntax(line, "expected true or false"))?);
            }
            "defuzzifier" => {
                let n = value
                    .strip_prefix("Centroid")
                    .and_then(|n| n.trim().parse().ok())
                    .ok_or_else(|| syntax(line, "expected `Centroid N`"))?;
                p.resolution = Some(n);
            }
            "default" => p.default = Some(number(line, value)?),
            "rule" => {
                let words: Vec<&str> = value.split_whitespace().collect();
                let ["if", _, "is", a, "and", _, "is", b, "then", _, "is", c] = words[..] else {
                    return Err(syntax(line, "expected `if X is A and Y is B then Z is C`"));
                };
                p.rules.push((a.to_owned(), b.to_owned(), c.to_owned()));
            }
            // Settings our exporter writes with a fixed value, and descriptions.
            _ => {}
        }
    }
    if let Some(p) = cur {
        systems.push(p.finish()?);
    }
    Ok(systems)
}

/// Reads every `[System]` of a `.fis` text.
pub fn read_fis(text: &str) -> Result<Vec<ReadSystem>, ReadError> {
    let mut systems = Vec::new();
    let mut cur: Option<Partial> = None;
    // Current section: "System", "Input", "Output", "Rules".
    let mut section = "";
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.trim();
        if l.is_empty() {
            continue;
        }
        if l.starts_with('[') {
            section = match l {
                "[System]" => {
                    if let Some(p) = cur.take() {
                        systems.push(p.finish()?);
                    }
                    cur = Some(Partial::default());
                    "System"
                }
                "[Output1]" => "Output",
                "[Rules]" => "Rules",
                _ if l.starts_with("[Input") => "Input",
                _ => return Err(syntax(line, format!("unknown section {l}"))),
            };
            let p = cur.as_mut().ok_or_else(|| syntax(line, "expected `[System]` first"))?;
            match section {
                "Input" => p.inputs.push(variable("")),
                "Output" => p.output = Some(variable("")),
                _ => {}
            }
            continue;
        }
        let p = cur.as_mut().ok_or_else(|| syntax(line, "expected `[System]` first"))?;
        if section == "Rules" {
            p.rules.push(fis_rule(line, l, p)?);
            continue;
        }
        let (key, value) = l.split_once('=').ok_or_else(|| syntax(line, "expected `Key=value`"))?;
        let unquote = |s: &str| s.trim().trim_matches('\'').to_owned();
        match (section, key) {
            ("System", "Name") => p.name = unquote(value),
            ("Input" | "Output", "Name") => {
                if let Some(v) = p.current(section == "Output") {
                    v.name = unquote(value);
                }
            }
            ("Input" | "Output", "Range") => {
                let (lo, hi) = range(line, value.trim().trim_start_matches('[').trim_end_matches(']'))?;
                if let Some(v) = p.current(section == "Output") {
                    (v.lo, v.hi) = (lo, hi);
                }
            }
            ("Input" | "Output", k) if k.starts_with("MF") => {
                // 'NB':'trimf',[a b c]
                let (name, rest) =
                    value.split_once(':').ok_or_else(|| syntax(line, "expected `'NAME':'trimf',[a b c]`"))?;
                let params = rest
                    .strip_prefix("'trimf',[")
                    .and_then(|r| r.strip_suffix(']'))
                    .ok_or_else(|| syntax(line, "expected a `trimf` term"))?;
                let t = triangle(line, &params.split_whitespace().collect::<Vec<_>>())?;
                if let Some(v) = p.current(section == "Output") {
                    v.terms.push((unquote(name), t));
                }
            }
            // Settings our exporter writes with a fixed value.
            _ => {}
        }
    }
    if let Some(p) = cur {
        systems.push(p.finish()?);
    }
    Ok(systems)
}

/// One `[Rules]` line `i j, k (1) : 1`, as term names.
fn fis_rule(line: usize, l: &str, p: &Partial) -> Result<(String, String, String), ReadError> {
    let bad = || syntax(line, "expected `i j, k (1) : 1`");
    let (antecedents, rest) = l.split_once(',').ok_or_else(bad)?;
    let (consequent, tail) = rest.split_once('(').ok_or_else(bad)?;
    if tail.split_whitespace().collect::<String>() != "1):1" {
        return Err(syntax(line, "only weight 1 and AND connection are supported"));
    }
    let index = |s: &str| s.parse::<usize>().ok().filter(|&k| k >= 1).ok_or_else(bad);
    let term = |v: Option<&ReadVariable>, k: usize| {
        v.and_then(|v| v.terms.get(k - 1))
            .map(|(n, _)| n.clone())
            .ok_or_else(|| syntax(line, "term index out of range"))
    };
    let [i, j] = antecedents.split_whitespace().collect::<Vec<_>>()[..] else { return Err(bad()) };
    let k = index(consequent.trim())?;
    Ok((term(p.inputs.first(), index(i)?)?, term(p.inputs.get(1), index(j)?)?, term(p.output.as_ref(), k)?))
}
