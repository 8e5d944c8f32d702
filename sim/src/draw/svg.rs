//! The one SVG writer of the workspace: a canvas in pixels (or, inside a transformed group,
//! any unit) to which shapes are appended as text, one element per line.
//!
//! Coordinates and sizes are written with a fixed number of decimals chosen per canvas, so
//! that the same drawing gives the same bytes on every machine; text and titles are
//! XML-escaped here, styles (`fill="..." stroke="..."`) are written as given.

use std::fmt::Write as _;

/// A point or a size, in the canvas's units.
pub type Xy = (f64, f64);

/// An SVG document being written.
#[derive(Debug, Clone)]
pub struct Svg {
    body: String,
    width: f64,
    height: f64,
    decimals: usize,
}

impl Svg {
    /// A white canvas of `width` x `height` pixels whose coordinates are written with
    /// `decimals` decimals.
    pub fn new(width: f64, height: f64, decimals: usize) -> Self {
        let mut svg = Self {
            body: String::new(),
            width,
            height,
            decimals,
        };
        svg.raw(&format!(
            r##"<rect x="0" y="0" width="{width:.0}" height="{height:.0}" fill="#ffffff"/>"##
        ));
        svg
    }

    /// The canvas width in pixels.
    pub fn width(&self) -> f64 {
        self.width
    }

    /// The canvas height in pixels.
    pub fn height(&self) -> f64 {
        self.height
    }

    /// An element written as given (it must be well-formed).
    pub fn raw(&mut self, element: &str) {
        self.body.push_str(element);
        self.body.push('\n');
    }

    /// `<g attrs>`: the shapes up to [`Svg::close_group`] share `attrs` (a style, a transform).
    pub fn open_group(&mut self, attrs: &str) {
        let _ = writeln!(self.body, "<g {attrs}>");
    }

    pub fn close_group(&mut self) {
        self.raw("</g>");
    }

    fn num(&self, v: f64) -> String {
        format!("{v:.*}", self.decimals)
    }

    fn points(&self, points: &[Xy]) -> String {
        let pts: Vec<String> = points
            .iter()
            .map(|&(x, y)| format!("{},{}", self.num(x), self.num(y)))
            .collect();
        pts.join(" ")
    }

    /// ` style`, or nothing for an empty style.
    fn style(style: &str) -> String {
        if style.is_empty() {
            String::new()
        } else {
            format!(" {style}")
        }
    }

    /// `<title>` content of a shape, shown as a tooltip.
    fn close(title: Option<&str>) -> String {
        match title {
            Some(t) => format!("><title>{}</title>", escape(t)),
            None => "/>".to_string(),
        }
    }

    /// A rectangle from its lower-left (in canvas coordinates: smallest x and y) corner.
    pub fn rect(&mut self, (x, y): Xy, (w, h): Xy, style: &str, title: Option<&str>) {
        let end = Self::close(title);
        let tail = if title.is_some() { "</rect>" } else { "" };
        let (x, y, w, h) = (self.num(x), self.num(y), self.num(w), self.num(h));
        let _ = writeln!(
            self.body,
            r#"<rect x="{x}" y="{y}" width="{w}" height="{h}"{}{end}{tail}"#,
            Self::style(style)
        );
    }

    pub fn circle(&mut self, (x, y): Xy, r: f64, style: &str, title: Option<&str>) {
        let end = Self::close(title);
        let tail = if title.is_some() { "</circle>" } else { "" };
        let (x, y, r) = (self.num(x), self.num(y), self.num(r));
        let _ = writeln!(
            self.body,
            r#"<circle cx="{x}" cy="{y}" r="{r}"{}{end}{tail}"#,
            Self::style(style)
        );
    }

    pub fn line(&mut self, (x1, y1): Xy, (x2, y2): Xy, style: &str) {
        let (x1, y1, x2, y2) = (self.num(x1), self.num(y1), self.num(x2), self.num(y2));
        let _ = writeln!(
            self.body,
            r#"<line x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}"{}/>"#,
            Self::style(style)
        );
    }

    /// Straight segments drawn as one path (`M a L b` each).
    pub fn segments(&mut self, segments: &[(Xy, Xy)], style: &str) {
        let d: Vec<String> = segments
            .iter()
            .map(|&((x1, y1), (x2, y2))| {
                format!(
                    "M{},{} L{},{}",
                    self.num(x1),
                    self.num(y1),
                    self.num(x2),
                    self.num(y2)
                )
            })
            .collect();
        let _ = writeln!(
            self.body,
            r#"<path d="{}"{}/>"#,
            d.join(" "),
            Self::style(style)
        );
    }

    pub fn polygon(&mut self, points: &[Xy], style: &str) {
        let _ = writeln!(
            self.body,
            r#"<polygon points="{}"{}/>"#,
            self.points(points),
            Self::style(style)
        );
    }

    /// An open, unfilled line through `points`.
    pub fn polyline(&mut self, points: &[Xy], style: &str) {
        let _ = writeln!(
            self.body,
            r#"<polyline points="{}" fill="none"{}/>"#,
            self.points(points),
            Self::style(style)
        );
    }

    /// Sans-serif text of `size` px whose baseline starts at `at`.
    pub fn text(&mut self, (x, y): Xy, size: f64, text: &str) {
        let (x, y) = (self.num(x), self.num(y));
        let _ = writeln!(
            self.body,
            r##"<text x="{x}" y="{y}" font-family="sans-serif" font-size="{size:.0}" fill="#222">{}</text>"##,
            escape(text)
        );
    }

    /// The document.
    pub fn finish(self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\">\n{}</svg>\n",
            self.body,
            w = self.width,
            h = self.height
        )
    }
}

/// Text as XML character data or attribute value.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_written_one_per_line_with_fixed_decimals() {
        let mut svg = Svg::new(100.4, 50.0, 1);
        svg.circle((1.0, 2.26), 3.0, r##"fill="#000""##, None);
        svg.rect((0.0, 0.0), (2.0, 1.0), "", Some("a <b> & \"c\""));
        svg.line((0.0, 0.0), (1.0, 1.0), "");
        svg.polyline(&[(0.0, 0.0), (1.0, 2.0)], r#"stroke="red""#);
        svg.segments(&[((0.0, 0.0), (1.0, 1.0))], r#"stroke="red""#);
        svg.text((5.0, 6.0), 12.0, "x < y");
        assert_eq!(
            svg.finish(),
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100\" height=\"50\" viewBox=\"0 0 100 50\">\n\
             <rect x=\"0\" y=\"0\" width=\"100\" height=\"50\" fill=\"#ffffff\"/>\n\
             <circle cx=\"1.0\" cy=\"2.3\" r=\"3.0\" fill=\"#000\"/>\n\
             <rect x=\"0.0\" y=\"0.0\" width=\"2.0\" height=\"1.0\"><title>a &lt;b&gt; &amp; &quot;c&quot;</title></rect>\n\
             <line x1=\"0.0\" y1=\"0.0\" x2=\"1.0\" y2=\"1.0\"/>\n\
             <polyline points=\"0.0,0.0 1.0,2.0\" fill=\"none\" stroke=\"red\"/>\n\
             <path d=\"M0.0,0.0 L1.0,1.0\" stroke=\"red\"/>\n\
             <text x=\"5.0\" y=\"6.0\" font-family=\"sans-serif\" font-size=\"12\" fill=\"#222\">x &lt; y</text>\n\
             </svg>\n"
        );
    }
}
