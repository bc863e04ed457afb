//! Figures: line charts drawn once, written as SVG and PNG by the same code.
//!
//! PNG text needs a font; the program ships DejaVu Sans (free licence, `assets/fonts`) and
//! registers it with plotters' pure-Rust `ab_glyph` renderer, so no system font library is
//! needed. SVG text is left to the viewer's sans-serif font.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The shipped font is known to be valid; a failure would only blank the PNG's text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Line style of a series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stroke {
    /// Solid line.
    Solid,
    /// Dashed line.
    Dashed,
    /// Markers only.
    Points,
}

/// One curve of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// The points, in data units.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Line style.
    pub stroke: Stroke,
}

impl Series {
    /// A series from its parts.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor, stroke: Stroke) -> Self {
        Self { label: label.into(), points, color, stroke }
    }
}

/// Colours used across the figures (colour-blind-safe Okabe–Ito palette).
pub mod palette {
    use plotters::style::RGBColor;
    /// Blue: the pursuer.
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    /// Vermillion: the evader.
    pub const RED: RGBColor = RGBColor(213, 94, 0);
    /// Bluish green.
    pub const GREEN: RGBColor = RGBColor(0, 158, 115);
    /// Orange.
    pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
    /// Grey: references and bounds.
    pub const GREY: RGBColor = RGBColor(110, 110, 110);
}

/// A line chart with a title, labelled axes (with units) and a legend.
#[derive(Debug, Clone)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// x-axis label, with the unit.
    pub x_label: String,
    /// y-axis label, with the unit.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Equal scales on both axes (paths in the plane).
    pub equal_aspect: bool,
}

const WIDTH: u32 = 900;
const HEIGHT: u32 = 640;

impl Chart {
    /// An empty chart.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            equal_aspect: false,
        }
    }

    /// Adds a series.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let pts = self.series.iter().flat_map(|s| s.points.iter()).filter(|p| p.0.is_finite() && p.1.is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if !x0.is_finite() {
            return ((0.0, 1.0), (0.0, 1.0));
        }
        let pad = |a: f64, b: f64| {
            let w = (b - a).abs().max(1e-9 * a.abs().max(1.0)).max(1e-12);
            (a - 0.05 * w, b + 0.05 * w)
        };
        let (mut xr, mut yr) = (pad(x0, x1), pad(y0, y1));
        if self.equal_aspect {
            // Plot area is about (WIDTH − 110) × (HEIGHT − 110) pixels.
            let aspect = (WIDTH - 110) as f64 / (HEIGHT - 110) as f64;
            let (w, h) = (xr.1 - xr.0, yr.1 - yr.0);
            if w / h < aspect {
                let extra = (h * aspect - w) / 2.0;
                xr = (xr.0 - extra, xr.1 + extra);
            } else {
                let extra = (w / aspect - h) / 2.0;
                yr = (yr.0 - extra, yr.1 + extra);
            }
        }
        (xr, yr)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let legend = self.legend();
        let (main, side) = match &legend {
            Some(l) if l.beside() => {
                let (main, side) = root.split_horizontally(WIDTH);
                (main, Some(side))
            }
            _ => (root.clone(), None),
        };
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(e)?;
        // Where each series puts ink, in the plotting area's pixels (for the legend's corner).
        let (px, py) = chart.plotting_area().get_pixel_range();
        let mut ink: Vec<(i32, i32)> = Vec::new();
        for s in &self.series {
            let color = s.color;
            let pts: Vec<(f64, f64)> =
                s.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
            let pixels: Vec<(i32, i32)> = pts
                .iter()
                .map(|p| {
                    let (x, y) = chart.backend_coord(p);
                    (x - px.start, y - py.start)
                })
                .collect();
            ink.extend(trace(&pixels, s.stroke != Stroke::Points));
            match s.stroke {
                Stroke::Solid => chart.draw_series(LineSeries::new(pts, color.stroke_width(2))).map_err(e)?,
                Stroke::Dashed => {
                    chart.draw_series(DashedLineSeries::new(pts, 8, 5, color.stroke_width(2))).map_err(e)?
                }
                Stroke::Points => {
                    chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, color.filled()))).map_err(e)?
                }
            };
        }
        match (legend, side) {
            (Some(l), Some(side)) => l.draw(&side, (5, 50)).map_err(e)?,
            (Some(l), None) => {
                let area = (px.end - px.start, py.end - py.start);
                let (dx, dy) = l.corner(area, &ink).offset(l.size, area);
                l.draw(root, (px.start + dx, py.start + dy)).map_err(e)?;
            }
            (None, _) => {}
        }
        root.present().map_err(e)?;
        Ok(())
    }

    /// Writes `<stem>.svg` and `<stem>.png` into `dir`.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<(), String> {
        register_font();
        let size = self.size();
        let svg = dir.join(format!("{stem}.svg"));
        self.draw(&SVGBackend::new(&svg, size).into_drawing_area())?;
        let png = dir.join(format!("{stem}.png"));
        self.draw(&BitMapBackend::new(&png, size).into_drawing_area())?;
        Ok(())
    }

    /// The figure's size in pixels: wider by the legend when it goes beside the plot.
    fn size(&self) -> (u32, u32) {
        let side = self.legend().filter(Legend::beside).map_or(0, |l| l.size.0 + 15);
        (WIDTH + side as u32, HEIGHT)
    }

    /// The legend of the labelled series, if any.
    fn legend(&self) -> Option<Legend<'_>> {
        let mut entries: Vec<(&str, Stroke, RGBColor)> =
            self.series.iter().filter(|s| !s.label.is_empty()).map(|s| (s.label.as_str(), s.stroke, s.color)).collect();
        if entries.is_empty() {
            return None;
        }
        // As many rows as the figure's height holds; the rest are counted on the last row.
        let more = entries.len().saturating_sub(LEGEND_ROWS_MAX);
        if more > 0 {
            entries.truncate(LEGEND_ROWS_MAX - 1);
        }
        let more = (more > 0).then(|| format!("… and {} more", more + 1));
        let font = legend_font();
        let labels = entries.iter().map(|(l, ..)| *l).chain(more.as_deref());
        let width = labels.filter_map(|l| font.font.box_size(l).ok()).map(|(w, _)| w as i32).max().unwrap_or(0);
        let rows = (entries.len() + usize::from(more.is_some())) as i32;
        Some(Legend { size: (width + 30 + 2 * LEGEND_MARGIN, rows * LEGEND_ROW + 2 * LEGEND_MARGIN), entries, more })
    }
}

/// Font size of the line charts' legends, px.
const LEGEND_FONT: u32 = 14;
/// Height of a legend's row, px.
const LEGEND_ROW: i32 = 20;
/// A legend's inner margin, px.
const LEGEND_MARGIN: i32 = 8;
/// A legend with more entries than this goes beside the plot (the figure gets wider): inside, it
/// would hide part of the curves wherever it went.
const LEGEND_INSIDE_MAX: usize = 6;
/// The rows a legend beside the plot has room for, from 50 px below the top of the figure.
const LEGEND_ROWS_MAX: usize = ((HEIGHT as i32 - 50 - 2 * LEGEND_MARGIN - 10) / LEGEND_ROW) as usize;

fn legend_font() -> TextStyle<'static> {
    ("sans-serif", LEGEND_FONT).into_font().into()
}

/// A line chart's legend: each entry's sample drawn as its series is, and its label.
struct Legend<'a> {
    entries: Vec<(&'a str, Stroke, RGBColor)>,
    /// "… and N more", when there are more series than rows.
    more: Option<String>,
    /// Width and height, px.
    size: (i32, i32),
}

/// A corner of the plotting area, for a legend inside it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Corner {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
}

impl Corner {
    /// The top-left point of a box of `size` in this corner of `area`, 5 px from its edges.
    fn offset(self, size: (i32, i32), area: (i32, i32)) -> (i32, i32) {
        let (right, lower) = (area.0 - size.0 - 5, area.1 - size.1 - 5);
        match self {
            Corner::UpperRight => (right, 5),
            Corner::UpperLeft => (5, 5),
            Corner::LowerRight => (right, lower),
            Corner::LowerLeft => (5, lower),
        }
    }
}

impl Legend<'_> {
    fn beside(&self) -> bool {
        self.entries.len() > LEGEND_INSIDE_MAX
    }

    /// The corner of the plotting area (`area` px) where the legend covers the fewest inked
    /// pixels; ties keep the upper right.
    fn corner(&self, area: (i32, i32), ink: &[(i32, i32)]) -> Corner {
        let (w, h) = self.size;
        let covered = |(x0, y0): (i32, i32)| {
            ink.iter().filter(|&&(x, y)| x >= x0 && x <= x0 + w && y >= y0 && y <= y0 + h).count()
        };
        [Corner::UpperRight, Corner::UpperLeft, Corner::LowerRight, Corner::LowerLeft]
            .into_iter()
            .min_by_key(|c| covered(c.offset(self.size, area)))
            .unwrap_or(Corner::UpperRight)
    }

    /// Draws the legend on `area` with its top-left corner at `at` (the area's pixels).
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        at: (i32, i32),
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let corners = [at, (at.0 + self.size.0, at.1 + self.size.1)];
        area.draw(&Rectangle::new(corners, WHITE.mix(0.85).filled()))?;
        area.draw(&Rectangle::new(corners, BLACK))?;
        let font = legend_font().pos(Pos::new(HPos::Left, VPos::Center));
        for (k, &(label, stroke, color)) in self.entries.iter().enumerate() {
            let (x, y) = (at.0 + LEGEND_MARGIN, at.1 + LEGEND_MARGIN + k as i32 * LEGEND_ROW + LEGEND_ROW / 2);
            let line = color.stroke_width(2);
            match stroke {
                Stroke::Solid => area.draw(&PathElement::new(vec![(x, y), (x + 20, y)], line))?,
                Stroke::Dashed => {
                    area.draw(&PathElement::new(vec![(x, y), (x + 8, y)], line))?;
                    area.draw(&PathElement::new(vec![(x + 13, y), (x + 20, y)], line))?;
                }
                Stroke::Points => area.draw(&Circle::new((x + 10, y), 3, color.filled()))?,
            }
            area.draw(&Text::new(label, (x + 30, y), font.clone()))?;
        }
        if let Some(more) = &self.more {
            let y = at.1 + LEGEND_MARGIN + self.entries.len() as i32 * LEGEND_ROW + LEGEND_ROW / 2;
            area.draw(&Text::new(more.as_str(), (at.0 + LEGEND_MARGIN + 30, y), font))?;
        }
        Ok(())
    }
}

/// The pixels a series inks: its points, and with `joined` the segments between them sampled
/// every 2 px (a series has at most a few thousand points, so this stays small).
fn trace(points: &[(i32, i32)], joined: bool) -> Vec<(i32, i32)> {
    let mut out = points.to_vec();
    if joined {
        for w in points.windows(2) {
            let (dx, dy) = ((w[1].0 - w[0].0) as f64, (w[1].1 - w[0].1) as f64);
            // Segments leaving the area by more than the figure's size are clipped anyway.
            let n = ((dx.abs().max(dy.abs()) / 2.0).ceil() as usize).min(2 * WIDTH as usize);
            out.extend((1..n).map(|k| {
                let f = k as f64 / n as f64;
                (w[0].0 + (f * dx).round() as i32, w[0].1 + (f * dy).round() as i32)
            }));
        }
    }
    out
}

/// A scalar field on a regular grid, drawn as a heat map with overlays.
#[derive(Debug, Clone)]
pub struct HeatMap {
    /// Title.
    pub title: String,
    /// x-axis label, with unit.
    pub x_label: String,
    /// y-axis label, with unit.
    pub y_label: String,
    /// Label of the colour scale, with unit.
    pub value_label: String,
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along y.
    pub ny: usize,
    /// Coordinates of node (0, 0).
    pub origin: (f64, f64),
    /// Spacing.
    pub spacing: f64,
    /// Values, row-major (`k = j·nx + i`); non-finite values are drawn grey ("not reached").
    pub values: Vec<f64>,
    /// Upper end of the colour scale.
    pub vmax: f64,
    /// Lines and points drawn over the map.
    pub overlays: Vec<Series>,
}

const NOT_REACHED: RGBColor = RGBColor(200, 200, 200);

fn viridis(h: f64) -> RGBColor {
    plotters::style::colors::colormaps::ViridisRGB::get_color(h.clamp(0.0, 1.0))
}

impl HeatMap {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, max_cells: usize) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
        root.fill(&WHITE).map_err(e)?;
        let (main, bar) = root.split_horizontally(WIDTH - 110);
        let (x0, y0) = self.origin;
        let (x1, y1) = (x0 + (self.nx - 1) as f64 * self.spacing, y0 + (self.ny - 1) as f64 * self.spacing);
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(e)?;
        let stride = self.nx.max(self.ny).div_ceil(max_cells).max(1);
        let h = self.spacing * stride as f64;
        let mut cells = Vec::new();
        for j in (0..self.ny).step_by(stride) {
            for i in (0..self.nx).step_by(stride) {
                let v = self.values[j * self.nx + i];
                let color = if v.is_finite() { viridis(v / self.vmax) } else { NOT_REACHED };
                let (cx, cy) = (x0 + i as f64 * self.spacing, y0 + j as f64 * self.spacing);
                cells
                    .push(Rectangle::new([(cx - h / 2.0, cy - h / 2.0), (cx + h / 2.0, cy + h / 2.0)], color.filled()));
            }
        }
        chart.draw_series(cells).map_err(e)?;
        for s in &self.overlays {
            let color = s.color;
            let pts: Vec<(f64, f64)> = s.points.clone();
            let anno = match s.stroke {
                Stroke::Solid => chart.draw_series(LineSeries::new(pts, color.stroke_width(2))).map_err(e)?,
                Stroke::Dashed => {
                    // Pairs of points: independent segments (contours).
                    chart
                        .draw_series(
                            pts.chunks(2)
                                .filter(|c| c.len() == 2)
                                .map(|c| PathElement::new(vec![c[0], c[1]], color.stroke_width(1))),
                        )
                        .map_err(e)?
                }
                Stroke::Points => {
                    chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 1, color.filled()))).map_err(e)?
                }
            };
            if !s.label.is_empty() {
                // Overlays are drawn as thin solid lines or dots (contours as segments, whatever
                // their `Stroke` says), often white: the legend outlines them in black, so that
                // they show on its light background.
                let anno = anno.label(s.label.clone());
                if s.stroke == Stroke::Points {
                    anno.legend(move |(x, y)| {
                        EmptyElement::at((x + 10, y))
                            + Circle::new((0, 0), 3, BLACK.filled())
                            + Circle::new((0, 0), 2, color.filled())
                    });
                } else {
                    let width = if s.stroke == Stroke::Solid { 2 } else { 1 };
                    anno.legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (20, 0)], BLACK.stroke_width(width + 2))
                            + PathElement::new(vec![(0, 0), (20, 0)], color.stroke_width(width))
                    });
                }
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(e)?;
        // Colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(55)
            .margin_right(10)
            .y_label_area_size(50)
            .caption(&self.value_label, ("sans-serif", 14))
            .build_cartesian_2d(0.0..1.0, 0.0..self.vmax)
            .map_err(e)?;
        cb.configure_mesh().disable_mesh().disable_x_axis().label_style(("sans-serif", 13)).draw().map_err(e)?;
        let n = 100;
        cb.draw_series((0..n).map(|k| {
            let (a, b) = (k as f64 / n as f64 * self.vmax, (k + 1) as f64 / n as f64 * self.vmax);
            Rectangle::new([(0.0, a), (1.0, b)], viridis((a + b) / 2.0 / self.vmax).filled())
        }))
        .map_err(e)?;
        root.present().map_err(e)?;
        Ok(())
    }

    /// Writes `<stem>.svg` (at most 160 cells a side, to keep the file small) and `<stem>.png`.
    pub fn save(&self, dir: &Path, stem: &str) -> Result<(), String> {
        register_font();
        let size = (WIDTH, HEIGHT + 100);
        let svg = dir.join(format!("{stem}.svg"));
        self.draw(&SVGBackend::new(&svg, size).into_drawing_area(), 160)?;
        let png = dir.join(format!("{stem}.png"));
        self.draw(&BitMapBackend::new(&png, size).into_drawing_area(), 800)?;
        Ok(())
    }
}

/// Iso-lines of a gridded field by marching squares, as independent segments (pairs of points).
/// Cells with a non-finite corner, or whose corners differ by more than `max_jump` (a
/// discontinuity such as a barrier), are skipped: a contour does not cross a jump.
pub fn contour_segments(map: &HeatMap, level: f64, max_jump: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let (x0, y0) = map.origin;
    let h = map.spacing;
    for j in 0..map.ny - 1 {
        for i in 0..map.nx - 1 {
            let k = j * map.nx + i;
            let c = [map.values[k], map.values[k + 1], map.values[k + map.nx + 1], map.values[k + map.nx]];
            if c.iter().any(|v| !v.is_finite()) {
                continue;
            }
            let (lo, hi) = c.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
            if hi - lo > max_jump || level < lo || level >= hi {
                continue;
            }
            // Corners counter-clockwise from (i, j); edges between consecutive corners.
            let pos = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
            let mut pts = Vec::new();
            for a in 0..4 {
                let b = (a + 1) % 4;
                if (c[a] < level) != (c[b] < level) {
                    let w = (level - c[a]) / (c[b] - c[a]);
                    let (px, py) = (pos[a].0 + w * (pos[b].0 - pos[a].0), pos[a].1 + w * (pos[b].1 - pos[a].1));
                    pts.push((x0 + (i as f64 + px) * h, y0 + (j as f64 + py) * h));
                }
            }
            for pair in pts.chunks(2).filter(|p| p.len() == 2) {
                out.extend_from_slice(pair);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_traced_segment_has_no_gap_wider_than_its_sampling() {
        let ink = trace(&[(0, 0), (100, 50)], true);
        // 100 px along x at 2 px per sample: 50 samples, the two ends among them.
        assert_eq!(ink.len(), 2 + 49);
        let mut xs: Vec<i32> = ink.iter().map(|p| p.0).collect();
        xs.sort();
        assert!(xs.windows(2).all(|w| w[1] - w[0] <= 2), "{xs:?}");
        // Points are not joined.
        assert_eq!(trace(&[(0, 0), (100, 50)], false).len(), 2);
    }

    #[test]
    fn each_legend_entry_is_drawn_as_its_series() {
        // One point per series: the series themselves draw no line, so every two-point line in
        // a series' colour is its legend sample.
        let chart = Chart::new("t", "x (m)", "y (m)")
            .with(Series::new("solid", vec![(0.0, 0.0)], palette::BLUE, Stroke::Solid))
            .with(Series::new("dashed", vec![(1.0, 1.0)], palette::RED, Stroke::Dashed))
            .with(Series::new("points", vec![(2.0, 2.0)], palette::GREEN, Stroke::Points));
        let mut svg = String::new();
        register_font();
        chart.draw(&SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area()).unwrap();
        let lines = |colour: &str| {
            svg.lines().filter(|l| l.contains("<polyline") && l.contains(colour) && l.matches(',').count() == 2).count()
        };
        let dots = |colour: &str| svg.lines().filter(|l| l.contains("<circle") && l.contains(colour)).count();
        assert_eq!((lines("#0072B2"), dots("#0072B2")), (1, 0), "solid: one line");
        assert_eq!((lines("#D55E00"), dots("#D55E00")), (2, 0), "dashed: two dashes");
        // Points: the data's dot and the legend's, no line.
        assert_eq!((lines("#009E73"), dots("#009E73")), (0, 2), "points: a dot");
    }

    #[test]
    fn the_legend_goes_to_the_emptiest_corner() {
        register_font();
        let chart = Chart::new("t", "x", "y")
            .with(Series::new("pursuer", vec![], palette::BLUE, Stroke::Solid))
            .with(Series::new("evader", vec![], palette::RED, Stroke::Solid));
        let legend = chart.legend().unwrap();
        assert!(!legend.beside());
        let area = (780, 530);
        // Nothing drawn: the upper right, as before.
        assert_eq!(legend.corner(area, &[]), Corner::UpperRight);
        // A curve through the upper part, from left to right: a lower corner.
        let upper = trace(&[(0, 40), (780, 40)], true);
        assert_eq!(legend.corner(area, &upper), Corner::LowerRight);
        // Ink in three corners but the lower left: there.
        let mut ink = upper;
        ink.extend(trace(&[(600, 500), (780, 500)], true));
        assert_eq!(legend.corner(area, &ink), Corner::LowerLeft);
    }

    #[test]
    fn a_long_legend_goes_beside_the_plot_and_widens_the_figure() {
        register_font();
        let mut chart = Chart::new("t", "x", "y");
        for k in 0..=LEGEND_INSIDE_MAX {
            chart = chart.with(Series::new(format!("series {k}"), vec![(k as f64, 1.0)], palette::BLUE, Stroke::Solid));
        }
        let legend = chart.legend().unwrap();
        assert!(legend.beside());
        // The box holds the longest label after the 30-px sample column, and the panel added
        // beside the plot holds the box, drawn 5 px from its edge; the plot keeps its width.
        let label = legend_font().font.box_size("series 6").unwrap().0 as i32;
        assert!(legend.size.0 >= label + 30, "{:?} for a {label}-px label", legend.size);
        let (width, height) = chart.size();
        assert!(width >= WIDTH + (5 + legend.size.0) as u32 && height == HEIGHT, "{width} × {height}");
        let short = Chart::new("t", "x", "y").with(Series::new("one", vec![], palette::BLUE, Stroke::Solid));
        assert_eq!(short.size(), (WIDTH, HEIGHT));
    }

    #[test]
    fn a_legend_with_more_series_than_rows_counts_the_rest_and_fits_the_figure() {
        register_font();
        let mut chart = Chart::new("t", "x", "y");
        for k in 0..300 {
            chart = chart.with(Series::new(format!("start {k}"), vec![(k as f64, 1.0)], palette::BLUE, Stroke::Points));
        }
        let legend = chart.legend().unwrap();
        assert_eq!(legend.entries.len(), LEGEND_ROWS_MAX - 1);
        assert_eq!(legend.more.as_deref(), Some(format!("… and {} more", 300 - (LEGEND_ROWS_MAX - 1)).as_str()));
        // Drawn from 50 px below the top, it ends inside the figure.
        assert!(50 + legend.size.1 <= HEIGHT as i32, "{:?}", legend.size);
    }
}
