//! Occupancy grids: ROS map_server maps (YAML + PGM/PNG) loaded with map_server's trinary
//! semantics, and the fast queries the simulator asks of them: ray casts by ray marching on a
//! Euclidean distance transform, and exact disc-versus-cells collision checks.
//!
//! Unknown cells and everything outside the image are blocked. The grid is stored with a
//! one-cell ring of blocked cells around the image, so the outside needs no special case.

use crate::edt::squared_edt;
use crate::error::{invalid, Result, SimError};
use crate::geometry::pt;
use crate::world::{open_regular, sane, MAX_COORD};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use trp_runtime::Point;

/// The fields of a map_server YAML file.
#[derive(Debug, Clone, Deserialize)]
pub struct MapYaml {
    pub image: PathBuf,
    pub resolution: f64,
    pub origin: Vec<f64>,
    #[serde(default)]
    pub negate: Flag,
    pub occupied_thresh: f64,
    pub free_thresh: f64,
    /// map_server's interpretation mode; only `trinary` (the default) is supported.
    #[serde(default)]
    pub mode: Option<String>,
}

/// map_server writes `negate` as 0/1; some tools write `true`/`false`.
#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(untagged)]
pub enum Flag {
    #[default]
    Unset,
    Int(i64),
    Bool(bool),
}

impl Flag {
    fn is_set(self) -> bool {
        matches!(self, Flag::Int(i) if i != 0) || matches!(self, Flag::Bool(true))
    }
}

/// The finest map resolution accepted, metres per cell.
pub const MIN_RESOLUTION: f64 = 1e-4;

/// The largest map image file read, bytes.
pub const MAX_IMAGE_BYTES: u64 = 256 << 20;

/// The most cells a map image may have (25 M, e.g. 5000 x 5000: 500 m square at 0.1 m);
/// larger maps are refused before decoding, as the grid and its distance transform need
/// about 20 bytes a cell.
pub const MAX_MAP_CELLS: usize = 25_000_000;

/// The marcher jumps only from a cell whose reach is at least this (7 cells, encoded as in
/// `Grid::reach`); nearer to walls it walks cell by cell. A jump is a dependent chain (a
/// multiply-add, two conversions, a load) and a likely mispredicted branch, while the walk's
/// steps pipeline well: measured on willow-full, jumps shorter than about 7 cells lose.
const JUMP_MIN: u8 = 1 + 7 * REACH_STEPS;
/// A walk goes back to jumping once it enters a cell with at least this reach (10 cells): a
/// little above `JUMP_MIN`, so that a walk is not left for a jump that soon walks again.
const JUMP_AGAIN: u8 = 1 + 10 * REACH_STEPS;
/// `Grid::reach` counts in steps of `1 / REACH_STEPS` cell (so it saturates at 63.5 cells,
/// which only shortens jumps).
const REACH_STEPS: u8 = 4;
/// The relative and absolute margin (cells) taken off every reach: far more than the rounding
/// of the square root and of the crossing-time arithmetic, far less than a reach step.
const REACH_MARGIN: f64 = 1e-5;

/// An occupancy grid with its distance transform.
#[derive(Debug, Clone)]
pub struct Grid {
    /// Size of the image in cells (without the blocked ring).
    pub width: usize,
    pub height: usize,
    /// Metres per cell.
    pub resolution: f64,
    /// World position of the lower-left corner of the image.
    pub origin: Point,
    padded_width: usize,
    padded_height: usize,
    blocked: Vec<bool>,
    /// Distance in cells from each (padded) cell centre to the nearest blocked cell centre
    /// (0 exactly for blocked cells).
    dist: Vec<f32>,
    /// How far a ray may go from any point of each (padded) cell without touching a blocked
    /// cell, what [`Grid::cast`] jumps by: the distance to the nearest blocked centre less
    /// `sqrt 2` (half a diagonal for the point's cell, half for the blocked one), less a
    /// margin, rounded down to `1 / REACH_STEPS` cell. Stored as `1 +` that many steps in one
    /// byte, so `0` means blocked: a byte a cell keeps the walk's loads in cache.
    reach: Vec<u8>,
    inv_res: f64,
}

impl Grid {
    /// A grid from cells in rows bottom-up (`blocked[j * width + i]`, `j = 0` the bottom row).
    pub fn from_cells(
        width: usize,
        height: usize,
        resolution: f64,
        origin: Point,
        cells: &[bool],
    ) -> Grid {
        let (pw, ph) = (width + 2, height + 2);
        let mut blocked = vec![true; pw * ph];
        for j in 0..height {
            for i in 0..width {
                blocked[(j + 1) * pw + i + 1] = cells.get(j * width + i).copied().unwrap_or(true);
            }
        }
        let d2 = squared_edt(&blocked, pw, ph);
        let dist = d2.iter().map(|&d2| d2.sqrt() as f32).collect();
        let reach = d2
            .iter()
            .zip(&blocked)
            .map(|(&d2, &b)| {
                if b {
                    0
                } else {
                    let r = (d2.sqrt() - std::f64::consts::SQRT_2) * (1.0 - REACH_MARGIN);
                    let q = ((r - REACH_MARGIN) * f64::from(REACH_STEPS)).floor();
                    1 + q.clamp(0.0, 254.0) as u8
                }
            })
            .collect();
        Grid {
            width,
            height,
            resolution,
            origin,
            padded_width: pw,
            padded_height: ph,
            blocked,
            dist,
            reach,
            inv_res: 1.0 / resolution,
        }
    }

    /// Load a map_server YAML file and its image (path relative to the YAML's folder).
    pub fn load(yaml_path: &Path) -> Result<Grid> {
        let text = crate::world::read_text(yaml_path)?;
        crate::world::check_nesting(yaml_path, &text)?;
        let de = serde_norway::Deserializer::from_str(&text);
        let yaml: MapYaml = serde_path_to_error::deserialize(de).map_err(|e| {
            let field = field_name(e.path());
            SimError::Parse {
                path: yaml_path.to_path_buf(),
                message: parse_message(&field, e.inner().to_string()),
                field,
            }
        })?;
        Self::from_yaml(yaml_path, &yaml)
    }

    fn from_yaml(yaml_path: &Path, yaml: &MapYaml) -> Result<Grid> {
        if !(yaml.resolution.is_finite() && (MIN_RESOLUTION..=MAX_COORD).contains(&yaml.resolution))
        {
            return Err(invalid(
                yaml_path,
                "resolution",
                format!("must be a positive number of metres per cell, from {MIN_RESOLUTION} to {MAX_COORD:e}"),
            ));
        }
        let [ox, oy, yaw] = yaml.origin[..] else {
            return Err(invalid(yaml_path, "origin", "must be [x, y, yaw]"));
        };
        if !(sane(ox) && sane(oy)) {
            return Err(invalid(
                yaml_path,
                "origin",
                format!("x and y must be finite, within ±{MAX_COORD:e} m"),
            ));
        }
        if yaw.abs() > 1e-9 {
            return Err(invalid(
                yaml_path,
                "origin",
                "a rotated map (yaw != 0) is not supported",
            ));
        }
        for (field, v) in [
            ("occupied_thresh", yaml.occupied_thresh),
            ("free_thresh", yaml.free_thresh),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(invalid(yaml_path, field, "must be between 0 and 1"));
            }
        }
        if let Flag::Int(i) = yaml.negate {
            if i != 0 && i != 1 {
                return Err(invalid(
                    yaml_path,
                    "negate",
                    format!("is {i}; must be 0 or 1 (or false / true)"),
                ));
            }
        }
        if yaml.free_thresh > yaml.occupied_thresh {
            return Err(invalid(
                yaml_path,
                "free_thresh",
                "must not exceed occupied_thresh",
            ));
        }
        if let Some(mode) = yaml.mode.as_deref().filter(|m| *m != "trinary") {
            return Err(invalid(
                yaml_path,
                "mode",
                format!("only `trinary` is supported, not `{mode}`"),
            ));
        }
        let image_path = yaml_path
            .parent()
            .unwrap_or(Path::new("."))
            .join(&yaml.image);
        let file = open_regular(&image_path, MAX_IMAGE_BYTES, "a map image")?;
        let decoder = image::ImageReader::new(std::io::BufReader::new(file))
            .with_guessed_format()
            .map_err(|source| SimError::Io {
                path: image_path.clone(),
                cause: source,
            })?
            .into_decoder()
            .map_err(|e| SimError::Image {
                path: image_path.clone(),
                message: e.to_string(),
            })?;
        // The size the header declares, checked before any pixel is decoded.
        let (dw, dh) = image::ImageDecoder::dimensions(&decoder);
        let cells = u64::from(dw) * u64::from(dh);
        if cells > MAX_MAP_CELLS as u64 {
            return Err(SimError::Image {
                path: image_path,
                message: format!(
                    "the image is {dw} x {dh} = {cells} cells, more than the {MAX_MAP_CELLS} a map may have (the simulator keeps about 20 bytes a cell)"
                ),
            });
        }
        let img = image::DynamicImage::from_decoder(decoder)
            .map_err(|e| SimError::Image {
                path: image_path.clone(),
                message: e.to_string(),
            })?
            .into_luma8();
        let (w, h) = (img.width() as usize, img.height() as usize);
        if w == 0 || h == 0 {
            return Err(SimError::Image {
                path: image_path,
                message: "the image is empty".into(),
            });
        }
        let (ex, ey) = (
            ox + w as f64 * yaml.resolution,
            oy + h as f64 * yaml.resolution,
        );
        if !(sane(ex) && sane(ey)) {
            return Err(invalid(
                yaml_path,
                "resolution",
                format!(
                    "the map ({w} x {h} cells of {} m from the origin) reaches beyond ±{MAX_COORD:e} m",
                    yaml.resolution
                ),
            ));
        }
        let negate = yaml.negate.is_set();
        let mut cells = vec![true; w * h];
        for (x, y, px) in img.enumerate_pixels() {
            let v = f64::from(px.0[0]) / 255.0;
            let occupancy = if negate { v } else { 1.0 - v };
            // Only cells known to be free are free: occupied and unknown both block.
            let free = occupancy < yaml.free_thresh;
            let row_from_bottom = h - 1 - y as usize;
            cells[row_from_bottom * w + x as usize] = !free;
        }
        Ok(Grid::from_cells(w, h, yaml.resolution, pt(ox, oy), &cells))
    }

    /// The padded index of the cell holding `p`, `None` beyond the blocked ring.
    #[inline]
    fn index(&self, x: f64, y: f64) -> Option<usize> {
        let i = ((x - self.origin.x) * self.inv_res).floor() + 1.0;
        let j = ((y - self.origin.y) * self.inv_res).floor() + 1.0;
        if i < 0.0 || j < 0.0 || i >= self.padded_width as f64 || j >= self.padded_height as f64 {
            return None;
        }
        Some(j as usize * self.padded_width + i as usize)
    }

    /// Whether the cell at `p` is blocked (outside the image counts as blocked).
    pub fn blocked_at(&self, p: Point) -> bool {
        self.index(p.x, p.y).is_none_or(|k| self.blocked[k])
    }

    /// Whether image cell `(i, j)` (`j = 0` the bottom row) is blocked.
    pub fn blocked_cell(&self, i: usize, j: usize) -> bool {
        i >= self.width || j >= self.height || self.blocked[(j + 1) * self.padded_width + i + 1]
    }

    /// The world bounds of the image.
    pub fn extent(&self) -> (Point, Point) {
        let max = pt(
            self.origin.x + self.width as f64 * self.resolution,
            self.origin.y + self.height as f64 * self.resolution,
        );
        (self.origin, max)
    }

    /// A lower bound on the distance from `p` to the nearest blocked cell, metres.
    pub fn clearance(&self, p: Point) -> f64 {
        match self.index(p.x, p.y) {
            Some(k) if !self.blocked[k] => {
                ((f64::from(self.dist[k]) - std::f64::consts::FRAC_1_SQRT_2) * self.resolution)
                    .max(0.0)
            }
            _ => 0.0,
        }
    }

    /// Whether a disc of `radius` at `p` overlaps no blocked cell (exact against cell squares).
    pub fn disc_is_free(&self, p: Point, radius: f64) -> bool {
        let Some(k) = self.index(p.x, p.y) else {
            return false;
        };
        if self.blocked[k] {
            return false;
        }
        // Far from every blocked cell: no need to look at squares.
        if (f64::from(self.dist[k]) - std::f64::consts::SQRT_2) * self.resolution >= radius {
            return true;
        }
        let res = self.resolution;
        let i0 = ((p.x - radius - self.origin.x) * self.inv_res).floor() as i64;
        let i1 = ((p.x + radius - self.origin.x) * self.inv_res).floor() as i64;
        let j0 = ((p.y - radius - self.origin.y) * self.inv_res).floor() as i64;
        let j1 = ((p.y + radius - self.origin.y) * self.inv_res).floor() as i64;
        for j in j0..=j1 {
            for i in i0..=i1 {
                let outside = i < 0 || j < 0 || i >= self.width as i64 || j >= self.height as i64;
                if !outside && !self.blocked_cell(i as usize, j as usize) {
                    continue;
                }
                let min_x = self.origin.x + i as f64 * res;
                let min_y = self.origin.y + j as f64 * res;
                let dx = (min_x - p.x).max(0.0).max(p.x - (min_x + res));
                let dy = (min_y - p.y).max(0.0).max(p.y - (min_y + res));
                if dx * dx + dy * dy < radius * radius {
                    return false;
                }
            }
        }
        true
    }

    /// Ray marching on the distance transform, exact: jump along the ray by the free distance
    /// the transform guarantees (the cell's `reach`); where that is short (next to walls) walk
    /// cell by cell (an incremental DDA) until a blocked cell, or until a cell far enough from
    /// walls to jump again. Thin walls and corners are never stepped over, and the hit lands
    /// on the boundary of the first blocked cell, as [`Grid::cast_dda`]'s does (to rounding:
    /// a walk's crossing times are summed from its first boundary, the DDA's from the
    /// origin's cell).
    ///
    /// Works in cell units on the padded grid, whose blocked ring stops every walk, so the
    /// inner loops need no bounds tests. Why it is faster than the plain walk on willow-full,
    /// where most free space is within a metre or two of a wall: `reach` is one byte a cell
    /// (the cache footprint of the walk's own `Vec<bool>`), a walk step is one add, one
    /// index step and one byte load, and jumps are only taken where they are long.
    pub fn cast(&self, origin: Point, dir: Point, max: f64) -> Option<f64> {
        let pw = self.padded_width;
        let gx0 = (origin.x - self.origin.x) * self.inv_res + 1.0;
        let gy0 = (origin.y - self.origin.y) * self.inv_res + 1.0;
        if !(gx0 >= 0.0 && gy0 >= 0.0 && gx0 < pw as f64 && gy0 < self.padded_height as f64) {
            // Outside the padded grid: outside the map, which blocks.
            return Some(0.0);
        }
        let max_c = max * self.inv_res;
        // Per-ray constants: the index step along each axis and the ray length per cell.
        let step_kx = if dir.x >= 0.0 {
            1
        } else {
            0usize.wrapping_sub(1)
        };
        let step_ky = if dir.y >= 0.0 {
            pw
        } else {
            0usize.wrapping_sub(pw)
        };
        let inv_x = if dir.x != 0.0 {
            1.0 / dir.x
        } else {
            f64::INFINITY
        };
        let inv_y = if dir.y != 0.0 {
            1.0 / dir.y
        } else {
            f64::INFINITY
        };
        let (delta_x, delta_y) = (inv_x.abs(), inv_y.abs());
        // The boundary a cell is left by: its `+ 1` side going up, its own side going down.
        // (A zero component goes "up": its next crossing is at `+ 1 - origin > 0` times +inf.)
        let (exit_x, exit_y) = (f64::from(dir.x >= 0.0), f64::from(dir.y >= 0.0));
        const STEP: f64 = 1.0 / REACH_STEPS as f64;
        let mut t = 0.0;
        loop {
            // Jump mode: the cell under the current point says how far is safe.
            let (gx, gy) = (gx0 + t * dir.x, gy0 + t * dir.y);
            // Truncation is `floor` here: jumps never leave the (non-negative) padded grid.
            let (i, j) = (gx as usize, gy as usize);
            let mut k = j * pw + i;
            let r = self.reach[k];
            if r == 0 {
                // Only the origin can be in a blocked cell: jumps stop short of them.
                return Some(t * self.resolution);
            }
            if r >= JUMP_MIN {
                t += f64::from(r - 1) * STEP;
                if t >= max_c {
                    return None;
                }
                continue;
            }
            // Walk mode: when the ray crosses the next x and the next y cell boundary, from
            // the boundaries themselves (not from the point at `t`, which is one dependent
            // step shorter and makes where a walk starts irrelevant to its crossing times).
            let mut next_x = (i as f64 + exit_x - gx0) * inv_x;
            let mut next_y = (j as f64 + exit_y - gy0) * inv_y;
            loop {
                // A branch, not selects: the predictor follows a ray's regular x/y pattern
                // well enough that a branch-free step (a longer dependent chain) is slower.
                if next_x < next_y {
                    t = next_x;
                    next_x += delta_x;
                    k = k.wrapping_add(step_kx);
                } else {
                    t = next_y;
                    next_y += delta_y;
                    k = k.wrapping_add(step_ky);
                }
                if t >= max_c {
                    return None;
                }
                let r = self.reach[k];
                if r == 0 {
                    return Some(t * self.resolution);
                }
                if r >= JUMP_AGAIN {
                    // Open space again. The point at `t` is on this cell's boundary (to
                    // rounding, which `reach`'s margin covers): jump from it by this cell's
                    // reach, which also guarantees progress.
                    t += f64::from(r - 1) * STEP;
                    if t >= max_c {
                        return None;
                    }
                    break;
                }
            }
        }
    }

    /// The reference caster: an exact cell walk (Amanatides & Woo's DDA) to the boundary of
    /// the first blocked cell. Slower; used to check and benchmark [`Grid::cast`].
    pub fn cast_dda(&self, origin: Point, dir: Point, max: f64) -> Option<f64> {
        let res = self.resolution;
        let gx = (origin.x - self.origin.x) * self.inv_res;
        let gy = (origin.y - self.origin.y) * self.inv_res;
        let mut i = gx.floor() as i64;
        let mut j = gy.floor() as i64;
        let step_i: i64 = if dir.x >= 0.0 { 1 } else { -1 };
        let step_j: i64 = if dir.y >= 0.0 { 1 } else { -1 };
        let delta_x = if dir.x != 0.0 {
            res / dir.x.abs()
        } else {
            f64::INFINITY
        };
        let delta_y = if dir.y != 0.0 {
            res / dir.y.abs()
        } else {
            f64::INFINITY
        };
        let next_x = if dir.x >= 0.0 {
            (i as f64 + 1.0) - gx
        } else {
            gx - i as f64
        };
        let next_y = if dir.y >= 0.0 {
            (j as f64 + 1.0) - gy
        } else {
            gy - j as f64
        };
        let mut t_x = if dir.x != 0.0 {
            next_x * delta_x
        } else {
            f64::INFINITY
        };
        let mut t_y = if dir.y != 0.0 {
            next_y * delta_y
        } else {
            f64::INFINITY
        };
        let mut t = 0.0;
        while t < max {
            let inside =
                i >= 0 && j >= 0 && (i as usize) < self.width && (j as usize) < self.height;
            if !inside || self.blocked_cell(i as usize, j as usize) {
                return Some(t);
            }
            if t_x < t_y {
                t = t_x;
                t_x += delta_x;
                i += step_i;
            } else {
                t = t_y;
                t_y += delta_y;
                j += step_j;
            }
        }
        None
    }
}

/// The parser's message without the field path it may repeat at its start (serde_norway
/// writes `walls[1]: unknown field ...`; we name the field once, ourselves).
pub(crate) fn parse_message(field: &str, message: String) -> String {
    match message.split_once(": ") {
        Some((path, rest)) if !path.is_empty() && field.starts_with(path) => rest.to_string(),
        _ => message,
    }
}

/// The dotted field path of a serde error (`origin`, `walls[2].from`), or `(file)` at the top.
pub(crate) fn field_name(path: &serde_path_to_error::Path) -> String {
    let s = path.to_string();
    if s == "." || s.is_empty() {
        "(file)".to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10 x 10 m room at 0.1 m with one-cell walls on its border.
    fn room() -> Grid {
        let n = 100;
        let cells: Vec<bool> = (0..n * n)
            .map(|k| k % n == 0 || k % n == n - 1 || k / n == 0 || k / n == n - 1)
            .collect();
        Grid::from_cells(n, n, 0.1, pt(0.0, 0.0), &cells)
    }

    #[test]
    fn marching_meets_the_wall_where_geometry_says() {
        let g = room();
        // From the centre to the inner face of the east wall at x = 9.9.
        let t = g.cast(pt(5.0, 5.0), pt(1.0, 0.0), 20.0).unwrap();
        assert!((t - 4.9).abs() < 1e-6, "{t}");
        let dda = g.cast_dda(pt(5.0, 5.0), pt(1.0, 0.0), 20.0).unwrap();
        assert!((dda - 4.9).abs() < 1e-9, "{dda}");
    }

    #[test]
    fn marching_agrees_with_the_cell_walk_in_every_direction() {
        let g = room();
        for k in 0..360 {
            let a = f64::from(k).to_radians();
            let dir = pt(a.cos(), a.sin());
            let o = pt(3.3, 6.1);
            let m = g.cast(o, dir, 20.0).unwrap();
            let d = g.cast_dda(o, dir, 20.0).unwrap();
            assert!((m - d).abs() < 1e-6, "angle {k}: march {m} dda {d}");
        }
    }

    #[test]
    fn clearance_is_a_lower_bound_in_metres() {
        let g = room();
        // The inner face of the west wall is at x = 0.1.
        let c = g.clearance(pt(1.05, 5.05));
        assert!(c <= 0.95 && c > 0.95 - 0.1, "{c}");
    }

    #[test]
    fn discs_touching_a_wall_are_not_free() {
        let g = room();
        assert!(g.disc_is_free(pt(5.0, 5.0), 0.25));
        assert!(g.disc_is_free(pt(0.36, 5.0), 0.25));
        assert!(!g.disc_is_free(pt(0.34, 5.0), 0.25));
        assert!(!g.disc_is_free(pt(-3.0, 5.0), 0.25));
    }
}
