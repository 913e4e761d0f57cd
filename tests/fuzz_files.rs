//! Fuzz of the files bristle reads besides parameter files (fixed seeds, 10⁴ cases each):
//! Magic Formula property files, tables, surface shards. Each case mutates a good file in one
//! way; the mutated file is either refused with a message that names it, or read to exactly
//! what it says — never a wrong or partial result without a word, never a panic. Mutations
//! that damage a file in a way its reader must see (a key twice, an unclosed quote, a cell
//! that is not a number, rows out of order …) must be refused.

mod common;

use common::Rng;

fn pick<'a, T>(rng: &mut Rng, v: &'a [T]) -> &'a T {
    &v[(rng.next_u64() % v.len() as u64) as usize]
}

fn index(rng: &mut Rng, n: usize) -> usize {
    (rng.next_u64() % n as u64) as usize
}

/// Values a careless edit leaves in a number's place: none of them is a finite number.
const NOT_A_NUMBER: [&str; 10] = [
    "abc", "1.2.3", "nan", "inf", "-inf", "1e999", "0x10", "1,5", "--1", "1e",
];

mod tir {
    use super::*;
    use bristle::mf::{tir, Coefficients, ALL_KEYS, K};

    /// The key of a `KEY = number` line.
    fn numeric_key(line: &str) -> Option<&str> {
        let (_, v) = line.split_once('=')?;
        let v = v.split('$').next()?.trim();
        v.parse::<f64>().ok().and(key_of(line))
    }

    /// The key of a `KEY = value` line.
    fn key_of(line: &str) -> Option<&str> {
        let (k, _) = line.split_once('=')?;
        let k = k.trim();
        (!k.is_empty() && !k.starts_with(['$', '!', '['])).then_some(k)
    }

    /// What a mutation may do to the result: `Refuse` (the reader must refuse the file),
    /// `Same` (it must read the original's coefficients), `Consistent` (either refuse, or read
    /// the original's coefficients except the keys it lists as missing, at their neutral
    /// values, and the key `edited` at the value written).
    enum Expect {
        Refuse(&'static str),
        Same,
        Consistent { edited: Option<(K, f64)> },
    }

    fn mutate(rng: &mut Rng, lines: &[String]) -> (String, Expect) {
        let mut l = lines.to_vec();
        let key_lines: Vec<usize> = (0..l.len())
            .filter(|&i| numeric_key(&l[i]).and_then(K::from_name).is_some())
            .collect();
        let join = |l: &[String]| l.join("\n") + "\n";
        match rng.next_u64() % 12 {
            0 => {
                l.remove(index(rng, l.len()));
                (join(&l), Expect::Consistent { edited: None })
            }
            1 => {
                // A numeric key twice, anywhere after its first line.
                let i = *pick(rng, &key_lines);
                let at = i + 1 + index(rng, l.len() - i);
                let dup = l[i].clone();
                l.insert(at, dup);
                (join(&l), Expect::Refuse("twice"))
            }
            2 => {
                let i = *pick(rng, &key_lines);
                let key = K::from_name(key_of(&l[i]).unwrap()).unwrap();
                let v = match rng.next_u64() % 4 {
                    0 => 0.0,
                    1 => -10f64.powf(rng.range(-3.0, 6.0)),
                    _ => 10f64.powf(rng.range(-6.0, 7.0)),
                };
                l[i] = format!("{} = {v:e} $ edited", key_of(&l[i]).unwrap());
                (
                    join(&l),
                    Expect::Consistent {
                        edited: Some((key, v)),
                    },
                )
            }
            3 => {
                let i = *pick(rng, &key_lines);
                l[i] = format!(
                    "{} = {} $ edited",
                    key_of(&l[i]).unwrap(),
                    pick(rng, &NOT_A_NUMBER)
                );
                (join(&l), Expect::Refuse("line"))
            }
            4 => {
                l.truncate(index(rng, l.len()));
                (join(&l), Expect::Consistent { edited: None })
            }
            5 => {
                let headers: Vec<usize> = (0..l.len()).filter(|&i| l[i].starts_with('[')).collect();
                l.remove(*pick(rng, &headers));
                (join(&l), Expect::Consistent { edited: None })
            }
            6 => {
                let i = *pick(rng, &key_lines);
                let c = *pick(rng, &['\0', '\u{1}', '\u{1b}', '\u{7}']);
                let at = index(rng, l[i].len().min(8)) + 1;
                l[i].insert(at, c);
                (join(&l), Expect::Refuse("line"))
            }
            7 => {
                let quoted: Vec<usize> = (0..l.len())
                    .filter(|&i| l[i].matches('\'').count() == 2 && !l[i].starts_with('$'))
                    .collect();
                let i = *pick(rng, &quoted);
                let last = l[i].rfind('\'').unwrap();
                l[i].remove(last);
                (join(&l), Expect::Refuse("quote"))
            }
            8 => {
                let (key, unit) = *pick(
                    rng,
                    &[
                        ("LENGTH", "'mm'"),
                        ("LENGTH", "'inch'"),
                        ("FORCE", "'kN'"),
                        ("FORCE", "'lbf'"),
                        ("ANGLE", "'degree'"),
                        ("MASS", "'lb'"),
                        ("TIME", "'ms'"),
                    ],
                );
                let i = l.iter().position(|s| key_of(s) == Some(key)).unwrap();
                l[i] = format!("{key} = {unit}");
                (join(&l), Expect::Refuse(key))
            }
            9 => {
                // A line of random printable characters.
                let n = 1 + index(rng, 40);
                let junk: String = (0..n)
                    .map(|_| char::from(b' ' + (rng.next_u64() % 95) as u8))
                    .collect();
                l.insert(index(rng, l.len() + 1), junk);
                (join(&l), Expect::Consistent { edited: None })
            }
            10 => {
                let i = index(rng, l.len() - 1);
                l.swap(i, i + 1);
                (join(&l), Expect::Consistent { edited: None })
            }
            _ => {
                // CRLF line ends and trailing blanks: the same file.
                let text: String = l
                    .iter()
                    .map(|s| format!("{s}{}\r\n", " ".repeat(index(rng, 3))))
                    .collect();
                (text, Expect::Same)
            }
        }
    }

    /// Whether `got` is `orig` except the keys `missing` lists (at their neutral values) and
    /// the key `edited` (at the value written); the first key that is not, with both values.
    fn difference(
        orig: &Coefficients,
        got: &tir::TirFile,
        edited: Option<(K, f64)>,
    ) -> Option<String> {
        let neutral = Coefficients::neutral(got.coefficients.version);
        if got.coefficients.version != orig.version {
            return Some(format!(
                "version {:?}, was {:?}",
                got.coefficients.version, orig.version
            ));
        }
        ALL_KEYS.iter().find_map(|&k| {
            let v = got.coefficients.get(k);
            let name = k.def().name;
            let ok = match edited {
                Some((e, w)) if e == k => v == w,
                _ => {
                    v.to_bits() == orig.get(k).to_bits()
                        || (got.missing.contains(&name) && v.to_bits() == neutral.get(k).to_bits())
                }
            };
            (!ok).then(|| {
                format!(
                    "{name} = {v}, was {} (missing: {:?})",
                    orig.get(k),
                    got.missing
                )
            })
        })
    }

    /// 10⁴ mutations of the published HMMWV PAC2002 file (fixed seed).
    #[test]
    fn ten_thousand_mutated_property_files() {
        let base = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/published/HMMWV_Pac02Tire.tir"
        ))
        .unwrap();
        let orig = tir::parse(&base, "base").unwrap().coefficients;
        let lines: Vec<String> = base.lines().map(str::to_string).collect();
        let mut rng = Rng(0x7112_F022_0000_0032);
        let (mut refused, mut read) = (0, 0);
        for case in 0..10_000 {
            let (text, expect) = mutate(&mut rng, &lines);
            let got = std::panic::catch_unwind(|| tir::parse(&text, "<fuzz>"))
                .unwrap_or_else(|_| panic!("case {case}: panic\n{text}"));
            match (&got, &expect) {
                (Err(e), Expect::Refuse(_) | Expect::Consistent { .. }) => {
                    let m = e.to_string();
                    assert!(
                        m.contains("`<fuzz>`") && !m.contains("internal") && m.len() < 400,
                        "case {case}: the refusal does not name the file: {m}"
                    );
                    if let Expect::Refuse(needle) = expect {
                        assert!(m.contains(needle), "case {case}: `{needle}` not in: {m}");
                    }
                    refused += 1;
                }
                (Err(e), Expect::Same) => panic!("case {case}: refused a good file: {e}"),
                (Ok(_), Expect::Refuse(why)) => {
                    panic!("case {case}: read a damaged file ({why})\n{text}")
                }
                (Ok(f), Expect::Same) => {
                    assert_eq!(f.coefficients, orig, "case {case}");
                    read += 1;
                }
                (Ok(f), Expect::Consistent { edited }) => {
                    if let Some(d) = difference(&orig, f, *edited) {
                        panic!("case {case}: read without a word: {d}\n{text}");
                    }
                    // The formulas at a few points: finite or not, never a panic (mf-eval
                    // refuses a grid where they are not finite).
                    let c = &f.coefficients;
                    let fz = c.get(K::FNOMIN);
                    std::panic::catch_unwind(|| {
                        for (sl, al) in [(0.0, 0.0), (-0.1, 0.05), (0.3, -0.2)] {
                            let _ = c.eval(sl, al, 0.02, fz);
                        }
                    })
                    .unwrap_or_else(|_| panic!("case {case}: eval panicked\n{text}"));
                    read += 1;
                }
            }
        }
        eprintln!("tir fuzz: {refused} refused, {read} read");
        assert!(
            refused > 3000 && read > 3000,
            "{refused} refused, {read} read"
        );
    }
}

mod tables {
    use super::*;
    use bristle::io::table;
    use bristle::transient::Input;

    /// A good table: 1 to 30 rows, s strictly ascending from 0 or beyond, σ in ±0.5.
    fn random_rows(rng: &mut Rng, columns: usize) -> Vec<Vec<f64>> {
        let n = 1 + index(rng, 30);
        let mut s = if rng.next_u64().is_multiple_of(2) {
            0.0
        } else {
            rng.range(0.0, 1.0)
        };
        (0..n)
            .map(|_| {
                s += rng.range(1e-4, 0.05);
                let mut row = vec![s];
                row.extend((1..columns).map(|_| rng.range(-0.5, 0.5)));
                row
            })
            .collect()
    }

    fn text_of(header: &[&str], rows: &[Vec<f64>]) -> Vec<String> {
        let mut l = vec![header.join(",")];
        l.extend(rows.iter().map(|r| {
            r.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(",")
        }));
        l
    }

    /// A harmless rewrite of a table's lines: the same table.
    fn same_table(rng: &mut Rng, lines: &[String]) -> String {
        let mut l = lines.to_vec();
        let kind = rng.next_u64() % 6;
        match kind {
            0 => l[0].insert(0, '\u{feff}'),
            1 => {
                // Blanks around the cells.
                for line in l.iter_mut() {
                    *line = line
                        .split(',')
                        .map(|c| {
                            format!(
                                "{}{c}{}",
                                " ".repeat(index(rng, 3)),
                                "\t".repeat(index(rng, 2))
                            )
                        })
                        .collect::<Vec<_>>()
                        .join(",");
                }
            }
            2 => {
                for _ in 0..1 + index(rng, 4) {
                    let at = 1 + index(rng, l.len());
                    let c = if rng.next_u64().is_multiple_of(2) {
                        ""
                    } else {
                        "# a comment, 1, 2"
                    };
                    l.insert(at, c.to_string());
                }
            }
            3 => {
                // Exponent form: the same numbers.
                for line in l.iter_mut().skip(1) {
                    *line = line
                        .split(',')
                        .map(|c| format!("{:e}", c.parse::<f64>().unwrap()))
                        .collect::<Vec<_>>()
                        .join(",");
                }
            }
            _ => {}
        }
        let end = if kind == 4 || rng.next_u64().is_multiple_of(3) {
            "\r\n"
        } else {
            "\n"
        };
        let mut t = l.join(end);
        if kind != 5 {
            t += end;
        }
        t
    }

    /// A damaging edit of a good table's lines (header at line 1): the text and what the
    /// refusal must say.
    fn damaged_table(rng: &mut Rng, lines: &[String]) -> (String, String) {
        let mut l = lines.to_vec();
        let rows = l.len() - 1;
        let r = 1 + index(rng, rows);
        let width = l[r].split(',').count();
        let needle = match rng.next_u64() % 4 {
            0 => {
                let mut cells: Vec<String> = l[r].split(',').map(str::to_string).collect();
                let c = index(rng, width);
                let bad = *pick(rng, &NOT_A_NUMBER);
                cells[c] = bad.to_string();
                l[r] = cells.join(",");
                match bad.contains(',') {
                    // `1,5`: one cell more.
                    true => format!("line {}: {} values", r + 1, width + 1),
                    false => format!("line {}, column", r + 1),
                }
            }
            1 => {
                l[r] += ",0.1";
                format!("line {}: {} values", r + 1, width + 1)
            }
            2 if width > 1 => {
                let cut = l[r].rfind(',').unwrap();
                l[r].truncate(cut);
                format!("line {}: {} values", r + 1, width - 1)
            }
            _ if rows >= 2 => {
                // Two rows swapped, or one given twice: s no longer strictly ascending.
                let q = if r == rows { r - 1 } else { r + 1 };
                if rng.next_u64().is_multiple_of(2) {
                    l.swap(r, q);
                } else {
                    l[q] = l[r].clone();
                }
                "strictly ascending".to_string()
            }
            _ => {
                l[r] = format!("{},{}", l[r], pick(rng, &NOT_A_NUMBER));
                format!("line {}", r + 1)
            }
        };
        (l.join("\n") + "\n", needle)
    }

    /// 10⁴ tables (fixed seed), `--table` and `--history` alike: every harmless rewrite of a
    /// good table reads exactly the good table's input; every damaged one is refused naming
    /// the table and the line (or what is out of order).
    #[test]
    fn ten_thousand_mutated_tables() {
        let mut rng = Rng(0x7AB1_E500_0000_0032);
        let (mut same, mut refused) = (0, 0);
        for case in 0..10_000 {
            let history = case % 2 == 1;
            let header: Vec<&str> = if history {
                let mut h = vec!["s"];
                h.extend(
                    ["sx", "sy", "phi"]
                        .iter()
                        .filter(|_| rng.next_u64().is_multiple_of(2)),
                );
                if h.len() == 1 {
                    h.push("sy");
                }
                h
            } else {
                vec!["s", "sigma"]
            };
            let rows = random_rows(&mut rng, header.len());
            let lines = text_of(&header, &rows);
            let read = |text: &str| -> bristle::Result<Vec<Input>> {
                std::panic::catch_unwind(|| {
                    if history {
                        let h = table::history(text, "<fuzz>", None)?;
                        Ok([h.sx, h.sy, h.phi].into_iter().flatten().collect())
                    } else {
                        Ok(vec![table::table_input(text, "<fuzz>", 1.0, None)?])
                    }
                })
                .unwrap_or_else(|_| panic!("case {case}: panic\n{text}"))
            };
            let good = read(&(lines.join("\n") + "\n"))
                .unwrap_or_else(|e| panic!("case {case}: a good table refused: {e}"));
            // Exactly the numbers written (shortest round-trip form).
            let s: Vec<f64> = rows.iter().map(|r| r[0]).collect();
            for (c, input) in good.iter().enumerate() {
                let Input::Table { s: gs, sigma } = input else {
                    panic!("case {case}: not a table")
                };
                assert_eq!(gs, &s, "case {case}");
                let want: Vec<f64> = rows.iter().map(|r| r[c + 1]).collect();
                assert_eq!(sigma, &want, "case {case}");
            }
            if rng.next_u64().is_multiple_of(2) {
                let text = same_table(&mut rng, &lines);
                match read(&text) {
                    Ok(got) => assert_eq!(got, good, "case {case}: {text:?}"),
                    Err(e) => panic!("case {case}: a harmless rewrite refused: {e}\n{text:?}"),
                }
                same += 1;
            } else {
                let (text, needle) = damaged_table(&mut rng, &lines);
                match read(&text) {
                    Ok(_) => panic!("case {case}: a damaged table read ({needle})\n{text}"),
                    Err(e) => {
                        let m = e.to_string();
                        assert!(
                            m.contains(&needle) && m.contains("`<fuzz>`") && m.len() < 400,
                            "case {case}: `{needle}` not in: {m}\n{text}"
                        );
                    }
                }
                refused += 1;
            }
        }
        eprintln!("table fuzz: {same} rewrites read alike, {refused} damaged refused");
    }
}

mod shards {
    use super::*;
    use std::path::Path;

    /// The six files of a three-shard surface: (name, bytes).
    type Files = Vec<(String, Vec<u8>)>;

    fn mutate_csv(rng: &mut Rng, bytes: &[u8]) -> Vec<u8> {
        let text = String::from_utf8(bytes.to_vec()).unwrap();
        let mut l: Vec<String> = text.lines().map(str::to_string).collect();
        let n = l.len();
        let r = 1 + index(rng, n - 1);
        match rng.next_u64() % 9 {
            0 => {
                l.remove(index(rng, n));
            }
            1 => {
                let dup = l[r].clone();
                l.insert(1 + index(rng, n - 1), dup);
            }
            2 => l.swap(r, 1 + index(rng, n - 1)),
            3 | 4 => {
                let mut cells: Vec<String> = l[r].split(',').map(str::to_string).collect();
                let c = index(rng, cells.len());
                cells[c] = match rng.next_u64() % 4 {
                    0 => pick(rng, &NOT_A_NUMBER).to_string(),
                    1 => String::new(),
                    2 => format!("{:e}", cells[c].parse::<f64>().unwrap_or(1.0)),
                    _ => format!("{}", rng.range(-5e3, 5e3)),
                };
                l[r] = cells.join(",");
            }
            5 => l[r] += ",0",
            6 => {
                let cut = index(rng, bytes.len());
                return bytes[..cut].to_vec();
            }
            7 => return text.replace('\n', "\r\n").into_bytes(),
            _ => l[0] = l[0].replacen("fx", "Fx", 1),
        }
        (l.join("\n") + "\n").into_bytes()
    }

    fn mutate_sidecar(rng: &mut Rng, bytes: &[u8]) -> Option<Vec<u8>> {
        let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
        match rng.next_u64() % 6 {
            0 => {
                let k = *pick(
                    rng,
                    &["index", "count", "first_row", "end_row", "grid_rows"],
                );
                let old = v["shard"][k].as_u64().unwrap();
                v["shard"][k] = serde_json::json!(old + 1 + rng.next_u64() % 3);
            }
            1 => {
                let old = v["rows"].as_u64().unwrap();
                v["rows"] = serde_json::json!(old + 1);
            }
            2 => v["bristle_version"] = serde_json::json!("0.0.1"),
            3 => {
                v["shard"].as_object_mut().unwrap().remove("csv_fnv1a64");
            }
            4 => return None,
            _ => {
                let cut = index(rng, bytes.len());
                return Some(bytes[..cut].to_vec());
            }
        }
        Some(serde_json::to_vec_pretty(&v).unwrap())
    }

    /// Runs one case in `dir`: `files` written (a `None` left out), `merge m.csv` of `args`.
    fn merge(
        dir: &Path,
        files: &[(String, Option<Vec<u8>>)],
        args: &[String],
    ) -> std::process::Output {
        for e in std::fs::read_dir(dir).unwrap() {
            std::fs::remove_file(e.unwrap().path()).unwrap();
        }
        for (name, bytes) in files {
            if let Some(b) = bytes {
                std::fs::write(dir.join(name), b).unwrap();
            }
        }
        let mut a = vec!["merge".to_string(), "m.csv".to_string()];
        a.extend_from_slice(args);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        common::cli::run_in(dir, &a)
    }

    /// 10⁴ tampered shard sets (fixed seed), merged by the command line: a merge that
    /// succeeds wrote exactly the surface of the untouched shards; a shard whose CSV bytes
    /// changed is always refused; every refusal names a shard and leaves nothing behind.
    #[test]
    fn ten_thousand_tampered_shard_sets() {
        let base = common::cli::tmpdir("fuzz", "shards-base");
        let mut files: Files = Vec::new();
        for k in 1..=3 {
            let o = common::cli::run_in(
                &base,
                &[
                    "surface",
                    "--sx",
                    "-0.1:0.1:4",
                    "--sy",
                    "0:0.1:3",
                    "--phi",
                    "0.3",
                    "--engine",
                    "cpu",
                    "--quiet",
                    "--no-plots",
                    "--shard",
                    &format!("{k}/3"),
                    "--out",
                    &format!("s{k}.csv"),
                ],
            );
            assert!(o.status.success(), "{}", common::cli::stderr(&o));
            for ext in ["csv", "json"] {
                let name = format!("s{k}.{ext}");
                files.push((name.clone(), std::fs::read(base.join(&name)).unwrap()));
            }
        }
        let shard_args: Vec<String> = (1..=3).map(|k| format!("s{k}.csv")).collect();
        let o = merge(
            &base,
            &files
                .iter()
                .map(|(n, b)| (n.clone(), Some(b.clone())))
                .collect::<Vec<_>>(),
            &shard_args,
        );
        assert!(o.status.success(), "{}", common::cli::stderr(&o));
        let reference = std::fs::read(base.join("m.csv")).unwrap();
        let cases = 10_000;
        let threads = 2;
        std::thread::scope(|scope| {
            for t in 0..threads {
                let (files, shard_args, reference) = (&files, &shard_args, &reference);
                scope.spawn(move || {
                    let dir = common::cli::tmpdir("fuzz", &format!("shards-{t}"));
                    let mut rng = Rng(0x5AA2_D500_0000_0032 + t as u64);
                    let mut refused = 0;
                    for case in (t..cases).step_by(threads) {
                        let mut set: Vec<(String, Option<Vec<u8>>)> = files
                            .iter()
                            .map(|(n, b)| (n.clone(), Some(b.clone())))
                            .collect();
                        let mut args = shard_args.clone();
                        let f = index(&mut rng, set.len());
                        let mut csv_changed = false;
                        match rng.next_u64() % 10 {
                            0 => {
                                // A shard left out, or given twice.
                                let i = index(&mut rng, 3);
                                if rng.next_u64().is_multiple_of(2) {
                                    args.remove(i);
                                } else {
                                    let again = args[i].clone();
                                    args.push(again);
                                }
                            }
                            1..=3 => {
                                let side = f | 1;
                                set[side].1 =
                                    mutate_sidecar(&mut rng, set[side].1.as_ref().unwrap());
                            }
                            _ => {
                                let csv = f & !1;
                                let new = mutate_csv(&mut rng, set[csv].1.as_ref().unwrap());
                                csv_changed = new != files[csv].1;
                                set[csv].1 = Some(new);
                            }
                        }
                        let o = merge(&dir, &set, &args);
                        let err = common::cli::stderr(&o);
                        assert!(!err.contains("panicked"), "case {case}: {err}");
                        if o.status.success() {
                            assert!(!csv_changed, "case {case}: a changed shard merged");
                            let got = std::fs::read(dir.join("m.csv")).unwrap();
                            assert!(got == *reference, "case {case}: merged a different surface");
                        } else {
                            assert!(
                                !dir.join("m.csv").exists() && !dir.join("m.json").exists(),
                                "case {case}: a refused merge left output"
                            );
                            assert!(
                                err.contains("s1.")
                                    || err.contains("s2.")
                                    || err.contains("s3.")
                                    || err.contains("shard"),
                                "case {case}: the refusal names no shard: {err}"
                            );
                            refused += 1;
                        }
                    }
                    eprintln!(
                        "shard fuzz thread {t}: {refused} refused of {}",
                        cases / threads
                    );
                    std::fs::remove_dir_all(&dir).unwrap();
                });
            }
        });
        std::fs::remove_dir_all(&base).unwrap();
    }
}
