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
    /// Text written beside the curve's last point (the labels of secondary curves, such
    /// as the dashed lines of constant σy in a Gough plot).
    pub end_label: Option<String>,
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

/// The sequential colour map viridis at t ∈ [0, 1] (dark blue to yellow), as RGB.
pub fn viridis(t: f64) -> [f64; 3] {
    // Viridis at five anchors, linearly interpolated.
    const V: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * 4.0;
    let j = (t.floor() as usize).min(3);
    let f = t - j as f64;
    [0, 1, 2].map(|a| V[j][a] + f * (V[j + 1][a] - V[j][a]))
}

/// An RGB triple (0–255 each) as an SVG colour.
fn hex(c: [f64; 3]) -> String {
    let b = |v: f64| v.round().clamp(0.0, 255.0) as u8;
    format!("#{:02x}{:02x}{:02x}", b(c[0]), b(c[1]), b(c[2]))
}

/// A colour for curve `i` of a family of `n`: the palette while it lasts (n ≤ 8), else a
/// sequential map (viridis), so that no two curves of a family share a colour.
pub fn family_colour(i: usize, n: usize) -> String {
    if n <= PALETTE.len() {
        return PALETTE[i % PALETTE.len()].to_string();
    }
    // Up to 0.9 of the map: its yellow end is hard to see on white.
    hex(viridis(0.9 * i.min(n - 1) as f64 / (n - 1) as f64))
}

/// A group of series with the same points: the first is drawn, the labels of all are kept.
struct Group {
    first: usize,
    labels: Vec<String>,
    end_labels: Vec<String>,
}

/// The series drawn (the first of each group of coinciding ones), each with the labels of
/// its group: two series coincide where they have the same points within 1e-4 of the plot's
/// extent (a twentieth of a pixel), as curves equal by a symmetry do.
fn coincident_groups(series: &[Series], span: (f64, f64)) -> Vec<Group> {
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
    let mut groups: Vec<Group> = Vec::new();
    for (j, ser) in series.iter().enumerate() {
        let g = match groups.iter_mut().find(|g| same(&series[g.first], ser)) {
            Some(g) => g,
            None => {
                groups.push(Group {
                    first: j,
                    labels: vec![],
                    end_labels: vec![],
                });
                groups.last_mut().expect("just pushed")
            }
        };
        if !ser.label.is_empty() {
            g.labels.push(ser.label.clone());
        }
        if let Some(e) = &ser.end_label {
            g.end_labels.push(e.clone());
        }
    }
    groups
}

/// One text for the labels of coinciding curves: "Fy, σx = -0.3" and "Fy, σx = 0.3" give
/// "Fy, σx = -0.3, 0.3" and `suffix`; labels without a common "… = " prefix are joined whole.
/// Whether every finite value of the series is 0 within 1e-4 of the plot's height `span` (a
/// twentieth of a pixel; it has at least one).
fn at_zero(ser: &Series, span: f64) -> bool {
    let mut ys = ser.points.iter().map(|p| p.1).filter(|y| y.is_finite());
    ys.clone().next().is_some() && ys.all(|y| y.abs() <= 1e-4 * span)
}

fn merged_label(labels: &[String], suffix: &str) -> String {
    if labels.len() == 1 {
        return labels[0].clone();
    }
    let prefix = labels[0].rfind("= ").map(|i| &labels[0][..i + 2]);
    let body = match prefix {
        Some(p) if labels.iter().all(|l| l.starts_with(p)) => {
            let values: Vec<&str> = labels.iter().map(|l| &l[p.len()..]).collect();
            format!("{p}{}", values.join(", "))
        }
        _ => labels.join(", "),
    };
    format!("{body}{suffix}")
}

/// `text` broken at spaces into lines of at most `width` characters (a longer word stays
/// whole on its line).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for word in text.split(' ') {
        if !cur.is_empty() && cur.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut cur));
        }
        if !cur.is_empty() {
            cur.push(' ');
        }
        cur.push_str(word);
    }
    lines.push(cur);
    lines
}

/// Legend text wraps at this many characters (the right margin at 12 px).
const LEGEND_WIDTH: usize = 22;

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

/// `s` as XML/HTML text: `&`, `<`, `>` escaped (for text content, not attribute values).
pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The data's extent; widened by 5 % each side where `pad` (the equal-aspect plots, whose
/// limits are not moved onto ticks).
fn bounds(series: &[Series], pad: bool) -> (f64, f64, f64, f64) {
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
    let widen = |lo: f64, hi: f64| {
        let d = if hi > lo {
            if pad {
                0.05 * (hi - lo)
            } else {
                0.0
            }
        } else {
            0.5 * lo.abs().max(1.0)
        };
        (lo - d, hi + d)
    };
    let (x0, x1) = widen(b.0, b.1);
    let (y0, y1) = widen(b.2, b.3);
    (x0, x1, y0, y1)
}

/// The plot area of a [`LinePlot`] and its data ranges: pixels of the page and of the
/// margins, and the map from data to pixels.
#[derive(Debug, Clone, Copy)]
struct Frame {
    h: f64,
    ml: f64,
    mt: f64,
    pw: f64,
    ph: f64,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Frame {
    fn px(&self, x: f64) -> f64 {
        self.ml + (x - self.x0) / (self.x1 - self.x0) * self.pw
    }
    fn py(&self, y: f64) -> f64 {
        self.mt + self.ph - (y - self.y0) / (self.y1 - self.y0) * self.ph
    }
}

/// The start of a picture `w` × `h` px: the `<svg>` element, a white page, the title.
fn svg_open(w: f64, h: f64, title: &str) -> String {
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
    s
}

/// ` stroke-dasharray="6 4"` for a dashed series.
fn dash(ser: &Series) -> &'static str {
    if ser.dashed {
        r#" stroke-dasharray="6 4""#
    } else {
        ""
    }
}

impl LinePlot {
    /// Renders the plot as a standalone SVG document.
    pub fn to_svg(&self) -> String {
        let (w, h) = (720.0, 540.0);
        let (ml, mr, mt, mb) = (90.0, 200.0, 50.0, 70.0);
        let (pw, ph) = (w - ml - mr, h - mt - mb);
        let (mut x0, mut x1, mut y0, mut y1) = bounds(&self.series, self.equal_aspect);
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
        let f = Frame {
            h,
            ml,
            mt,
            pw,
            ph,
            x0,
            x1,
            y0,
            y1,
        };
        let mut s = svg_open(w, h, &self.title);
        let (xt, yt) = nice.unwrap_or_else(|| (ticks(x0, x1, 7), ticks(y0, y1, 6)));
        self.axes(&mut s, &f, &xt, &yt);
        let groups = coincident_groups(&self.series, (x1 - x0, y1 - y0));
        self.curves(&mut s, &f, &groups);
        self.end_labels(&mut s, &f, &groups);
        self.legend(&mut s, &f, &groups);
        s.push_str("</svg>\n");
        s
    }

    /// The grid, the zero lines, the frame, the ticks and the axis labels.
    fn axes(&self, s: &mut String, f: &Frame, xt: &[f64], yt: &[f64]) {
        let (ml, mt, pw, ph) = (f.ml, f.mt, f.pw, f.ph);
        let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
        let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
        let segment = |s: &mut String, (x1, y1): (f64, f64), (x2, y2): (f64, f64)| {
            let _ = writeln!(
                s,
                r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}"/>"#
            );
        };
        let vline = |s: &mut String, x: f64| segment(s, (f.px(x), mt), (f.px(x), mt + ph));
        let hline = |s: &mut String, y: f64| segment(s, (ml, f.py(y)), (ml + pw, f.py(y)));
        // Grid and ticks.
        let _ = writeln!(s, r##"<g stroke="#e4e4e4" stroke-width="1">"##);
        xt.iter().for_each(|&t| vline(s, t));
        yt.iter().for_each(|&t| hline(s, t));
        let _ = writeln!(s, "</g>");
        // Zero lines.
        let _ = writeln!(s, r##"<g stroke="#999" stroke-width="1">"##);
        if f.x0 < 0.0 && f.x1 > 0.0 {
            vline(s, 0.0);
        }
        if f.y0 < 0.0 && f.y1 > 0.0 {
            hline(s, 0.0);
        }
        let _ = writeln!(s, "</g>");
        let _ = writeln!(
            s,
            r#"<rect x="{ml}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="black"/>"#
        );
        for &t in xt {
            let _ = writeln!(
                s,
                r#"<text class="xtick" x="{:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
                f.px(t),
                mt + ph + 18.0,
                fmt_tick(t, xstep)
            );
        }
        for &t in yt {
            let _ = writeln!(
                s,
                r#"<text class="ytick" x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"#,
                ml - 6.0,
                f.py(t) + 4.0,
                fmt_tick(t, ystep)
            );
        }
        let _ = writeln!(
            s,
            r#"<text class="xlabel" x="{:.1}" y="{:.1}" text-anchor="middle" font-size="14">{}</text>"#,
            ml + pw / 2.0,
            f.h - 22.0,
            esc(&self.xlabel)
        );
        let _ = writeln!(
            s,
            r#"<text class="ylabel" x="22" y="{:.1}" text-anchor="middle" font-size="14" transform="rotate(-90 22 {:.1})">{}</text>"#,
            mt + ph / 2.0,
            mt + ph / 2.0,
            esc(&self.ylabel)
        );
    }

    /// The curves (one a group of coincident series), clipped to the plot area.
    fn curves(&self, s: &mut String, f: &Frame, groups: &[Group]) {
        let (ml, mt, pw, ph) = (f.ml, f.mt, f.pw, f.ph);
        let _ = writeln!(
            s,
            r#"<defs><clipPath id="area"><rect x="{ml}" y="{mt}" width="{pw}" height="{ph}"/></clipPath></defs>"#
        );
        let _ = writeln!(
            s,
            r#"<g clip-path="url(#area)" fill="none" stroke-width="1.6">"#
        );
        for ser in groups.iter().map(|g| &self.series[g.first]) {
            let d = path_data(
                ser.points
                    .iter()
                    .map(|&(x, y)| (x.is_finite() && y.is_finite()).then(|| (f.px(x), f.py(y)))),
                2,
            );
            // A curve that is zero throughout lies on the zero line: drawn wider, with open
            // markers every 40 px, so that it shows (and the legend says so).
            let zero = at_zero(ser, f.y1 - f.y0);
            let _ = writeln!(
                s,
                r#"<path d="{}" stroke="{}"{}{}/>"#,
                d,
                ser.colour,
                dash(ser),
                if zero { r#" stroke-width="3""# } else { "" }
            );
            if zero {
                let _ = writeln!(s, r#"<g class="zeromarks" stroke="{}">"#, ser.colour);
                let mut last = f64::NEG_INFINITY;
                for &(x, y) in ser.points.iter().filter(|(x, _)| x.is_finite()) {
                    let px = f.px(x);
                    if px - last >= 40.0 {
                        let _ = writeln!(
                            s,
                            r#"<circle cx="{px:.1}" cy="{:.1}" r="3.5" fill="white"/>"#,
                            f.py(y)
                        );
                        last = px;
                    }
                }
                let _ = writeln!(s, "</g>");
            }
        }
        let _ = writeln!(s, "</g>");
    }

    /// The labels of secondary curves at their last points, moved off each other.
    fn end_labels(&self, s: &mut String, f: &Frame, groups: &[Group]) {
        let (ml, mt, pw, ph) = (f.ml, f.mt, f.pw, f.ph);
        let mut placed: Vec<(f64, f64, f64)> = Vec::new();
        for g in groups.iter().filter(|g| !g.end_labels.is_empty()) {
            let ser = &self.series[g.first];
            let Some(&(x, y)) = ser
                .points
                .iter()
                .rev()
                .find(|(x, y)| x.is_finite() && y.is_finite())
            else {
                continue;
            };
            let text = merged_label(&g.end_labels, "");
            let tw = 6.3 * text.chars().count() as f64;
            let (sx, sy) = (f.px(x), f.py(y));
            let right = sx + 5.0 + tw <= ml + pw - 2.0;
            let (l, r) = if right {
                (sx + 5.0, sx + 5.0 + tw)
            } else {
                (sx - 5.0 - tw, sx - 5.0)
            };
            let (l, r) = (l.max(ml + 2.0), r.max(ml + 2.0 + tw));
            let clamp = |v: f64| v.clamp(mt + 12.0, mt + ph - 4.0);
            let free = |yy: f64| {
                placed
                    .iter()
                    .all(|&(a, b, c)| (yy - c).abs() >= 12.0 || r < a || l > b)
            };
            let mut ty = clamp(sy + 4.0);
            for k in 1..=12u32 {
                if free(ty) {
                    break;
                }
                let shift = 12.0 * k.div_ceil(2) as f64 * if k % 2 == 1 { 1.0 } else { -1.0 };
                ty = clamp(sy + 4.0 + shift);
            }
            placed.push((l, r, ty));
            let _ = writeln!(
                s,
                r##"<text class="curvelabel" x="{l:.1}" y="{ty:.1}" font-size="11" fill="#333" stroke="white" stroke-width="3" paint-order="stroke">{}</text>"##,
                esc(&text)
            );
        }
    }

    /// The legend: a key and the (wrapped) labels of each group.
    fn legend(&self, s: &mut String, f: &Frame, groups: &[Group]) {
        let (ml, pw) = (f.ml, f.pw);
        let mut ly = f.mt + 8.0;
        for g in groups.iter().filter(|g| !g.labels.is_empty()) {
            let ser = &self.series[g.first];
            let mut label = merged_label(&g.labels, " (coincide)");
            if at_zero(ser, f.y1 - f.y0) {
                label.push_str(": zero throughout");
            }
            let lines = wrap(&label, LEGEND_WIDTH);
            let _ = writeln!(
                s,
                r#"<line class="legendkey" x1="{:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{}" stroke-width="2"{}/>"#,
                ml + pw + 12.0,
                ml + pw + 40.0,
                ser.colour,
                dash(ser)
            );
            for line in lines {
                let _ = writeln!(
                    s,
                    r#"<text class="legend" x="{:.1}" y="{:.1}" font-size="12">{}</text>"#,
                    ml + pw + 46.0,
                    ly + 4.0,
                    esc(&line)
                );
                ly += 15.0;
            }
            ly += 3.0;
        }
    }
}

/// A surface over a parameter grid, for [`surface_view`]: `rows × cols` points (x, y, z) in
/// data units, row-major (point (r, c) at r · cols + c). One row or one column is a curve.
#[derive(Debug, Clone)]
pub struct Mesh3 {
    /// Number of rows (the first parameter).
    pub rows: usize,
    /// Number of columns (the second parameter).
    pub cols: usize,
    /// The points, row-major; a non-finite coordinate leaves out the faces it touches.
    pub points: Vec<[f64; 3]>,
}

/// Azimuth of the viewer of [`surface_view`] (from +x towards +y), rad.
const VIEW_AZIMUTH: f64 = -60.0 * std::f64::consts::PI / 180.0;
/// Elevation of the viewer above the x–y plane, rad.
const VIEW_ELEVATION: f64 = 25.0 * std::f64::consts::PI / 180.0;
/// Half-height of the box in the units of its half-width.
const BOX_HEIGHT: f64 = 0.8;

/// An orthographic view of a surface (the tire action surface, Fig. 11.38): each axis on
/// its own nice limits, the faces coloured by height (viridis, with a colour bar) and lit
/// from above, drawn back to front (painter's order) over the three back panes of the box
/// with their grid lines, ticks on the front edges; a one-row mesh is drawn as a curve
/// coloured by height with its shadow on the floor.
pub fn surface_view(title: &str, labels: [&str; 3], mesh: &Mesh3) -> String {
    let (w, h) = (780.0, 620.0);
    let v = View::fit(mesh, (w, h));
    let mut s = svg_open(w, h, title);
    v.panes(&mut s);
    let (rows, cols) = (mesh.rows, mesh.cols);
    if rows >= 2 && cols >= 2 && mesh.points.len() == rows * cols {
        v.faces(&mut s, mesh);
    } else {
        v.curve(&mut s, mesh);
    }
    // Ticks and labels: x and y on the floor's front edges, z on the leftmost vertical edge.
    let floor_centre = v.scr([0.0, 0.0, v.far[2]]);
    let outward_from = |u: [f64; 3]| {
        let (x, y) = v.scr(u);
        let (dx, dy) = (x - floor_centre.0, y - floor_centre.1);
        let n = (dx * dx + dy * dy).sqrt().max(1e-9);
        (dx / n, dy / n)
    };
    let x_edge = [0.0, v.near[1], v.far[2]];
    v.axis_edge(&mut s, 0, x_edge, outward_from(x_edge), labels[0]);
    let y_edge = [v.near[0], 0.0, v.far[2]];
    v.axis_edge(&mut s, 1, y_edge, outward_from(y_edge), labels[1]);
    let z_edge = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
        .into_iter()
        .map(|(sx, sy)| [sx, sy, 0.0])
        .min_by(|a, b| v.scr(*a).0.total_cmp(&v.scr(*b).0))
        .expect("four edges");
    v.axis_edge(&mut s, 2, z_edge, (-1.0, 0.0), labels[2]);
    colour_bar(&mut s, (w, h), (v.lo[2], v.hi[2]), &v.tk[2], labels[2]);
    s.push_str("</svg>\n");
    s
}

/// The box of [`surface_view`] and its projection: each axis's nice limits and ticks, the
/// box's half-sizes, the viewer's frame (view, right, up), the screen scale and origin, and
/// the back and front sides of the box on each axis.
struct View {
    lo: [f64; 3],
    hi: [f64; 3],
    tk: Vec<Vec<f64>>,
    half: [f64; 3],
    view: [f64; 3],
    right: [f64; 3],
    up: [f64; 3],
    k: f64,
    origin: (f64, f64),
    far: [f64; 3],
    near: [f64; 3],
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn finite3(p: &[f64; 3]) -> bool {
    p.iter().all(|v| v.is_finite())
}

impl View {
    /// The limits of the finite points of `mesh`, the box fitted into the drawing area of a
    /// `page` = (w, h) picture left of the colour bar.
    fn fit(mesh: &Mesh3, (w, h): (f64, f64)) -> View {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in mesh.points.iter().filter(|p| finite3(p)) {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        let mut tk: Vec<Vec<f64>> = Vec::with_capacity(3);
        for a in 0..3 {
            let (l0, l1, t) = nice_axis(lo[a], hi[a]);
            (lo[a], hi[a]) = (l0, l1);
            tk.push(t);
        }
        let half = [1.0, 1.0, BOX_HEIGHT];
        let (sa, ca) = VIEW_AZIMUTH.sin_cos();
        let (se, ce) = VIEW_ELEVATION.sin_cos();
        let view = [ce * ca, ce * sa, se];
        let right = [-sa, ca, 0.0];
        let up = [-se * ca, -se * sa, ce];
        // Fit the box's corners into the drawing area left of the colour bar.
        let corners: Vec<[f64; 3]> = (0..8)
            .map(|c| [0, 1, 2].map(|a| if c >> a & 1 == 1 { half[a] } else { -half[a] }))
            .collect();
        let (mut bx0, mut bx1, mut by0, mut by1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &c in &corners {
            let (x, y) = (dot3(c, right), dot3(c, up));
            (bx0, bx1, by0, by1) = (bx0.min(x), bx1.max(x), by0.min(y), by1.max(y));
        }
        let (ax0, ax1, ay0, ay1) = (110.0, w - 200.0, 70.0, h - 80.0);
        let k = ((ax1 - ax0) / (bx1 - bx0)).min((ay1 - ay0) / (by1 - by0));
        let origin = (
            0.5 * (ax0 + ax1) - k * 0.5 * (bx0 + bx1),
            0.5 * (ay0 + ay1) + k * 0.5 * (by0 + by1),
        );
        let far = [0, 1, 2].map(|a| -view[a].signum() * half[a]);
        let near = [0, 1, 2].map(|a| view[a].signum() * half[a]);
        View {
            lo,
            hi,
            tk,
            half,
            view,
            right,
            up,
            k,
            origin,
            far,
            near,
        }
    }

    /// A point in the box's units ([−1, 1]², [−BOX_HEIGHT, BOX_HEIGHT]).
    fn norm(&self, p: [f64; 3]) -> [f64; 3] {
        let (lo, hi, half) = (self.lo, self.hi, self.half);
        [0, 1, 2].map(|a| half[a] * (2.0 * (p[a] - lo[a]) / (hi[a] - lo[a]) - 1.0))
    }

    /// A point of the box on the screen.
    fn scr(&self, u: [f64; 3]) -> (f64, f64) {
        (
            self.origin.0 + self.k * dot3(u, self.right),
            self.origin.1 - self.k * dot3(u, self.up),
        )
    }

    /// Points of the box as an SVG points list.
    fn pts(&self, us: &[[f64; 3]]) -> String {
        us.iter()
            .map(|&u| {
                let (x, y) = self.scr(u);
                format!("{x:.1},{y:.1}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// The tick `t` of axis `a` in the box's units.
    fn nt(&self, a: usize, t: f64) -> f64 {
        self.half[a] * (2.0 * (t - self.lo[a]) / (self.hi[a] - self.lo[a]) - 1.0)
    }

    /// The colour of the height z.
    fn zcol(&self, z: f64) -> [f64; 3] {
        viridis((z - self.lo[2]) / (self.hi[2] - self.lo[2]))
    }

    /// The three back panes (each at the far side of its axis) with grid lines at the ticks.
    fn panes(&self, s: &mut String) {
        let (far, half) = (self.far, self.half);
        let _ = writeln!(
            s,
            r##"<g class="panes" stroke="#c8c8c8" stroke-width="0.8">"##
        );
        for a in 0..3 {
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let corner = |sb: f64, sc: f64| {
                let mut u = [0.0; 3];
                u[a] = far[a];
                u[b] = sb * half[b];
                u[c] = sc * half[c];
                u
            };
            let quad = [
                corner(-1.0, -1.0),
                corner(1.0, -1.0),
                corner(1.0, 1.0),
                corner(-1.0, 1.0),
            ];
            let _ = writeln!(
                s,
                r##"<polygon points="{}" fill="#f3f3f3"/>"##,
                self.pts(&quad)
            );
            for (d, e) in [(b, c), (c, b)] {
                for &t in &self.tk[d] {
                    let mut u0 = [0.0; 3];
                    u0[a] = far[a];
                    u0[d] = self.nt(d, t);
                    u0[e] = -half[e];
                    let mut u1 = u0;
                    u1[e] = half[e];
                    let _ = writeln!(
                        s,
                        r#"<polyline points="{}" fill="none"/>"#,
                        self.pts(&[u0, u1])
                    );
                }
            }
        }
        let _ = writeln!(s, "</g>");
    }

    /// The surface: its faces lit and coloured by height, back to front.
    fn faces(&self, s: &mut String, mesh: &Mesh3) {
        let (rows, cols) = (mesh.rows, mesh.cols);
        let (view, up, right) = (self.view, self.up, self.right);
        let light = {
            let l = [0, 1, 2].map(|a| view[a] + 0.8 * up[a] - 0.4 * right[a]);
            let n = dot3(l, l).sqrt();
            l.map(|v| v / n)
        };
        let mut faces: Vec<(f64, String)> = Vec::with_capacity((rows - 1) * (cols - 1));
        for r in 0..rows - 1 {
            for c in 0..cols - 1 {
                let q = [
                    mesh.points[r * cols + c],
                    mesh.points[r * cols + c + 1],
                    mesh.points[(r + 1) * cols + c + 1],
                    mesh.points[(r + 1) * cols + c],
                ];
                if !q.iter().all(finite3) {
                    continue;
                }
                let u = q.map(|p| self.norm(p));
                let depth = u.iter().map(|&v| dot3(v, view)).sum::<f64>() / 4.0;
                let d1 = [0, 1, 2].map(|a| u[2][a] - u[0][a]);
                let d2 = [0, 1, 2].map(|a| u[3][a] - u[1][a]);
                let n = [
                    d1[1] * d2[2] - d1[2] * d2[1],
                    d1[2] * d2[0] - d1[0] * d2[2],
                    d1[0] * d2[1] - d1[1] * d2[0],
                ];
                let nn = dot3(n, n).sqrt();
                let shade = if nn > 0.0 {
                    0.72 + 0.28 * (dot3(n, light) / nn).abs()
                } else {
                    1.0
                };
                let z = q.iter().map(|p| p[2]).sum::<f64>() / 4.0;
                let fill = self.zcol(z).map(|v| v * shade);
                faces.push((
                    depth,
                    format!(
                        r#"<polygon class="face" points="{}" fill="{}" stroke="{}"/>"#,
                        self.pts(&u),
                        hex(fill),
                        hex(fill.map(|v| 0.6 * v))
                    ),
                ));
            }
        }
        // Back to front; ties in the order of the grid (deterministic).
        faces.sort_by(|a, b| a.0.total_cmp(&b.0));
        let _ = writeln!(s, r#"<g stroke-width="0.4" stroke-linejoin="round">"#);
        for (_, f) in &faces {
            let _ = writeln!(s, "{f}");
        }
        let _ = writeln!(s, "</g>");
    }

    /// A one-row mesh: its shadow on the floor, then segments coloured by height.
    fn curve(&self, s: &mut String, mesh: &Mesh3) {
        let shadow = path_data(
            mesh.points.iter().map(|p| {
                finite3(p).then(|| {
                    let mut u = self.norm(*p);
                    u[2] = self.far[2];
                    self.scr(u)
                })
            }),
            1,
        );
        let _ = writeln!(
            s,
            r##"<path class="shadow" d="{shadow}" fill="none" stroke="#aaa" stroke-width="1.2" stroke-dasharray="4 3"/>"##
        );
        let _ = writeln!(
            s,
            r#"<g class="curve" stroke-width="2.4" stroke-linecap="round">"#
        );
        for pq in mesh.points.windows(2) {
            if finite3(&pq[0]) && finite3(&pq[1]) {
                let (x0, y0) = self.scr(self.norm(pq[0]));
                let (x1, y1) = self.scr(self.norm(pq[1]));
                let _ = writeln!(
                    s,
                    r#"<line x1="{x0:.1}" y1="{y0:.1}" x2="{x1:.1}" y2="{y1:.1}" stroke="{}"/>"#,
                    hex(self.zcol(0.5 * (pq[0][2] + pq[1][2])))
                );
            }
        }
        let _ = writeln!(s, "</g>");
    }

    /// The ticks and the label `label` of axis `a` along the box edge through `fixed`,
    /// written `outward` (a unit screen direction) from it.
    fn axis_edge(
        &self,
        s: &mut String,
        a: usize,
        fixed: [f64; 3],
        outward: (f64, f64),
        label: &str,
    ) {
        let tk = &self.tk[a];
        let step = if tk.len() > 1 { tk[1] - tk[0] } else { 1.0 };
        let anchor = if outward.0 > 0.35 {
            "start"
        } else if outward.0 < -0.35 {
            "end"
        } else {
            "middle"
        };
        let _ = writeln!(s, r##"<g class="axis" font-size="11" fill="#333">"##);
        for (n, &t) in tk.iter().enumerate() {
            let mut u = fixed;
            u[a] = self.nt(a, t);
            let (x, y) = self.scr(u);
            let _ = writeln!(
                s,
                r##"<line x1="{x:.1}" y1="{y:.1}" x2="{:.1}" y2="{:.1}" stroke="#666"/>"##,
                x + 5.0 * outward.0,
                y + 5.0 * outward.1,
            );
            // The vertical axis's lowest label would sit on the floor's corner label.
            if a == 2 && n == 0 {
                continue;
            }
            let _ = writeln!(
                s,
                r#"<text class="tick" x="{:.1}" y="{:.1}" text-anchor="{anchor}">{}</text>"#,
                x + 12.0 * outward.0,
                y + 12.0 * outward.1 + 4.0,
                fmt_tick(t, step)
            );
        }
        // The vertical axis is labelled above its top, the floor's at their middles.
        let mut mid = fixed;
        mid[a] = if a == 2 { self.half[2] } else { 0.0 };
        let (x, y) = self.scr(mid);
        let (lx, ly, anchor) = if a == 2 {
            (x, y - 18.0, "middle")
        } else {
            (x + 52.0 * outward.0, y + 52.0 * outward.1 + 5.0, anchor)
        };
        let _ = writeln!(
            s,
            r#"<text class="axislabel" x="{lx:.1}" y="{ly:.1}" text-anchor="{anchor}" font-size="14" fill="black">{}</text>"#,
            esc(label)
        );
        let _ = writeln!(s, "</g>");
    }
}

/// The colour bar of the surface view: the viridis map of z over `z` = (lo, hi) with the
/// ticks `ticks` and the label, at the right of a `page` = (w, h) picture.
fn colour_bar(
    s: &mut String,
    (w, h): (f64, f64),
    (zlo, zhi): (f64, f64),
    ticks: &[f64],
    label: &str,
) {
    let (cbx, cb0, cb1) = (w - 110.0, 110.0, h - 130.0);
    // Viridis is linear between its five anchors: a five-stop gradient is the map exactly.
    let stops: String = (0..5)
        .rev()
        .map(|i| {
            let t = i as f64 / 4.0;
            format!(
                r#"<stop offset="{}" stop-color="{}"/>"#,
                1.0 - t,
                hex(viridis(t))
            )
        })
        .collect();
    let _ = writeln!(
        s,
        r#"<g class="colourbar"><defs><linearGradient id="zmap" x1="0" y1="0" x2="0" y2="1">{stops}</linearGradient></defs>"#
    );
    let _ = writeln!(
        s,
        r##"<rect x="{cbx:.1}" y="{cb0:.1}" width="18" height="{:.1}" fill="url(#zmap)" stroke="#444"/>"##,
        cb1 - cb0
    );
    let zstep = if ticks.len() > 1 {
        ticks[1] - ticks[0]
    } else {
        1.0
    };
    for &t in ticks {
        let y = cb1 - (t - zlo) / (zhi - zlo) * (cb1 - cb0);
        let _ = writeln!(
            s,
            r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#444"/><text x="{:.1}" y="{:.1}" font-size="11">{}</text>"##,
            cbx + 18.0,
            cbx + 23.0,
            cbx + 26.0,
            y + 4.0,
            fmt_tick(t, zstep)
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="13">{}</text>"#,
        cbx + 9.0,
        cb0 - 14.0,
        esc(label)
    );
    let _ = writeln!(s, "</g>");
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
        let mesh = Mesh3 {
            rows: 1,
            cols: 3,
            points: vec![
                [0.0, -3000.0, -20.0],
                [1000.0, 0.0, 0.0],
                [2000.0, 3000.0, 20.0],
            ],
        };
        let svg = surface_view("t", ["x", "y", "z"], &mesh);
        let labels: Vec<&str> = svg
            .split("class=\"tick\"")
            .skip(1)
            .map(|s| s.split('>').nth(1).unwrap().split('<').next().unwrap())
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
            end_label: None,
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

    /// Face centres on screen, in the order drawn.
    fn face_centres(svg: &str) -> Vec<(f64, f64)> {
        svg.split("class=\"face\" points=\"")
            .skip(1)
            .map(|f| {
                let pts: Vec<(f64, f64)> = f
                    .split('"')
                    .next()
                    .unwrap()
                    .split(' ')
                    .map(|p| {
                        let (x, y) = p.split_once(',').unwrap();
                        (x.parse().unwrap(), y.parse().unwrap())
                    })
                    .collect();
                let n = pts.len() as f64;
                (
                    pts.iter().map(|p| p.0).sum::<f64>() / n,
                    pts.iter().map(|p| p.1).sum::<f64>() / n,
                )
            })
            .collect()
    }

    #[test]
    fn surface_faces_are_drawn_back_to_front() {
        // A level plane seen from above: the nearer a face, the lower on the screen its
        // centre (exactly: orthographic view); painter's order draws them with y increasing.
        let n = 12;
        let points = (0..n * n)
            .map(|k| {
                let (x, y) = ((k / n) as f64, (k % n) as f64);
                [x, y, 0.0]
            })
            .collect();
        let svg = surface_view(
            "t",
            ["x", "y", "z"],
            &Mesh3 {
                rows: n,
                cols: n,
                points,
            },
        );
        let c = face_centres(&svg);
        assert_eq!(c.len(), (n - 1) * (n - 1));
        for w in c.windows(2) {
            assert!(
                w[1].1 >= w[0].1 - 0.051,
                "{:?} drawn after {:?}",
                w[1],
                w[0]
            );
        }
        assert!(c.first().unwrap().1 < c.last().unwrap().1 - 100.0);
    }

    #[test]
    fn surface_mesh_skips_faces_with_a_non_finite_corner() {
        let mut points: Vec<[f64; 3]> = (0..16)
            .map(|k| [(k / 4) as f64, (k % 4) as f64, (k as f64).sin()])
            .collect();
        points[5] = [f64::NAN; 3];
        let svg = surface_view(
            "t",
            ["x", "y", "z"],
            &Mesh3 {
                rows: 4,
                cols: 4,
                points,
            },
        );
        assert_eq!(face_centres(&svg).len(), 9 - 4);
        assert!(!svg.contains("NaN"));
    }
}
