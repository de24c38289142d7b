//! The control side of a page: the trajectory (α(t) against its reference
//! and the command, u and u_ad, f against f̂) and the adaptive law's health
//! (‖Ŵ‖, ‖V̂‖, ‖μ_i‖, the attention z(t), eᵀPe), with the change times marked.

use super::data::{Csv, RunDir};
use super::page::{figure, note, quantile_table};
use super::svg::{Axis, Chart, PALETTE, Scale, Series, envelope, number};

const BUCKETS: usize = 900;

/// One plotted column: legend name, column name, scale factor.
type Col<'a> = (&'a str, &'a str, f64);

fn plot(csv: &Csv, run: &RunDir, title: &str, cols: &[Col<'_>], y: (Scale, &str)) -> String {
    let Some(t) = csv.col("t") else {
        return String::new();
    };
    let mut series = Vec::new();
    let mut values: Vec<(String, Vec<f64>)> = Vec::new();
    for (i, (name, col, k)) in cols.iter().enumerate() {
        let Some(v) = csv.col(col) else { continue };
        let pts: Vec<(f64, f64)> = t.iter().zip(v).map(|(t, v)| (*t, v * k)).collect();
        values.push((name.to_string(), pts.iter().map(|p| p.1).collect()));
        series.push(Series::new(
            name,
            PALETTE[i % PALETTE.len()],
            envelope(&pts, BUCKETS),
        ));
    }
    if series.is_empty() {
        return String::new();
    }
    let x = Axis::fit(t.iter().copied(), Scale::Linear, "t (s)");
    let ya = Axis::fit(
        series.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
        y.0,
        y.1,
    );
    let mut c = Chart::new(title, x, ya);
    c.series = series;
    c.vlines = run
        .change_times
        .iter()
        .map(|t| (*t, format!("change {}", number(*t))))
        .collect();
    let rows: Vec<(&str, &[f64])> = values.iter().map(|(n, v)| (n.as_str(), &v[..])).collect();
    figure(&c.render(), &quantile_table(&rows, number))
}

/// α(t), s, x_ref, u, u_ad and f against f̂.
pub fn trajectory_section(run: &RunDir) -> String {
    let Some(csv) = run.trajectory.as_ref().filter(|c| !c.is_empty()) else {
        return note("No trajectory.csv in this directory.");
    };
    let oi = run.config.as_ref().map_or(1, |c| c.plant.output_index);
    let (x, xr) = (format!("x_{oi}"), format!("xref_{oi}"));
    let deg = 180.0 / std::f64::consts::PI;
    let mut o = String::from(r#"<div class="figs">"#);
    o += &plot(
        csv,
        run,
        "output α(t) against the reference and the command",
        &[("α", &x, deg), ("α_ref", &xr, deg), ("s", "s", deg)],
        (Scale::Linear, "deg"),
    );
    o += &plot(
        csv,
        run,
        "control u and its adaptive part u_ad",
        &[("u", "u_0", 1.0), ("u_ad", "u_ad_0", 1.0)],
        (Scale::Linear, "u"),
    );
    o += &plot(
        csv,
        run,
        "uncertainty f against the NN's estimate f̂",
        &[("f", "f", 1.0), ("f̂", "f_hat_0", 1.0)],
        (Scale::Linear, "f"),
    );
    o += "</div>";
    o
}

/// ‖Ŵ‖, ‖V̂‖, ‖μ_i‖, z_i and eᵀPe from `signals.csv`.
pub fn adaptive_section(run: &RunDir) -> String {
    let Some(csv) = run.signals.as_ref().filter(|c| !c.is_empty()) else {
        return note(
            "No signals.csv in this directory: the adaptive law's signals are recorded by `mannhil run` (run.record_signals = true); `simulate` does not record them.",
        );
    };
    let mut o = String::from(r#"<div class="figs">"#);
    o += &plot(
        csv,
        run,
        "weight norms (Frobenius)",
        &[("‖Ŵ‖", "W_norm", 1.0), ("‖V̂‖", "V_norm", 1.0)],
        (Scale::Linear, "norm"),
    );
    o += &plot(
        csv,
        run,
        "Lyapunov term e(t)ᵀ P e(t)",
        &[("eᵀPe", "ePe", 1.0)],
        (Scale::Log, "eᵀPe (log)"),
    );
    let mus = csv.cols_with("mu_norm_");
    if !mus.is_empty() {
        let names: Vec<(String, String)> = mus
            .iter()
            .map(|(c, _)| (format!("‖μ_{}‖", &c[8..]), c.to_string()))
            .collect();
        let cols: Vec<Col<'_>> = names
            .iter()
            .map(|(n, c)| (n.as_str(), c.as_str(), 1.0))
            .collect();
        o += &plot(
            csv,
            run,
            "memory norms ‖μ_i‖ per location",
            &cols,
            (Scale::Linear, "norm"),
        );
        let zs: Vec<(String, String)> = csv
            .cols_with("z_")
            .iter()
            .map(|(c, _)| (format!("z_{}", &c[2..]), c.to_string()))
            .collect();
        let cols: Vec<Col<'_>> = zs
            .iter()
            .map(|(n, c)| (n.as_str(), c.as_str(), 1.0))
            .collect();
        o += &plot(
            csv,
            run,
            "attention weights z_i(t)",
            &cols,
            (Scale::Linear, "z"),
        );
    } else {
        o += &note("The plain NN has no memory: no ‖μ_i‖ and no attention.");
    }
    o += "</div>";
    o
}
