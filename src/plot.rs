//! Small SVG line plots with labelled axes (the pictures of `bristle surface`), and an
//! axonometric view for the action surface (Fig. 11.38). No dependencies.

use std::fmt::Write;

/// One polyline of a plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// Points (x, y) in data units; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// Dashed line.
    pub dashed: bool,
    /// Colour (any SVG colour).
    pub colour: String,
}

/// A 2-D line plot.
#[derive(Debug, Clone)]
pub struct LinePlot {
    /// Title.
    pub title: String,
    /// Label of the x axis, with the unit.
    pub xlabel: String,
    /// Label of the y axis, with the unit.
    pub ylabel: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Same scale on both axes (friction circles).
    pub equal_aspect: bool,
}

/// A palette of distinguishable colours.
pub const PALETTE: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#e377c2",
];

/// The indices (first, last) of the multiples of `step` inside [lo, hi], or (`outward`)
/// of those covering it (to rounding: a multiple a 1e-9 step beyond a bound counts as on it).
fn step_range(lo: f64, hi: f64, step: f64, outward: bool) -> (i64, i64) {
    let (a, b) = (lo / step, hi / step);
    if outward {
        ((a + 1e-9).floor() as i64, (b - 1e-9).ceil() as i64)
    } else {
        ((a - 1e-9).ceil() as i64, (b + 1e-9).floor() as i64)
    }
}

/// The tick step for [lo, hi] (finite, lo < hi): 1, 2, 2.5 or 5 × 10^k giving 5–8 ticks
/// where one does, the count closest to `target` among those (else overall).
fn nice_step(lo: f64, hi: f64, target: f64, outward: bool) -> f64 {
    let k0 = ((hi - lo) / 20.0).log10().floor() as i32;
    let mut best: Option<((bool, f64), f64)> = None;
    for k in k0..=k0 + 3 {
        for m in [1.0, 2.0, 2.5, 5.0] {
            let step = m * 10f64.powi(k);
            let (i0, i1) = step_range(lo, hi, step, outward);
            let c = (i1 - i0 + 1) as f64;
            let key = ((5.0..=8.0).contains(&c), -(c - target).abs());
            if best.is_none_or(|b| key > b.0) {
                best = Some((key, step));
            }
        }
    }
    best.map_or(hi - lo, |b| b.1)
}

/// "Nice" tick positions inside [lo, hi] ([`nice_step`]: 5–8 ticks where a nice step gives
/// them, the count closest to `target`).
pub fn ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !lo.is_finite() || !hi.is_finite() || hi <= lo {
        return vec![lo];
    }
    let step = nice_step(lo, hi, target as f64, false);
    let (i0, i1) = step_range(lo, hi, step, false);
    (i0..=i1).map(|i| i as f64 * step).collect()
}

/// The axis of data on [lo, hi] widened to nice limits: multiples of a 1, 2, 2.5 or
/// 5 × 10^k step with 5–8 ticks (the count closest to 6). Returns (lower limit, upper limit,
/// ticks).
pub fn nice_axis(lo: f64, hi: f64) -> (f64, f64, Vec<f64>) {
    if !lo.is_finite() || !hi.is_finite() || hi <= lo {
        let c = if lo.is_finite() { lo } else { 0.0 };
        let d = 0.5 * c.abs().max(1.0);
        return nice_axis(c - d, c + d);
    }
    let step = nice_step(lo, hi, 6.0, true);
    let (i0, i1) = step_range(lo, hi, step, true);
    let t: Vec<f64> = (i0..=i1).map(|i| i as f64 * step).collect();
    (t[0], t[t.len() - 1], t)
}

/// A colour for curve `i` of a family of `n`: the palette while it lasts (n ≤ 8), else a
/// sequential map (viridis), so that no two curves of a family share a colour.
pub fn family_colour(i: usize, n: usize) -> String {
    if n <= PALETTE.len() {
        return PALETTE[i % PALETTE.len()].to_string();
    }
    // Viridis at five anchors, linearly interpolated.
    const V: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    // Up to 0.9 of the map: its yellow end is hard to see on white.
    let t = 0.9 * i.min(n - 1) as f64 / (n - 1) as f64 * 4.0;
    let j = (t.floor() as usize).min(3);
    let f = t - j as f64;
    let c: Vec<u8> = (0..3)
        .map(|a| (V[j][a] + f * (V[j + 1][a] - V[j][a])).round() as u8)
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Indices of the series drawn (the first of each group of coinciding ones), each with the
/// labels of its group: two series coincide where they have the same points within 1e-4 of
/// the plot's extent (a twentieth of a pixel), as curves equal by a symmetry do.
fn coincident_groups(series: &[Series], span: (f64, f64)) -> Vec<(usize, Vec<String>)> {
    let same = |a: &Series, b: &Series| {
        a.points.len() == b.points.len()
            && a.dashed == b.dashed
            && a.points.iter().zip(&b.points).all(|(p, q)| {
                let ok = |u: f64, v: f64, s: f64| {
                    (u.is_nan() && v.is_nan()) || (u - v).abs() <= 1e-4 * s
                };
                ok(p.0, q.0, span.0) && ok(p.1, q.1, span.1)
            })
    };
    let mut groups: Vec<(usize, Vec<String>)> = Vec::new();
    for (j, ser) in series.iter().enumerate() {
        match groups.iter_mut().find(|(i, _)| same(&series[*i], ser)) {
            Some((_, labels)) => {
                if !ser.label.is_empty() {
                    labels.push(ser.label.clone());
                }
            }
            None => groups.push((
                j,
                if ser.label.is_empty() {
                    vec![]
                } else {
                    vec![ser.label.clone()]
                },
            )),
        }
    }
    groups
}

fn fmt_tick(v: f64, step: f64) -> String {
    // As many decimals as the step needs (2.5 → 1, 0.05 → 2, 1000 → 0).
    let dec = (0..8)
        .find(|&d| {
            let m = step * 10f64.powi(d);
            (m - m.round()).abs() < 1e-6 * m.abs().max(1.0)
        })
        .unwrap_or(8) as usize;
    let s = format!("{v:.dec$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

/// SVG path data through screen points; `None` (a non-finite data point) lifts the pen.
fn path_data(points: impl Iterator<Item = Option<(f64, f64)>>, decimals: usize) -> String {
    let mut d = String::new();
    let mut pen = false;
    for p in points {
        match p {
            Some((x, y)) => {
                let _ = write!(
                    d,
                    "{}{x:.decimals$},{y:.decimals$} ",
                    if pen { "L" } else { "M" }
                );
                pen = true;
            }
            None => pen = false,
        }
    }
    d.truncate(d.trim_end().len());
    d
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn bounds(series: &[Series]) -> (f64, f64, f64, f64) {
    let mut b = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
            }
        }
    }
    if !b.0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |lo: f64, hi: f64| {
        let d = if hi > lo {
            0.05 * (hi - lo)
        } else {
            0.5 * lo.abs().max(1.0)
        };
        (lo - d, hi + d)
    };
    let (x0, x1) = pad(b.0, b.1);
    let (y0, y1) = pad(b.2, b.3);
    (x0, x1, y0, y1)
}

impl LinePlot {
    /// Renders the plot as a standalone SVG document.
    pub fn to_svg(&self) -> String {
        let (w, h) = (720.0, 540.0);
        let (ml, mr, mt, mb) = (90.0, 190.0, 50.0, 70.0);
        let (pw, ph) = (w - ml - mr, h - mt - mb);
        let (mut x0, mut x1, mut y0, mut y1) = bounds(&self.series);
        let mut nice = None;
        if !self.equal_aspect {
            let (a0, a1, xt) = nice_axis(x0, x1);
            let (b0, b1, yt) = nice_axis(y0, y1);
            (x0, x1, y0, y1) = (a0, a1, b0, b1);
            nice = Some((xt, yt));
        }
        if self.equal_aspect {
            // Same units per pixel on both axes.
            let sx = (x1 - x0) / pw;
            let sy = (y1 - y0) / ph;
            let s = sx.max(sy);
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            x0 = cx - 0.5 * s * pw;
            x1 = cx + 0.5 * s * pw;
            y0 = cy - 0.5 * s * ph;
            y1 = cy + 0.5 * s * ph;
        }
        let px = |x: f64| ml + (x - x0) / (x1 - x0) * pw;
        let py = |y: f64| mt + ph - (y - y0) / (y1 - y0) * ph;
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="13">"#
        );
        let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="28" text-anchor="middle" font-size="14">{}</text>"#,
            w / 2.0,
            esc(&self.title)
        );
        // Grid and ticks.
        let (xt, yt) = nice.unwrap_or_else(|| (ticks(x0, x1, 7), ticks(y0, y1, 6)));
        let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
        let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
        let _ = writeln!(s, r##"<g stroke="#e4e4e4" stroke-width="1">"##);
        for &t in &xt {
            let _ = writeln!(
                s,
                r#"<line x1="{0:.2}" y1="{1:.2}" x2="{0:.2}" y2="{2:.2}"/>"#,
                px(t),
                mt,
                mt + ph
            );
        }
        for &t in &yt {
            let _ = writeln!(
                s,
                r#"<line x1="{1:.2}" y1="{0:.2}" x2="{2:.2}" y2="{0:.2}"/>"#,
                py(t),
                ml,
                ml + pw
            );
        }
        let _ = writeln!(s, "</g>");
        // Zero lines.
        let _ = writeln!(s, r##"<g stroke="#999" stroke-width="1">"##);
        if x0 < 0.0 && x1 > 0.0 {
            let _ = writeln!(
                s,
                r#"<line x1="{0:.2}" y1="{1:.2}" x2="{0:.2}" y2="{2:.2}"/>"#,
                px(0.0),
                mt,
                mt + ph
            );
        }
        if y0 < 0.0 && y1 > 0.0 {
            let _ = writeln!(
                s,
                r#"<line x1="{1:.2}" y1="{0:.2}" x2="{2:.2}" y2="{0:.2}"/>"#,
                py(0.0),
                ml,
                ml + pw
            );
        }
        let _ = writeln!(s, "</g>");
        let _ = writeln!(
            s,
            r#"<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
        );
        for &t in &xt {
            let _ = writeln!(
                s,
                r#"<text x="{:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
                px(t),
                mt + ph + 18.0,
                fmt_tick(t, xstep)
            );
        }
        for &t in &yt {
            let _ = writeln!(
                s,
                r#"<text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"#,
                ml - 6.0,
                py(t) + 4.0,
                fmt_tick(t, ystep)
            );
        }
        let _ = writeln!(
            s,
            r#"<text class="xlabel" x="{:.1}" y="{:.1}" text-anchor="middle" font-size="14">{}</text>"#,
            ml + pw / 2.0,
            h - 22.0,
            esc(&self.xlabel)
        );
        let _ = writeln!(
            s,
            r#"<text class="ylabel" x="22" y="{:.1}" text-anchor="middle" font-size="14" transform="rotate(-90 22 {:.1})">{}</text>"#,
            mt + ph / 2.0,
            mt + ph / 2.0,
            esc(&self.ylabel)
        );
        // Lines, clipped to the plot area.
        let _ = writeln!(
            s,
            r#"<defs><clipPath id="area"><rect x="{ml}" y="{mt}" width="{pw}" height="{ph}"/></clipPath></defs>"#
        );
        let _ = writeln!(
            s,
            r#"<g clip-path="url(#area)" fill="none" stroke-width="1.6">"#
        );
        let groups = coincident_groups(&self.series, (x1 - x0, y1 - y0));
        for ser in groups.iter().map(|(i, _)| &self.series[*i]) {
            let d = path_data(
                ser.points
                    .iter()
                    .map(|&(x, y)| (x.is_finite() && y.is_finite()).then(|| (px(x), py(y)))),
                2,
            );
            let dash = if ser.dashed {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            };
            let _ = writeln!(s, r#"<path d="{}" stroke="{}"{dash}/>"#, d, ser.colour);
        }
        let _ = writeln!(s, "</g>");
        // Legend.
        let mut ly = mt + 8.0;
        for (i, labels) in groups.iter().filter(|(_, l)| !l.is_empty()) {
            let ser = &self.series[*i];
            let label = if labels.len() > 1 {
                format!("{} (coincide)", labels.join(", "))
            } else {
                labels[0].clone()
            };
            let dash = if ser.dashed {
                r#" stroke-dasharray="6 4""#
            } else {
                ""
            };
            let _ = writeln!(
                s,
                r#"<line x1="{:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{}" stroke-width="2"{dash}/><text x="{:.1}" y="{:.1}">{}</text>"#,
                ml + pw + 12.0,
                ml + pw + 40.0,
                ser.colour,
                ml + pw + 46.0,
                ly + 4.0,
                esc(&label)
            );
            ly += 18.0;
        }
        s.push_str("</svg>\n");
        s
    }
}

/// A 3-D polyline for [`surface_view`].
#[derive(Debug, Clone)]
pub struct Line3 {
    /// Points (x, y, z) in data units.
    pub points: Vec<[f64; 3]>,
    /// Colour.
    pub colour: String,
}

/// An axonometric view of 3-D polylines (the tire action surface, Fig. 11.38), each axis
/// scaled to its own range, with labelled axes.
pub fn surface_view(title: &str, labels: [&str; 3], lines: &[Line3]) -> String {
    let (w, h) = (760.0, 620.0);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for l in lines {
        for p in &l.points {
            for a in 0..3 {
                if p[a].is_finite() {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                }
            }
        }
    }
    for a in 0..3 {
        if hi[a].is_nan() || lo[a].is_nan() || hi[a] <= lo[a] {
            lo[a] = if lo[a].is_finite() { lo[a] - 1.0 } else { -1.0 };
            hi[a] = lo[a] + 2.0;
        }
    }
    // Unit cube → screen: x to the right-down, y to the left-down, z up.
    let (cx, cy, r) = (w / 2.0, h / 2.0 + 25.0, 200.0);
    let proj = |p: [f64; 3]| {
        let u: Vec<f64> = (0..3)
            .map(|a| 2.0 * (p[a] - lo[a]) / (hi[a] - lo[a]) - 1.0)
            .collect();
        let sx = cx + r * (0.8 * u[0] - 0.8 * u[1]);
        let sy = cy + r * (0.3 * u[0] + 0.3 * u[1] - 0.6 * u[2]);
        (sx, sy)
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="28" text-anchor="middle" font-size="14">{}</text>"#,
        w / 2.0,
        esc(title)
    );
    // Box edges at the back and the three labelled axes from the corner (lo, lo, lo).
    let corner = [lo[0], lo[1], lo[2]];
    let _ = writeln!(s, r##"<g stroke="#888" stroke-width="1" fill="none">"##);
    for a in 0..3 {
        let mut end = corner;
        end[a] = hi[a];
        let (x1, y1) = proj(corner);
        let (x2, y2) = proj(end);
        let _ = writeln!(
            s,
            r#"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}"/>"#
        );
        let ts = ticks(lo[a], hi[a], 5);
        let step = if ts.len() > 1 {
            ts[1] - ts[0]
        } else {
            hi[a] - lo[a]
        };
        for &t in &ts {
            let mut p = corner;
            p[a] = t;
            let (tx, ty) = proj(p);
            let _ = writeln!(
                s,
                r##"<circle cx="{tx:.1}" cy="{ty:.1}" r="1.5" fill="#888"/><text x="{:.1}" y="{:.1}" font-size="11" fill="#444" stroke="none">{}</text>"##,
                tx + 4.0,
                ty + 12.0,
                fmt_tick(t, step)
            );
        }
        let (lx, ly) = proj(end);
        let _ = writeln!(
            s,
            r#"<text class="axislabel" x="{:.1}" y="{:.1}" font-size="14" fill="black" stroke="none">{}</text>"#,
            lx + 6.0,
            ly - 6.0,
            esc(labels[a])
        );
    }
    let _ = writeln!(s, "</g>");
    let _ = writeln!(s, r#"<g fill="none" stroke-width="1.1">"#);
    for l in lines {
        let d = path_data(
            l.points
                .iter()
                .map(|p| p.iter().all(|v| v.is_finite()).then(|| proj(*p))),
            1,
        );
        let _ = writeln!(s, r#"<path d="{d}" stroke="{}"/>"#, l.colour);
    }
    let _ = writeln!(s, "</g>");
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_five_to_eight_nice_steps() {
        let mut cases = 0;
        for e in -6..7 {
            for span in [1.0, 1.3, 1.7, 2.2, 3.0, 3.9, 4.5, 6.1, 7.7, 9.4] {
                for off in [-0.73, -0.5, 0.0, 0.11, 0.5, 2.0] {
                    let w = span * 10f64.powi(e);
                    let (lo, hi) = (off * w, off * w + w);
                    let (l0, l1, t) = nice_axis(lo, hi);
                    assert!((5..=8).contains(&t.len()), "[{lo}, {hi}]: {t:?}");
                    // Within rounding of the data (a tick a 1e-9 step inside is the limit).
                    assert!(l0 <= lo + 1e-8 * w && l1 >= hi - 1e-8 * w);
                    assert_eq!((l0, l1), (t[0], *t.last().unwrap()));
                    let step = t[1] - t[0];
                    let m = step / 10f64.powf(step.log10().floor());
                    assert!(
                        [1.0, 2.0, 2.5, 5.0, 10.0]
                            .iter()
                            .any(|c| (m - c).abs() < 1e-9),
                        "[{lo}, {hi}]: step {step}"
                    );
                    assert!(l1 - l0 <= 2.0 * w, "[{lo}, {hi}] widened to [{l0}, {l1}]");
                    cases += 1;
                }
            }
        }
        assert_eq!(cases, 13 * 10 * 6);
    }

    #[test]
    fn tick_labels_carry_no_useless_decimals() {
        // The action surface's axes once read "20.00000" and "2000.0".
        let lines = [Line3 {
            points: vec![
                [0.0, -3000.0, -20.0],
                [1000.0, 0.0, 0.0],
                [2000.0, 3000.0, 20.0],
            ],
            colour: "#000".into(),
        }];
        let svg = surface_view("t", ["x", "y", "z"], &lines);
        let labels: Vec<&str> = svg
            .split("fill=\"#444\" stroke=\"none\">")
            .skip(1)
            .map(|s| s.split('<').next().unwrap())
            .collect();
        assert!(labels.len() >= 15, "{labels:?}");
        for l in &labels {
            assert!(!(l.contains('.') && l.ends_with('0')), "label {l}");
        }
    }

    #[test]
    fn family_colours_never_collide() {
        for n in 1..=40 {
            let c: std::collections::BTreeSet<String> =
                (0..n).map(|i| family_colour(i, n)).collect();
            assert_eq!(c.len(), n, "{n} curves");
        }
    }

    #[test]
    fn coinciding_curves_are_drawn_once_and_said_so() {
        let s = |label: &str, k: f64| Series {
            label: label.into(),
            points: (0..20).map(|i| (i as f64, k * (i as f64).sin())).collect(),
            dashed: false,
            colour: "#000".into(),
        };
        let svg = LinePlot {
            title: "t".into(),
            xlabel: "x".into(),
            ylabel: "y".into(),
            series: vec![s("A", 1.0), s("B", 1.0), s("C", 2.0)],
            equal_aspect: false,
        }
        .to_svg();
        assert_eq!(svg.matches("<path ").count(), 2);
        assert!(
            svg.contains("A, B (coincide)") && svg.contains(">C<"),
            "{svg}"
        );
    }
}
