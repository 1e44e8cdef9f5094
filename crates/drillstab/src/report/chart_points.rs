//! The chart's `points.csv` rows (`drillstab chart`, the report's `chart_points.csv`): one
//! evaluated node ([`ChartNode`]) per line, written so that it reads back exactly, with a
//! check field that refuses a row cut short, changed, or written for another chart (the
//! resume of an interrupted chart reads its own rows back).

use crate::analysis::chart::{ChartNode, NodeClass, NodeValue};

/// Header of a chart's `points.csv` (one [`to_row`] per line).
pub const POINTS_HEADER: &str = "speed_rpm,speed_rad_s,wob_kN,growth_rate_1_s,frequency_rad_s,stable,dominant,grid_i,grid_j,check";

/// The node as a `points.csv` row: speed \[rpm, rad/s\], WOB \[kN\], growth rate \[1/s\],
/// frequency \[rad/s\], stable (empty for no drilling), dominant motion, grid indices, and
/// a check field: the CRC-32 (8 hex digits) of `key` and the row before it. Numbers in
/// shortest round-trip form, so a row reads back exactly. `key` 0 for a chart that is not
/// resumed; [`chart_key`] of its description otherwise.
pub fn to_row(node: &ChartNode, key: u32) -> String {
    let (stable, dominant) = match node.value.class {
        NodeClass::Stable => ("true", "none"),
        NodeClass::UnstableAxial => ("false", "axial"),
        NodeClass::UnstableTorsional => ("false", "torsional"),
        NodeClass::NoDrilling => ("", "no-drilling"),
    };
    let body = format!(
        "{},{},{},{},{},{},{},{},{}",
        node.speed * 60.0 / (2.0 * std::f64::consts::PI),
        node.speed,
        node.wob / 1e3,
        node.value.growth_rate,
        node.value.frequency,
        stable,
        dominant,
        node.i,
        node.j
    );
    format!("{body},{:08x}", row_check(key, &body))
}

/// Reads a [`to_row`] row back: None unless the check field matches `key` and the row,
/// every field parses, and the numbers fit the class (finite growth rate and frequency for
/// a drilling node, NaN for no drilling).
pub fn from_row(line: &str, key: u32) -> Option<ChartNode> {
    let (body, check) = line.rsplit_once(',')?;
    if check.len() != 8 || u32::from_str_radix(check, 16).ok()? != row_check(key, body) {
        return None;
    }
    let f: Vec<&str> = body.split(',').collect();
    if f.len() != 9 {
        return None;
    }
    let class = match (f[5], f[6]) {
        ("true", "none") => NodeClass::Stable,
        ("false", "axial") => NodeClass::UnstableAxial,
        ("false", "torsional") => NodeClass::UnstableTorsional,
        ("", "no-drilling") => NodeClass::NoDrilling,
        _ => return None,
    };
    let value = NodeValue {
        growth_rate: f[3].parse().ok()?,
        frequency: f[4].parse().ok()?,
        class,
    };
    let finite = value.growth_rate.is_finite() && value.frequency.is_finite();
    if finite == (class == NodeClass::NoDrilling) {
        return None;
    }
    Some(ChartNode {
        i: f[7].parse().ok()?,
        j: f[8].parse().ok()?,
        speed: f[1].parse().ok()?,
        wob: f[2].parse::<f64>().ok()? * 1e3,
        value,
    })
}

/// The key of a chart's rows ([`to_row`]): the CRC-32 of a text that describes the chart
/// completely (ranges, resolution, parameters).
pub fn chart_key(description: &str) -> u32 {
    crc32fast::hash(description.as_bytes())
}

/// CRC-32 of `key` (little-endian) followed by `body`.
fn row_check(key: u32, body: &str) -> u32 {
    let mut h = crc32fast::Hasher::new();
    h.update(&key.to_le_bytes());
    h.update(body.as_bytes());
    h.finalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(i: u32, growth_rate: f64, class: NodeClass) -> ChartNode {
        let frequency = if class == NodeClass::NoDrilling {
            f64::NAN
        } else {
            1.0 / 3.0
        };
        ChartNode {
            i,
            j: 2 * i,
            speed: 0.1 + i as f64 / 7.0,
            wob: 1e3 * (1.0 + i as f64 / 3.0),
            value: NodeValue {
                growth_rate,
                frequency,
                class,
            },
        }
    }

    #[test]
    fn rows_read_back_exactly_and_truncated_or_foreign_rows_are_refused() {
        let nodes = [
            node(0, -0.125, NodeClass::Stable),
            node(1, 0.3, NodeClass::UnstableAxial),
            node(2, 1e-17, NodeClass::UnstableTorsional),
            node(3, f64::NAN, NodeClass::NoDrilling),
        ];
        for n in &nodes {
            let row = to_row(n, 0);
            let back = from_row(&row, 0).unwrap();
            assert_eq!((back.i, back.j, back.speed), (n.i, n.j, n.speed));
            assert_eq!(back.value.class, n.value.class);
            let (g, g0) = (back.value.growth_rate, n.value.growth_rate);
            assert!(g == g0 || (g.is_nan() && g0.is_nan()), "{g} {g0}");
            // cutting the grid indices off leaves 8 fields
            assert!(from_row(&row[..row.len() - 4], 0).is_none(), "{row}");
            // another chart's key
            assert!(from_row(&row, 1).is_none());
            assert!(from_row(&to_row(n, 7), 7).is_some());
        }
        assert!(from_row("120,12.5,10", 0).is_none());
    }
}
