//! Tire characterization (sect. 11.5.1) from the field solver, against the book's numbers
//! and the closed forms.

use bristle::analytic;
use bristle::characterize::mf_fit::{brush_at, tir_header, tir_notes, MfPoint, Output};
use bristle::characterize::{c_sigma_tilde, characterize, fit_mf};
use bristle::mf::{Version, K};
use bristle::model::{Shape, Tire};
use bristle::steady::Discretization;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn book_tire_numbers_and_magic_formula() {
    // Data set (11.52), sect. 11.5.1: C_σ = 37.8 kN, σ_s = 0.267, σ_p = 0.20,
    // μ_p F_z = 2.835 kN; four-condition fit B = 12.1, C = 1.10, D = 2.835 kN, E = −3.63.
    let t = Tire::default();
    let c = characterize(&t, &Discretization::default()).unwrap();
    println!("{c:?}");
    assert!((c.c_sigma - 37_800.0).abs() < 0.01, "{}", c.c_sigma);
    assert!((c.sigma_s - 0.267).abs() < 5e-4, "{}", c.sigma_s);
    assert!((c.sigma_p.unwrap() - 0.20).abs() < 1e-3, "{:?}", c.sigma_p);
    assert!((c.ft_max - 2835.0).abs() < 1e-6, "{}", c.ft_max);
    assert!((c.ft_sigma_s - 2800.0).abs() < 1e-6, "{}", c.ft_sigma_s);
    let m = c.magic_formula.unwrap();
    assert!((m.b - 12.1).abs() < 0.05, "{m:?}");
    assert!((m.c - 1.10).abs() < 0.005, "{m:?}");
    assert!((m.d - 2835.0).abs() < 1.0, "{m:?}");
    assert!((m.e + 3.63).abs() < 0.05, "{m:?}");
    assert!(m.stiffens_initially());
    // The least-squares fit over (0, 3 σ_s] is closer to the brush curve than the
    // four-condition fit (acceptance of issue 11).
    let r4 = c.magic_formula_residual.unwrap();
    let (lsq, rl) = c.magic_formula_lsq.unwrap();
    println!("four conditions: {r4:?}; least squares {lsq:?}: {rl:?}");
    assert!(rl.rms < r4.rms && rl.max < r4.max, "{rl:?} vs {r4:?}");
}

#[test]
fn field_solver_agrees_with_the_closed_forms() {
    // Rectangles (isotropic, anisotropic, χ = 0) and an ellipse: the linear stiffnesses of
    // (11.77), (11.82), (11.84)–(11.85), (11.89) to 2e-7 (measured ≤ 7e-8); the peak (11.112)–(11.113) on the
    // isotropic rectangle.
    let cases = [
        Tire::default(),
        Tire {
            ky: 1.5e7,
            ..Tire::default()
        },
        Tire {
            chi: 0.0,
            ..Tire::default()
        },
        Tire {
            shape: Shape::Ellipse,
            ..Tire::default()
        },
        Tire {
            shape: Shape::Ellipse,
            kx: 2e7,
            ky: 4e7,
            ..Tire::default()
        },
    ];
    for t in &cases {
        let c = characterize(t, &Discretization::default()).unwrap();
        let l = analytic::linear_stiffness(t);
        for (name, got, want) in [
            ("c_sigma", c.c_sigma, l.c_sigma_x),
            ("c_sigma_y", c.c_sigma_y, l.c_sigma_y),
            ("c_phi", c.c_phi, l.c_phi),
            ("c_m_sigma", c.c_m_sigma, l.c_m_sigma),
            ("c_m_phi", c.c_m_phi, l.c_m_phi),
            ("c_gamma", c.c_gamma, l.c_gamma),
        ] {
            println!(
                "{:?} ky {}: {name} relative error {:.1e}",
                t.shape,
                t.ky,
                rel(got, want)
            );
            assert!(
                rel(got, want) < 2e-7,
                "{:?} ky {}: {name} {got} vs {want} ({:e})",
                t.shape,
                t.ky,
                rel(got, want)
            );
        }
        let (sx, sy) = analytic::relaxation_lengths(t);
        assert!(rel(c.relaxation_length_x, sx) < 2e-7 && rel(c.relaxation_length_y, sy) < 2e-7);
        if t.shape == Shape::Rectangle && t.is_isotropic() {
            if t.chi > 0.0 {
                let sp = c.sigma_p.unwrap();
                assert!(rel(sp, analytic::rect_sigma_peak(t)) < 1e-7, "{c:?}");
            }
            assert!(rel(c.mu_p, analytic::rect_mu_peak(t)) < 1e-9, "{c:?}");
            // F_t(σ_s) = μ1 F_z (11.110): the whole patch slides from σ_s.
            assert!(rel(c.ft_sigma_s, t.mu1() * t.fz()) < 1e-9, "{c:?}");
        }
        if t.shape == Shape::Ellipse && t.is_isotropic() {
            // (11.119) at σ_s.
            let want = analytic::ellipse_ft(t, c.sigma_s);
            assert!(
                rel(c.ft_sigma_s, want) < 1e-12,
                "{} vs {want}",
                c.ft_sigma_s
            );
        }
        // A peak above the asymptote on the rectangle with χ > 0; none with χ = 0 nor on
        // these ellipses (their short lines still adhere: F_t rises to μ1 F_z). Without a peak
        // there is no four-condition fit, and it says why.
        let peaked = t.shape == Shape::Rectangle && t.chi > 0.0;
        assert_eq!(c.sigma_p.is_some(), peaked, "{c:?}");
        match &c.magic_formula {
            Ok(_) => assert!(peaked),
            Err(e) => assert!(!peaked && e.contains("no peak"), "{e}"),
        }
    }
}

#[test]
fn generalized_slip_stiffness_from_the_field_solver() {
    // (11.116) on the rectangle to 1e-7, and Exercise 11.9.10's printed values
    // (C̃σ/Cσ = 0.80, 0.63, 0.38 at σx = 0.05, 0.1, 0.2 with χ = 0.2; 0.81, 0.65, 0.41 with
    // χ = 0.1) within 0.007 — the exercise rounds σ_s to 0.27 (tests/chapter.rs).
    let d = Discretization::default();
    for (chi, want) in [(0.2, [0.80, 0.63, 0.38]), (0.1, [0.81, 0.65, 0.41])] {
        let t = Tire {
            chi,
            ..Tire::default()
        };
        let c = analytic::c_sigma(&t);
        for (sx, w) in [0.05, 0.1, 0.2].into_iter().zip(want) {
            let got = c_sigma_tilde(&t, &d, sx).unwrap();
            let closed = analytic::rect_c_sigma_tilde(&t, sx);
            assert!(
                rel(got, closed) < 1e-7,
                "chi {chi} sx {sx}: {got} vs {closed}"
            );
            assert!(
                (got / c - w).abs() <= 0.007,
                "chi {chi} sx {sx}: {}",
                got / c
            );
        }
    }
    // And where no closed form exists: an anisotropic ellipse softens too, monotonically.
    let t = Tire {
        shape: Shape::Ellipse,
        kx: 2e7,
        ky: 4e7,
        ..Tire::default()
    };
    let v: Vec<f64> = [0.0, 0.05, 0.1, 0.2]
        .iter()
        .map(|&s| c_sigma_tilde(&t, &d, s).unwrap())
        .collect();
    assert!(
        rel(v[0], analytic::linear_stiffness(&t).c_sigma_y) < 2e-7,
        "{v:?}"
    );
    assert!(v.windows(2).all(|w| w[1] < w[0]), "{v:?}");
}

#[test]
fn superellipse_stiffnesses_at_the_characterization_panels() {
    // The superellipse's line ends (x0 ~ (π/2 − τ)^(2/n) in the sine map) need more lines:
    // at the 16 panels `bristle characterize` uses, C_σ and C_Mφ are within 2e-6 of
    // (11.77), (11.82) (at the default 4 panels up to 2e-5 was measured).
    let d = Discretization {
        panels: 16,
        estimate: false,
        ..Discretization::default()
    };
    for n in [2.8, 4.0, 7.4] {
        let t = Tire {
            shape: Shape::Superellipse { n },
            ..Tire::default()
        };
        let c = characterize(&t, &d).unwrap();
        let l = analytic::linear_stiffness(&t);
        for (name, got, want) in [
            ("c_sigma", c.c_sigma, l.c_sigma_x),
            ("c_phi", c.c_phi, l.c_phi),
            ("c_m_phi", c.c_m_phi, l.c_m_phi),
        ] {
            assert!(rel(got, want) < 2e-6, "n {n}: {name} {got} vs {want}");
        }
    }
}

/// The line rules of two published Magic Formula readers, written out here (not their code):
/// MFPy (jmcavalcante/MFPy, `preprocess.read_tir`, MF 5.2) and TyreDyn
/// (NiekvanRossem/TyreDyn, `io/read_file.read_tir`, MF 6.1). Both strip each line, skip
/// `$-` rules and `!` comments, open a section at `[NAME]`, and take every other line that
/// holds `=` for a key: the part before its first `$` (unless the line starts with `$`)
/// must split at `=` into exactly two parts, inside a section (before the first one MFPy
/// fails with `KeyError: None`, TyreDyn with `UnboundLocalError`). MFPy also needs FITTYP
/// in [MODEL]. Both strip the line end, so LF and CRLF files read alike (bristle's own
/// reader on CRLF: `mf::tir`'s unit tests).
fn check_readers_rules(text: &str) -> Result<(), String> {
    let mut section: Option<String> = None;
    let mut fittyp = false;
    for (i, raw) in text.lines().enumerate() {
        let l = raw.trim();
        if l.starts_with("$-") || l.starts_with('!') {
            continue;
        }
        if l.starts_with('[') && l.ends_with(']') {
            section = Some(l[1..l.len() - 1].to_string());
            continue;
        }
        if !l.contains('=') {
            continue;
        }
        let key_value = match l.split_once('$') {
            Some((kv, _)) if !l.starts_with('$') => kv,
            _ => l,
        };
        let parts: Vec<&str> = key_value.split('=').collect();
        if parts.len() != 2 {
            return Err(format!(
                "line {}: `{l}` splits at `=` in {} parts",
                i + 1,
                parts.len()
            ));
        }
        let Some(sec) = &section else {
            return Err(format!("line {}: `{l}` is a key before any section", i + 1));
        };
        fittyp |= sec == "MODEL" && parts[0].trim() == "FITTYP";
    }
    if fittyp {
        Ok(())
    } else {
        Err("no FITTYP in [MODEL]".into())
    }
}

/// The rules of Project Chrono's PAC2002 reader (`ChPac02Tire::SetMFParamsByFile`), written
/// out here (not its code): it reads a line into a 200-byte buffer (a longer line is read as
/// two, the second parsed as a line of its own), cuts a trailing comment one character
/// before its `$` (that character must be a blank), takes a [UNITS] key as the text before the
/// character in front of `=` (a blank there too); it refuses a PROPERTY_FILE_FORMAT other than
/// 'PAC2002' or 'MF_05', combines the slips by a friction ellipse (ignoring the fitted
/// combined-slip coefficients) unless FE_METHOD = 'NO', evaluates Mx with QSX1–QSX11 and My
/// with QSY1–QSY8, and sets the pressure terms to zero without a [TIRE_CONDITIONS] section
/// (which gives IP and IP_NOM). Only the MF 5.2 file is Chrono's.
fn check_chrono_rules(text: &str) -> Result<(), String> {
    let mut section = String::new();
    let mut keys: Vec<(String, String, String)> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        // fgets(line, 200, fp) holds 199 bytes, the line end (CRLF: two) included.
        if raw.len() + 2 > 199 {
            return Err(format!("line {} is {} characters long", i + 1, raw.len()));
        }
        let l = raw.trim_start();
        if l.starts_with('!') || l.starts_with('$') {
            continue;
        }
        if let Some(name) = l.strip_prefix('[') {
            section = name.trim_end().trim_end_matches(']').to_string();
            continue;
        }
        if let Some(at) = l.find('$') {
            if !l[..at].ends_with([' ', '\t']) {
                return Err(format!("line {}: no blank before its `$`", i + 1));
            }
        }
        let Some((k, v)) = l.split('$').next().unwrap().split_once('=') else {
            continue;
        };
        if section == "UNITS" && !k.ends_with(' ') {
            return Err(format!("line {}: no blank before `=` in [UNITS]", i + 1));
        }
        keys.push((section.clone(), k.trim().to_string(), v.trim().to_string()));
    }
    let get = |sec: &str, key: &str| {
        keys.iter()
            .find(|(s, k, _)| s == sec && k == key)
            .map(|(_, _, v)| v.as_str())
    };
    match get("MODEL", "PROPERTY_FILE_FORMAT") {
        Some("'PAC2002'") | Some("'MF_05'") => {}
        other => return Err(format!("PROPERTY_FILE_FORMAT {other:?}")),
    }
    if get("MODEL", "FE_METHOD") != Some("'NO'") {
        return Err("FE_METHOD is not 'NO': Chrono uses a friction ellipse".into());
    }
    for n in 1..=11 {
        get("OVERTURNING_COEFFICIENTS", &format!("QSX{n}")).ok_or(format!("no QSX{n}"))?;
    }
    for n in 1..=8 {
        get("ROLLING_COEFFICIENTS", &format!("QSY{n}")).ok_or(format!("no QSY{n}"))?;
    }
    for k in ["IP", "IP_NOM"] {
        let v: f64 = get("TIRE_CONDITIONS", k)
            .ok_or(format!("no [TIRE_CONDITIONS] {k}"))?
            .parse()
            .map_err(|_| format!("{k} is not a number"))?;
        if v <= 0.0 {
            return Err(format!(
                "{k} = {v}: the pressure ratio would divide by zero"
            ));
        }
    }
    Ok(())
}

/// TyreDyn's validation of an MF 6.1 [MODEL] (`utils/tir_validation.ModelSection`, written out
/// here): FITTYP, TYRESIDE, LONGVL, VXLOW, ROAD_INCREMENT and ROAD_DIRECTION present, and no
/// string but TYRESIDE and FITTYP.
fn check_tyredyn_model(text: &str) -> Result<(), String> {
    let mut in_model = false;
    let mut seen = Vec::new();
    for l in text.lines().map(str::trim) {
        if l.starts_with('[') {
            in_model = l == "[MODEL]";
            continue;
        }
        if !in_model || l.starts_with('$') || l.starts_with('!') {
            continue;
        }
        let Some((k, v)) = l.split('$').next().unwrap().split_once('=') else {
            continue;
        };
        let (k, v) = (k.trim(), v.trim());
        if v.starts_with('\'') && k != "TYRESIDE" && k != "FITTYP" {
            return Err(format!("[MODEL] {k} is a string: TyreDyn wants a number"));
        }
        seen.push(k.to_string());
    }
    for k in [
        "FITTYP",
        "TYRESIDE",
        "LONGVL",
        "VXLOW",
        "ROAD_INCREMENT",
        "ROAD_DIRECTION",
    ] {
        if !seen.iter().any(|s| s == k) {
            return Err(format!("[MODEL] has no {k}"));
        }
    }
    Ok(())
}

/// A reader written for CRLF files that drops one character of line end before parsing
/// (MATLAB MF readers): every line must end in CRLF, or it loses the `]` of a section
/// header.
fn check_crlf(text: &str) -> Result<(), String> {
    let mut pieces: Vec<&str> = text.split('\n').collect();
    if pieces.pop() != Some("") {
        return Err("the file does not end with a line end".into());
    }
    for (i, p) in pieces.iter().enumerate() {
        let cut = &p[..p.len().saturating_sub(1)];
        if !p.ends_with('\r') || cut.contains('\r') {
            return Err(format!("line {} does not end in CRLF", i + 1));
        }
        if p.starts_with('[') && !cut.ends_with(']') {
            return Err(format!("line {}: `{cut}` lost its `]`", i + 1));
        }
    }
    Ok(())
}

/// The strict shape of a `.tir` line: a section header, a comment, `KEY = value [$comment]`
/// with a number or a quoted string, or a row of the [SHAPE] table.
fn check_tir_line(line: &str, section: &str) -> Result<(), String> {
    let l = line.trim();
    if l.starts_with('$') || l.starts_with('!') {
        return Ok(());
    }
    if l.starts_with('[') {
        return if l.ends_with(']') && l.len() > 2 {
            Ok(())
        } else {
            Err(format!("header `{l}`"))
        };
    }
    if section == "SHAPE"
        && (l == "{radial width}" || l.split_whitespace().all(|v| v.parse::<f64>().is_ok()))
    {
        return Ok(());
    }
    let (k, rest) = l
        .split_once('=')
        .ok_or(format!("`{l}` is not KEY = value"))?;
    let k = k.trim();
    if k.is_empty()
        || !k
            .chars()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
    {
        return Err(format!("key `{k}`"));
    }
    let v = rest.split('$').next().unwrap().trim();
    if v.is_empty() {
        return Err(format!("`{k}` has a blank value"));
    }
    if v.starts_with('\'') {
        return if v.len() >= 2 && v.ends_with('\'') {
            Ok(())
        } else {
            Err(format!("`{k}` string"))
        };
    }
    v.parse::<f64>()
        .map(|_| ())
        .map_err(|_| format!("`{k}` = `{v}` is not a number"))
}

#[test]
fn exported_tir_reproduces_the_brush_model() {
    // Book tire, an ellipse and an anisotropic tread, MF 5.2 and 6.1: the exported `.tir`
    // parses as the standard format (every line of the allowed shapes, every key of the
    // template present), and read back by bristle's evaluator reproduces the brush model's
    // F_x(κ), F_y(α), M_z(α), the combined slip and camber on each channel's check grid
    // within the reported residual (the brush values solved again here); the least-squares
    // fit's residual is a few per cent of Fz at most; ISO signs.
    let dir = std::env::temp_dir().join(format!("bristle-tir-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let d = Discretization {
        estimate: false,
        panels: 16,
        ..Discretization::default()
    };
    for (name, t) in [
        ("book", Tire::default()),
        (
            "ellipse",
            Tire {
                shape: Shape::Ellipse,
                ..Tire::default()
            },
        ),
        (
            "anisotropic",
            Tire {
                ky: 1.5e7,
                ..Tire::default()
            },
        ),
    ] {
        let c = characterize(&t, &d).unwrap();
        for version in [Version::V52, Version::V61] {
            let fit = fit_mf(&t, &d, &c, version).unwrap();
            let header = tir_header(&t, &fit);
            let notes = tir_notes(&fit);
            let text = bristle::mf::tir::write(
                &fit.coefficients,
                &bristle::mf::tir::TirText {
                    header: &header,
                    notes: &notes,
                },
            );
            let path = dir.join(format!("{name}-{}.tir", version.name()));
            std::fs::write(&path, &text).unwrap();
            assert!(text.is_ascii(), "a .tir is ASCII");
            let mut section = String::new();
            for (i, line) in text.lines().enumerate() {
                if let Some(s) = line.strip_prefix('[') {
                    section = s.trim_end_matches(']').to_string();
                }
                check_tir_line(line, &section).unwrap_or_else(|e| panic!("line {}: {e}", i + 1));
            }
            check_readers_rules(&text)
                .unwrap_or_else(|e| panic!("{name} MF {}: {e}", version.name()));
            check_crlf(&text).unwrap_or_else(|e| panic!("{name} MF {}: {e}", version.name()));
            match version {
                Version::V52 => {
                    check_chrono_rules(&text).unwrap_or_else(|e| panic!("{name} Chrono: {e}"))
                }
                Version::V61 => {
                    check_tyredyn_model(&text).unwrap_or_else(|e| panic!("{name} TyreDyn: {e}"))
                }
            }
            let back = bristle::mf::tir::read(&path).unwrap();
            assert!(back.missing.is_empty(), "{:?}", back.missing);
            assert!(back.unknown.is_empty(), "{:?}", back.unknown);
            assert_eq!(back.coefficients, fit.coefficients);
            let m = &back.coefficients;
            let fz = m.get(K::FNOMIN);
            assert_eq!(fz, t.fz());
            for ch in &fit.channels {
                let scale = if ch.output == Output::Mz {
                    t.fz() * t.a
                } else {
                    t.fz()
                };
                println!(
                    "{name} MF {} {:<12} rms {:.3e} max {:.3e} ({:.2} % of scale)",
                    version.name(),
                    ch.name,
                    ch.residual.rms,
                    ch.residual.max,
                    100.0 * ch.residual.max / scale
                );
                // A guard that the fit converged (not an accuracy claim: the Magic Formula's
                // combined-slip forms reach 1–2.5 % of Fz rms on these tires).
                assert!(
                    ch.residual.rms < 0.03 * scale && ch.residual.max < 0.1 * scale,
                    "{name} {}",
                    ch.name
                );
                for p in &ch.points {
                    let brush = brush_at(&t, &d, p).unwrap();
                    let mf = m.eval(p.sl, p.alpha, p.gamma, fz);
                    let (b, v) = match ch.output {
                        Output::Fx => (brush.fx, mf.fx),
                        Output::Fy => (brush.fy, mf.fy),
                        Output::Mz => (brush.mz, mf.mz),
                    };
                    // The same solves and the same coefficients bit for bit: no slack.
                    assert!(
                        (v - b).abs() <= ch.residual.max,
                        "{name} {} at {p:?}: MF {v} brush {b}, reported max {}",
                        ch.name,
                        ch.residual.max
                    );
                }
            }
            // ISO signs: braking (SL < 0, bristle's κx > 0) gives Fx < 0 in both; α > 0 and
            // γ > 0 give Fy < 0.
            let brake = MfPoint {
                sl: -0.05,
                alpha: 0.0,
                gamma: 0.0,
            };
            assert!(
                brush_at(&t, &d, &brake).unwrap().fx < 0.0 && m.eval(-0.05, 0.0, 0.0, fz).fx < 0.0
            );
            assert!(m.eval(0.05, 0.0, 0.0, fz).fx > 0.0 && m.get(K::PKX1) > 0.0);
            assert!(m.eval(0.0, 0.05, 0.0, fz).fy < 0.0 && m.get(K::PKY1) < 0.0);
            let cam = MfPoint {
                sl: 0.0,
                alpha: 0.0,
                gamma: 0.05,
            };
            assert!(
                brush_at(&t, &d, &cam).unwrap().fy < 0.0 && m.eval(0.0, 0.0, 0.05, fz).fy < 0.0
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
