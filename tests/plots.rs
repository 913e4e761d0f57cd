//! The pictures of `bristle surface` read as an engineer reads them: every legend entry has
//! a curve of its own look, no two curves of a family share a colour, 5–8 nice tick labels
//! without useless decimals, labelled secondary curves, the action surface as a shaded mesh
//! as fine as the grid allows, axis labels clear of the ticks and inside the picture.
//! On a coarse (5 × 5), a fine (61 × 61), a one-row (1 × 61) and a non-square (9 × 31) grid.

mod common;

use roxmltree::{Document, Node};
use std::collections::BTreeSet;
use std::path::Path;

/// Runs `bristle surface` on the CPU engine with the grid `sx`, `sy`, `phi`; returns the
/// plot directory.
fn plots(name: &str, sx: &str, sy: &str, phi: &str) -> common::cli::TestDir {
    let d = common::cli::tmpdir("plots", name);
    let o = common::cli::run_in(
        &d,
        &[
            "surface", "--sx", sx, "--sy", sy, "--phi", phi, "--out", "s.csv", "--engine", "cpu",
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", common::cli::stderr(&o));
    d.into_sub("s_plots")
}

const GRIDS: [(&str, &str, &str, &str); 4] = [
    ("coarse", "-0.3:0.3:5", "-0.3:0.3:5", "0"),
    ("fine", "-0.3:0.3:61", "-0.3:0.3:61", "0"),
    ("row", "0.1", "-0.3:0.3:61", "0"),
    ("nonsquare", "-0.2:0.3:9", "-0.1:0.25:31", "0.5"),
];

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn class<'a>(doc: &'a Document, c: &str) -> Vec<Node<'a, 'a>> {
    doc.descendants()
        .filter(|e| e.attribute("class") == Some(c))
        .collect()
}

fn num(n: &Node, a: &str) -> f64 {
    n.attribute(a).unwrap().parse().unwrap()
}

fn texts(nodes: &[Node]) -> Vec<String> {
    nodes
        .iter()
        .map(|n| n.text().unwrap_or("").to_string())
        .collect()
}

/// The tick labels of one axis say no more than their step needs: one number of decimals
/// for the axis, the fewest that write every label exactly ("20", "2.5, 5.0, 7.5"; never
/// "20.00000").
fn assert_tidy(name: &str, labels: &[String]) {
    let decimals = |l: &str| l.split_once('.').map_or(0, |(_, d)| d.len());
    let d = labels.iter().map(|l| decimals(l)).max().unwrap_or(0);
    for l in labels {
        assert!(l.parse::<f64>().is_ok(), "{name}: tick label {l:?}");
        assert!(
            decimals(l) == d || (l == "0" && d > 0),
            "{name}: mixed decimals {labels:?}"
        );
    }
    if d > 0 {
        assert!(
            labels.iter().any(|l| !l.ends_with('0')),
            "{name}: useless decimals {labels:?}"
        );
    }
}

/// Every picture of every grid: the line plots' legends, colours, ticks and secondary curves.
#[test]
fn line_plots_legends_colours_ticks_and_secondary_labels() {
    let mut seen = BTreeSet::new();
    for (tag, sx, sy, phi) in GRIDS {
        let dir = plots(tag, sx, sy, phi);
        for entry in std::fs::read_dir(&dir).unwrap() {
            let name = entry.unwrap().file_name().to_string_lossy().into_owned();
            if !name.ends_with(".svg") || name == "action_surface.svg" {
                continue;
            }
            seen.insert(name.clone());
            let text = read(&dir, &name);
            let doc = Document::parse(&text).unwrap();
            let what = format!("{tag}/{name}");
            let width = num(&doc.root_element(), "width");
            // Ticks: 5–8 on each axis (the friction circles keep an equal scale: 4–9).
            for axis in ["xtick", "ytick"] {
                let t = texts(&class(&doc, axis));
                let ok = if name.starts_with("friction_circle") {
                    (4..=9).contains(&t.len())
                } else {
                    (5..=8).contains(&t.len())
                };
                assert!(ok, "{what}: {} {axis} labels {t:?}", t.len());
                assert_tidy(&what, &t);
            }
            // Legend: one key per look (colour, dash); each look drawn by a path.
            let drawn: BTreeSet<(String, bool)> = doc
                .descendants()
                .filter(|e| e.has_tag_name("path"))
                .map(|e| {
                    (
                        e.attribute("stroke").unwrap_or("").to_string(),
                        e.attribute("stroke-dasharray").is_some(),
                    )
                })
                .collect();
            let keys: Vec<(String, bool)> = class(&doc, "legendkey")
                .iter()
                .map(|e| {
                    (
                        e.attribute("stroke").unwrap().to_string(),
                        e.attribute("stroke-dasharray").is_some(),
                    )
                })
                .collect();
            let distinct: BTreeSet<_> = keys.iter().cloned().collect();
            assert_eq!(
                distinct.len(),
                keys.len(),
                "{what}: legend keys share a look"
            );
            for k in &keys {
                assert!(drawn.contains(k), "{what}: legend key {k:?} has no curve");
            }
            // Legend text stays inside the picture (about 7 px per character at 12 px).
            for t in class(&doc, "legend") {
                let chars = t.text().unwrap_or("").chars().count() as f64;
                assert!(
                    num(&t, "x") + 6.8 * chars <= width,
                    "{what}: legend text {:?} runs off the picture",
                    t.text()
                );
            }
            // Secondary (dashed grey) curves each carry a label, unless drawn once for two.
            let secondary = doc
                .descendants()
                .filter(|e| e.has_tag_name("path") && e.attribute("stroke") == Some("#666"))
                .count();
            let labels = class(&doc, "curvelabel").len();
            if name == "gough.svg" || name == "mz_vs_fx.svg" {
                let (nx, ny) = (count(sx), count(sy));
                if (name == "gough.svg" && nx > 1) || (name == "mz_vs_fx.svg" && ny > 1) {
                    assert!(secondary >= 2, "{what}: {secondary} secondary curves");
                }
                assert_eq!(labels, secondary, "{what}: secondary curves without labels");
            } else {
                assert_eq!((labels, secondary), (0, 0), "{what}");
            }
        }
    }
    assert_eq!(seen.len(), 6, "{seen:?}");
}

/// Values of a grid argument (`A:B:N` or one value).
fn count(g: &str) -> usize {
    g.split(':').nth(2).map_or(1, |n| n.parse().unwrap())
}

/// The friction circle by slip angle has nine curves, the palette eight: all distinct.
#[test]
fn nine_slip_angles_nine_colours() {
    let dir = plots("alpha", "-0.3:0.3:21", "-0.3:0.3:21", "0");
    let text = read(&dir, "friction_circle_alpha.svg");
    let doc = Document::parse(&text).unwrap();
    let keys: Vec<&str> = class(&doc, "legendkey")
        .iter()
        .map(|e| e.attribute("stroke").unwrap())
        .collect();
    let colours: BTreeSet<&str> = keys.iter().copied().collect();
    assert_eq!(keys.len(), 9, "{keys:?}");
    assert_eq!(colours.len(), 9, "{keys:?}");
    // Each line of constant α is solved finely, whatever the grid.
    let coarse = plots("alpha-coarse", "-0.3:0.3:5", "-0.3:0.3:5", "0");
    let text = read(&coarse, "friction_circle_alpha.svg");
    let doc = Document::parse(&text).unwrap();
    for p in doc.descendants().filter(|e| e.has_tag_name("path")) {
        let vertices = p.attribute("d").unwrap().matches(['M', 'L']).count();
        assert!(
            vertices >= 100,
            "{vertices} vertices on a line of constant α"
        );
    }
}

/// Fy(σx, σy) = Fy(−σx, σy) on the isotropic book tire: those curves are drawn once, and
/// the legend says so (no entry without a visible curve of its own).
#[test]
fn curves_equal_by_symmetry_are_drawn_once_and_said_so() {
    let dir = plots("symmetry", "-0.3:0.3:7", "-0.3:0.3:21", "0");
    let text = read(&dir, "fy_vs_sy.svg");
    let doc = Document::parse(&text).unwrap();
    let legend = texts(&class(&doc, "legend")).join(" ");
    for v in ["0.3", "0.2", "0.1"] {
        assert!(
            legend.contains(&format!("Fy, σx = -{v}, {v} (coincide)")),
            "{legend}"
        );
    }
    let solid = doc
        .descendants()
        .filter(|e| e.has_tag_name("path") && e.attribute("stroke-dasharray").is_none())
        .count();
    assert_eq!(solid, 4, "Fy at |σx| = 0.3, 0.2, 0.1 and 0");
}

/// The action surface: a shaded mesh from the grid (every grid line up to 41 each way),
/// painter's order, a colour bar; one row is a curve; labels clear of ticks and inside.
#[test]
fn action_surface_is_a_shaded_mesh_as_fine_as_the_grid() {
    for (tag, sx, sy, phi) in GRIDS {
        let dir = plots(&format!("surface-{tag}"), sx, sy, phi);
        let text = read(&dir, "action_surface.svg");
        let doc = Document::parse(&text).unwrap();
        let what = format!("{tag} action surface");
        let faces = class(&doc, "face");
        let (nx, ny) = (count(sx), count(sy));
        let lines = |n: usize| {
            let stride = (n - 1).div_ceil(40).max(1);
            (n - 1).div_ceil(stride) + 1
        };
        if nx > 1 && ny > 1 {
            assert_eq!(
                faces.len(),
                (lines(nx) - 1) * (lines(ny) - 1),
                "{what}: mesh"
            );
            // Faces coloured by height: at least a dozen distinct fills on a fine grid.
            let fills: BTreeSet<&str> =
                faces.iter().map(|f| f.attribute("fill").unwrap()).collect();
            assert!(
                fills.len() >= (faces.len() / 2).min(12),
                "{what}: {} fills",
                fills.len()
            );
        } else {
            assert!(faces.is_empty(), "{what}");
            let segments = doc
                .descendants()
                .filter(|e| {
                    e.has_tag_name("line")
                        && e.parent().and_then(|p| p.attribute("class")) == Some("curve")
                })
                .count();
            assert_eq!(segments, nx.max(ny) - 1, "{what}: curve segments");
        }
        assert_eq!(class(&doc, "colourbar").len(), 1, "{what}");
        // Ticks: 5–8 nice labels per axis (the vertical axis leaves its lowest one to the
        // floor's corner), tidy.
        let axes = class(&doc, "axis");
        assert_eq!(axes.len(), 3, "{what}");
        for (n, g) in axes.iter().enumerate() {
            let t: Vec<String> = g
                .children()
                .filter(|e| e.attribute("class") == Some("tick"))
                .map(|e| e.text().unwrap_or("").to_string())
                .collect();
            let range = if n == 2 { 4..=7 } else { 5..=8 };
            assert!(range.contains(&t.len()), "{what}: axis {n} ticks {t:?}");
            assert_tidy(&what, &t);
        }
        // Axis labels: inside the picture, and at least 14 px from every tick label anchor.
        let (w, h) = (
            num(&doc.root_element(), "width"),
            num(&doc.root_element(), "height"),
        );
        let labels = class(&doc, "axislabel");
        assert_eq!(texts(&labels), ["Fx (N)", "Fy (N)", "Mz (N·m)"], "{what}");
        for l in &labels {
            let (x, y) = (num(l, "x"), num(l, "y"));
            let half = 3.6 * l.text().unwrap().chars().count() as f64;
            let (x0, x1) = match l.attribute("text-anchor") {
                Some("end") => (x - 2.0 * half, x),
                Some("middle") => (x - half, x + half),
                _ => (x, x + 2.0 * half),
            };
            assert!(
                x0 >= 0.0 && x1 <= w && y > 14.0 && y <= h,
                "{what}: {:?} at ({x}, {y})",
                l.text()
            );
            for t in class(&doc, "tick") {
                let (tx, ty) = (num(&t, "x"), num(&t, "y"));
                let dx = if tx < x0 {
                    x0 - tx
                } else if tx > x1 {
                    tx - x1
                } else {
                    0.0
                };
                assert!(
                    dx.hypot(ty - y) >= 14.0,
                    "{what}: {:?} collides with tick {:?}",
                    l.text(),
                    t.text()
                );
            }
        }
    }
}

/// `--png` writes each picture as PNG beside its SVG at 2 pixels per unit; a run without it
/// leaves no stale PNG in the plot directory; `--png` without a picture is refused.
#[test]
fn png_beside_every_svg() {
    let d = common::cli::tmpdir("plots", "png");
    let run = |args: &[&str]| common::cli::outcome(&d, args);
    let base = [
        "surface",
        "--sx",
        "-0.3:0.3:7",
        "--sy",
        "-0.3:0.3:7",
        "--out",
        "s.csv",
        "--engine",
        "cpu",
        "--quiet",
    ];
    let (ok, err) = run(&[&base[..], &["--png"]].concat());
    assert!(ok, "{err}");
    let names = |ext: &str| {
        let mut v: Vec<String> = std::fs::read_dir(d.join("s_plots"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(ext))
            .map(|n| n.trim_end_matches(ext).to_string())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(".svg").len(), 7);
    assert_eq!(names(".svg"), names(".png"));
    for n in names(".svg") {
        let svg = read(&d.join("s_plots"), &format!("{n}.svg"));
        let doc = Document::parse(&svg).unwrap();
        let (w, h) = (
            num(&doc.root_element(), "width"),
            num(&doc.root_element(), "height"),
        );
        let png = std::fs::read(d.join("s_plots").join(format!("{n}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{n}");
        let dim = |o: usize| u32::from_be_bytes(png[o..o + 4].try_into().unwrap()) as f64;
        assert_eq!((dim(16), dim(20)), (2.0 * w, 2.0 * h), "{n}");
    }
    let (ok, err) = run(&base);
    assert!(ok, "{err}");
    assert!(
        names(".png").is_empty(),
        "stale PNGs left: {:?}",
        names(".png")
    );
    // Pictures of the other commands: the PNG twin of --svg; --png alone is refused.
    let (ok, err) = run(&[
        "field", "--sx", "0.1", "--sy", "0", "--out", "f.csv", "--svg", "f.svg", "--png",
    ]);
    assert!(ok, "{err}");
    assert!(d.join("f.png").is_file());
    let (ok, err) = run(&["transient", "--sx", "0.1", "--out", "t.csv", "--png"]);
    assert!(!ok && err.contains("--svg"), "{err}");
    assert!(!d.join("t.csv").exists());
}
