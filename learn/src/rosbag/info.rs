//! What `trp info` reports about a bag, as `ros2 bag info` does: files, storage, size,
//! duration and time span, message counts per topic and type, and for each laser topic its
//! beams, field of view and ranges (declared and seen).

use super::msgs::{self, Kind, LaserScan};
use super::{Bag, BagError, Storage, Topic};
use std::collections::HashMap;
use std::fmt;

/// The geometry and ranges of one laser topic over all its scans.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LaserInfo {
    pub topic: String,
    pub frame_id: String,
    pub scans: u64,
    pub beams_min: usize,
    pub beams_max: usize,
    pub angle_min: f64,
    pub angle_max: f64,
    pub angle_increment: f64,
    /// Declared range limits.
    pub range_min: f64,
    pub range_max: f64,
    /// Nearest and farthest valid return seen, when any.
    pub seen: Option<(f64, f64)>,
    /// Beams without a valid return (inf, NaN, or outside the declared limits).
    pub invalid: u64,
    pub beams: u64,
}

/// The report of `trp info`.
#[derive(Debug, Clone, PartialEq)]
pub struct BagInfo {
    pub files: Vec<String>,
    pub storage: Option<Storage>,
    pub size: u64,
    pub topics: Vec<Topic>,
    /// First and last log time, ns since the epoch.
    pub span: Option<(i64, i64)>,
    pub lasers: Vec<LaserInfo>,
}

/// Read every message of `bag`, decoding the laser scans.
pub fn info(bag: &Bag) -> Result<BagInfo, BagError> {
    let mut span: Option<(i64, i64)> = None;
    let mut lasers: HashMap<usize, LaserInfo> = HashMap::new();
    let mut scan = LaserScan::default();
    let topics = bag.read(&mut |topics, m| {
        span = Some(match span {
            None => (m.log_time, m.log_time),
            Some((a, b)) => (a.min(m.log_time), b.max(m.log_time)),
        });
        let Some(topic) = topics.get(m.topic) else {
            return Ok(());
        };
        let (Some(Kind::LaserScan), Some(enc)) = (topic.kind, topic.encoding) else {
            return Ok(());
        };
        msgs::decode_scan(m.data, enc, &mut scan)
            .map_err(|e| format!("{}: {e}", topic.type_name))?;
        let l = lasers.entry(m.topic).or_insert_with(|| LaserInfo {
            topic: topic.name.clone(),
            frame_id: scan.header.frame_id.clone(),
            beams_min: usize::MAX,
            ..LaserInfo::default()
        });
        if l.scans == 0 {
            l.angle_min = f64::from(scan.angle_min);
            l.angle_max = f64::from(scan.angle_max);
            l.angle_increment = f64::from(scan.angle_increment);
            l.range_min = f64::from(scan.range_min);
            l.range_max = f64::from(scan.range_max);
        }
        l.scans += 1;
        l.beams_min = l.beams_min.min(scan.ranges.len());
        l.beams_max = l.beams_max.max(scan.ranges.len());
        for &r in &scan.ranges {
            let r = f64::from(r);
            l.beams += 1;
            let valid =
                r.is_finite() && r >= f64::from(scan.range_min) && r <= f64::from(scan.range_max);
            if !valid {
                l.invalid += 1;
                continue;
            }
            l.seen = Some(match l.seen {
                None => (r, r),
                Some((a, b)) => (a.min(r), b.max(r)),
            });
        }
        Ok(())
    })?;
    let mut lasers: Vec<(usize, LaserInfo)> = lasers.into_iter().collect();
    lasers.sort_by_key(|(i, _)| *i);
    Ok(BagInfo {
        files: bag
            .files
            .iter()
            .map(|(p, _)| p.display().to_string())
            .collect(),
        storage: bag.storage(),
        size: bag.size(),
        topics,
        span,
        lasers: lasers.into_iter().map(|(_, l)| l).collect(),
    })
}

/// `YYYY-MM-DD HH:MM:SS.mmm UTC` of nanoseconds since the epoch (proleptic Gregorian).
pub fn utc(ns: i64) -> String {
    let secs = ns.div_euclid(1_000_000_000);
    let ms = ns.rem_euclid(1_000_000_000) / 1_000_000;
    let days = secs.div_euclid(86_400);
    let tod = secs.rem_euclid(86_400);
    // Days to civil date (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}.{ms:03} UTC",
        tod / 3600,
        tod % 3600 / 60,
        tod % 60
    )
}

fn size(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1024.0 * 1024.0 {
        format!("{:.1} MiB", b / (1024.0 * 1024.0))
    } else if b >= 1024.0 {
        format!("{:.1} KiB", b / 1024.0)
    } else {
        format!("{bytes} B")
    }
}

impl fmt::Display for BagInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "Files:             {}",
            self.files.join("\n                   ")
        )?;
        writeln!(f, "Bag size:          {}", size(self.size))?;
        writeln!(
            f,
            "Storage id:        {}",
            self.storage.map_or("?", Storage::name)
        )?;
        match self.span {
            Some((a, b)) => {
                writeln!(f, "Duration:          {:.3} s", (b - a) as f64 / 1e9)?;
                writeln!(
                    f,
                    "Start:             {} ({}.{:09})",
                    utc(a),
                    a.div_euclid(1_000_000_000),
                    a.rem_euclid(1_000_000_000)
                )?;
                writeln!(
                    f,
                    "End:               {} ({}.{:09})",
                    utc(b),
                    b.div_euclid(1_000_000_000),
                    b.rem_euclid(1_000_000_000)
                )?;
            }
            None => writeln!(f, "Duration:          0 s (no messages)")?,
        }
        let total: u64 = self.topics.iter().map(|t| t.count).sum();
        writeln!(f, "Messages:          {total}")?;
        let name_w = self.topics.iter().map(|t| t.name.len()).max().unwrap_or(0);
        let type_w = self
            .topics
            .iter()
            .map(|t| t.type_name.len())
            .max()
            .unwrap_or(0);
        for (i, t) in self.topics.iter().enumerate() {
            writeln!(
                f,
                "{}Topic: {:<name_w$} | Type: {:<type_w$} | Count: {:>6} | Serialization Format: {}{}",
                if i == 0 { "Topic information: " } else { "                   " },
                t.name,
                t.type_name,
                t.count,
                t.serialization,
                if t.decoded() { "" } else { " | not read by trp" }
            )?;
        }
        let skipped = super::raw::skipped_types(&self.topics);
        if !skipped.is_empty() {
            let n: u64 = skipped.iter().map(|(_, c)| c).sum();
            writeln!(
                f,
                "Not read:          {n} messages of {} ({})",
                crate::abstraction::plural(skipped.len() as u64, "type"),
                skipped
                    .iter()
                    .map(|(t, c)| format!("{t}: {c}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )?;
        }
        for l in &self.lasers {
            let beams = if l.beams_min == l.beams_max {
                format!("{}", l.beams_max)
            } else {
                format!("{}-{}", l.beams_min, l.beams_max)
            };
            let fov = (l.angle_max - l.angle_min).to_degrees();
            writeln!(
                f,
                "Laser {} (frame {}): {} scans, {beams} beams, field of view {fov:.1} deg \
                 ({:.1} to {:.1} deg, {:.2} deg steps), ranges {:.2}-{:.2} m declared, {}; \
                 {:.1}% of beams without a return",
                l.topic,
                l.frame_id,
                l.scans,
                l.angle_min.to_degrees(),
                l.angle_max.to_degrees(),
                l.angle_increment.to_degrees(),
                l.range_min,
                l.range_max,
                match l.seen {
                    Some((a, b)) => format!("{a:.3}-{b:.3} m seen"),
                    None => "no valid return seen".to_string(),
                },
                100.0 * l.invalid as f64 / (l.beams.max(1)) as f64
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates() {
        assert_eq!(utc(0), "1970-01-01 00:00:00.000 UTC");
        assert_eq!(
            utc(1_727_032_732_184_428_829),
            "2024-09-22 19:18:52.184 UTC"
        );
        assert_eq!(utc(951_782_400_000_000_000), "2000-02-29 00:00:00.000 UTC");
    }
}
