//! Line plots and stacked multi-panel line plots, written as PNG.
//!
//! A [`LinePlot`] holds series, vertical markers and shaded x bands; [`MultiPanel`] stacks several
//! of them in one image. Both are plain data: build them, then call `write_png`.
//!
//! Ranges are autoscaled over the finite data with a 5 % margin unless given. Points with a
//! non-finite coordinate are skipped and break a line, so a gap in the data shows as a gap.
//! Everything outside the axes is clipped.

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{Context, Result, anyhow, bail};
use plotters::chart::SeriesAnno;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::colour::{band_shade, series_colour};

/// The drawing area of a whole image or of one panel.
pub(crate) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;
/// A chart with linear `f64` axes.
pub(crate) type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Smallest accepted image side, in pixels.
const MIN_SIDE_PX: u32 = 32;
/// Largest accepted image side, in pixels.
const MAX_SIDE_PX: u32 = 16_384;
/// Relative margin added on each side of an autoscaled range.
const MARGIN: f64 = 0.05;
/// Number of x and y tick labels requested from plotters.
const X_TICKS: usize = 10;
const Y_TICKS: usize = 8;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SeriesStyle {
    /// Straight segments between consecutive points.
    #[default]
    Line,
    /// A filled dot at each point.
    Points,
    /// Piecewise constant: each value is held until the next point's x ("step after").
    Step,
}

/// One data series of a plot.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineSeries {
    /// Legend text; an empty label leaves the series out of the legend.
    pub label: String,
    /// `(x, y)` points in drawing order; a point with a non-finite coordinate is skipped.
    pub points: Vec<(f64, f64)>,
    /// Line, points or steps.
    pub style: SeriesStyle,
    /// Index into the ten-colour palette (wraps around).
    pub colour: usize,
}

impl LineSeries {
    /// A series drawn as a line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, colour: usize) -> Self {
        Self {
            label: label.into(),
            points,
            style: SeriesStyle::Line,
            colour,
        }
    }

    /// A series drawn as dots.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>, colour: usize) -> Self {
        Self {
            style: SeriesStyle::Points,
            ..Self::line(label, points, colour)
        }
    }

    /// A series drawn as steps (each value held until the next x).
    #[allow(dead_code)] // part of the figure API (tested here); no command draws steps yet
    pub fn step(label: impl Into<String>, points: Vec<(f64, f64)>, colour: usize) -> Self {
        Self {
            style: SeriesStyle::Step,
            ..Self::line(label, points, colour)
        }
    }

    /// Builds the points from parallel x and y slices (the shorter one sets the length).
    pub fn from_xy(label: impl Into<String>, x: &[f64], y: &[f64], colour: usize) -> Self {
        Self::line(
            label,
            x.iter().copied().zip(y.iter().copied()).collect(),
            colour,
        )
    }
}

/// A vertical line across the plot at one x, e.g. a support or the end of a stage.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Marker {
    /// Position on the x axis.
    pub x: f64,
    /// Legend text; empty leaves the marker out of the legend.
    pub label: String,
    /// Index into the palette.
    pub colour: usize,
    /// Dashed instead of solid.
    pub dashed: bool,
}

/// A shaded x range across the full height, e.g. a stage of a response or the evaluation section.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Band {
    /// Start of the range on the x axis.
    pub x0: f64,
    /// End of the range on the x axis (may be below `x0`; the range is what is shaded).
    pub x1: f64,
    /// Text written at the top left of the band; may be empty.
    pub label: String,
}

/// Where the legend goes.
#[allow(dead_code)] // every corner is tested here; the commands use the default so far
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LegendPosition {
    /// Upper right corner inside the axes.
    #[default]
    UpperRight,
    /// Upper left corner inside the axes.
    UpperLeft,
    /// Lower right corner inside the axes.
    LowerRight,
    /// Lower left corner inside the axes.
    LowerLeft,
    /// No legend.
    Hidden,
}

/// A 2-D line plot: series, vertical markers and shaded x bands, with a legend.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinePlot {
    /// Caption above the axes; may be empty.
    pub title: String,
    /// X axis description, with its unit.
    pub x_label: String,
    /// Y axis description, with its unit.
    pub y_label: String,
    /// The data, drawn in order (later on top).
    pub series: Vec<LineSeries>,
    /// Vertical lines, drawn above the bands and below the series.
    pub vertical_markers: Vec<Marker>,
    /// Shaded x ranges, drawn first.
    pub bands: Vec<Band>,
    /// Fixed x range; `None` autoscales over the data with a 5 % margin.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None` autoscales over the data shown with a 5 % margin.
    pub y_range: Option<(f64, f64)>,
    /// Legend placement.
    pub legend: LegendPosition,
}

impl LinePlot {
    /// An empty plot with a title and axis descriptions.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// Writes the plot as a PNG of `width` × `height` pixels.
    ///
    /// # Errors
    /// The path does not end in `.png`, the size is outside 32–16384 px, a fixed range is not an
    /// increasing finite pair, or drawing or writing the file fails. Without a usable system font
    /// the figure is written without text (and a warning is printed once).
    pub fn write_png(&self, path: &Path, width: u32, height: u32) -> Result<()> {
        self.write_png_with(path, width, height, text_available())
    }

    pub(crate) fn write_png_with(
        &self,
        path: &Path,
        width: u32,
        height: u32,
        text: bool,
    ) -> Result<()> {
        let render = || -> Result<()> {
            check_target(path, width, height)?;
            let look = Look::new(width, text);
            let frame = Frame::for_plot(self, self.x_extent()?, &look, true)?;
            render_png(path, width, height, |root| {
                draw_line_plot(root, self, &frame, &look)
            })
        };
        render().with_context(|| format!("writing figure {}", path.display()))
    }

    /// The x range drawn: the fixed one, or the data (else markers and bands) with a margin.
    fn x_extent(&self) -> Result<(f64, f64)> {
        if let Some(range) = self.x_range {
            return checked_range(range, "x_range");
        }
        let data = bounds(self.finite_points().map(|p| p.0));
        let extras = || {
            bounds(
                self.vertical_markers
                    .iter()
                    .map(|m| m.x)
                    .chain(self.bands.iter().flat_map(|b| [b.x0, b.x1])),
            )
        };
        padded(data.or_else(extras).unwrap_or((0.0, 1.0)))
    }

    /// The y range drawn over `x`: the fixed one, or the data within `x` with a margin.
    fn y_extent(&self, (x0, x1): (f64, f64)) -> Result<(f64, f64)> {
        if let Some(range) = self.y_range {
            return checked_range(range, "y_range");
        }
        let shown = self
            .finite_points()
            .filter(|p| p.0 >= x0 && p.0 <= x1)
            .map(|p| p.1);
        padded(bounds(shown).unwrap_or((0.0, 1.0)))
    }

    fn finite_points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(|p| is_finite(*p))
    }
}

/// Several line plots stacked vertically in one image, e.g. uplift above uplift velocity.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MultiPanel {
    /// Caption above all panels; may be empty.
    pub title: String,
    /// The panels from top to bottom; each keeps its own title, labels and legend.
    pub panels: Vec<LinePlot>,
    /// One x range for all panels (the union of theirs); the x description is then written
    /// under the bottom panel only.
    pub shared_x: bool,
}

impl MultiPanel {
    /// Writes the panels as one PNG of `width` × `height` pixels, panels of equal height.
    ///
    /// # Errors
    /// As [`LinePlot::write_png`], and when there are no panels.
    pub fn write_png(&self, path: &Path, width: u32, height: u32) -> Result<()> {
        self.write_png_with(path, width, height, text_available())
    }

    pub(crate) fn write_png_with(
        &self,
        path: &Path,
        width: u32,
        height: u32,
        text: bool,
    ) -> Result<()> {
        let render = || -> Result<()> {
            check_target(path, width, height)?;
            if self.panels.is_empty() {
                bail!("a multi-panel figure needs at least one panel");
            }
            let mut ranges = self
                .panels
                .iter()
                .map(LinePlot::x_extent)
                .collect::<Result<Vec<_>>>()?;
            if self.shared_x {
                let union = ranges
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                        (lo.min(r.0), hi.max(r.1))
                    });
                ranges.iter_mut().for_each(|r| *r = union);
            }
            let look = Look::new(width, text);
            let last = self.panels.len() - 1;
            let mut frames = Vec::with_capacity(self.panels.len());
            for (i, (panel, &x)) in self.panels.iter().zip(&ranges).enumerate() {
                let x_desc = !self.shared_x || i == last;
                let frame = Frame::for_plot(panel, x, &look, x_desc)
                    .with_context(|| format!("panel {}", i + 1))?;
                frames.push(frame);
            }
            // One y label width for all panels, so that their plotting areas line up.
            let y_area = frames.iter().map(|f| f.y_area).max().unwrap_or(0);
            frames.iter_mut().for_each(|f| f.y_area = y_area);
            render_png(path, width, height, |root| {
                let body = if text && !self.title.is_empty() {
                    root.titled(&self.title, look.font(22.0))
                        .map_err(draw_err)?
                } else {
                    root.clone()
                };
                let areas = body.split_evenly((self.panels.len(), 1));
                for (i, ((panel, area), frame)) in
                    self.panels.iter().zip(&areas).zip(&frames).enumerate()
                {
                    draw_line_plot(area, panel, frame, &look)
                        .with_context(|| format!("panel {}", i + 1))?;
                }
                Ok(())
            })
        };
        render().with_context(|| format!("writing figure {}", path.display()))
    }
}

/// Whether plotters can render text with a system sans-serif font. Probed once; when it
/// cannot, a warning goes to stderr and figures are drawn without text.
pub fn text_available() -> bool {
    static AVAILABLE: OnceLock<bool> = OnceLock::new();
    *AVAILABLE.get_or_init(|| {
        match FontDesc::new(FontFamily::SansSerif, 12.0, FontStyle::Normal).box_size("Ag0.5") {
            Ok(_) => true,
            Err(e) => {
                eprintln!("warning: no usable system font ({e}); figures are written without text");
                false
            }
        }
    })
}

/// Sizes and fonts of one figure, scaled with its width.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Look {
    /// Whether text is drawn; without a font every text is made transparent, which plotters
    /// skips before it loads a font.
    pub(crate) text: bool,
    scale: f64,
}

impl Look {
    pub(crate) fn new(width: u32, text: bool) -> Self {
        Self {
            text,
            scale: (f64::from(width) / 1000.0).clamp(0.6, 3.0),
        }
    }

    /// A length of `base` pixels at 1000 px width, scaled.
    pub(crate) fn px(&self, base: f64) -> u32 {
        (base * self.scale).round().max(1.0) as u32
    }

    /// A sans-serif style of `base` pixels at 1000 px width; transparent without text.
    pub(crate) fn font(&self, base: f64) -> TextStyle<'static> {
        let style = TextStyle::from((FontFamily::SansSerif, base * self.scale).into_font());
        if self.text {
            style.color(&BLACK)
        } else {
            style.color(&TRANSPARENT)
        }
    }

    /// Width of a y label area holding tick labels from `fmt` over `lo..hi` and a description.
    pub(crate) fn y_label_area(&self, fmt: &TickFormat, lo: f64, hi: f64) -> u32 {
        if !self.text {
            return self.px(12.0);
        }
        let chars = [lo, hi, 0.5 * (lo + hi), lo + 0.1 * (hi - lo)]
            .iter()
            .map(|&v| fmt.format(v).chars().count())
            .max()
            .unwrap_or(4);
        self.px(chars as f64 * 0.62 * LABEL_PX + 1.5 * DESC_PX + 14.0)
    }

    /// Height of the x label area: tick labels and, if wanted, a description.
    pub(crate) fn x_label_area(&self, with_desc: bool) -> u32 {
        match (self.text, with_desc) {
            (false, _) => self.px(12.0),
            (true, true) => self.px(LABEL_PX + 1.5 * DESC_PX + 16.0),
            (true, false) => self.px(LABEL_PX + 14.0),
        }
    }
}

/// Tick label size at 1000 px width.
pub(crate) const LABEL_PX: f64 = 15.0;
/// Axis description size at 1000 px width.
pub(crate) const DESC_PX: f64 = 17.0;
/// Caption size at 1000 px width.
pub(crate) const TITLE_PX: f64 = 20.0;

/// Tick label formatting chosen for an axis range: fixed decimals, or scientific notation for
/// very large or very small magnitudes. Trailing zeros are trimmed.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TickFormat {
    decimals: usize,
    scientific: bool,
    zero_below: f64,
}

impl TickFormat {
    /// The format for about `ticks` labels over `lo..hi`.
    pub(crate) fn for_range(lo: f64, hi: f64, ticks: usize) -> Self {
        let step = ((hi - lo).abs() / ticks.max(1) as f64).max(f64::MIN_POSITIVE);
        let magnitude = lo.abs().max(hi.abs());
        let scientific = magnitude >= 1e5 || (magnitude > 0.0 && magnitude < 1e-3);
        let digits = |x: f64| (-x.log10().floor()).max(0.0) as usize + 1;
        let decimals = if scientific {
            let exponent = magnitude.log10().floor();
            digits(step / 10f64.powf(exponent)).min(6)
        } else {
            digits(step).min(10)
        };
        Self {
            decimals,
            scientific,
            zero_below: step * 1e-6,
        }
    }

    /// The label of one tick value.
    pub(crate) fn format(&self, v: f64) -> String {
        if v.abs() < self.zero_below || v == 0.0 {
            return "0".to_owned();
        }
        if self.scientific {
            let s = format!("{:.*e}", self.decimals, v);
            match s.split_once('e') {
                Some((mantissa, exponent)) => format!("{}e{exponent}", trim_zeros(mantissa)),
                None => s,
            }
        } else {
            trim_zeros(&format!("{:.*}", self.decimals, v)).to_owned()
        }
    }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// An axis-aligned rectangle in data coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Window {
    pub(crate) x0: f64,
    pub(crate) x1: f64,
    pub(crate) y0: f64,
    pub(crate) y1: f64,
}

/// The axes of one line plot, settled before anything is drawn.
#[derive(Clone, Copy, Debug)]
struct Frame {
    window: Window,
    /// Width of the y label area in pixels.
    y_area: u32,
    /// Whether the x description is written.
    x_desc: bool,
}

impl Frame {
    fn for_plot(plot: &LinePlot, x: (f64, f64), look: &Look, x_desc: bool) -> Result<Self> {
        let y = plot.y_extent(x)?;
        Ok(Self {
            window: Window {
                x0: x.0,
                x1: x.1,
                y0: y.0,
                y1: y.1,
            },
            y_area: look.y_label_area(&TickFormat::for_range(y.0, y.1, Y_TICKS), y.0, y.1),
            x_desc: x_desc && !plot.x_label.is_empty(),
        })
    }
}

/// Creates the PNG, fills it white, runs `draw` and writes the file. When drawing or writing
/// fails, the partial file is removed, so an error never leaves a figure behind.
pub(crate) fn render_png(
    path: &Path,
    width: u32,
    height: u32,
    draw: impl FnOnce(&Area<'_>) -> Result<()>,
) -> Result<()> {
    let result = {
        let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(draw_err)
            .and_then(|()| draw(&root))
            .and_then(|()| root.present().map_err(draw_err))
        // Dropping the backend here writes whatever was drawn; it is removed below on error.
    };
    if result.is_err() {
        let _ = std::fs::remove_file(path);
    }
    result
}

/// Draws one line plot into `area` within `frame`.
fn draw_line_plot(area: &Area<'_>, plot: &LinePlot, frame: &Frame, look: &Look) -> Result<()> {
    let window = frame.window;
    let (x, y) = ((window.x0, window.x1), (window.y0, window.y1));
    let x_desc = frame.x_desc;
    let x_fmt = TickFormat::for_range(x.0, x.1, X_TICKS);
    let y_fmt = TickFormat::for_range(y.0, y.1, Y_TICKS);
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(look.px(12.0))
        .margin_right(look.px(28.0))
        .x_label_area_size(look.x_label_area(x_desc))
        .y_label_area_size(frame.y_area);
    if look.text && !plot.title.is_empty() {
        builder.caption(&plot.title, look.font(TITLE_PX));
    }
    let mut chart = builder
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(draw_err)?;

    let x_label = |v: &f64| x_fmt.format(*v);
    let y_label = |v: &f64| y_fmt.format(*v);
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(X_TICKS)
        .y_labels(Y_TICKS)
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style(look.font(LABEL_PX))
        .axis_desc_style(look.font(DESC_PX))
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .axis_style(BLACK.mix(0.8));
    if look.text {
        if x_desc {
            mesh.x_desc(plot.x_label.as_str());
        }
        if !plot.y_label.is_empty() {
            mesh.y_desc(plot.y_label.as_str());
        }
    }
    mesh.draw().map_err(draw_err)?;

    draw_bands(&mut chart, &plot.bands, window, look)?;
    draw_markers(&mut chart, &plot.vertical_markers, window, look)?;
    draw_series(&mut chart, &plot.series, window, look, false)?;
    let labelled = plot.series.iter().any(|s| !s.label.is_empty())
        || plot.vertical_markers.iter().any(|m| {
            !m.label.is_empty() && m.x.is_finite() && m.x >= window.x0 && m.x <= window.x1
        });
    if labelled {
        draw_legend(&mut chart, plot.legend, look)?;
    }
    Ok(())
}

fn draw_bands<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    bands: &[Band],
    w: Window,
    look: &Look,
) -> Result<()> {
    for (i, band) in bands.iter().enumerate() {
        if !(band.x0.is_finite() && band.x1.is_finite()) {
            continue;
        }
        let lo = band.x0.min(band.x1).max(w.x0);
        let hi = band.x0.max(band.x1).min(w.x1);
        if lo >= hi {
            continue;
        }
        let shade = band_shade(i);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(lo, w.y0), (hi, w.y1)],
                shade.mix(0.2).filled(),
            )))
            .map_err(draw_err)?;
        // A label wider than its band would run into the next one's (a 0.05 s passing stage
        // in a 16 s record): such bands go unlabelled (about 0.6 em per character).
        let (plot_px, _) = chart.plotting_area().dim_in_pixel();
        let band_px = (hi - lo) / (w.x1 - w.x0) * f64::from(plot_px);
        let label_px = f64::from(look.px(0.6 * 13.0)) * band.label.chars().count() as f64
            + f64::from(look.px(10.0));
        let wide_enough = band_px >= label_px;
        if look.text && !band.label.is_empty() && wide_enough {
            let inset = look.px(5.0) as i32;
            let text = EmptyElement::at((lo, w.y1))
                + Text::new(band.label.clone(), (inset, inset), look.font(13.0));
            chart.draw_series(std::iter::once(text)).map_err(draw_err)?;
        }
    }
    Ok(())
}

fn draw_markers<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    markers: &[Marker],
    w: Window,
    look: &Look,
) -> Result<()> {
    const DASHES: usize = 40;
    for marker in markers {
        if !(marker.x.is_finite() && marker.x >= w.x0 && marker.x <= w.x1) {
            continue;
        }
        let colour = series_colour(marker.colour);
        let style = ShapeStyle::from(colour).stroke_width(look.px(1.5));
        let pieces: Vec<Vec<(f64, f64)>> = if marker.dashed {
            let step = (w.y1 - w.y0) / (2 * DASHES) as f64;
            (0..DASHES)
                .map(|k| {
                    let y = w.y0 + 2.0 * k as f64 * step;
                    vec![(marker.x, y), (marker.x, y + step)]
                })
                .collect()
        } else {
            vec![vec![(marker.x, w.y0), (marker.x, w.y1)]]
        };
        draw_thick(chart, &pieces, colour, look.px(1.5), w)?;
        if !marker.label.is_empty() {
            // Two pieces: touching when solid, with a gap when dashed.
            let gap = if marker.dashed { 12 } else { 8 };
            legend_entry(chart)?
                .label(marker.label.clone())
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (8, 0)], style)
                        + PathElement::new(vec![(gap, 0), (20, 0)], style)
                });
        }
    }
    Ok(())
}

/// Draws the series clipped to `w`; with `halo` each line gets a white outline first so it
/// stands out on a heat map.
pub(crate) fn draw_series<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    series: &[LineSeries],
    w: Window,
    look: &Look,
    halo: bool,
) -> Result<()> {
    let width = look.px(2.0);
    for s in series {
        let colour = series_colour(s.colour);
        let style = ShapeStyle::from(colour).stroke_width(width);
        let anno = match s.style {
            SeriesStyle::Points => {
                let radius = look.px(3.0);
                let dots: Vec<(f64, f64)> = s
                    .points
                    .iter()
                    .copied()
                    .filter(|p| is_finite(*p) && inside(*p, w))
                    .collect();
                if halo {
                    chart
                        .draw_series(
                            dots.iter()
                                .map(|&p| Circle::new(p, radius + 1, WHITE.filled())),
                        )
                        .map_err(draw_err)?;
                }
                let anno = chart
                    .draw_series(
                        dots.into_iter()
                            .map(|p| Circle::new(p, radius, style.filled())),
                    )
                    .map_err(draw_err)?;
                if !s.label.is_empty() {
                    anno.label(s.label.clone())
                        .legend(move |(x, y)| Circle::new((x + 10, y), radius, style.filled()));
                }
                continue;
            }
            SeriesStyle::Line | SeriesStyle::Step => {
                let lines = if s.style == SeriesStyle::Step {
                    clip_polyline(&step_points(&s.points), w)
                } else {
                    clip_polyline(&s.points, w)
                };
                if halo {
                    draw_thick(chart, &lines, WHITE, width + 3, w)?;
                }
                draw_thick(chart, &lines, colour, width, w)?;
                legend_entry(chart)?
            }
        };
        if !s.label.is_empty() {
            anno.label(s.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
    }
    Ok(())
}

/// Draws polylines `width` pixels wide as width² one-pixel passes shifted by whole pixels;
/// plotters' own wide lines grow spikes at the joints of short segments.
fn draw_thick<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    lines: &[Vec<(f64, f64)>],
    colour: RGBColor,
    width: u32,
    w: Window,
) -> Result<()> {
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let dx = (w.x1 - w.x0) / f64::from(pw.max(1));
    let dy = (w.y1 - w.y0) / f64::from(ph.max(1));
    let width = width.clamp(1, 16) as i32;
    let half = (width - 1) / 2;
    for i in 0..width {
        for j in 0..width {
            let (ox, oy) = (f64::from(i - half) * dx, f64::from(j - half) * dy);
            chart
                .draw_series(lines.iter().map(|line| {
                    let shifted: Vec<(f64, f64)> =
                        line.iter().map(|&(x, y)| (x + ox, y + oy)).collect();
                    PathElement::new(shifted, colour)
                }))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// An empty series to hang a legend entry on.
fn legend_entry<'c, 'a: 'c, 'b: 'a>(
    chart: &'c mut Chart<'a, 'b>,
) -> Result<&'c mut SeriesAnno<'a, BitMapBackend<'b>>> {
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
        .map_err(draw_err)
}

/// Draws the legend of the labelled series, unless hidden or without text.
pub(crate) fn draw_legend<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    position: LegendPosition,
    look: &Look,
) -> Result<()> {
    let position = match position {
        LegendPosition::Hidden => return Ok(()),
        _ if !look.text => return Ok(()),
        LegendPosition::UpperRight => SeriesLabelPosition::UpperRight,
        LegendPosition::UpperLeft => SeriesLabelPosition::UpperLeft,
        LegendPosition::LowerRight => SeriesLabelPosition::LowerRight,
        LegendPosition::LowerLeft => SeriesLabelPosition::LowerLeft,
    };
    chart
        .configure_series_labels()
        .position(position)
        .margin(look.px(10.0))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(look.font(14.0))
        .draw()
        .map_err(draw_err)
}

/// Points of a step-after curve: each value held until the next x. A non-finite point stays
/// in place and breaks the curve.
fn step_points(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * points.len());
    for (i, &p) in points.iter().enumerate() {
        if i > 0 {
            let prev = points[i - 1];
            if is_finite(prev) && is_finite(p) {
                out.push((p.0, prev.1));
            }
        }
        out.push(p);
    }
    out
}

/// Splits a polyline into the pieces inside `w`; non-finite points break it.
pub(crate) fn clip_polyline(points: &[(f64, f64)], w: Window) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    fn flush(current: &mut Vec<(f64, f64)>, out: &mut Vec<Vec<(f64, f64)>>) {
        if current.len() >= 2 {
            out.push(std::mem::take(current));
        } else {
            current.clear();
        }
    }
    for pair in points.windows(2) {
        let (p, q) = (pair[0], pair[1]);
        if !(is_finite(p) && is_finite(q)) {
            flush(&mut current, &mut out);
            continue;
        }
        match clip_segment(p, q, w) {
            None => flush(&mut current, &mut out),
            Some((a, b, start_clipped, end_clipped)) => {
                if start_clipped || current.is_empty() {
                    flush(&mut current, &mut out);
                    current.push(a);
                }
                current.push(b);
                if end_clipped {
                    flush(&mut current, &mut out);
                }
            }
        }
    }
    flush(&mut current, &mut out);
    out
}

/// Liang–Barsky clipping of the segment `p`–`q` to `w`: the visible part and whether its start
/// and end were moved.
type Clipped = ((f64, f64), (f64, f64), bool, bool);
fn clip_segment(p: (f64, f64), q: (f64, f64), w: Window) -> Option<Clipped> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (pk, qk) in [
        (-dx, p.0 - w.x0),
        (dx, w.x1 - p.0),
        (-dy, p.1 - w.y0),
        (dy, w.y1 - p.1),
    ] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let t = qk / pk;
            if pk < 0.0 {
                if t > t1 {
                    return None;
                }
                t0 = t0.max(t);
            } else {
                if t < t0 {
                    return None;
                }
                t1 = t1.min(t);
            }
        }
    }
    let at = |t: f64| {
        if t == 0.0 {
            p
        } else if t == 1.0 {
            q
        } else {
            (p.0 + t * dx, p.1 + t * dy)
        }
    };
    Some((at(t0), at(t1), t0 > 0.0, t1 < 1.0))
}

fn is_finite(p: (f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

fn inside(p: (f64, f64), w: Window) -> bool {
    p.0 >= w.x0 && p.0 <= w.x1 && p.1 >= w.y0 && p.1 <= w.y1
}

/// Smallest and largest finite value, if any.
pub(crate) fn bounds(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((f64::min(lo, v), f64::max(hi, v))),
        })
}

/// Widens an empty or vanishingly thin range so an axis can be drawn over it.
pub(crate) fn widen_degenerate(lo: f64, hi: f64) -> (f64, f64) {
    let magnitude = lo.abs().max(hi.abs());
    if hi > lo && hi - lo > 1e-9 * magnitude {
        return (lo, hi);
    }
    let half = if magnitude > 0.0 {
        0.05 * magnitude
    } else {
        1.0
    };
    (lo.min(hi) - half, lo.max(hi) + half)
}

/// The range widened if degenerate and padded by the 5 % margin on each side.
fn padded((lo, hi): (f64, f64)) -> Result<(f64, f64)> {
    let (lo, hi) = widen_degenerate(lo, hi);
    let pad = MARGIN * (hi - lo);
    let range = (lo - pad, hi + pad);
    if range.0.is_finite() && range.1.is_finite() {
        Ok(range)
    } else {
        Err(anyhow!("the data range {lo:e}..{hi:e} is too wide to plot"))
    }
}

/// A range given by the caller, which must be finite and increasing.
fn checked_range((lo, hi): (f64, f64), name: &str) -> Result<(f64, f64)> {
    if lo.is_finite() && hi.is_finite() && hi > lo {
        Ok((lo, hi))
    } else {
        bail!("{name} ({lo}, {hi}) must be finite and increasing")
    }
}

/// Checks the file name and the image size before anything is drawn.
pub(crate) fn check_target(path: &Path, width: u32, height: u32) -> Result<()> {
    let png = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if !png {
        bail!("the figure file name must end in .png");
    }
    for (name, side) in [("width", width), ("height", height)] {
        if !(MIN_SIDE_PX..=MAX_SIDE_PX).contains(&side) {
            bail!("image {name} {side} px is outside {MIN_SIDE_PX}..={MAX_SIDE_PX} px");
        }
    }
    Ok(())
}

/// Turns a plotters error (whose type is generic over the backend) into an `anyhow` error.
pub(crate) fn draw_err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("drawing failed: {e}")
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::path::PathBuf;

    /// A fresh directory for one test's files under the system temp dir.
    pub(crate) fn test_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("catenary-output-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Checks the PNG signature and returns the IHDR width and height (bytes 16..24).
    pub(crate) fn png_size(path: &Path) -> (u32, u32) {
        let bytes = std::fs::read(path).unwrap();
        assert!(
            bytes.len() > 5_000,
            "{} is only {} bytes",
            path.display(),
            bytes.len()
        );
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
        assert_eq!(&bytes[12..16], b"IHDR");
        let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
        (be(&bytes[16..20]), be(&bytes[20..24]))
    }

    /// A plot exercising every element: three styles, NaN gaps, an empty series, markers, bands.
    pub(crate) fn response_plot() -> LinePlot {
        let t: Vec<f64> = (0..=400).map(|i| f64::from(i) * 0.01).collect();
        let uplift: Vec<(f64, f64)> = t
            .iter()
            .map(|&t| {
                let y = if (2.0..2.1).contains(&t) {
                    f64::NAN
                } else {
                    0.05 * (1.0 - (-t).exp()) + 0.01 * (7.0 * t).sin()
                };
                (t, y)
            })
            .collect();
        let measured = t
            .iter()
            .step_by(20)
            .map(|&t| (t, 0.05 * (1.0 - (-t).exp())))
            .collect();
        let command = (0..=8)
            .map(|i| (f64::from(i) * 0.5, 0.01 * f64::from(i % 4)))
            .collect();
        LinePlot {
            series: vec![
                LineSeries::line("uplift", uplift, 0),
                LineSeries::points("measured", measured, 1),
                LineSeries::step("command", command, 2),
                LineSeries::line("empty", Vec::new(), 3),
            ],
            vertical_markers: vec![
                Marker {
                    x: 1.0,
                    label: "contact".into(),
                    colour: 3,
                    dashed: true,
                },
                Marker {
                    x: 3.0,
                    label: "release".into(),
                    colour: 4,
                    dashed: false,
                },
                Marker {
                    x: 99.0,
                    label: "off the axes".into(),
                    colour: 5,
                    dashed: false,
                },
            ],
            bands: vec![
                Band {
                    x0: 0.0,
                    x1: 1.0,
                    label: "approach".into(),
                },
                Band {
                    x0: 1.0,
                    x1: 3.0,
                    label: "contact".into(),
                },
                Band {
                    x0: 3.0,
                    x1: 10.0,
                    label: "release".into(),
                },
            ],
            ..LinePlot::new("Pantograph uplift", "time t [s]", "uplift [m]")
        }
    }

    #[test]
    fn line_plot_is_written_with_the_requested_size() {
        let path = test_dir("line").join("uplift.png");
        response_plot().write_png(&path, 900, 500).unwrap();
        assert_eq!(png_size(&path), (900, 500));
    }

    #[test]
    fn line_plot_without_fonts_is_still_written() {
        let path = test_dir("no-text").join("uplift.png");
        response_plot()
            .write_png_with(&path, 640, 400, false)
            .unwrap();
        assert_eq!(png_size(&path), (640, 400));
    }

    /// Run by `missing_system_fonts_give_figures_without_text` in a child process whose
    /// fontconfig sees no fonts.
    #[test]
    #[ignore = "run as a child process by missing_system_fonts_give_figures_without_text"]
    fn fontless_child() {
        assert!(!text_available(), "fontconfig still found a font");
        let path = PathBuf::from(std::env::var_os("CATENARY_TEST_PNG").unwrap());
        response_plot().write_png(&path, 640, 400).unwrap();
    }

    #[test]
    fn missing_system_fonts_give_figures_without_text() {
        let dir = test_dir("fontless");
        let config = dir.join("fonts.conf");
        std::fs::write(
            &config,
            "<?xml version=\"1.0\"?>\n<fontconfig></fontconfig>\n",
        )
        .unwrap();
        let png = dir.join("uplift.png");
        let out = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "cli::output::plot::tests::fontless_child",
                "--ignored",
                "--nocapture",
            ])
            .env("FONTCONFIG_FILE", &config)
            .env("CATENARY_TEST_PNG", &png)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "{}{stderr}",
            String::from_utf8_lossy(&out.stdout)
        );
        assert!(stderr.contains("no usable system font"), "{stderr}");
        assert_eq!(png_size(&png), (640, 400));
    }

    #[test]
    fn empty_and_all_nan_plots_are_written() {
        let dir = test_dir("empty");
        LinePlot::new("nothing", "x", "y")
            .write_png(&dir.join("empty.png"), 400, 300)
            .unwrap();
        let nan = LinePlot {
            series: vec![LineSeries::line("nan", vec![(f64::NAN, 1.0); 3], 0)],
            ..LinePlot::new("", "", "")
        };
        nan.write_png(&dir.join("nan.png"), 400, 300).unwrap();
        assert!(dir.join("nan.png").exists());
    }

    #[test]
    fn multi_panel_stacks_panels_in_one_image() {
        let dir = test_dir("multi");
        let path = dir.join("shared.png");
        let top = response_plot();
        let velocity = LinePlot {
            series: vec![LineSeries::line(
                "uplift velocity",
                (0..200)
                    .map(|i| {
                        (
                            f64::from(i) * 0.02,
                            0.07 * (7.0 * f64::from(i) * 0.02).cos(),
                        )
                    })
                    .collect(),
                1,
            )],
            ..LinePlot::new("", "time t [s]", "velocity [m/s]")
        };
        let figure = MultiPanel {
            title: "Uplift and uplift velocity".into(),
            panels: vec![top, velocity],
            shared_x: true,
        };
        figure.write_png(&path, 900, 800).unwrap();
        assert_eq!(png_size(&path), (900, 800));
        let independent = MultiPanel {
            shared_x: false,
            ..figure
        };
        let path = dir.join("independent.png");
        independent.write_png(&path, 700, 700).unwrap();
        assert_eq!(png_size(&path), (700, 700));
    }

    #[test]
    fn bad_targets_and_ranges_are_errors_naming_the_problem() {
        let dir = test_dir("bad");
        let plot = response_plot();
        let e = plot.write_png(&dir.join("a.svg"), 400, 300).unwrap_err();
        assert!(format!("{e:#}").contains(".png"), "{e:#}");
        let e = plot.write_png(&dir.join("a.png"), 4, 300).unwrap_err();
        assert!(format!("{e:#}").contains("width"), "{e:#}");
        let bad = LinePlot {
            y_range: Some((1.0, 1.0)),
            ..plot
        };
        let e = bad.write_png(&dir.join("a.png"), 400, 300).unwrap_err();
        assert!(format!("{e:#}").contains("y_range"), "{e:#}");
        assert!(!dir.join("a.png").exists(), "an error left a file behind");
        let e = MultiPanel::default()
            .write_png(&dir.join("m.png"), 400, 300)
            .unwrap_err();
        assert!(format!("{e:#}").contains("panel"), "{e:#}");
        let missing = dir.join("no-such-dir").join("a.png");
        assert!(response_plot().write_png(&missing, 400, 300).is_err());
    }

    #[test]
    fn autoscale_adds_five_percent_and_honours_fixed_ranges() {
        let plot = LinePlot {
            series: vec![LineSeries::line("", vec![(0.0, -1.0), (10.0, 3.0)], 0)],
            ..LinePlot::default()
        };
        let x = plot.x_extent().unwrap();
        assert!(
            (x.0 + 0.5).abs() < 1e-12 && (x.1 - 10.5).abs() < 1e-12,
            "{x:?}"
        );
        let y = plot.y_extent(x).unwrap();
        assert!(
            (y.0 + 1.2).abs() < 1e-12 && (y.1 - 3.2).abs() < 1e-12,
            "{y:?}"
        );
        let fixed = LinePlot {
            y_range: Some((-5.0, 5.0)),
            ..plot
        };
        assert_eq!(fixed.y_extent(x).unwrap(), (-5.0, 5.0));
        let flat = widen_degenerate(2.0, 2.0);
        assert!(flat.0 < 2.0 && flat.1 > 2.0);
    }

    #[test]
    fn clipping_keeps_the_inside_and_breaks_at_nan() {
        let w = Window {
            x0: 0.0,
            x1: 1.0,
            y0: 0.0,
            y1: 1.0,
        };
        let pieces = clip_polyline(
            &[
                (0.5, 0.5),
                (0.5, 2.0),
                (0.7, 0.5),
                (0.8, 0.5),
                (f64::NAN, 0.0),
                (0.1, 0.1),
                (0.2, 0.2),
            ],
            w,
        );
        assert_eq!(pieces.len(), 3, "{pieces:?}");
        assert_eq!(pieces[0], vec![(0.5, 0.5), (0.5, 1.0)]);
        assert_eq!(pieces[1].len(), 3);
        assert!((pieces[1][0].1 - 1.0).abs() < 1e-12);
        assert_eq!(pieces[2], vec![(0.1, 0.1), (0.2, 0.2)]);
        assert!(clip_polyline(&[(2.0, 2.0), (3.0, 3.0)], w).is_empty());
    }

    #[test]
    fn step_holds_each_value_until_the_next_x() {
        assert_eq!(
            step_points(&[(0.0, 1.0), (1.0, 2.0), (2.0, 0.0)]),
            vec![(0.0, 1.0), (1.0, 1.0), (1.0, 2.0), (2.0, 2.0), (2.0, 0.0)]
        );
    }

    #[test]
    fn tick_labels_are_short_and_switch_to_scientific() {
        let f = TickFormat::for_range(0.0, 1.0, 10);
        assert_eq!(f.format(0.30000000000000004), "0.3");
        assert_eq!(f.format(-1e-17), "0");
        let small = TickFormat::for_range(0.0, 2e-4, 10);
        assert_eq!(small.format(1.5e-4), "1.5e-4");
        let big = TickFormat::for_range(0.0, 3e6, 10);
        assert_eq!(big.format(2.5e6), "2.5e6");
        assert_eq!(TickFormat::for_range(0.0, 100.0, 10).format(40.0), "40");
    }
}
