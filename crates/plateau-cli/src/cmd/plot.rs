//! `plateau plot CSV -o PNG`: stacked history panels, or a log–log convergence plot, from a CSV
//! table whose first column is x.

use std::path::Path;
use std::process::ExitCode;

use anyhow::{bail, Context};
use plateau::io;
use plateau_cli::canvas::parse_size;
use plateau_cli::plot::{self, Panel, Series};

use crate::args::PlotArgs;

/// A parsed CSV table: column names and columns of numbers (NaN for empty or missing cells).
#[derive(Debug)]
struct Table {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

pub fn run(a: &PlotArgs) -> anyhow::Result<ExitCode> {
    let (w, h) = parse_size(&a.size, plot::MAX_SIDE).map_err(anyhow::Error::msg)?;
    if w < plot::MIN_SIDE || h < plot::MIN_SIDE {
        bail!(
            "--size {} is too small for a plot: each side needs at least {} pixels",
            a.size,
            plot::MIN_SIDE
        );
    }
    let text = std::fs::read_to_string(&a.csv)
        .with_context(|| format!("cannot read {}", a.csv.display()))?;
    let table = parse_csv(&text).with_context(|| format!("cannot parse {}", a.csv.display()))?;
    if table.names.len() < 2 {
        bail!(
            "{} has {} column(s); plot needs x and at least one more",
            a.csv.display(),
            table.names.len()
        );
    }
    let cols: Vec<usize> = if a.columns.is_empty() {
        (1..table.names.len()).collect()
    } else {
        a.columns
            .iter()
            .map(|c| column(&table, c))
            .collect::<anyhow::Result<_>>()?
    };
    let log: Vec<usize> = a
        .log_y
        .iter()
        .map(|c| column(&table, c))
        .collect::<anyhow::Result<_>>()?;
    let x = &table.columns[0];
    let series = |c: usize| Series {
        label: table.names[c].clone(),
        x: x.clone(),
        y: table.columns[c].clone(),
    };
    let title = a.title.clone().unwrap_or_else(|| file_name(&a.csv));
    let png = if a.loglog {
        let s: Vec<Series> = cols.iter().map(|&c| series(c)).collect();
        plot::loglog_png(&s, &table.names[0], "", &title, (w, h))?
    } else {
        let panels: Vec<Panel> = cols
            .iter()
            .map(|&c| Panel {
                title: table.names[c].clone(),
                log_y: log.contains(&c),
                series: vec![series(c)],
            })
            .collect();
        plot::history_png(&panels, &table.names[0], &title, (w, h))?
    };
    super::prepare_output(&a.output)?;
    io::write_atomic(&a.output, &png).context("cannot write the plot")?;
    eprintln!(
        "{} rows, {} series -> {}",
        x.len(),
        cols.len(),
        a.output.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// A column by name or 1-based number.
fn column(t: &Table, name: &str) -> anyhow::Result<usize> {
    let name = name.trim();
    if let Some(i) = t.names.iter().position(|n| n == name) {
        return Ok(i);
    }
    if let Ok(k) = name.parse::<usize>() {
        if (1..=t.names.len()).contains(&k) {
            return Ok(k - 1);
        }
    }
    bail!(
        "no column {name:?}; the columns are {} (or their numbers 1..={})",
        t.names.join(", "),
        t.names.len()
    )
}

/// Parses comma-separated numbers; the first row is a header unless it is all numbers. Blank
/// lines and lines starting with `#` are skipped; empty cells, `nan` and missing trailing cells
/// are NaN.
fn parse_csv(text: &str) -> anyhow::Result<Table> {
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((first_line, first)) = rows.next() else {
        bail!("the file has no rows");
    };
    let cells = |l: &str| -> Vec<String> {
        l.split(',')
            .map(|c| c.trim().trim_matches('"').to_string())
            .collect()
    };
    let head = cells(first);
    let numeric = head.iter().all(|c| parse_cell(c).is_some());
    let names: Vec<String> = if numeric {
        (1..=head.len()).map(|k| format!("column {k}")).collect()
    } else {
        head.clone()
    };
    let mut columns = vec![Vec::new(); names.len()];
    let mut push = |line: usize, row: Vec<String>| -> anyhow::Result<()> {
        if row.len() > names.len() {
            bail!(
                "line {line} has {} cells, the header has {}",
                row.len(),
                names.len()
            );
        }
        for (k, col) in columns.iter_mut().enumerate() {
            let cell = row.get(k).map(String::as_str).unwrap_or("");
            let v = parse_cell(cell).with_context(|| {
                format!("line {line}, column {}: {cell:?} is not a number", k + 1)
            })?;
            col.push(v);
        }
        Ok(())
    };
    if numeric {
        push(first_line, head)?;
    }
    for (line, l) in rows {
        push(line, cells(l))?;
    }
    Ok(Table { names, columns })
}

fn parse_cell(c: &str) -> Option<f64> {
    if c.is_empty() || c.eq_ignore_ascii_case("nan") {
        return Some(f64::NAN);
    }
    c.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_with_header_blanks_and_nan() {
        let t = parse_csv("# comment\niter,area,grad\n0,1.5,\n1,1.2,nan\n\n2,1.1,0.01\n").unwrap();
        assert_eq!(t.names, ["iter", "area", "grad"]);
        assert_eq!(t.columns[1], [1.5, 1.2, 1.1]);
        assert!(t.columns[2][0].is_nan() && t.columns[2][1].is_nan());
        assert_eq!(column(&t, "grad").unwrap(), 2);
        assert_eq!(column(&t, "2").unwrap(), 1);
        assert!(column(&t, "zzz").is_err());
    }

    #[test]
    fn csv_without_header_and_bad_cells() {
        let t = parse_csv("1,2\n3,4\n").unwrap();
        assert_eq!(t.names, ["column 1", "column 2"]);
        assert_eq!(t.columns[0], [1.0, 3.0]);
        let e = parse_csv("a,b\n1,x\n").unwrap_err();
        assert!(format!("{e:#}").contains("line 2"), "{e:#}");
        assert!(parse_csv("").is_err());
    }
}
