//! A small inline-SVG line chart: linear or log axes, polylines, a rug of
//! event marks along the top, shaded bands and labelled vertical lines.
//! Every chart carries `data-points` (the points it drew) so a test can tell
//! an empty plot from a full one.

use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering};

pub use super::axis::{Axis, Scale, number};
use super::page::escape;
pub use super::thin::envelope;

/// Distinct, print-safe line colours, cycled.
pub const PALETTE: [&str; 8] = [
    "#1f5fbf", "#d0462c", "#e8a21a", "#2e9a52", "#8444b0", "#5a5a5a", "#17a2b8", "#b5477d",
];

/// A line.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// CSS colour.
    pub colour: String,
    /// The points, in drawing order.
    pub points: Vec<(f64, f64)>,
    /// Dashed (e.g. a floor or a reference).
    pub dashed: bool,
}

impl Series {
    /// A solid line.
    pub fn new(name: &str, colour: &str, points: Vec<(f64, f64)>) -> Series {
        Series {
            name: name.to_string(),
            colour: colour.to_string(),
            points,
            dashed: false,
        }
    }

    /// The same line, dashed.
    pub fn dashed(mut self) -> Series {
        self.dashed = true;
        self
    }
}

/// A mark in the rug along the top of the plot (e.g. one deadline miss).
#[derive(Debug, Clone)]
pub struct Mark {
    /// Where, on the x axis.
    pub x: f64,
    /// CSS class (e.g. `miss cause-state_late`).
    pub class: String,
    /// CSS colour (empty: the class's style sheet colour).
    pub colour: String,
    /// Hover text (left out when empty).
    pub title: String,
}

/// A chart of lines, marks, shaded bands and vertical lines.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Title drawn above the plot.
    pub title: String,
    /// Width and height, px.
    pub size: (u32, u32),
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// The lines.
    pub series: Vec<Series>,
    /// The rug marks.
    pub marks: Vec<Mark>,
    /// Shaded x intervals (e.g. host stalls).
    pub bands: Vec<(f64, f64)>,
    /// Labelled vertical lines (e.g. the paper's change times).
    pub vlines: Vec<(f64, String)>,
}

static NEXT_ID: AtomicUsize = AtomicUsize::new(0);
const MARGIN: (f64, f64, f64, f64) = (70.0, 14.0, 40.0, 40.0); // left, right, top, bottom

impl Chart {
    /// An empty chart.
    pub fn new(title: &str, x: Axis, y: Axis) -> Chart {
        Chart {
            title: title.to_string(),
            size: (620, 250),
            x,
            y,
            series: Vec::new(),
            marks: Vec::new(),
            bands: Vec::new(),
            vlines: Vec::new(),
        }
    }

    fn px(&self, x: f64, y: f64) -> (f64, f64) {
        let (l, r, t, b) = MARGIN;
        let (w, h) = (self.size.0 as f64 - l - r, self.size.1 as f64 - t - b);
        (l + self.x.unit(x) * w, t + (1.0 - self.y.unit(y)) * h)
    }

    fn drawable(&self, (x, y): (f64, f64)) -> bool {
        x.is_finite()
            && y.is_finite()
            && (self.x.scale == Scale::Linear || x > 0.0)
            && (self.y.scale == Scale::Linear || y > 0.0)
    }

    /// The chart as an `<svg>` element.
    pub fn render(&self) -> String {
        let id = NEXT_ID.fetch_add(1, Ordering::Relaxed);
        let (w, h) = self.size;
        let (l, r, t, b) = MARGIN;
        let (pw, ph) = (w as f64 - l - r, h as f64 - t - b);
        let drawn: usize = self
            .series
            .iter()
            .map(|s| s.points.iter().filter(|p| self.drawable(**p)).count())
            .sum();
        let mut o = String::new();
        let _ = write!(
            o,
            r#"<svg class="plot" viewBox="0 0 {w} {h}" width="{w}" height="{h}" data-points="{drawn}" data-marks="{}" role="img"><title>{}</title><defs><clipPath id="c{id}"><rect x="{l}" y="{t}" width="{pw}" height="{ph}"/></clipPath></defs><rect x="{l}" y="{t}" width="{pw}" height="{ph}" class="area"/>"#,
            self.marks.len(),
            escape(&self.title)
        );
        let _ = write!(
            o,
            r#"<text x="{l}" y="16" class="ct">{}</text>"#,
            escape(&self.title)
        );
        self.render_grid(&mut o);
        let _ = write!(o, r#"<g clip-path="url(#c{id})">"#);
        self.render_bands(&mut o);
        self.render_vlines(&mut o);
        for s in &self.series {
            self.render_series(&mut o, s);
        }
        for m in &self.marks {
            self.render_mark(&mut o, m);
        }
        o.push_str("</g>");
        self.render_legend(&mut o);
        o.push_str("</svg>");
        o
    }

    /// The shaded x intervals, each at least 1.5 px wide.
    fn render_bands(&self, o: &mut String) {
        let (_, _, t, b) = MARGIN;
        let ph = self.size.1 as f64 - t - b;
        for (x0, x1) in &self.bands {
            let (a, _) = self.px(*x0, self.y.lo);
            let (z, _) = self.px(*x1, self.y.lo);
            let _ = write!(
                o,
                r#"<rect class="stall" x="{a:.1}" y="{t}" width="{:.1}" height="{ph}"/>"#,
                (z - a).max(1.5)
            );
        }
    }

    /// The labelled vertical lines, each label at the line's foot.
    fn render_vlines(&self, o: &mut String) {
        let (_, _, t, b) = MARGIN;
        let ph = self.size.1 as f64 - t - b;
        for (x, label) in &self.vlines {
            let (px, _) = self.px(*x, self.y.lo);
            let _ = write!(
                o,
                r#"<line class="vline" x1="{px:.1}" x2="{px:.1}" y1="{t}" y2="{}"/><text class="vl" x="{:.1}" y="{}">{}</text>"#,
                t + ph,
                px + 3.0,
                t + ph - 4.0,
                escape(label)
            );
        }
    }

    /// One rug mark along the top of the plot, with its colour and hover text
    /// when set.
    fn render_mark(&self, o: &mut String, m: &Mark) {
        let t = MARGIN.2;
        let (px, _) = self.px(m.x, self.y.lo);
        let _ = write!(
            o,
            r#"<rect class="{}" x="{:.1}" y="{t}" width="2" height="9""#,
            m.class,
            px - 1.0
        );
        if !m.colour.is_empty() {
            let _ = write!(o, r#" fill="{}""#, m.colour);
        }
        if m.title.is_empty() {
            o.push_str("/>");
        } else {
            o.push('>');
            let _ = write!(o, "<title>{}</title></rect>", escape(&m.title));
        }
    }

    fn render_series(&self, o: &mut String, s: &Series) {
        let mut pts = String::new();
        for p in s.points.iter().filter(|p| self.drawable(**p)) {
            let (x, y) = self.px(p.0, p.1);
            let _ = write!(pts, "{x:.1},{y:.1} ");
        }
        let dash = if s.dashed {
            r#" stroke-dasharray="5 3""#
        } else {
            ""
        };
        let _ = write!(
            o,
            r#"<polyline class="line" fill="none" stroke="{}" stroke-width="1.3"{dash} points="{}"><title>{}</title></polyline>"#,
            s.colour,
            pts.trim_end(),
            escape(&s.name)
        );
    }

    fn render_grid(&self, o: &mut String) {
        let (l, _, t, b) = MARGIN;
        let (w, h) = (self.size.0 as f64, self.size.1 as f64);
        let xt = if self.x.ticks.is_empty() {
            self.x.auto_ticks()
        } else {
            self.x.ticks.clone()
        };
        let yt = if self.y.ticks.is_empty() {
            self.y.auto_ticks()
        } else {
            self.y.ticks.clone()
        };
        for (v, text) in xt {
            let (x, _) = self.px(v, self.y.lo);
            let _ = write!(
                o,
                r#"<line class="grid" x1="{x:.1}" x2="{x:.1}" y1="{t}" y2="{:.1}"/><text class="tk" x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                h - b,
                h - b + 14.0,
                escape(&text)
            );
        }
        for (v, text) in yt {
            let (_, y) = self.px(self.x.lo, v);
            let _ = write!(
                o,
                r#"<line class="grid" x1="{l}" x2="{:.1}" y1="{y:.1}" y2="{y:.1}"/><text class="tk" x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
                w - MARGIN.1,
                l - 5.0,
                y + 4.0,
                escape(&text)
            );
        }
        let _ = write!(
            o,
            r#"<text class="al" x="{:.1}" y="{:.1}" text-anchor="middle">{}</text><text class="al" transform="translate(14 {:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
            l + (w - l - MARGIN.1) / 2.0,
            h - 6.0,
            escape(&self.x.label),
            t + (h - t - b) / 2.0,
            escape(&self.y.label)
        );
    }

    fn render_legend(&self, o: &mut String) {
        let mut x = MARGIN.0;
        for s in &self.series {
            let dash = if s.dashed {
                r#" stroke-dasharray="4 2""#
            } else {
                ""
            };
            let _ = write!(
                o,
                r#"<line x1="{x:.1}" x2="{:.1}" y1="28" y2="28" stroke="{}" stroke-width="2.5"{dash}/><text class="lg" x="{:.1}" y="32">{}</text>"#,
                x + 14.0,
                s.colour,
                x + 17.0,
                escape(&s.name)
            );
            x += 26.0 + 6.0 * s.name.chars().count() as f64;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_chart_counts_its_points_and_marks_and_drops_non_positive_values_on_a_log_axis() {
        let mut c = Chart::new(
            "t<1>",
            Axis::new(0.0, 10.0, Scale::Linear, "s"),
            Axis::new(1.0, 1000.0, Scale::Log, "ns"),
        );
        c.series.push(Series::new(
            "a",
            PALETTE[0],
            vec![(1.0, 10.0), (2.0, 0.0), (3.0, 100.0)],
        ));
        c.marks.push(Mark {
            x: 2.0,
            class: "miss".into(),
            colour: "red".into(),
            title: "tick 2".into(),
        });
        let svg = c.render();
        assert!(svg.contains(r#"data-points="2""#), "{svg}");
        assert!(svg.contains(r#"data-marks="1""#));
        assert!(svg.contains("t&lt;1&gt;"), "titles are escaped");
        assert_eq!(svg.matches(r#"class="miss""#).count(), 1);
    }
}
