//! Heat maps of a field over a grid, with a colour bar and overlay lines, written as PNG.
//!
//! The field is resampled to the pixel grid: each pixel shows the mean of the cells whose centres
//! fall in it (or the cell under it when the grid is coarser than the pixels), so a 400 × 2000 grid
//! costs one pass over the cells plus one over the pixels.

use std::ops::Range;
use std::path::Path;

use anyhow::{Context, Result, bail};
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::colour::ColourScale;
use super::plot::{
    Area, DESC_PX, LABEL_PX, LegendPosition, LineSeries, Look, TITLE_PX, TickFormat, Window,
    check_target, draw_err, draw_legend, draw_series, render_png, text_available,
};

/// Number of colour steps drawn in the colour bar.
const BAR_STEPS: usize = 256;
/// Number of labels requested on the colour bar.
const BAR_TICKS: usize = 8;

/// A field `z(x, y)` on a rectilinear grid, drawn as a heat map with a colour bar.
///
/// The colour map is blue–white–red, symmetric about zero, when the finite values of `z` have
/// both signs, and viridis over their range otherwise. Non-finite values are grey.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContourPlot {
    /// Caption above the figure; may be empty.
    pub title: String,
    /// X axis description, with its unit.
    pub x_label: String,
    /// Y axis description, with its unit.
    pub y_label: String,
    /// Cell centres along x, strictly increasing.
    pub x: Vec<f64>,
    /// Cell centres along y, strictly increasing.
    pub y: Vec<f64>,
    /// Values, row-major: `z[iy * x.len() + ix]`, `y.len()` rows of `x.len()` columns.
    pub z: Vec<f64>,
    /// Colour bar description, with the unit of `z`.
    pub colour_label: String,
    /// Lines drawn on top (e.g. the force trajectory), each with a white outline.
    pub overlay_lines: Vec<LineSeries>,
    /// Legend placement for labelled overlay lines.
    pub legend: LegendPosition,
}

impl ContourPlot {
    /// Writes the heat map as a PNG of `width` × `height` pixels; the axes span the cells' outer
    /// edges (half a spacing beyond the first and last centre).
    ///
    /// # Errors
    /// `x` or `y` is empty, not finite or not strictly increasing, `z` does not hold
    /// `x.len() × y.len()` values, the path does not end in `.png`, the size is outside
    /// 32–16384 px, or drawing or writing fails. Without a usable system font the figure is
    /// written without text.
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
            self.check_grid()?;
            let look = Look::new(width, text);
            render_png(path, width, height, |root| self.draw(root, width, &look))
        };
        render().with_context(|| format!("writing figure {}", path.display()))
    }

    fn check_grid(&self) -> Result<()> {
        for (name, axis) in [("x", &self.x), ("y", &self.y)] {
            if axis.is_empty() {
                bail!("the contour plot's {name} axis has no values");
            }
            if let Some(i) = axis.iter().position(|v| !v.is_finite()) {
                bail!("{name}[{i}] = {} is not finite", axis[i]);
            }
            if let Some(i) = axis.windows(2).position(|w| w[1] <= w[0]) {
                bail!(
                    "{name} must be strictly increasing, but {name}[{}] = {} follows {name}[{i}] = {}",
                    i + 1,
                    axis[i + 1],
                    axis[i]
                );
            }
        }
        let cells = self.x.len() * self.y.len();
        if self.z.len() != cells {
            bail!(
                "z has {} values, expected {} rows (y) × {} columns (x) = {cells}",
                self.z.len(),
                self.y.len(),
                self.x.len()
            );
        }
        Ok(())
    }

    fn draw(&self, root: &Area<'_>, width: u32, look: &Look) -> Result<()> {
        let body = if look.text && !self.title.is_empty() {
            root.titled(&self.title, look.font(TITLE_PX))
                .map_err(draw_err)?
        } else {
            root.clone()
        };
        let bar_width = look.px(if look.text { 130.0 } else { 50.0 });
        let (main, bar) = body.split_horizontally(width.saturating_sub(bar_width));

        let x_edges = cell_edges(&self.x);
        let y_edges = cell_edges(&self.y);
        let window = Window {
            x0: x_edges[0],
            x1: x_edges[x_edges.len() - 1],
            y0: y_edges[0],
            y1: y_edges[y_edges.len() - 1],
        };
        let x_fmt = TickFormat::for_range(window.x0, window.x1, 10);
        let y_fmt = TickFormat::for_range(window.y0, window.y1, 8);
        let mut chart = ChartBuilder::on(&main)
            .margin(look.px(12.0))
            .x_label_area_size(look.x_label_area(!self.x_label.is_empty()))
            .y_label_area_size(look.y_label_area(&y_fmt, window.y0, window.y1))
            .build_cartesian_2d(window.x0..window.x1, window.y0..window.y1)
            .map_err(draw_err)?;

        let scale = ColourScale::for_values(&self.z);
        let (columns, rows) = chart.plotting_area().get_pixel_range();
        self.draw_cells(root, &scale, &x_edges, &y_edges, columns, rows.clone())?;

        let x_label = |v: &f64| x_fmt.format(*v);
        let y_label = |v: &f64| y_fmt.format(*v);
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh()
            .x_labels(10)
            .y_labels(8)
            .x_label_formatter(&x_label)
            .y_label_formatter(&y_label)
            .label_style(look.font(LABEL_PX))
            .axis_desc_style(look.font(DESC_PX))
            .axis_style(BLACK.mix(0.8));
        if look.text {
            if !self.x_label.is_empty() {
                mesh.x_desc(self.x_label.as_str());
            }
            if !self.y_label.is_empty() {
                mesh.y_desc(self.y_label.as_str());
            }
        }
        mesh.draw().map_err(draw_err)?;

        draw_series(&mut chart, &self.overlay_lines, window, look, true)?;
        if self.overlay_lines.iter().any(|s| !s.label.is_empty()) {
            draw_legend(&mut chart, self.legend, look)?;
        }
        self.draw_colour_bar(&bar, &scale, rows, look)
    }

    /// Paints every pixel of the plotting area with the mean of the cells it covers.
    fn draw_cells(
        &self,
        root: &Area<'_>,
        scale: &ColourScale,
        x_edges: &[f64],
        y_edges: &[f64],
        columns: Range<i32>,
        rows: Range<i32>,
    ) -> Result<()> {
        let (lo_x, hi_x) = (x_edges[0], x_edges[x_edges.len() - 1]);
        let (lo_y, hi_y) = (y_edges[0], y_edges[y_edges.len() - 1]);
        let cols = pixel_cells(&self.x, x_edges, columns.len(), lo_x, hi_x, false);
        let rws = pixel_cells(&self.y, y_edges, rows.len(), lo_y, hi_y, true);
        let nx = self.x.len();
        for (py, iy) in rows.zip(&rws) {
            for (px, ix) in columns.clone().zip(&cols) {
                let (mut sum, mut count) = (0.0, 0_u32);
                for row in self.z[iy.start * nx..iy.end * nx].chunks_exact(nx) {
                    for &v in &row[ix.clone()] {
                        if v.is_finite() {
                            sum += v;
                            count += 1;
                        }
                    }
                }
                let value = if count > 0 {
                    sum / f64::from(count)
                } else {
                    f64::NAN
                };
                root.draw_pixel((px, py), &scale.colour(value))
                    .map_err(draw_err)?;
            }
        }
        Ok(())
    }

    /// The colour bar, aligned with the plotting area rows `rows` of the heat map.
    fn draw_colour_bar(
        &self,
        bar: &Area<'_>,
        scale: &ColourScale,
        rows: Range<i32>,
        look: &Look,
    ) -> Result<()> {
        let (lo, hi) = scale.range();
        let top = bar.get_base_pixel().1;
        let height = bar.dim_in_pixel().1 as i32;
        let fmt = TickFormat::for_range(lo, hi, BAR_TICKS);
        let labels = if look.text {
            look.y_label_area(&fmt, lo, hi)
        } else {
            look.px(5.0)
        };
        let mut chart = ChartBuilder::on(bar)
            .margin_top((rows.start - top).max(0) as u32)
            .margin_bottom((top + height - rows.end).max(0) as u32)
            .margin_left(look.px(14.0))
            .margin_right(look.px(4.0))
            .right_y_label_area_size(labels)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(draw_err)?;
        let step = (hi - lo) / BAR_STEPS as f64;
        chart
            .draw_series((0..BAR_STEPS).map(|k| {
                let v0 = lo + k as f64 * step;
                let v1 = if k + 1 == BAR_STEPS { hi } else { v0 + step };
                Rectangle::new(
                    [(0.0, v0), (1.0, v1)],
                    scale.colour(0.5 * (v0 + v1)).filled(),
                )
            }))
            .map_err(draw_err)?;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, lo), (1.0, hi)],
                BLACK.mix(0.8).stroke_width(1),
            )))
            .map_err(draw_err)?;
        // Ticks and labels are drawn here rather than by plotters' mesh, whose right-axis tick
        // sits so close to its label that it reads as a minus sign.
        let tick = look.px(4.0) as i32;
        let gap = tick + look.px(5.0) as i32;
        let ticks = RangedCoordf64::from(lo..hi).key_points(BAR_TICKS);
        let label_style = look.font(LABEL_PX).pos(Pos::new(HPos::Left, VPos::Center));
        chart
            .draw_series(ticks.into_iter().map(|v| {
                EmptyElement::at((1.0, v))
                    + PathElement::new(vec![(0, 0), (tick, 0)], BLACK.mix(0.8))
                    + Text::new(fmt.format(v), (gap, 0), label_style.clone())
            }))
            .map_err(draw_err)?;
        if look.text && !self.colour_label.is_empty() {
            let (x1, _) = bar.dim_in_pixel();
            let middle = (rows.start + rows.end) / 2 - top;
            let style = look
                .font(DESC_PX)
                .transform(FontTransform::Rotate90)
                .pos(Pos::new(HPos::Center, VPos::Top));
            bar.draw_text(
                &self.colour_label,
                &style,
                (x1 as i32 - look.px(4.0) as i32, middle),
            )
            .map_err(draw_err)?;
        }
        Ok(())
    }
}

/// Cell boundaries: midpoints between centres, and half a spacing beyond the ends (±0.5 for a
/// single centre). `centres` is non-empty and strictly increasing.
fn cell_edges(centres: &[f64]) -> Vec<f64> {
    let n = centres.len();
    if n == 1 {
        return vec![centres[0] - 0.5, centres[0] + 0.5];
    }
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(centres[0] - 0.5 * (centres[1] - centres[0]));
    edges.extend(centres.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    edges.push(centres[n - 1] + 0.5 * (centres[n - 1] - centres[n - 2]));
    edges
}

/// For each of `pixels` equal pixel intervals over `lo..hi` (top-down when `descending`), the
/// range of cells whose centres fall in it, or the one cell under its middle when none does.
fn pixel_cells(
    centres: &[f64],
    edges: &[f64],
    pixels: usize,
    lo: f64,
    hi: f64,
    descending: bool,
) -> Vec<Range<usize>> {
    let span = hi - lo;
    let last = centres.len() - 1;
    (0..pixels)
        .map(|p| {
            let k = if descending { pixels - 1 - p } else { p };
            let a = lo + span * k as f64 / pixels as f64;
            let b = lo + span * (k + 1) as f64 / pixels as f64;
            let first = centres.partition_point(|&c| c < a);
            let end = centres.partition_point(|&c| c < b);
            if first < end {
                first..end
            } else {
                let mid = 0.5 * (a + b);
                let cell = edges
                    .partition_point(|&e| e <= mid)
                    .saturating_sub(1)
                    .min(last);
                cell..cell + 1
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::plot::tests::{png_size, test_dir};
    use super::*;

    /// A travelling wave field over position × time with a force trajectory on top.
    fn wave(nx: usize, ny: usize, offset: f64) -> ContourPlot {
        let x: Vec<f64> = (0..nx).map(|i| i as f64 * 100.0 / nx as f64).collect();
        let y: Vec<f64> = (0..ny).map(|j| j as f64 * 2.0 / ny as f64).collect();
        let mut z = Vec::with_capacity(nx * ny);
        for &t in &y {
            for &s in &x {
                z.push(offset + 0.05 * ((s - 40.0 * t) * 0.3).sin() * (-0.02 * s).exp());
            }
        }
        let trajectory = y.iter().map(|&t| (40.0 * t, t)).collect();
        ContourPlot {
            title: "Contact-wire uplift".into(),
            x_label: "position along the line [m]".into(),
            y_label: "time t [s]".into(),
            x,
            y,
            z,
            colour_label: "uplift [m]".into(),
            overlay_lines: vec![LineSeries::line("pantograph", trajectory, 7)],
            ..ContourPlot::default()
        }
    }

    #[test]
    fn both_sign_field_is_written_with_a_diverging_map() {
        let path = test_dir("contour-div").join("field.png");
        let plot = wave(300, 120, 0.0);
        assert!(matches!(
            ColourScale::for_values(&plot.z),
            ColourScale::Diverging { .. }
        ));
        plot.write_png(&path, 1000, 600).unwrap();
        assert_eq!(png_size(&path), (1000, 600));
    }

    #[test]
    fn one_sign_field_is_written_with_a_sequential_map() {
        let path = test_dir("contour-seq").join("field.png");
        let plot = wave(80, 50, 0.2);
        assert!(matches!(
            ColourScale::for_values(&plot.z),
            ColourScale::Sequential { .. }
        ));
        plot.write_png(&path, 800, 500).unwrap();
        assert_eq!(png_size(&path), (800, 500));
    }

    #[test]
    fn large_grid_is_resampled_to_the_pixels() {
        let path = test_dir("contour-large").join("field.png");
        let mut plot = wave(2000, 400, 0.0);
        plot.z[5] = f64::NAN;
        plot.write_png(&path, 1000, 600).unwrap();
        assert_eq!(png_size(&path), (1000, 600));
    }

    #[test]
    fn contour_without_fonts_is_still_written() {
        let path = test_dir("contour-no-text").join("field.png");
        wave(60, 40, 0.0)
            .write_png_with(&path, 600, 400, false)
            .unwrap();
        assert_eq!(png_size(&path), (600, 400));
    }

    #[test]
    fn malformed_grids_are_errors_naming_the_axis() {
        let dir = test_dir("contour-bad");
        let mut plot = wave(10, 5, 0.0);
        plot.z.pop();
        let e = plot.write_png(&dir.join("a.png"), 400, 300).unwrap_err();
        assert!(format!("{e:#}").contains("z has 49 values"), "{e:#}");
        let mut plot = wave(10, 5, 0.0);
        plot.y[3] = plot.y[2];
        let e = plot.write_png(&dir.join("a.png"), 400, 300).unwrap_err();
        assert!(
            format!("{e:#}").contains("y must be strictly increasing"),
            "{e:#}"
        );
        let empty = ContourPlot::default();
        assert!(empty.write_png(&dir.join("a.png"), 400, 300).is_err());
    }

    #[test]
    fn pixels_average_fine_cells_and_pick_coarse_ones() {
        let centres = [0.5, 1.5, 2.5, 3.5];
        let edges = cell_edges(&centres);
        assert_eq!(edges, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(
            pixel_cells(&centres, &edges, 2, 0.0, 4.0, false),
            vec![0..2, 2..4]
        );
        assert_eq!(
            pixel_cells(&centres, &edges, 8, 0.0, 4.0, true)[..2],
            [3..4, 3..4]
        );
        assert_eq!(cell_edges(&[2.0]), vec![1.5, 2.5]);
    }
}
