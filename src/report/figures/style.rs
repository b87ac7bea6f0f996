//! The visual vocabulary shared by the figures: a colour-blind-safe palette, marker
//! shapes that stay distinct in greyscale, the canvas and the legend.

use plotters::coord::Shift;
use plotters::element::{ComposedElement, DashedPathElement};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
pub type Drawn<T> = Result<T, Box<dyn std::error::Error>>;
pub type PlaneChart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// A chart of the breadboard plane in N (mm) with its mesh drawn, as Figs. 1 and 4 use it.
pub fn breadboard_chart<'a, 'b>(area: &'a Area<'b>, x: std::ops::Range<f64>, y: std::ops::Range<f64>) -> Drawn<PlaneChart<'a, 'b>> {
    let mut chart = ChartBuilder::on(area).margin(10).x_label_area_size(40).y_label_area_size(56).build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .bold_line_style(LIGHT_GREY)
        .x_label_formatter(&|v: &f64| format!("{v:.0}"))
        .y_label_formatter(&|v: &f64| format!("{v:.0}"))
        .x_desc("x in N (mm)")
        .y_desc("y in N (mm)")
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .draw()?;
    Ok(chart)
}

pub const FONT: &str = "sans-serif";

/// Okabe-Ito colours, ordered so neighbours differ in lightness too.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

pub fn colour(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

pub const GREY: RGBColor = RGBColor(150, 150, 150);
pub const LIGHT_GREY: RGBColor = RGBColor(225, 225, 225);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
    Cross,
    Plus,
    Star,
}

const SHAPES: [Shape; 8] = [Shape::Circle, Shape::Square, Shape::TriangleUp, Shape::Diamond, Shape::TriangleDown, Shape::Cross, Shape::Plus, Shape::Star];

/// A marker shape per series; past the eighth series the shapes repeat hollow.
pub fn shape(index: usize) -> (Shape, bool) {
    (SHAPES[index % SHAPES.len()], (index / SHAPES.len()).is_multiple_of(2))
}

/// Vertices of a star with `points` tips around the origin (pixels).
fn star_vertices(radius: i32, points: usize) -> Vec<(i32, i32)> {
    (0..2 * points)
        .map(|i| {
            let r = if i % 2 == 0 { radius as f64 } else { radius as f64 * 0.45 };
            let angle = std::f64::consts::PI * (i as f64 / points as f64) - std::f64::consts::FRAC_PI_2;
            ((r * angle.cos()).round() as i32, (r * angle.sin()).round() as i32)
        })
        .collect()
}

/// The outline of a shape around the origin (pixels); open shapes are one stroked path.
fn outline(shape: Shape, s: i32) -> (Vec<(i32, i32)>, bool) {
    match shape {
        Shape::Circle => {
            let r = s as f64 + 0.5;
            let points = (0..16)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / 16.0;
                    ((r * a.cos()).round() as i32, (r * a.sin()).round() as i32)
                })
                .collect();
            (points, true)
        }
        Shape::Square => (vec![(-s, -s), (s, -s), (s, s), (-s, s)], true),
        Shape::TriangleUp => (vec![(0, -s - 1), (s + 1, s), (-s - 1, s)], true),
        Shape::TriangleDown => (vec![(0, s + 1), (s + 1, -s), (-s - 1, -s)], true),
        Shape::Diamond => (vec![(0, -s - 1), (s + 1, 0), (0, s + 1), (-s - 1, 0)], true),
        Shape::Star => (star_vertices(s + 2, 5), true),
        // Through the centre and back, so one path draws both strokes.
        Shape::Cross => (vec![(-s, -s), (s, s), (0, 0), (-s, s), (s, -s)], false),
        Shape::Plus => (vec![(-s - 1, 0), (s + 1, 0), (0, 0), (0, -s - 1), (0, s + 1)], false),
    }
}

/// Every marker is a filled outline and a stroked path around an anchor point.
pub type Marker<C, DB> = ComposedElement<C, DB, Polygon<(i32, i32)>, PathElement<(i32, i32)>>;

/// A marker centred on `at`, `size` its half-width in pixels.
pub fn marker<C, DB: DrawingBackend>(shape: Shape, at: C, size: i32, colour: RGBColor, filled: bool) -> Marker<C, DB> {
    let (mut points, closed) = outline(shape, size);
    let fill = if filled && closed { colour.filled() } else { colour.mix(0.0).filled() };
    let area = Polygon::new(points.clone(), fill);
    if closed {
        points.push(points[0]);
    }
    // Open shapes are strokes only: thin strokes would vanish beside the filled ones.
    let stroke = colour.stroke_width(if filled && closed { 1 } else { 2 });
    EmptyElement::at(at) + area + PathElement::new(points, stroke)
}

/// An SVG canvas of `width` x `height` pixels, white, drawn by `draw`.
pub fn canvas(width: u32, height: u32, draw: impl FnOnce(&Area) -> Drawn<()>) -> Drawn<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(svg)
}

pub fn text_style(size: u32, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).pos(Pos::new(h, v))
}

pub fn bold_text_style(size: u32, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle::from((FONT, size, FontStyle::Bold).into_font()).pos(Pos::new(h, v))
}

/// What a legend entry shows beside its text.
#[derive(Debug, Clone)]
pub enum Glyph {
    Marker {
        shape: Shape,
        colour: RGBColor,
        filled: bool,
        size: i32,
    },
    Line {
        colour: RGBColor,
        dash: Option<(u32, u32)>,
    },
    /// A ring with its marker on it, as Fig. 1 rings training sites.
    Ring {
        shape: Shape,
        colour: RGBColor,
        filled: bool,
        angle: f64,
    },
    Bar {
        fill: RGBColor,
    },
    Tick,
}

pub struct LegendEntry {
    pub glyph: Glyph,
    pub text: String,
}

/// Breaks `text` into lines of at most `width` characters at spaces.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split_whitespace() {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// A legend drawn down `area` from its top-left corner, entries wrapped to fit.
pub fn legend(area: &Area, heading: &str, entries: &[LegendEntry]) -> Drawn<()> {
    let (width, _) = area.dim_in_pixel();
    let chars_per_line = ((width.saturating_sub(44)) / 7).max(8) as usize;
    let mut y = 12;
    area.draw(&Text::new(heading.to_string(), (8, y), bold_text_style(13, HPos::Left, VPos::Center)))?;
    y += 22;
    for entry in entries {
        let lines = wrap(&entry.text, chars_per_line);
        draw_glyph(area, &entry.glyph, (22, y))?;
        for (i, line) in lines.iter().enumerate() {
            area.draw(&Text::new(line.clone(), (42, y + 15 * i as i32), text_style(12, HPos::Left, VPos::Center)))?;
        }
        y += 15 * lines.len().max(1) as i32 + 8;
    }
    Ok(())
}

fn draw_glyph(area: &Area, glyph: &Glyph, (x, y): (i32, i32)) -> Drawn<()> {
    match glyph {
        Glyph::Marker { shape, colour, filled, size } => area.draw(&marker(*shape, (x, y), *size, *colour, *filled))?,
        Glyph::Line { colour, dash } => line(area, &[(x - 14, y), (x + 14, y)], *colour, *dash)?,
        Glyph::Ring { shape, colour, filled, angle } => {
            const R: i32 = 8;
            area.draw(&Circle::new((x, y), R, colour.stroke_width(2)))?;
            let at = (x + (R as f64 * angle.cos()).round() as i32, y + (R as f64 * angle.sin()).round() as i32);
            area.draw(&marker(*shape, at, 3, *colour, *filled))?;
        }
        Glyph::Bar { fill } => area.draw(&Rectangle::new([(x - 14, y - 4), (x + 14, y + 4)], fill.filled()))?,
        Glyph::Tick => area.draw(&PathElement::new(vec![(x, y - 8), (x, y + 8)], BLACK.stroke_width(2)))?,
    }
    Ok(())
}

/// A polyline in pixel coordinates, solid or dashed.
fn line(area: &Area, points: &[(i32, i32)], colour: RGBColor, dash: Option<(u32, u32)>) -> Drawn<()> {
    let style = colour.stroke_width(2);
    match dash {
        None => area.draw(&PathElement::new(points.to_vec(), style))?,
        Some((on, off)) => area.draw(&DashedPathElement::new(points.iter().copied(), on, off, style))?,
    }
    Ok(())
}

/// Widens a degenerate or inverted range so every axis has a positive span.
pub fn padded_range(min: f64, max: f64, fraction: f64, floor_span: f64) -> std::ops::Range<f64> {
    let (min, max) = if min.is_finite() && max.is_finite() && max >= min { (min, max) } else { (0.0, 1.0) };
    let span = (max - min).max(floor_span);
    let centre = 0.5 * (min + max);
    let half = 0.5 * span * (1.0 + 2.0 * fraction);
    (centre - half)..(centre + half)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_breaks_at_spaces() {
        assert_eq!(wrap("Small 3-point, SA Small 3-point", 16), vec!["Small 3-point,", "SA Small 3-point"]);
        assert_eq!(wrap("x", 16), vec!["x"]);
    }

    #[test]
    fn padded_range_never_collapses() {
        let r = padded_range(2.0, 2.0, 0.05, 1.0);
        assert!(r.end - r.start >= 1.0);
        let r = padded_range(f64::NAN, 1.0, 0.05, 1.0);
        assert!(r.start.is_finite() && r.end > r.start);
    }

    #[test]
    fn shapes_differ_for_seven_series() {
        let shapes: Vec<Shape> = (0..7).map(|i| shape(i).0).collect();
        for (i, a) in shapes.iter().enumerate() {
            assert!(!shapes[i + 1..].contains(a));
        }
    }
}
