//! An input table as fmpy reads one (a time column, then a column per input) and what a run does
//! with it: a float input of continuous variability interpolated linearly, every other held at
//! its last value; a repeated time a discontinuity; outside the table, the first or last row.

use super::values::{Buffer, Kind};
use super::{Driver, Var};
use crate::Error;

/// Input signals over time: `times` ascending (a time given twice is a step), a column of values
/// per name; an array input is as many consecutive columns of its name as it has elements (fmpy's
/// files write them space-separated in one cell).
#[derive(Debug, Clone, PartialEq)]
pub struct Inputs {
    /// The variables, in the order of the columns.
    pub names: Vec<String>,
    /// The time of each row.
    pub times: Vec<f64>,
    /// For each name, its value at each row.
    pub columns: Vec<Vec<Cell>>,
}

/// A value of an input table: a whole number exactly as written (a 64-bit integer input keeps
/// every digit), any other number as a float.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell {
    /// A whole number written without a point or exponent (true and false are 1 and 0).
    Whole(i128),
    /// Any other number.
    Float(f64),
}

impl Cell {
    /// The value as a float (a whole number rounded to the nearest).
    pub fn as_f64(self) -> f64 {
        match self {
            Cell::Whole(n) => n as f64,
            Cell::Float(x) => x,
        }
    }
}

impl Inputs {
    /// The table in a CSV text: a header `time,name,...` (names may be in double quotes), then a
    /// row of numbers each (a Boolean as 0 or 1, or true or false; an array's elements in one
    /// cell separated by spaces, as many in every row as in the first).
    pub fn from_csv(text: &str) -> Result<Inputs, String> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or("the input file is empty")?;
        let unquote = |s: &str| s.trim().trim_matches('"').to_string();
        let mut names: Vec<String> = header.split(',').map(unquote).collect();
        if names.len() < 2 || names[0] != "time" {
            return Err(format!(
                "the input file's header {header:?} is not `time,` followed by the inputs' names"
            ));
        }
        names.remove(0);
        let mut times = vec![];
        // Each header column's number of values, from the first row (fmpy's rule).
        let mut widths: Option<Vec<usize>> = None;
        let mut columns: Vec<Vec<Cell>> = vec![];
        for (index, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != names.len() + 1 {
                return Err(format!(
                    "line {} of the input file has {} fields, the header {}",
                    index + 1,
                    fields.len(),
                    names.len() + 1
                ));
            }
            let number = |field: &str, column: &str| -> Result<Cell, String> {
                match field {
                    "true" => Ok(Cell::Whole(1)),
                    "false" => Ok(Cell::Whole(0)),
                    _ => field.parse().map(Cell::Whole).or_else(|_| {
                        field.parse().map(Cell::Float).map_err(|_| {
                            format!(
                                "line {} of the input file: {field:?} ({column}) is not a number",
                                index + 1
                            )
                        })
                    }),
                }
            };
            let t = number(fields[0], "time")?.as_f64();
            if !t.is_finite() || times.last().is_some_and(|&last| t < last) {
                return Err(format!(
                    "line {} of the input file: time {t} is not finite and at least the row \
                     before's (the times must ascend)",
                    index + 1
                ));
            }
            times.push(t);
            let cells: Vec<Vec<&str>> = fields[1..]
                .iter()
                .map(|f| f.split_whitespace().collect())
                .collect();
            let widths = widths.get_or_insert_with(|| {
                let w: Vec<usize> = cells.iter().map(|c| c.len().max(1)).collect();
                columns = vec![vec![]; w.iter().sum()];
                w
            });
            let mut column = columns.iter_mut();
            for ((name, cell), &width) in names.iter().zip(&cells).zip(widths.iter()) {
                if cell.len() != width {
                    return Err(format!(
                        "line {} of the input file: {name} has {} values, {width} in the first row",
                        index + 1,
                        cell.len()
                    ));
                }
                for field in cell {
                    let next = column
                        .next()
                        .ok_or("the columns were counted from the first row")?;
                    next.push(number(field, name)?);
                }
            }
        }
        let Some(widths) = widths else {
            return Err("the input file has a header but no rows".into());
        };
        let names = names
            .into_iter()
            .zip(widths)
            .flat_map(|(name, w)| std::iter::repeat_n(name, w))
            .collect();
        Ok(Inputs {
            names,
            times,
            columns,
        })
    }

    /// The row whose value holds at `t`: the last at or before it (after an event at `t`), or
    /// the last before it (before one); the first row before the table starts.
    fn held_row(&self, t: f64, after_event: bool) -> usize {
        let n = if after_event {
            self.times.partition_point(|&x| x <= t)
        } else {
            self.times.partition_point(|&x| x < t)
        };
        n.saturating_sub(1)
    }

    /// Column `c` at `t`, linear between rows; at a repeated time the value before or after it.
    fn linear(&self, c: usize, t: f64, after_event: bool) -> f64 {
        let times = &self.times;
        let value = |i: usize| self.columns[c][i].as_f64();
        let j = if after_event {
            times.partition_point(|&x| x <= t)
        } else {
            times.partition_point(|&x| x < t)
        };
        if j == 0 {
            return value(0);
        }
        if j == times.len() {
            return value(j - 1);
        }
        let (t0, t1) = (times[j - 1], times[j]);
        let s = (t - t0) / (t1 - t0);
        value(j - 1) + s * (value(j) - value(j - 1))
    }

    /// The first time after `t` at which a held input changes or a time repeats: a time event of
    /// Model Exchange.
    fn next_event(&self, t: f64, held: &[usize]) -> Option<f64> {
        let start = self.times.partition_point(|&x| x <= t);
        (start.max(1)..self.times.len())
            .find(|&i| {
                self.times[i] == self.times[i - 1]
                    || held
                        .iter()
                        .any(|&c| self.columns[c][i] != self.columns[c][i - 1])
            })
            .map(|i| self.times[i])
            .filter(|&e| e > t)
    }
}

/// Inputs of one type and kind (continuous or held), set in one call.
struct Group {
    kind: Kind,
    continuous: bool,
    refs: Vec<u32>,
    /// The table's column of each value (an array's reference has one per element).
    columns: Vec<usize>,
    buffer: Buffer,
}

/// An input table bound to an FMU's variables, its values checked against their types.
pub(crate) struct Bound {
    table: Inputs,
    groups: Vec<Group>,
    /// The table's columns of held inputs.
    held: Vec<usize>,
}

impl Bound {
    /// Each column bound to an input variable of `variables`, every value of the table checked
    /// to be one of its type.
    pub(crate) fn new(table: Inputs, variables: &[Var], fmi3: bool) -> Result<Bound, Error> {
        let mut groups: Vec<Group> = vec![];
        let mut held = vec![];
        let mut c = 0;
        while c < table.names.len() {
            let name = &table.names[c];
            // An array's elements: the consecutive columns of its name.
            let width = table.names[c..].iter().take_while(|n| *n == name).count();
            let run = c..c + width;
            c += width;
            let v = super::find(variables, name)?;
            let refuse = |rule: String| Error::Simulation(format!("input {name}: {rule}"));
            if v.causality != model_description::Causality::Input {
                return Err(refuse(format!(
                    "the variable's causality is {}, not input",
                    v.causality_name()
                )));
            }
            if v.elements != Some(width) {
                return Err(refuse(match v.elements {
                    Some(n) => {
                        format!("the table gives {width} values a row, the variable has {n}")
                    }
                    None => "an array of no known size".into(),
                }));
            }
            if matches!(v.kind, Kind::String | Kind::Binary | Kind::Clock) {
                return Err(refuse(format!(
                    "a {} input is not given in a table of numbers",
                    v.type_name
                )));
            }
            let mut probe = v.kind.buffer(1, fmi3);
            for column in run.clone() {
                for (row, &x) in table.columns[column].iter().enumerate() {
                    probe.set_number(0, x).map_err(|rule| {
                        let x = match x {
                            Cell::Whole(n) => n.to_string(),
                            Cell::Float(x) => x.to_string(),
                        };
                        refuse(format!(
                            "{x} (row {} of the table) is no {}: {rule}",
                            row + 1,
                            v.type_name
                        ))
                    })?;
                }
            }
            let continuous = v.kind.is_float() && v.continuous;
            if !continuous {
                held.extend(run.clone());
            }
            match groups
                .iter_mut()
                .find(|g| g.kind == v.kind && g.continuous == continuous)
            {
                Some(g) => {
                    g.refs.push(v.vr);
                    g.columns.extend(run);
                }
                None => groups.push(Group {
                    kind: v.kind,
                    continuous,
                    refs: vec![v.vr],
                    columns: run.collect(),
                    buffer: probe,
                }),
            }
        }
        for g in &mut groups {
            g.buffer = g.kind.buffer(g.columns.len(), fmi3);
        }
        Ok(Bound {
            table,
            groups,
            held,
        })
    }

    /// Sets the inputs at `t`: the continuous ones, the held ones or both; at a discontinuity the
    /// values after it where `after_event`.
    pub(crate) fn apply(
        &mut self,
        d: &dyn Driver,
        t: f64,
        continuous: bool,
        held: bool,
        after_event: bool,
    ) -> Result<(), Error> {
        let table = &self.table;
        for g in &mut self.groups {
            if (g.continuous && !continuous) || (!g.continuous && !held) {
                continue;
            }
            for (k, &c) in g.columns.iter().enumerate() {
                let x = if g.continuous {
                    Cell::Float(table.linear(c, t, after_event))
                } else {
                    table.columns[c][table.held_row(t, after_event)]
                };
                // Checked for every row in `new`; an interpolated float is always one.
                g.buffer
                    .set_number(k, x)
                    .map_err(|rule| Error::Simulation(format!("input at t = {t}: {rule}")))?;
            }
            d.set(g.kind, &g.refs, &g.buffer)?;
        }
        Ok(())
    }

    /// The next time after `t` at which the inputs jump.
    pub(crate) fn next_event(&self, t: f64) -> Option<f64> {
        self.table.next_event(t, &self.held)
    }

    /// Whether any input varies continuously (to be set at each evaluation of Model Exchange).
    pub(crate) fn has_continuous(&self) -> bool {
        self.groups.iter().any(|g| g.continuous)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Inputs {
        Inputs::from_csv("time,\"u\",n\n0,0,0\n1,1,0\n1,3,1\n2,5,1\n").unwrap()
    }

    #[test]
    fn a_table_is_read_as_fmpy_writes_one() {
        let t = table();
        assert_eq!(t.names, ["u", "n"]);
        assert_eq!(t.times, [0.0, 1.0, 1.0, 2.0]);
        assert_eq!(t.columns[1], [0, 0, 1, 1].map(Cell::Whole));
        let e = Inputs::from_csv("t,u\n0,1\n").unwrap_err();
        assert!(e.contains("is not `time,`"), "{e}");
        let e = Inputs::from_csv("time,u\n0,1\n1,x\n").unwrap_err();
        assert!(
            e.contains("line 3 of the input file: \"x\" (u) is not a number"),
            "{e}"
        );
        let e = Inputs::from_csv("time,u\n1,1\n0,1\n").unwrap_err();
        assert!(e.contains("the times must ascend"), "{e}");
        let e = Inputs::from_csv("time,u\n0,1,2\n").unwrap_err();
        assert!(
            e.contains("line 2 of the input file has 3 fields, the header 2"),
            "{e}"
        );
    }

    #[test]
    fn linear_between_rows_and_either_side_of_a_step() {
        let t = table();
        assert_eq!(t.linear(0, 0.5, false), 0.5);
        assert_eq!(t.linear(0, 1.0, false), 1.0);
        assert_eq!(t.linear(0, 1.0, true), 3.0);
        assert_eq!(t.linear(0, 1.5, false), 4.0);
        assert_eq!(t.linear(0, -1.0, false), 0.0);
        assert_eq!(t.linear(0, 9.0, false), 5.0);
        assert_eq!(t.columns[1][t.held_row(1.0, false)], Cell::Whole(0));
        assert_eq!(t.columns[1][t.held_row(1.0, true)], Cell::Whole(1));
        assert_eq!(t.columns[1][t.held_row(0.5, true)], Cell::Whole(0));
        let big = Inputs::from_csv("time,n\n0,18446744073709551615\n").unwrap();
        assert_eq!(big.columns[0][0], Cell::Whole(u64::MAX.into()));
        assert_eq!(t.next_event(0.0, &[1]), Some(1.0));
        assert_eq!(t.next_event(1.0, &[1]), None);
        assert_eq!(t.next_event(0.0, &[]), Some(1.0));
    }
}
