//! The TRP hierarchy drawn as SVG, as the paper's Fig. 1 (`trp compile --emit svg`): TRPs
//! are rounded boxes (name, then their `goal` conditions), primitive actions ellipses on the
//! bottom row, and each rule an arrow from its TRP to what it does, labelled `N: condition`
//! (N its priority). Laid out here, so no Graphviz is needed: a layered (Sugiyama-style)
//! drawing of a [`Hierarchy`], deterministic for a given hierarchy. Pure.
//!
//! The steps: ranks by longest path from the roots (actions below every TRP); each edge
//! becomes a chain of virtual nodes, one per rank it crosses, the first carrying its label, so
//! labels get room of their own and long edges route around boxes; rows ordered by
//! barycentre sweeps (keeping the order with the fewest crossings); x positions by isotonic
//! regression towards the neighbours' mean under the minimum separations; edges as smooth
//! curves through their virtual nodes.

use super::graph::{Hierarchy, Node};
use std::fmt::Write as _;

const NAME_SIZE: f64 = 14.0;
const TEXT_SIZE: f64 = 12.0;
/// Width of one character of the monospace font, in units of its size.
const CHAR_WIDTH: f64 = 0.6;
const LINE: f64 = 1.3;
/// Horizontal room between neighbours in a row, and vertical between rows.
const GAP_X: f64 = 28.0;
const GAP_Y: f64 = 22.0;
const MARGIN: f64 = 16.0;
/// A label line is wrapped at a top-level comma past this many characters.
const WRAP: usize = 34;

/// What a node of the layout is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// A node of the hierarchy (index into `nodes`).
    Real(usize),
    /// The labelled first bend of edge `e`.
    Label(usize),
    /// A further bend of edge `e`.
    Bend(usize),
}

#[derive(Debug, Clone)]
struct VNode {
    kind: Kind,
    /// Row: real nodes on even rows, bends on odd ones.
    row: usize,
    width: f64,
    height: f64,
    x: f64,
}

/// The text lines of a node and of each edge's label.
struct Texts {
    nodes: Vec<Vec<String>>,
    labels: Vec<Vec<String>>,
}

fn text_width(line: &str, size: f64) -> f64 {
    line.chars().count() as f64 * size * CHAR_WIDTH
}

/// Split a condition at its top-level commas (not inside parentheses).
fn literals(condition: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut current = String::new();
    for c in condition.chars() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            _ => {}
        }
        if c == ',' && depth <= 0 {
            out.push(format!("{},", current.trim()));
            current.clear();
        } else {
            current.push(c);
        }
    }
    out.push(current.trim().to_string());
    out
}

/// `N: condition`, wrapped at top-level commas into lines of about [`WRAP`] characters.
fn label_lines(rule: usize, condition: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = format!("{rule}:");
    for lit in literals(condition) {
        if line.chars().count() + 1 + lit.chars().count() > WRAP && line.contains(' ') {
            lines.push(std::mem::take(&mut line));
            line = format!("   {lit}");
        } else {
            line.push(' ');
            line.push_str(&lit);
        }
    }
    lines.push(line);
    lines
}

impl Texts {
    fn of(h: &Hierarchy) -> Texts {
        let nodes = h
            .nodes
            .iter()
            .map(|n| match n {
                Node::Trp { name, goals } => {
                    let mut lines = vec![name.clone()];
                    lines.extend(goals.iter().map(|g| format!("goal: {g}")));
                    lines
                }
                Node::Action(name) => vec![name.clone()],
            })
            .collect();
        let labels = h
            .edges
            .iter()
            .map(|e| label_lines(e.rule, &e.condition))
            .collect();
        Texts { nodes, labels }
    }
}

/// Ranks by longest path from the nodes nothing points to; actions on the row below every TRP.
fn ranks(h: &Hierarchy) -> Vec<usize> {
    let n = h.nodes.len();
    let mut rank = vec![0usize; n];
    // Relaxation bounded by the node count: a hierarchy is acyclic (the checker proves it), and
    // a cycle in a hand-built one only stops growing here instead of looping.
    for _ in 0..n {
        let mut changed = false;
        for e in &h.edges {
            let (Some(&ru), Some(&rv)) = (rank.get(e.from), rank.get(e.to)) else {
                continue;
            };
            if rv < ru + 1 && e.from != e.to {
                rank[e.to] = ru + 1;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let bottom = h
        .nodes
        .iter()
        .zip(&rank)
        .filter(|(n, _)| matches!(n, Node::Trp { .. }))
        .map(|(_, r)| r + 1)
        .max()
        .unwrap_or(0);
    for (i, node) in h.nodes.iter().enumerate() {
        if matches!(node, Node::Action(_)) {
            rank[i] = bottom;
        }
    }
    rank
}

/// The layout: virtual nodes by row (in order), each edge's chain of virtual nodes.
struct Layout {
    vnodes: Vec<VNode>,
    rows: Vec<Vec<usize>>,
    /// Per edge: its source, its bends (top to bottom), its target (virtual node ids).
    chains: Vec<Vec<usize>>,
    row_y: Vec<f64>,
    row_height: Vec<f64>,
}

impl Layout {
    fn new(h: &Hierarchy, texts: &Texts) -> Layout {
        let rank = ranks(h);
        let mut vnodes: Vec<VNode> = h
            .nodes
            .iter()
            .enumerate()
            .map(|(i, node)| {
                let lines = &texts.nodes[i];
                let wide = lines
                    .iter()
                    .enumerate()
                    .map(|(k, l)| text_width(l, if k == 0 { NAME_SIZE } else { TEXT_SIZE }))
                    .fold(0.0, f64::max);
                let (width, height) = match node {
                    Node::Trp { .. } => (
                        wide + 24.0,
                        NAME_SIZE * LINE + (lines.len() - 1) as f64 * TEXT_SIZE * LINE + 14.0,
                    ),
                    Node::Action(_) => (wide + 30.0, NAME_SIZE * LINE + 14.0),
                };
                VNode {
                    kind: Kind::Real(i),
                    row: 2 * rank[i],
                    width,
                    height,
                    x: 0.0,
                }
            })
            .collect();
        let mut chains = Vec::new();
        for (e, edge) in h.edges.iter().enumerate() {
            if edge.from >= rank.len() || edge.to >= rank.len() {
                chains.push(Vec::new()); // a hand-built edge to nowhere: not drawn
                continue;
            }
            let (from_row, to_row) = (2 * rank[edge.from], 2 * rank[edge.to]);
            let mut chain = vec![edge.from];
            for row in from_row + 1..to_row {
                let (kind, width, height) = if row == from_row + 1 {
                    let lines = &texts.labels[e];
                    let w = lines
                        .iter()
                        .map(|l| text_width(l, TEXT_SIZE))
                        .fold(0.0, f64::max);
                    (
                        Kind::Label(e),
                        w + 12.0,
                        lines.len() as f64 * TEXT_SIZE * LINE,
                    )
                } else {
                    (Kind::Bend(e), 8.0, 0.0)
                };
                chain.push(vnodes.len());
                vnodes.push(VNode {
                    kind,
                    row,
                    width,
                    height,
                    x: 0.0,
                });
            }
            chain.push(edge.to);
            chains.push(chain);
        }
        let n_rows = vnodes.iter().map(|v| v.row + 1).max().unwrap_or(0);
        let mut rows = vec![Vec::new(); n_rows];
        for (i, v) in vnodes.iter().enumerate() {
            rows[v.row].push(i);
        }
        let mut layout = Layout {
            vnodes,
            rows,
            chains,
            row_y: Vec::new(),
            row_height: Vec::new(),
        };
        layout.order();
        layout.place_x();
        layout.place_y();
        layout
    }

    /// Neighbours of each virtual node in the row above and the row below.
    fn neighbours(&self) -> (Vec<Vec<usize>>, Vec<Vec<usize>>) {
        let mut up = vec![Vec::new(); self.vnodes.len()];
        let mut down = vec![Vec::new(); self.vnodes.len()];
        for chain in &self.chains {
            for pair in chain.windows(2) {
                if let [a, b] = pair {
                    down[*a].push(*b);
                    up[*b].push(*a);
                }
            }
        }
        (up, down)
    }

    fn positions(&self) -> Vec<usize> {
        let mut pos = vec![0; self.vnodes.len()];
        for row in &self.rows {
            for (k, &v) in row.iter().enumerate() {
                pos[v] = k;
            }
        }
        pos
    }

    fn crossings(&self) -> usize {
        let pos = self.positions();
        let mut segments: Vec<Vec<(usize, usize)>> = vec![Vec::new(); self.rows.len()];
        for chain in &self.chains {
            for pair in chain.windows(2) {
                if let [a, b] = pair {
                    segments[self.vnodes[*a].row].push((pos[*a], pos[*b]));
                }
            }
        }
        let mut count = 0;
        for segs in &segments {
            for (i, s) in segs.iter().enumerate() {
                for t in &segs[i + 1..] {
                    if (s.0 < t.0 && s.1 > t.1) || (s.0 > t.0 && s.1 < t.1) {
                        count += 1;
                    }
                }
            }
        }
        count
    }

    /// Barycentre sweeps down and up; the order with the fewest crossings is kept.
    fn order(&mut self) {
        let (up, down) = self.neighbours();
        let mut best = (self.crossings(), self.rows.clone());
        for sweep in 0..8 {
            let downward = sweep % 2 == 0;
            let row_ids: Vec<usize> = if downward {
                (1..self.rows.len()).collect()
            } else {
                (0..self.rows.len().saturating_sub(1)).rev().collect()
            };
            for r in row_ids {
                let pos = self.positions();
                let adj = if downward { &up } else { &down };
                let mut keyed: Vec<(f64, usize, usize)> = self.rows[r]
                    .iter()
                    .enumerate()
                    .map(|(k, &v)| {
                        let ns = &adj[v];
                        let key = if ns.is_empty() {
                            k as f64
                        } else {
                            ns.iter().map(|&n| pos[n] as f64).sum::<f64>() / ns.len() as f64
                        };
                        (key, k, v)
                    })
                    .collect();
                keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                self.rows[r] = keyed.into_iter().map(|(_, _, v)| v).collect();
            }
            let c = self.crossings();
            if c < best.0 {
                best = (c, self.rows.clone());
            }
        }
        self.rows = best.1;
    }

    /// x positions: packed, then pulled towards the neighbours' mean, row by row.
    fn place_x(&mut self) {
        for row in &self.rows {
            let mut x = 0.0;
            for (k, &v) in row.iter().enumerate() {
                if k > 0 {
                    x += self.vnodes[row[k - 1]].width / 2.0 + GAP_X + self.vnodes[v].width / 2.0;
                }
                self.vnodes[v].x = x;
            }
        }
        let (up, down) = self.neighbours();
        for round in 0..24 {
            let row_ids: Vec<usize> = if round % 2 == 0 {
                (0..self.rows.len()).collect()
            } else {
                (0..self.rows.len()).rev().collect()
            };
            for r in row_ids {
                let row = self.rows[r].clone();
                let targets: Vec<f64> = row
                    .iter()
                    .map(|&v| {
                        let ns: Vec<usize> = up[v].iter().chain(&down[v]).copied().collect();
                        if ns.is_empty() {
                            self.vnodes[v].x
                        } else {
                            ns.iter().map(|&n| self.vnodes[n].x).sum::<f64>() / ns.len() as f64
                        }
                    })
                    .collect();
                let gaps: Vec<f64> = row
                    .windows(2)
                    .map(|w| match w {
                        [a, b] => self.vnodes[*a].width / 2.0 + GAP_X + self.vnodes[*b].width / 2.0,
                        _ => 0.0,
                    })
                    .collect();
                for (&v, x) in row.iter().zip(separated(&targets, &gaps)) {
                    self.vnodes[v].x = x;
                }
            }
        }
        let left = self
            .vnodes
            .iter()
            .map(|v| v.x - v.width / 2.0)
            .fold(f64::INFINITY, f64::min);
        if left.is_finite() {
            for v in &mut self.vnodes {
                v.x += MARGIN - left;
            }
        }
    }

    fn place_y(&mut self) {
        let mut y = MARGIN;
        for row in &self.rows {
            let h = row
                .iter()
                .map(|&v| self.vnodes[v].height)
                .fold(0.0, f64::max);
            self.row_y.push(y);
            self.row_height.push(h);
            y += h + GAP_Y;
        }
    }

    /// Centre of a virtual node, vertically in the middle of its row.
    fn centre_y(&self, v: usize) -> f64 {
        let row = self.vnodes[v].row;
        self.row_y[row] + self.row_height[row] / 2.0
    }

    fn width(&self) -> f64 {
        self.vnodes
            .iter()
            .map(|v| v.x + v.width / 2.0)
            .fold(0.0, f64::max)
            + MARGIN
    }

    fn height(&self) -> f64 {
        match (self.row_y.last(), self.row_height.last()) {
            (Some(y), Some(h)) => y + h + MARGIN,
            _ => 2.0 * MARGIN,
        }
    }
}

/// The positions nearest (least squares) to `targets` with `x[i+1] - x[i] >= gaps[i]`: with
/// `y[i] = x[i] - (gaps before i)` the constraint is `y` non-decreasing, an isotonic
/// regression solved by pooling adjacent violators.
fn separated(targets: &[f64], gaps: &[f64]) -> Vec<f64> {
    let mut offset = Vec::with_capacity(targets.len());
    let mut acc = 0.0;
    for i in 0..targets.len() {
        if i > 0 {
            acc += gaps.get(i - 1).copied().unwrap_or(0.0);
        }
        offset.push(acc);
    }
    // Blocks of (mean, count).
    let mut blocks: Vec<(f64, usize)> = Vec::new();
    for (t, o) in targets.iter().zip(&offset) {
        let mut block = (t - o, 1usize);
        while let Some(&(m, c)) = blocks.last() {
            if m <= block.0 {
                break;
            }
            blocks.pop();
            let n = c + block.1;
            block = ((m * c as f64 + block.0 * block.1 as f64) / n as f64, n);
        }
        blocks.push(block);
    }
    let mut out = Vec::with_capacity(targets.len());
    for (m, c) in blocks {
        for _ in 0..c {
            let i = out.len();
            out.push(m + offset[i]);
        }
    }
    out
}

/// Text for SVG character data and attribute values: markup escaped, characters XML does
/// not allow (controls other than tab and newline) replaced.
fn xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            '\t' | '\n' => out.push(' '),
            c if c.is_control() || c == '\u{fffe}' || c == '\u{ffff}' => out.push('\u{fffd}'),
            c => out.push(c),
        }
    }
    out
}

impl Hierarchy {
    /// The hierarchy as a standalone SVG document, drawn as the paper's Fig. 1.
    pub fn svg(&self) -> String {
        let texts = Texts::of(self);
        let l = Layout::new(self, &texts);
        let (w, h) = (l.width(), l.height());
        let mut o = String::new();
        let _ = writeln!(
            o,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\" font-family=\"DejaVu Sans Mono, Menlo, Consolas, monospace\">"
        );
        o.push_str(
            "<title>TRP hierarchy</title>\n\
             <defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"10\" refY=\"5\" markerWidth=\"8\" markerHeight=\"8\" orient=\"auto-start-reverse\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#333\"/></marker></defs>\n\
             <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        );
        // Edges first, so boxes and labels lie above them.
        for (e, chain) in l.chains.iter().enumerate() {
            let (Some(&first), Some(&last)) = (chain.first(), chain.last()) else {
                continue;
            };
            let mut points = Vec::new();
            let top = l.vnodes[first].row;
            points.push((
                l.vnodes[first].x,
                l.row_y[top] + (l.row_height[top] + l.vnodes[first].height) / 2.0,
            ));
            for &v in chain.iter().skip(1).take(chain.len().saturating_sub(2)) {
                let node = &l.vnodes[v];
                // The edge runs down the label's left side; the text sits to its right.
                let x = match node.kind {
                    Kind::Label(_) => node.x - node.width / 2.0 + 4.0,
                    _ => node.x,
                };
                let row = node.row;
                points.push((x, l.row_y[row]));
                points.push((x, l.row_y[row] + l.row_height[row]));
            }
            let bottom = l.vnodes[last].row;
            points.push((
                l.vnodes[last].x,
                l.row_y[bottom] + (l.row_height[bottom] - l.vnodes[last].height) / 2.0,
            ));
            let mut d = format!("M{:.1},{:.1}", points[0].0, points[0].1);
            for pair in points.windows(2) {
                if let [(x0, y0), (x1, y1)] = pair {
                    let dy = (y1 - y0) / 2.0;
                    let _ = write!(
                        d,
                        " C{x0:.1},{:.1} {x1:.1},{:.1} {x1:.1},{y1:.1}",
                        y0 + dy,
                        y1 - dy
                    );
                }
            }
            let title = self
                .edges
                .get(e)
                .map(|edge| format!("rule {}: {}", edge.rule, edge.condition))
                .unwrap_or_default();
            let _ = writeln!(
                o,
                "<path d=\"{d}\" fill=\"none\" stroke=\"#333\" stroke-width=\"1.2\" marker-end=\"url(#arrow)\"><title>{}</title></path>",
                xml(&title)
            );
        }
        for (v, node) in l.vnodes.iter().enumerate() {
            let cy = l.centre_y(v);
            match node.kind {
                Kind::Real(i) => {
                    let lines = &texts.nodes[i];
                    let (x0, y0) = (node.x - node.width / 2.0, cy - node.height / 2.0);
                    let is_trp = matches!(self.nodes.get(i), Some(Node::Trp { .. }));
                    if is_trp {
                        let _ = writeln!(
                            o,
                            "<rect x=\"{x0:.1}\" y=\"{y0:.1}\" width=\"{:.1}\" height=\"{:.1}\" rx=\"8\" fill=\"#e8eef9\" stroke=\"#2c4a85\" stroke-width=\"1.6\"/>",
                            node.width, node.height
                        );
                    } else {
                        let _ = writeln!(
                            o,
                            "<ellipse cx=\"{:.1}\" cy=\"{cy:.1}\" rx=\"{:.1}\" ry=\"{:.1}\" fill=\"#f4f4f4\" stroke=\"#555\" stroke-width=\"1.2\"/>",
                            node.x,
                            node.width / 2.0,
                            node.height / 2.0
                        );
                    }
                    let mut y = y0 + 7.0 + NAME_SIZE;
                    for (k, line) in lines.iter().enumerate() {
                        let (size, weight) = if k == 0 {
                            (NAME_SIZE, if is_trp { " font-weight=\"bold\"" } else { "" })
                        } else {
                            (TEXT_SIZE, "")
                        };
                        if k > 0 {
                            y += TEXT_SIZE * LINE;
                        }
                        let _ = writeln!(
                            o,
                            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"{size}\"{weight} text-anchor=\"middle\">{}</text>",
                            node.x,
                            y - 3.0,
                            xml(line)
                        );
                    }
                }
                Kind::Label(e) => {
                    let lines = &texts.labels[e];
                    let x = node.x - node.width / 2.0 + 10.0;
                    let mut y = l.row_y[node.row] + (l.row_height[node.row] - node.height) / 2.0;
                    for line in lines {
                        y += TEXT_SIZE * LINE;
                        let _ = writeln!(
                            o,
                            "<text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"{TEXT_SIZE}\" fill=\"#222\" xml:space=\"preserve\">{}</text>",
                            y - 4.0,
                            xml(line)
                        );
                    }
                }
                Kind::Bend(_) => {}
            }
        }
        o.push_str("</svg>\n");
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::graph::Edge;

    #[test]
    fn labels_wrap_at_top_level_commas() {
        assert_eq!(label_lines(3, "true"), ["3: true"]);
        let lines = label_lines(
            1,
            "front_zone(S) = obstacle_free, goal_angle(S) > 0 rad, not (landmark(S, L), dist(L) <= 1.5 m)",
        );
        assert_eq!(
            lines,
            [
                "1: front_zone(S) = obstacle_free,",
                "   goal_angle(S) > 0 rad,",
                "   not (landmark(S, L), dist(L) <= 1.5 m)"
            ]
        );
    }

    #[test]
    fn separation_is_kept_and_targets_met_where_they_can_be() {
        assert_eq!(separated(&[0.0, 100.0], &[10.0]), [0.0, 100.0]);
        // Both want 0: they share the violation equally.
        assert_eq!(separated(&[0.0, 0.0], &[10.0]), [-5.0, 5.0]);
        let x = separated(&[5.0, 0.0, 3.0], &[4.0, 4.0]);
        assert!(
            x[1] - x[0] >= 4.0 - 1e-9 && x[2] - x[1] >= 4.0 - 1e-9,
            "{x:?}"
        );
    }

    #[test]
    fn markup_in_names_and_conditions_is_escaped() {
        let h = Hierarchy {
            nodes: vec![
                Node::Trp {
                    name: "a<b>&\"'".into(),
                    goals: vec!["x < 1 m\u{7}".into()],
                },
                Node::Action("stop".into()),
            ],
            edges: vec![Edge {
                from: 0,
                to: 1,
                rule: 1,
                condition: "d(S) <= 0.5 m, </text><script>".into(),
            }],
        };
        let svg = h.svg();
        assert!(!svg.contains("<script>") && !svg.contains("a<b"), "{svg}");
        assert!(svg.contains("a&lt;b&gt;&amp;&quot;&#39;"), "{svg}");
        assert!(svg.contains("goal: x &lt; 1 m\u{fffd}"), "{svg}");
        // Every element opened is closed: the tags balance.
        let opened = svg.matches("<text").count();
        assert_eq!(opened, svg.matches("</text>").count());
    }

    #[test]
    fn a_cyclic_hand_built_hierarchy_still_draws() {
        let h = Hierarchy {
            nodes: vec![
                Node::Trp {
                    name: "a".into(),
                    goals: vec![],
                },
                Node::Trp {
                    name: "b".into(),
                    goals: vec![],
                },
            ],
            edges: vec![
                Edge {
                    from: 0,
                    to: 1,
                    rule: 0,
                    condition: "true".into(),
                },
                Edge {
                    from: 1,
                    to: 0,
                    rule: 0,
                    condition: "true".into(),
                },
            ],
        };
        assert!(h.svg().ends_with("</svg>\n"));
        assert!(Hierarchy::default().svg().ends_with("</svg>\n"));
    }
}
