//! `mannhil fmu inspect`: the FMU's interfaces and step-size limits, and a
//! table of every variable (aliases and arrays included) whose columns fit
//! their longest entry.

use std::fmt::Write as _;

use super::describe::{Dim, Fmu, FmuDescription, Interface, VarInfo};

/// The table's columns; `vr` is right-aligned.
const HEADER: [&str; 10] = [
    "name",
    "vr",
    "causality",
    "variability",
    "initial",
    "type",
    "unit (display)",
    "dimensions",
    "alias of",
    "start",
];

/// Prints `mannhil fmu inspect`'s description of an FMU.
pub fn inspect(fmu: &Fmu) -> String {
    let d = &fmu.description;
    let mut s = String::new();
    let yes = |b: bool| if b { "yes" } else { "no" };
    let _ = writeln!(s, "{}  ({})", fmu.path.display(), d.model_name);
    let _ = writeln!(s, "  FMI version         {}", d.fmi_version);
    let _ = writeln!(
        s,
        "  kinds               co-simulation: {}, model exchange: {}, scheduled execution: {}",
        offered(d.cs_identifier.as_deref()),
        offered(d.me_identifier.as_deref()),
        yes(d.scheduled_execution)
    );
    let _ = writeln!(s, "  runs as             {}", runs_as(fmu.interface()));
    let _ = writeln!(
        s,
        "  continuous states   {}   event indicators: {}",
        d.continuous_states, d.event_indicators
    );
    let opt = |v: Option<f64>| v.map_or("not given".to_string(), |v| format!("{v} s"));
    let _ = writeln!(s, "  default step size   {}", opt(d.default_step));
    let _ = writeln!(s, "  fixed internal step {}", opt(d.fixed_internal_step));
    let _ = writeln!(
        s,
        "  variable step size  {}",
        d.variable_step.map_or("not given", yes)
    );
    let _ = writeln!(
        s,
        "  get/set FMU state   {}   directional derivatives: {}",
        yes(d.can_get_set_state),
        yes(d.directional_derivatives)
    );
    let _ = writeln!(s, "  {} variables:", d.variables.len());
    s + &table(d)
}

/// `yes (identifier)` or `no`.
fn offered(identifier: Option<&str>) -> String {
    identifier.map_or("no".to_string(), |id| format!("yes ({id})"))
}

/// Which interface mannhil uses, and what that means.
fn runs_as(interface: Option<Interface>) -> &'static str {
    match interface {
        Some(Interface::CoSimulation) => "Co-Simulation (one doStep per control period)",
        Some(Interface::ModelExchange) => {
            "Model Exchange (mannhil integrates it: RK4, plant.substeps sub-steps per period)"
        }
        None => "nothing: mannhil needs Co-Simulation or Model Exchange",
    }
}

/// One row of the variables table.
fn row(d: &FmuDescription, v: &VarInfo) -> [String; 10] {
    let unit = match (&v.unit, &v.display_unit) {
        (Some(u), Some(du)) if du != u => format!("{u} ({du})"),
        (Some(u), _) => u.clone(),
        (None, Some(du)) => format!("({du})"),
        (None, None) => "-".into(),
    };
    let or_dash = |o: Option<&str>| o.unwrap_or("-").to_string();
    [
        v.name.clone(),
        v.vr.to_string(),
        v.causality.clone(),
        v.variability.clone(),
        or_dash(v.initial.as_deref()),
        v.ty.name(d.version).to_string(),
        unit,
        dims_text(d, &v.dims),
        or_dash(v.alias_of.as_deref()),
        or_dash(v.start.as_deref()),
    ]
}

/// `[3]`, `[n_table]` (a structural parameter, by name) or `-` for a scalar.
pub(super) fn dims_text(d: &FmuDescription, dims: &[Dim]) -> String {
    if dims.is_empty() {
        return "-".into();
    }
    let each: Vec<String> = (dims.iter())
        .map(|dim| match *dim {
            Dim::Fixed(n) => n.to_string(),
            Dim::Structural(vr) => (d.variables.iter().find(|v| v.vr == vr))
                .map_or(format!("vr {vr}"), |v| v.name.clone()),
        })
        .collect();
    format!("[{}]", each.join(", "))
}

/// The variables as a table, each column as wide as its longest entry.
fn table(d: &FmuDescription) -> String {
    let rows: Vec<[String; 10]> = d.variables.iter().map(|v| row(d, v)).collect();
    let mut widths = HEADER.map(str::len);
    for r in &rows {
        for (w, cell) in widths.iter_mut().zip(r) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut s = String::new();
    let header = HEADER.map(str::to_string);
    for r in std::iter::once(&header).chain(&rows) {
        let mut line = String::from("   ");
        for (i, (cell, w)) in r.iter().zip(widths).enumerate() {
            let pad = " ".repeat(w - cell.chars().count());
            match i {
                1 => line += &format!(" {pad}{cell} "),
                9 => line += &format!(" {cell}"),
                _ => line += &format!(" {cell}{pad}"),
            }
        }
        let _ = writeln!(s, "{}", line.trim_end());
    }
    s
}
