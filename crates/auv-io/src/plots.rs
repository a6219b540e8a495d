//! Figures (PNG and SVG, drawn by `plotters` with a shipped DejaVu Sans font, no system
//! libraries) and the self-contained HTML report.

use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

/// A figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("plot {name}: {reason}")]
pub struct PlotError {
    /// Which figure.
    pub name: String,
    /// Why.
    pub reason: String,
}

/// One line of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Points `(x, y)`, drawn joined in order.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A series named `label`.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
        }
    }
}

/// A line chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    /// File stem and identifier (`energy_distance`).
    pub name: String,
    /// Title above the chart.
    pub title: String,
    /// X axis label with unit.
    pub x_label: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Same scale on both axes (plan views).
    pub equal_axes: bool,
}

const FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

fn bounds(c: &Chart) -> ((f64, f64), (f64, f64)) {
    let pts = c
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in pts {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        let span = (b - a).abs();
        // A flat line (a constant speed, a probability of 1 everywhere) gets a readable axis
        // around its value rather than one of rounding-sized steps.
        let span = if span < 1e-6 * a.abs().max(1.0) {
            0.25 * a.abs().max(1.0)
        } else {
            span
        };
        (a - 0.04 * span, b + 0.04 * span)
    };
    let (mut x, mut y) = (pad(x0, x1), pad(y0, y1));
    if c.equal_axes {
        let (wx, wy) = (x.1 - x.0, y.1 - y.0);
        let w = wx.max(wy * 1.5);
        let h = w / 1.5;
        let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
        x = (cx - 0.5 * w, cx + 0.5 * w);
        y = (cy - 0.5 * h, cy + 0.5 * h);
    }
    (x, y)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    c: &Chart,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let ((x0, x1), (y0, y1)) = bounds(c);
    let mut chart = axes(
        &root,
        &c.title,
        20,
        (&c.x_label, &c.y_label),
        (x0..x1, y0..y1),
        true,
    )?;
    lines(&mut chart, &c.series, 2)?;
    if c.series.len() > 1 || c.series.first().is_some_and(|s| !s.label.is_empty()) {
        legend(&mut chart)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

type Axes<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The axes every figure has: a caption, labelled axes over `x` and `y`, light lines off (or
/// no mesh at all).
fn axes<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    caption_size: u32,
    (x_label, y_label): (&str, &str),
    (x, y): (std::ops::Range<f64>, std::ops::Range<f64>),
    mesh: bool,
) -> Result<Axes<'a, DB>, String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", caption_size))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x, y)
        .map_err(e)?;
    let mut m = chart.configure_mesh();
    if mesh {
        m.light_line_style(WHITE.mix(0.0));
    } else {
        m.disable_mesh();
    }
    m.x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(e)?;
    Ok(chart)
}

/// The lines of `series` in the palette's colors, each in the legend.
fn lines<'a, DB: DrawingBackend + 'a>(
    chart: &mut Axes<'a, DB>,
    series: &[Series],
    width: u32,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    for (i, s) in series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(width),
            ))
            .map_err(e)?
            .label(&s.label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(3))
            });
    }
    Ok(())
}

/// The legend, upper right.
fn legend<'a, DB: DrawingBackend + 'a>(chart: &mut Axes<'a, DB>) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(("sans-serif", 12))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|x| x.to_string())
}

/// Size of every figure (pixels).
pub const SIZE: (u32, u32) = (960, 600);

/// A figure this module draws: a line [`Chart`] or a [`Heatmap`].
pub trait Figure {
    /// File stem.
    fn name(&self) -> &str;
    /// Draws it on `root`.
    fn draw_on<DB: DrawingBackend>(
        &self,
        root: DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String>;
}

/// [`Figure`] for a type with a `name` field, drawn by a function of it.
macro_rules! figure {
    ($t:ty, $draw:ident) => {
        impl Figure for $t {
            fn name(&self) -> &str {
                &self.name
            }
            fn draw_on<DB: DrawingBackend>(
                &self,
                root: DrawingArea<DB, plotters::coord::Shift>,
            ) -> Result<(), String> {
                $draw(root, self)
            }
        }
    };
}

figure!(Chart, draw);
figure!(Heatmap, draw_heatmap);
figure!(Map, draw_map);

fn plot_error(f: &impl Figure, reason: String) -> PlotError {
    PlotError {
        name: f.name().to_string(),
        reason,
    }
}

/// The figure as an SVG document.
pub fn svg(f: &impl Figure) -> Result<String, PlotError> {
    register_font();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, SIZE).into_drawing_area();
        f.draw_on(root).map_err(|r| plot_error(f, r))?;
    }
    Ok(out)
}

/// Writes `DIR/NAME.png` and `DIR/NAME.svg`; returns the SVG text.
pub fn write(f: &impl Figure, dir: &Path) -> Result<String, PlotError> {
    register_font();
    let err = |reason: String| plot_error(f, reason);
    let png = dir.join(format!("{}.png", f.name()));
    // The bitmap encoder picks its format from the extension: the partial file keeps it.
    let tmp = dir.join(format!("{}.partial.png", f.name()));
    {
        let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
        f.draw_on(root).map_err(err)?;
    }
    std::fs::rename(&tmp, &png).map_err(|e| err(e.to_string()))?;
    let text = svg(f)?;
    crate::output::write_atomic(&dir.join(format!("{}.svg", f.name())), &text)
        .map_err(|e| err(e.to_string()))?;
    Ok(text)
}

/// Escapes text for HTML.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A self-contained HTML report: a title, a table of `(quantity, value)` rows, an optional
/// preformatted block, and the figures inline as SVG. Readable offline in any browser.
pub fn html_report(
    title: &str,
    rows: &[(String, String)],
    pre: Option<&str>,
    figures: &[(String, String)],
) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str(&format!("<title>{}</title>\n", escape(title)));
    h.push_str("<style>body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;margin:2em;max-width:1000px;color:#222}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:4px 10px;text-align:left}\
th{background:#eef}pre{background:#f6f6f6;padding:1em;overflow-x:auto;font-size:12px}\
figure{margin:1.5em 0}figcaption{font-style:italic;margin-top:.3em}svg{max-width:100%;height:auto}</style>\n</head>\n<body>\n");
    h.push_str(&format!(
        "<h1>{}</h1>\n<table>\n<tr><th>quantity</th><th>value</th></tr>\n",
        escape(title)
    ));
    for (k, v) in rows {
        h.push_str(&format!(
            "<tr><td>{}</td><td>{}</td></tr>\n",
            escape(k),
            escape(v)
        ));
    }
    h.push_str("</table>\n");
    if let Some(p) = pre {
        h.push_str(&format!("<pre>{}</pre>\n", escape(p)));
    }
    for (caption, svg) in figures {
        let body = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
        h.push_str(&format!(
            "<figure>\n{body}\n<figcaption>{}</figcaption>\n</figure>\n",
            escape(caption)
        ));
    }
    h.push_str("<p>Made by auv-energy.</p>\n</body>\n</html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_png_svg_and_html() {
        let dir = std::env::temp_dir().join(format!("auv-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let c = Chart {
            name: "test".into(),
            title: "Battery energy".into(),
            x_label: "distance (km)".into(),
            y_label: "energy (kJ)".into(),
            series: vec![
                Series::new("a", vec![(0.0, 10.0), (1.0, 5.0), (2.0, 0.0)]),
                Series::new("b", vec![(0.0, 10.0), (2.5, 0.0)]),
            ],
            equal_axes: false,
        };
        let svg = write(&c, &dir).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("Battery energy") && svg.contains("distance (km)")
        );
        let png = std::fs::read(dir.join("test.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let html = html_report(
            "R & D",
            &[("range".into(), "1 km".into())],
            Some("a<b"),
            &[("fig".into(), svg)],
        );
        assert!(html.contains("R &amp; D") && html.contains("a&lt;b") && html.contains("<svg"));
        assert!(!html.contains("<?xml"));
    }
}

/// A heat map: a value per cell of a grid of `x` by `y` (a probability over launch time and
/// hotel load), colored from dark blue (0) through teal to yellow (1) and written in each cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Heatmap {
    /// File stem.
    pub name: String,
    /// Title above the map.
    pub title: String,
    /// X axis label with unit.
    pub x_label: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// Cell centres along x, increasing.
    pub x: Vec<f64>,
    /// Cell centres along y, increasing.
    pub y: Vec<f64>,
    /// Values in `[0, 1]`, row by row (`values[j * x.len() + i]` at `(x[i], y[j])`); NaN blank.
    pub values: Vec<f64>,
}

/// The color of `v` in `[0, 1]`: linear between dark blue, teal and yellow.
fn heat_color(v: f64) -> RGBColor {
    let stops = [
        (0.0, (38.0, 30.0, 110.0)),
        (0.5, (33.0, 145.0, 140.0)),
        (1.0, (253.0, 231.0, 37.0)),
    ];
    let v = v.clamp(0.0, 1.0);
    let (a, b) = if v <= 0.5 {
        (stops[0], stops[1])
    } else {
        (stops[1], stops[2])
    };
    let t = (v - a.0) / (b.0 - a.0);
    let mix = |p: f64, q: f64| (p + (q - p) * t).round() as u8;
    RGBColor(
        mix(a.1 .0, b.1 .0),
        mix(a.1 .1, b.1 .1),
        mix(a.1 .2, b.1 .2),
    )
}

/// The cell edges around increasing centres `c` (midway between them; a lone centre gets a
/// cell of width 1).
fn edges(c: &[f64]) -> Vec<f64> {
    match c.len() {
        0 => vec![0.0, 1.0],
        1 => vec![c[0] - 0.5, c[0] + 0.5],
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(c[0] - 0.5 * (c[1] - c[0]));
            for w in c.windows(2) {
                e.push(0.5 * (w[0] + w[1]));
            }
            e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
            e
        }
    }
}

fn draw_heatmap<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    h: &Heatmap,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (ex, ey) = (edges(&h.x), edges(&h.y));
    let mut chart = axes(
        &root,
        &h.title,
        20,
        (&h.x_label, &h.y_label),
        (ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1]),
        false,
    )?;
    let nx = h.x.len();
    let label = nx * h.y.len() <= 600;
    for (j, _) in h.y.iter().enumerate() {
        for (i, _) in h.x.iter().enumerate() {
            let v = h.values.get(j * nx + i).copied().unwrap_or(f64::NAN);
            if v.is_nan() {
                continue;
            }
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(ex[i], ey[j]), (ex[i + 1], ey[j + 1])],
                    heat_color(v).filled(),
                )))
                .map_err(e)?;
            if label {
                let color = if v > 0.6 { BLACK } else { WHITE };
                let text = format!("{v:.2}");
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (0.5 * (ex[i] + ex[i + 1]), 0.5 * (ey[j] + ey[j + 1])),
                        ("sans-serif", 11).into_font().color(&color).pos(
                            plotters::style::text_anchor::Pos::new(
                                plotters::style::text_anchor::HPos::Center,
                                plotters::style::text_anchor::VPos::Center,
                            ),
                        ),
                    )))
                    .map_err(e)?;
            }
        }
    }
    root.present().map_err(e)?;
    Ok(())
}

/// A map in the plane at equal scale: shaded cells (land, places without data), arrows (the
/// current), lines (routes) and labelled markers.
#[derive(Clone, Debug, PartialEq)]
pub struct Map {
    /// File stem.
    pub name: String,
    /// Title above the map.
    pub title: String,
    /// X axis label with unit.
    pub x_label: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// The extent drawn: `((x0, x1), (y0, y1))`.
    pub extent: ((f64, f64), (f64, f64)),
    /// Shaded cells `[x0, y0, x1, y1]` (land, no data).
    pub shaded: Vec<[f64; 4]>,
    /// Areas drawn hatched in red (avoided polygons).
    pub areas: Vec<Vec<(f64, f64)>>,
    /// Arrows: from `(x, y)` by `(dx, dy)`, in axis units.
    pub arrows: Vec<[f64; 4]>,
    /// What an arrow's length means (shown under the title), e.g. `arrows: 0.5 m/s = 1 cell`.
    pub arrow_note: String,
    /// The lines, drawn in order (the first on top is the last).
    pub lines: Vec<Series>,
    /// Labelled points.
    pub markers: Vec<(String, (f64, f64))>,
}

fn draw_map<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    m: &Map,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    // Equal scale: widen the shorter side of the extent to the drawing's aspect.
    let ((mut x0, mut x1), (mut y0, mut y1)) = m.extent;
    let (w, h) = ((x1 - x0).max(1e-9), (y1 - y0).max(1e-9));
    let aspect = 1.45;
    if w / h < aspect {
        let grow = 0.5 * (h * aspect - w);
        x0 -= grow;
        x1 += grow;
    } else {
        let grow = 0.5 * (w / aspect - h);
        y0 -= grow;
        y1 += grow;
    }
    let caption = if m.arrow_note.is_empty() {
        m.title.clone()
    } else {
        format!("{} ({})", m.title, m.arrow_note)
    };
    let mut chart = axes(
        &root,
        &caption,
        18,
        (&m.x_label, &m.y_label),
        (x0..x1, y0..y1),
        true,
    )?;
    let land = RGBColor(190, 180, 160);
    chart
        .draw_series(
            m.shaded
                .iter()
                .map(|c| Rectangle::new([(c[0], c[1]), (c[2], c[3])], land.filled())),
        )
        .map_err(e)?;
    let red = RGBColor(214, 39, 40);
    for poly in &m.areas {
        chart
            .draw_series(std::iter::once(Polygon::new(
                poly.clone(),
                red.mix(0.25).filled(),
            )))
            .map_err(e)?;
        let mut closed = poly.clone();
        closed.extend(poly.first().copied());
        chart
            .draw_series(std::iter::once(PathElement::new(
                closed,
                red.stroke_width(2),
            )))
            .map_err(e)?;
    }
    let grey = RGBColor(110, 110, 110);
    for a in &m.arrows {
        let (x, y, dx, dy) = (a[0], a[1], a[2], a[3]);
        let (tx, ty) = (x + dx, y + dy);
        let (hx, hy) = (-0.3 * dx, -0.3 * dy);
        let (px, py) = (-0.5 * hy, 0.5 * hx);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x, y), (tx, ty)],
                grey.stroke_width(1),
            )))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![
                    (tx + hx + px, ty + hy + py),
                    (tx, ty),
                    (tx + hx - px, ty + hy - py),
                ],
                grey.stroke_width(1),
            )))
            .map_err(e)?;
    }
    lines(&mut chart, &m.lines, 3)?;
    for (label, p) in &m.markers {
        chart
            .draw_series(std::iter::once(Circle::new(*p, 5, BLACK.filled())))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (p.0, p.1),
                ("sans-serif", 14).into_font(),
            )))
            .map_err(e)?;
    }
    if !m.lines.is_empty() {
        legend(&mut chart)?;
    }
    root.present().map_err(e)?;
    Ok(())
}
