//! SVG pictures of the stress field, in the style of Figs. 11.11–11.13 and 11.18–11.20:
//! the patch outline, stress arrows (adhesion and sliding in two colours), the separation
//! line and the normalized forces in the title. The leading edge is at the top (x up,
//! y to the left, as seen from above with z towards the viewer).

use crate::model::Tire;
use crate::slip::Slip;
use crate::steady::field::{Field, ZoneState};
use std::fmt::Write;

/// Colour of adhesion arrows (the chapter's green bristles, Fig. 11.18).
pub const ADHESION_COLOUR: &str = "#1b9e3e";
/// Colour of sliding arrows (red bristles).
pub const SLIDING_COLOUR: &str = "#d62728";

/// The patch's scales: ticks in mm along y (below the patch, +y to the left) and along x
/// (left of it, +x up), at a step of 5, 10, 20, 25 or 50 mm giving 2–6 ticks a half-axis.
fn ticks(s: &mut String, (a, b): (f64, f64), scale: f64, (cx, cy): (f64, f64)) {
    let (base_y, base_x) = (cy + a * scale + 18.0, cx - b * scale - 18.0);
    let _ = writeln!(
        s,
        r##"<g stroke="#333" stroke-width="1" font-size="11" fill="#333">"##
    );
    // y runs left on the page (x_page = cx − y·scale), x runs up (y_page = cy − x·scale).
    let end = axis(s, b, |v, d| {
        let px = cx - v * scale;
        format!(
            r#"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{:.1}"/><text x="{px:.1}" y="{:.1}" text-anchor="middle" stroke="none">{d}</text>"#,
            base_y - 4.0,
            base_y + 4.0,
            base_y + 16.0
        )
    });
    let _ = writeln!(
        s,
        r#"<line x1="{:.1}" y1="{base_y:.1}" x2="{:.1}" y2="{base_y:.1}"/><text x="{:.1}" y="{:.1}" stroke="none">y (mm)</text><text x="{:.1}" y="{:.1}" text-anchor="end" stroke="none" font-size="13">+y (left)</text>"#,
        cx - end * scale,
        cx + end * scale,
        cx + end * scale + 8.0,
        base_y + 4.0,
        cx - end * scale - 22.0,
        base_y + 4.0
    );
    let end = axis(s, a, |v, d| {
        let py = cy - v * scale;
        format!(
            r#"<line x1="{:.1}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}"/><text x="{:.1}" y="{:.1}" text-anchor="end" stroke="none">{d}</text>"#,
            base_x - 4.0,
            base_x + 4.0,
            base_x - 7.0,
            py + 4.0
        )
    });
    let _ = writeln!(
        s,
        r#"<line x1="{base_x:.1}" y1="{:.1}" x2="{base_x:.1}" y2="{:.1}"/><text x="{base_x:.1}" y="{:.1}" text-anchor="middle" stroke="none">x (mm)</text></g>"#,
        cy - end * scale,
        cy + end * scale,
        cy - end * scale - 12.0
    );
}

/// The ticks of one half-length `half` (m): each drawn by `tick(position m, label mm)`;
/// returns the outermost tick's position (m).
fn axis(s: &mut String, half: f64, tick: impl Fn(f64, f64) -> String) -> f64 {
    let mm = half * 1e3;
    let st = [5.0, 10.0, 20.0, 25.0, 50.0, 100.0]
        .into_iter()
        .find(|st| mm / st <= 6.0)
        .unwrap_or(100.0);
    let n = (mm / st).floor() as i64;
    for i in -n..=n {
        let d = i as f64 * st;
        let _ = writeln!(s, "{}", tick(d * 1e-3, d));
    }
    n as f64 * st * 1e-3
}

/// Renders the field as a standalone SVG document.
pub fn field_svg(tire: &Tire, slip: &Slip, field: &Field) -> String {
    let (a, b) = (tire.a, tire.b);
    let scale = 360.0 / (2.0 * a.max(b)); // px per m
    let margin = 70.0;
    let w = (2.0 * b * scale + 2.0 * margin).max(600.0);
    let h = 2.0 * a * scale + 2.0 * margin + 60.0;
    let cx = w / 2.0;
    let cy = margin + 40.0 + a * scale;
    // Screen coordinates: x up, y to the left.
    let sx = |y: f64| cx - y * scale;
    let sy = |x: f64| cy - x * scale;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.1} {h:.1}" font-family="sans-serif">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let r = &field.result;
    let _ = writeln!(
        s,
        r#"<text x="{cx:.1}" y="22" text-anchor="middle" font-size="15">(σx, σy, φ) = ({}, {}, {} 1/m)</text>"#,
        fmt(slip.sx),
        fmt(slip.sy),
        fmt(slip.phi)
    );
    let _ = writeln!(
        s,
        r#"<text x="{cx:.1}" y="42" text-anchor="middle" font-size="15">(Fx/Fz, Fy/Fz) = ({}, {}), Mz_D = {} N·m, {}</text>"#,
        fixed(r.fx_n, 2),
        fixed(r.fy_n, 2),
        fixed(r.mz_d, 1),
        tire.shape
    );
    // Outline.
    let n = 200;
    let mut pts = Vec::with_capacity(2 * n + 2);
    for i in 0..=n {
        let y = -b + 2.0 * b * i as f64 / n as f64;
        pts.push((sx(y), sy(tire.shape.x0(a, b, y))));
    }
    for i in (0..=n).rev() {
        let y = -b + 2.0 * b * i as f64 / n as f64;
        pts.push((sx(y), sy(-tire.shape.x0(a, b, y))));
    }
    let path: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.2},{y:.2}")).collect();
    let _ = writeln!(
        s,
        r##"<polygon points="{}" fill="#f4f4f4" stroke="black" stroke-width="1.5"/>"##,
        path.join(" ")
    );
    // Axes.
    let _ = writeln!(
        s,
        r##"<g stroke="#555" stroke-width="1"><line x1="{x1:.1}" y1="{cy:.1}" x2="{x2:.1}" y2="{cy:.1}" stroke-dasharray="4 3"/><line x1="{cx:.1}" y1="{y1:.1}" x2="{cx:.1}" y2="{y2:.1}" stroke-dasharray="4 3"/></g>"##,
        x1 = sx(b) - 10.0,
        x2 = sx(-b) + 10.0,
        y1 = sy(a) - 10.0,
        y2 = sy(-a) + 10.0
    );
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" font-size="13">+x (forward: the leading edge)</text>"#,
        cx + 6.0,
        sy(a) - 14.0
    );
    ticks(&mut s, (a, b), scale, (cx, cy));
    zone_shading(&mut s, &field.zones, (&sx, &sy), scale);
    // Arrows: length proportional to |t|, the largest one cell long.
    let tmax = field
        .points
        .iter()
        .map(|p| p.t[0].hypot(p.t[1]))
        .fold(0.0, f64::max);
    let cell = (2.0 * a / field.nx as f64).min(2.0 * b / field.ny as f64) * scale * 0.95;
    let _ = writeln!(s, "<g stroke-width=\"1.3\">");
    for p in &field.points {
        let mag = p.t[0].hypot(p.t[1]);
        let colour = match p.state {
            ZoneState::Adhesion => ADHESION_COLOUR,
            ZoneState::Sliding => SLIDING_COLOUR,
        };
        let (x0, y0) = (sx(p.y), sy(p.x));
        if tmax <= 0.0 || mag <= 0.0 {
            let _ = writeln!(
                s,
                r#"<circle cx="{x0:.2}" cy="{y0:.2}" r="1.2" fill="{colour}"/>"#
            );
            continue;
        }
        let len = cell * mag / tmax;
        // Stress components (tx along x = up, ty along y = left).
        let dx = -p.t[1] / mag * len;
        let dy = -p.t[0] / mag * len;
        let (x1, y1) = (x0 + dx, y0 + dy);
        let hl = (0.3 * len).clamp(2.0, 7.0).min(len);
        let ang = dy.atan2(dx);
        let (h1x, h1y) = (x1 - hl * (ang - 0.45).cos(), y1 - hl * (ang - 0.45).sin());
        let (h2x, h2y) = (x1 - hl * (ang + 0.45).cos(), y1 - hl * (ang + 0.45).sin());
        let _ = writeln!(
            s,
            r#"<path d="M{x0:.2},{y0:.2} L{x1:.2},{y1:.2} M{h1x:.2},{h1y:.2} L{x1:.2},{y1:.2} L{h2x:.2},{h2y:.2}" stroke="{colour}" fill="none"/>"#
        );
    }
    let _ = writeln!(s, "</g>");
    // The boundary of every adhesion region (islands included).
    let _ = writeln!(
        s,
        r#"<path d="{}" fill="none" stroke="{ADHESION_COLOUR}" stroke-width="1.6"/>"#,
        zone_outline(&field.zones, &sx, &sy)
    );
    // Separation line.
    let sep: Vec<String> = field
        .separation
        .iter()
        .map(|&(y, xs)| format!("{:.2},{:.2}", sx(y), sy(xs)))
        .collect();
    let _ = writeln!(
        s,
        r##"<polyline points="{}" fill="none" stroke="#1f3fbf" stroke-width="2"/>"##,
        sep.join(" ")
    );
    legend(&mut s, h - 16.0, cell, tmax);
    s.push_str("</svg>\n");
    s
}

/// The legend below the patch (`ly` its last line, px) and the arrows' key: an arrow
/// `cell` px long, the longest one's stress `tmax` (Pa).
fn legend(s: &mut String, ly: f64, cell: f64, tmax: f64) {
    let _ = writeln!(
        s,
        r##"<g font-size="12"><rect x="12" y="{:.1}" width="12" height="4" fill="{ADHESION_COLOUR}"/><text x="30" y="{:.1}">adhesion</text><rect x="100" y="{:.1}" width="12" height="4" fill="{SLIDING_COLOUR}"/><text x="118" y="{:.1}">sliding</text><rect x="180" y="{:.1}" width="12" height="4" fill="#1f3fbf"/><text x="198" y="{:.1}">separation line x_s(y)</text><rect x="360" y="{:.1}" width="12" height="8" fill="{ADHESION_COLOUR}" fill-opacity="0.13" stroke="{ADHESION_COLOUR}"/><text x="378" y="{:.1}">adhesion regions</text><text x="12" y="{:.1}">arrows: tangential stress t on the tire, to scale:</text></g>"##,
        ly - 24.0,
        ly - 20.0,
        ly - 24.0,
        ly - 20.0,
        ly - 24.0,
        ly - 20.0,
        ly - 26.0,
        ly - 20.0,
        ly,
    );
    // The key: the longest arrow's length and its stress.
    let kx = 350.0;
    let _ = writeln!(
        s,
        r##"<path d="M{kx:.1},{:.1} L{:.1},{:.1} M{:.1},{:.1} L{:.1},{:.1} L{:.1},{:.1}" stroke="#333" stroke-width="1.6" fill="none"/><text x="{:.1}" y="{:.1}" font-size="12">{:.3} MPa</text>"##,
        ly - 4.0,
        kx + cell,
        ly - 4.0,
        kx + cell - (0.3 * cell).clamp(3.0, 7.0),
        ly - 8.0,
        kx + cell,
        ly - 4.0,
        kx + cell - (0.3 * cell).clamp(3.0, 7.0),
        ly,
        kx + cell + 6.0,
        ly,
        tmax / 1e6
    );
}

/// The adhesion regions shaded, band by band (screen coordinates by `sx`(y) and `sy`(x),
/// `scale` px per m).
fn zone_shading(
    s: &mut String,
    zones: &[crate::steady::field::ZoneBand],
    (sx, sy): (&impl Fn(f64) -> f64, &impl Fn(f64) -> f64),
    scale: f64,
) {
    let _ = writeln!(s, r#"<g fill="{ADHESION_COLOUR}" fill-opacity="0.13">"#);
    for z in zones {
        for &(lo, hi) in &z.adhesion {
            let _ = writeln!(
                s,
                r#"<rect x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}"/>"#,
                sx(z.y_hi),
                sy(hi),
                (z.y_hi - z.y_lo) * scale,
                (hi - lo) * scale
            );
        }
    }
    let _ = writeln!(s, "</g>");
}

/// The path of the adhesion regions' boundary: each interval's ends across its band, and
/// along each edge between bands the stretches of x that one band adheres on and the other
/// does not (screen coordinates by `sx`(y) and `sy`(x)).
fn zone_outline(
    zones: &[crate::steady::field::ZoneBand],
    sx: &impl Fn(f64) -> f64,
    sy: &impl Fn(f64) -> f64,
) -> String {
    let mut d = String::new();
    let mut seg = |(y1, x1): (f64, f64), (y2, x2): (f64, f64)| {
        let _ = write!(
            d,
            "M{:.2},{:.2}L{:.2},{:.2}",
            sx(y1),
            sy(x1),
            sx(y2),
            sy(x2)
        );
    };
    let inside = |iv: &[(f64, f64)], x: f64| iv.iter().any(|&(lo, hi)| lo < x && x < hi);
    let none: Vec<(f64, f64)> = Vec::new();
    for (j, z) in zones.iter().enumerate() {
        for &(lo, hi) in &z.adhesion {
            seg((z.y_lo, hi), (z.y_hi, hi));
            seg((z.y_lo, lo), (z.y_hi, lo));
        }
        // The edge below this band (against the band before, or nothing), and the last
        // band's upper edge.
        let below = if j == 0 {
            &none
        } else {
            &zones[j - 1].adhesion
        };
        let mut edges = vec![(z.y_lo, below, &z.adhesion)];
        if j + 1 == zones.len() {
            edges.push((z.y_hi, &z.adhesion, &none));
        }
        for (y, p, q) in edges {
            let mut xs: Vec<f64> = p
                .iter()
                .chain(q.iter())
                .flat_map(|&(l, h)| [l, h])
                .collect();
            xs.sort_by(f64::total_cmp);
            for w in xs.windows(2) {
                let m = 0.5 * (w[0] + w[1]);
                if w[1] > w[0] && inside(p, m) != inside(q, m) {
                    seg((y, w[0]), (y, w[1]));
                }
            }
        }
    }
    d
}

/// `v` with at most 4 decimals, trailing zeros dropped, without a negative zero (the
/// pictures' labels).
pub(crate) fn fmt(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// `v` with `d` decimals, without a negative zero.
fn fixed(v: f64, d: usize) -> String {
    let s = format!("{v:.d$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}
