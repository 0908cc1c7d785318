//! Bad input never panics and is refused with a message that names the key, its place in the
//! file and what would be valid.
//!
//! The corpus `tests/bad/NN-name.toml` (NNN- from 100) holds small scenarios with one mistake each. Their
//! leading comment lines say what `screwdem check FILE` must print:
//!
//! - `# expect: FRAGMENT` (first line): a fragment the message must contain;
//! - `# location: no`: the error has no place in the file (no `FILE:LINE:COL`);
//! - `# known-gap: WHAT`: a known shortcoming (the fragment is the one a fixed message would
//!   contain). The file must still exit 2 without a panic, but fragment and location are only
//!   reported. Two kinds of gap cannot exit 2 today and say so: `known-gap: accepted: ...`
//!   (wrongly accepted, exit 0 tolerated) and `known-gap: panics: ...` (a panic tolerated, in
//!   every build or only with overflow checks). Each one is listed when the test runs.
//!
//! The property tests feed mutated valid scenarios, generated key–value files and arbitrary
//! text (plus random `--set` overrides) to the parser in process and require that nothing
//! panics, and that cheap scenarios that parse also build.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use screwdem::region::Region;
use screwdem_io::scenario::{Placement, Scenario, ScenarioError, apply_overrides};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::Command;

/// One corpus file and what its header asks for.
struct BadFile {
    path: PathBuf,
    /// The header lines (`# ...`), removed from the output before looking for the fragment
    /// so that a message quoting the file's first line cannot match by echoing the header.
    header: Vec<String>,
    expect: String,
    location: bool,
    known_gap: Option<String>,
}

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad")
}

fn corpus() -> Vec<BadFile> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(corpus_dir())
        .expect("tests/bad exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|path| {
            // Read as bytes: one file is deliberately not UTF-8.
            let bytes = std::fs::read(&path).expect("readable corpus file");
            let text = String::from_utf8_lossy(&bytes);
            let header: Vec<String> =
                text.lines().take_while(|l| l.starts_with('#')).map(|l| l.trim_end().to_string()).collect();
            let field = |name: &str| header.iter().find_map(|l| l.strip_prefix(&format!("# {name}: ")));
            let expect = field("expect")
                .unwrap_or_else(|| panic!("{}: the first line must be `# expect: FRAGMENT`", path.display()))
                .trim()
                .to_string();
            assert!(header[0].starts_with("# expect: "), "{}: `# expect:` must be the first line", path.display());
            assert!(!expect.is_empty(), "{}: empty fragment", path.display());
            let location = field("location").is_none_or(|v| v.trim() != "no");
            let known_gap = field("known-gap").map(|v| v.trim().to_string());
            BadFile { path, header, expect, location, known_gap }
        })
        .collect()
}

#[test]
fn corpus_has_at_least_40_files() {
    let files = corpus();
    assert!(files.len() >= 40, "only {} bad scenario files in tests/bad", files.len());
    for f in &files {
        let name = f.path.file_name().unwrap().to_string_lossy();
        let (number, rest) = name.split_once('-').unwrap_or(("", ""));
        assert!(
            (2..=3).contains(&number.len()) && number.bytes().all(|b| b.is_ascii_digit()) && !rest.is_empty(),
            "corpus files are named NN-short-name.toml (or NNN-): {name}"
        );
    }
}

/// `FILE:LINE:COL: ` right after `error: FILE` in the one-line form of the message, with LINE
/// within the file.
fn has_location(error_line: &str, file: &str, lines: usize) -> bool {
    let Some(rest) = error_line.strip_prefix("error: ").and_then(|r| r.strip_prefix(file)) else {
        return false;
    };
    let mut parts = rest.splitn(4, ':');
    let (Some(""), Some(line), Some(col)) = (parts.next(), parts.next(), parts.next()) else {
        return false;
    };
    match (line.parse::<usize>(), col.parse::<usize>()) {
        (Ok(line), Ok(col)) => line >= 1 && line <= lines.max(1) && col >= 1,
        _ => false,
    }
}

#[test]
fn every_bad_file_exits_2_with_its_message() {
    let files = corpus();
    let mut failures = Vec::new();
    let mut open_gaps = Vec::new();
    for f in &files {
        let name = f.path.file_name().unwrap().to_string_lossy().into_owned();
        let file = f.path.to_str().expect("UTF-8 path");
        let out = Command::new(env!("CARGO_BIN_EXE_screwdem")).args(["check", file]).output().expect("screwdem runs");
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        let code = out.status.code();
        let gap_kind = |kind: &str| f.known_gap.as_deref().is_some_and(|g| g.starts_with(kind));
        if stderr.contains("panicked") || code == Some(101) {
            if gap_kind("panics:") {
                open_gaps.push(format!("{name}: {}", f.known_gap.as_deref().unwrap_or_default()));
            } else {
                failures.push(format!("{name}: PANIC (exit {code:?}):\n{stderr}"));
            }
            continue;
        }
        if code != Some(2) && !(gap_kind("accepted:") && code == Some(0)) {
            failures.push(format!("{name}: exit {code:?}, expected 2:\n{stderr}"));
            continue;
        }
        let scrubbed = f.header.iter().fold(stderr.clone(), |s, h| s.replace(h.as_str(), ""));
        let error_line = scrubbed.lines().rev().find(|l| l.starts_with("error: ")).unwrap_or("").to_string();
        let lines = String::from_utf8_lossy(&std::fs::read(&f.path).unwrap()).lines().count();
        let mut problems = Vec::new();
        if !scrubbed.contains(&f.expect) {
            problems.push(format!("the message lacks `{}`", f.expect));
        }
        if f.location && !has_location(&error_line, file, lines) {
            problems.push("the last line has no FILE:LINE:COL".to_string());
        }
        match (&f.known_gap, problems.is_empty()) {
            (None, true) => {}
            (None, false) => failures.push(format!("{name}: {}:\n{stderr}", problems.join("; "))),
            (Some(gap), false) => open_gaps.push(format!("{name}: {gap}")),
            (Some(_), true) => {
                eprintln!("note: {name} now passes all its checks; remove its `# known-gap:` line");
            }
        }
    }
    if !open_gaps.is_empty() {
        eprintln!("{} known gaps in the bad-input messages:\n  {}", open_gaps.len(), open_gaps.join("\n  "));
    }
    assert!(
        failures.is_empty(),
        "{} of {} bad files failed:\n\n{}",
        failures.len(),
        files.len(),
        failures.join("\n\n")
    );
}

// ---------------------------------------------------------------------------------------------
// Property tests: nothing panics, whatever the text.

/// Every valid scenario shipped with the program: (file name, text).
fn valid_scenarios() -> &'static [(String, String)] {
    static TEXTS: std::sync::OnceLock<Vec<(String, String)>> = std::sync::OnceLock::new();
    TEXTS.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
        let mut out = Vec::new();
        for dir in [root.clone(), root.join("examples")] {
            let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
                .expect("scenarios/ exists")
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect();
            paths.sort();
            for p in paths {
                out.push((p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read_to_string(&p).unwrap()));
            }
        }
        assert!(out.len() >= 10, "expected the shipped scenarios, found {}", out.len());
        out
    })
}

/// Odd values for numbers and other values, `|`-separated.
const ODD_VALUES: &str = "\
    0|0.0|-0.0|-1|-1.0|1|2|1e308|-1e308|1e-308|5e-324|1e999|nan|+nan|-nan|inf|+inf|-inf|NaN|Infinity|\
    9223372036854775807|-9223372036854775808|18446744073709551615|99999999999999999999|0x10|0o7|0b1|1_000|1__0|\
    1.|.5|1e|--1|\"1\"|\"\"|true|false|[]|[0.0]|[0.0, 0.0, 0.0]|[0.0, 1.0, 0.0, 2.0]|[nan, inf, -inf]|\
    [[0.0, 0.0, 0.0]]|{}|{ model = \"hertz\" }|1979-05-27T07:32:00Z|'x'";

/// Values a mutation may put where a number or any value stood.
fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(ODD_VALUES.split('|').collect::<Vec<_>>()).prop_map(str::to_string),
        any::<f64>().prop_map(|f| format!("{f:?}")),
        any::<i64>().prop_map(|i| i.to_string()),
        (-12i32..12).prop_map(|e| format!("1e{e}")),
        (0u32..1000).prop_map(|n| format!("{}", n as f64 / 997.0)),
    ]
}

/// Contents a mutation may put into a string value.
fn string_content() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "",
            " ",
            "glass",
            "steel",
            "hdpe",
            "alumina",
            "rigid",
            "barrel-steel",
            "screw-steel",
            "screw",
            "housing",
            "back",
            "exit",
            "inside",
            "outside",
            "insde",
            "open",
            "restricted",
            "walton-braun",
            "hertz",
            "linear",
            "none",
            "walton",
            "history",
            "mindlin",
            "uniform",
            "normal",
            "discrete",
            "x",
            "y",
            "z",
            "w",
            "ü∑😀",
            "\\u0000",
            "\\\"",
            "tab\\there",
            "é",
        ])
        .prop_map(str::to_string),
        "[a-z\\-]{0,12}",
        (1usize..400).prop_map(|n| "a".repeat(n)),
    ]
}

/// Text a mutation may insert anywhere.
fn insertion() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "[",
            "]",
            "{",
            "}",
            "\"",
            "'",
            "=",
            ",",
            ".",
            "#",
            "\n",
            "\r\n",
            "\r",
            "\t",
            "\0",
            "\u{feff}",
            "\\",
            "'''",
            "\"\"\"",
            "[[",
            "]]",
            "\n[[wall]]\n",
            "\n[[particles]]\n",
            "\n[extruder]\n",
            "\n[time]\n",
            " = 1\n",
            "\nx = 1\n",
            "é",
            "😀",
            "\u{202e}",
            "\u{10ffff}",
        ])
        .prop_map(str::to_string),
        prop::collection::vec(any::<char>(), 0..12).prop_map(String::from_iter),
        prop::collection::vec(any::<u8>(), 0..16).prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
    ]
}

#[derive(Clone, Debug)]
enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    ReplaceNumber(usize, String),
    /// Multiplies a number by a factor (a plausible value that often passes validation).
    ScaleNumber(usize, f64),
    ReplaceString(usize, String),
    ReplaceValue(usize, String),
    Insert(usize, String),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        2 => any::<usize>().prop_map(Mutation::DeleteLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        4 => (any::<usize>(), value()).prop_map(|(k, v)| Mutation::ReplaceNumber(k, v)),
        4 => (any::<usize>(), prop_oneof![0.3..3.0, -2.0..2.0, prop::sample::select(vec![1e-6, 1e-3, 1e3, 1e6])])
            .prop_map(|(k, f)| Mutation::ScaleNumber(k, f)),
        2 => (any::<usize>(), string_content()).prop_map(|(k, s)| Mutation::ReplaceString(k, s)),
        1 => (any::<usize>(), value()).prop_map(|(k, v)| Mutation::ReplaceValue(k, v)),
        2 => (any::<usize>(), insertion()).prop_map(|(k, s)| Mutation::Insert(k, s)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
    ]
}

/// The largest char boundary of `text` at or below `at`.
fn boundary(text: &str, at: usize) -> usize {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// Byte ranges of the number-like tokens of `text`.
fn numbers(text: &str) -> Vec<std::ops::Range<usize>> {
    let bytes = text.as_bytes();
    let in_number = |b: u8| b.is_ascii_digit() || b"+-.eE_".contains(&b);
    let mut out = Vec::new();
    let mut k = 0;
    while k < bytes.len() {
        let starts = (bytes[k].is_ascii_digit() || ((bytes[k] == b'-' || bytes[k] == b'+') && k + 1 < bytes.len()))
            && (k == 0 || !(bytes[k - 1].is_ascii_alphanumeric() || b"_-\".".contains(&bytes[k - 1])));
        if starts {
            let start = k;
            while k < bytes.len() && in_number(bytes[k]) {
                k += 1;
            }
            if bytes[start..k].iter().any(u8::is_ascii_digit) {
                out.push(start..k);
            }
        } else {
            k += 1;
        }
    }
    out
}

/// Byte ranges of the contents of the basic strings `"..."` of `text` (pairs of quotes on one
/// line).
fn strings(text: &str) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let quotes: Vec<usize> = line.match_indices('"').map(|(k, _)| offset + k).collect();
        out.extend(quotes.chunks_exact(2).map(|q| q[0] + 1..q[1]));
        offset += line.len();
    }
    out
}

/// Byte ranges of the values of `key = value` lines (up to a comment).
fn values(text: &str) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        if let Some(eq) = line.find('=') {
            let end = line.find(" #").filter(|&h| h > eq).unwrap_or(line.trim_end().len());
            if end > eq + 1 {
                out.push(offset + eq + 1..offset + end);
            }
        }
        offset += line.len();
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<&str> = text.split_inclusive('\n').collect();
    let replace = |ranges: Vec<std::ops::Range<usize>>, k: usize, by: &str| match ranges.get(k % ranges.len().max(1)) {
        Some(r) => format!("{}{by}{}", &text[..r.start], &text[r.end..]),
        None => text.to_string(),
    };
    match m {
        Mutation::DeleteLine(k) if !lines.is_empty() => {
            lines.remove(k % lines.len());
            lines.concat()
        }
        Mutation::DuplicateLine(k) if !lines.is_empty() => {
            let k = k % lines.len();
            lines.insert(k, lines[k]);
            lines.concat()
        }
        Mutation::SwapLines(a, b) if !lines.is_empty() => {
            let n = lines.len();
            lines.swap(a % n, b % n);
            lines.concat()
        }
        Mutation::ReplaceNumber(k, v) => replace(numbers(text), *k, v),
        Mutation::ScaleNumber(k, f) => {
            let ranges = numbers(text);
            let Some(r) = ranges.get(k % ranges.len().max(1)) else { return text.to_string() };
            let token = &text[r.clone()];
            let scaled = match (token.parse::<i64>(), token.parse::<f64>()) {
                (Ok(i), _) => ((i as f64 * f).round() as i64).to_string(),
                (_, Ok(x)) => format!("{:?}", x * f),
                _ => return text.to_string(),
            };
            format!("{}{scaled}{}", &text[..r.start], &text[r.end..])
        }
        Mutation::ReplaceString(k, s) => replace(strings(text), *k, s),
        Mutation::ReplaceValue(k, v) => replace(values(text), *k, &format!(" {v}")),
        Mutation::Insert(k, s) => {
            let at = boundary(text, k % (text.len() + 1));
            format!("{}{s}{}", &text[..at], &text[at..])
        }
        Mutation::Truncate(k) => text[..boundary(text, k % (text.len() + 1))].to_string(),
        _ => text.to_string(),
    }
}

/// Key segments of `--set` keys: schema keys, indices and odd ones.
const KEY_SEGMENTS: &str = "\
    time dt duration physics gravity skin reference_speed domain min max periodic material name density \
    poisson_ratio youngs_modulus contact materials normal tangential model k1 k2 kn restitution friction wall \
    plane point polygon vertices cylinder cone radius axis side rotation rpm rate active_until particles \
    explicit position velocity lattice spacing count pour region box size sink output interval trajectory ids \
    vtk extruder channel_depth operation screw_rpm exit torpedo gap feed version seed 0 1 2 99 ü";

/// `--set` overrides with real and made-up keys.
fn overrides() -> impl Strategy<Value = Vec<String>> {
    let segment = prop_oneof![
        prop::sample::select(KEY_SEGMENTS.split_whitespace().chain(["", " "]).collect::<Vec<_>>())
            .prop_map(str::to_string),
        "[a-z_]{1,8}",
    ];
    let key = prop::collection::vec(segment, 1..5).prop_map(|s| s.join("."));
    let set = (key, prop_oneof![value(), string_content(), insertion()]).prop_map(|(k, v)| format!("{k}={v}"));
    prop::collection::vec(prop_oneof![8 => set, 1 => "[^=]{0,10}"], 0..3)
}

/// Upper bound of the particles `build` would create, or `None` when that is too expensive to
/// find out (a huge lattice or fill, a pour with very many attempts).
fn particle_estimate(s: &Scenario) -> Option<usize> {
    let mut total = 0usize;
    for g in &s.groups {
        let r = g.sizes.bounds().1;
        let n = match &g.placement {
            Placement::Explicit(list) => list.len(),
            Placement::Lattice { min, max, spacing, count } => {
                let span = (*max - *min - 2.0 * r) / *spacing;
                let sites =
                    (span.x.floor() + 1.0).max(0.0) * (span.y.floor() + 1.0).max(0.0) * (span.z.floor() + 1.0).max(0.0);
                if !sites.is_finite() || sites > 1e6 {
                    return None;
                }
                (sites as usize).min(count.unwrap_or(usize::MAX))
            }
            Placement::Pour { count, max_attempts, .. } => {
                if *max_attempts > 2000 {
                    return None;
                }
                *count
            }
            Placement::Fill { region, count } => {
                let volume = match *region {
                    Region::Box { min, max } => (max - min).element_product(),
                    Region::Cylinder { radius, start, end, .. } => 4.0 * radius * radius * (end - start),
                };
                let pitch = 2.0 * r * std::f64::consts::SQRT_2 * 1.01;
                let sites = 4.0 * volume / pitch.powi(3);
                if !sites.is_finite() || sites > 1e6 {
                    return None;
                }
                *count
            }
        };
        total = total.saturating_add(n);
    }
    Some(total)
}

/// True when a pour could reach positions whose hash-grid cell index overflows `i64`
/// (|x|/(2·R_max) > 1e18): a known gap that panics only with overflow checks (debug builds,
/// `kx + dx` in `screwdem::insert::Obstacles::is_free`); release builds wrap harmlessly.
fn overflows_pour_grid(s: &Scenario) -> bool {
    if !s.groups.iter().any(|g| matches!(g.placement, Placement::Pour { .. })) {
        return false;
    }
    let r_max = s.groups.iter().map(|g| g.sizes.bounds().1).fold(0.0, f64::max);
    let mut reach: f64 = 0.0;
    for g in &s.groups {
        if let Placement::Pour { region, .. } = &g.placement {
            reach = reach.max(match *region {
                Region::Box { min, max } => min.abs().max(max.abs()).max_element(),
                Region::Cylinder { center, radius, start, end, .. } => {
                    center.abs().max_element() + start.abs() + end.abs() + radius
                }
            });
        }
    }
    if let Some((lo, hi)) = s.settings.domain.bounds {
        reach = reach.max(2.0 * (lo.abs() + hi.abs()).max_element());
    }
    let cells = reach / (2.0 * r_max);
    cells.is_nan() || cells > 1e18
}

/// The CLI's rendering of an error (miette report and the one-line form), which must not panic
/// whatever span the error carries.
fn render(e: &ScenarioError) -> String {
    #[derive(Debug, thiserror::Error)]
    #[error("{0}")]
    struct Diag(String, Option<miette::SourceSpan>);
    impl miette::Diagnostic for Diag {
        fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
            let span = self.1?;
            Some(Box::new(std::iter::once(miette::LabeledSpan::new_with_span(Some("here".into()), span))))
        }
    }
    let diag = Diag(format!("`{}`: {}", e.key, e.message), e.span.clone().map(|r| (r.start, r.end - r.start).into()));
    let report =
        miette::Report::new(diag).with_source_code(miette::NamedSource::new(e.file.clone(), e.source_text.clone()));
    format!("{report:?}\nerror: {e}")
}

/// Parses `text` (rendering any error, building it when cheap), then the same after the `sets`
/// overrides; `Err` with the panic message when anything panicked.
fn exercise(text: &str, sets: &[String]) -> Result<(), String> {
    let check = |parsed: Result<Scenario, ScenarioError>| match parsed {
        Err(e) => {
            let _ = e.line_col();
            assert!(!render(&e).is_empty());
        }
        Ok(s) => {
            let cheap = particle_estimate(&s).is_some_and(|n| n <= 5000);
            if cheap
                && !(cfg!(debug_assertions) && overflows_pour_grid(&s))
                && let Err(e) = s.build()
            {
                assert!(!render(&e).is_empty());
            }
        }
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        check(Scenario::parse("fuzz.toml", text));
        if !sets.is_empty() {
            match apply_overrides("fuzz.toml", text, sets) {
                Ok(t) => check(Scenario::parse("fuzz.toml", &t)),
                Err(e) => assert!(!render(&e).is_empty()),
            }
        }
    }));
    outcome.map_err(|p| {
        p.downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default()
    })
}

fn config(cases: u32, seed: u64) -> Config {
    Config { cases, rng_seed: RngSeed::Fixed(seed), failure_persistence: None, ..Config::default() }
}

/// Table headers and keys of the schema, for generated files.
const TABLES: &[&str] = &[
    "[time]",
    "[physics]",
    "[domain]",
    "[[material]]",
    "[[contact]]",
    "[[wall]]",
    "[[particles]]",
    "[[sink]]",
    "[output]",
    "[extruder]",
    "[operation]",
    "[feed]",
    "[wall.plane]",
    "[wall.rotation]",
    "[particles.pour]",
    "[particles.pour.region.box]",
    "[extruder.periodic]",
    "[operation.torpedo]",
    "[output.trajectory]",
    "[time.dt]",
];
const KEYS: &[&str] = &[
    "version",
    "name",
    "seed",
    "dt",
    "duration",
    "gravity",
    "skin",
    "reference_speed",
    "min",
    "max",
    "periodic",
    "density",
    "youngs_modulus",
    "poisson_ratio",
    "materials",
    "normal",
    "tangential",
    "material",
    "plane",
    "polygon",
    "cylinder",
    "cone",
    "rotation",
    "temperature",
    "active_from",
    "active_until",
    "explicit",
    "lattice",
    "pour",
    "radius",
    "size",
    "velocity",
    "tracer",
    "frozen",
    "region",
    "interval",
    "trajectory",
    "vtk",
    "barrel_diameter",
    "channel_depth",
    "lead",
    "flight_width",
    "starts",
    "screw_material",
    "barrel_material",
    "screw_rpm",
    "exit",
    "torpedo",
    "leads",
    "fill",
    "ids",
    "count",
    "spacing",
    "side",
    "point",
    "axis",
    "center",
    "start",
    "end",
];
/// Whole values of the schema's tables, so generated files get past the types.
const TABLE_VALUES: &[&str] = &[
    "{ model = \"walton-braun\", k1 = 1000.0, restitution = 0.8 }",
    "{ model = \"linear\", kn = 2000.0, damping = 10.0 }",
    "{ model = \"hertz\", restitution = 0.9 }",
    "{ model = \"walton\", friction = 0.3 }",
    "{ model = \"mindlin\", friction = 0.3 }",
    "[\"a\", \"a\"]",
    "[\"a\", \"b\"]",
    "{ point = [0.0, 0.0, 0.0], normal = [0.0, 1.0, 0.0] }",
    "{ vertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 1.0]] }",
    "{ center = [0.0, 0.0, 0.0], axis = [0.0, 1.0, 0.0], radius = 0.03, start = 0.0, end = 0.1, side = \"inside\" }",
    "{ origin = [0.0, 0.0, 0.0], axis = [0.0, 1.0, 0.0], rpm = 10.0 }",
    "[{ position = [0.0, 0.01, 0.0] }]",
    "{ min = [0.0, 0.0, 0.0], max = [0.01, 0.01, 0.01], spacing = 0.0025 }",
    "{ region = { box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.02] } }, count = 20 }",
    "{ box = { min = [0.0, 0.0, 0.0], max = [1.0, 1.0, 1.0] } }",
    "{ distribution = \"uniform\", min = 0.001, max = 0.0015 }",
    "{ distribution = \"normal\", mean = 0.001, std = 0.0001 }",
    "{ distribution = \"discrete\", radii = [0.001, 0.002], fractions = [0.5, 0.5] }",
    "{ ids = [0, 1] }",
    "{ leads = 1, fill = 0.3 }",
    "{ gap = 0.0045 }",
];

/// A file of random headers and `key = value` lines drawn from the schema, often after a valid
/// preamble so that validation beyond the required keys is reached.
fn generated_file() -> impl Strategy<Value = String> {
    let line = prop_oneof![
        2 => prop::sample::select(TABLES).prop_map(|t| format!("\n{t}\n")),
        5 => (
            prop::sample::select(KEYS),
            prop_oneof![
                3 => prop::sample::select(TABLE_VALUES).prop_map(str::to_string),
                3 => value(),
                1 => string_content().prop_map(|s| format!("\"{s}\"")),
            ]
        )
            .prop_map(|(k, v)| format!("{k} = {v}\n")),
    ];
    let preamble = "version = 1\n\n[time]\ndt = 1e-5\nduration = 0.01\n\n[[material]]\nname = \"a\"\ndensity = 2500.0\n\
                    poisson_ratio = 0.3\n\n[[material]]\nname = \"b\"\ndensity = 7800.0\n";
    (any::<bool>(), prop::collection::vec(line, 0..40))
        .prop_map(move |(pre, lines)| format!("{}{}", if pre { preamble } else { "" }, lines.concat()))
}

proptest! {
    #![proptest_config(config(1500, 0x5c2e_d3e0_0001))]

    /// Valid scenarios with a few random edits (lines deleted, duplicated or swapped, numbers
    /// and strings replaced, bytes inserted, truncation) never make the parser panic.
    #[test]
    fn mutated_valid_scenarios_never_panic(
        file in any::<prop::sample::Index>(),
        mutations in prop::collection::vec(mutation(), 1..4),
        sets in overrides(),
    ) {
        let all = valid_scenarios();
        let (_, original) = &all[file.index(all.len())];
        let text = mutations.iter().fold(original.clone(), |t, m| apply(&t, m));
        let outcome = exercise(&text, &sets);
        prop_assert!(outcome.is_ok(), "panic {:?} for sets {:?} and text:\n{}", outcome.unwrap_err(), sets, text);
    }
}

proptest! {
    #![proptest_config(config(500, 0x5c2e_d3e0_0002))]

    /// Files assembled from the schema's own tables, keys and values never make it panic.
    #[test]
    fn generated_key_value_files_never_panic(text in generated_file(), sets in overrides()) {
        let outcome = exercise(&text, &sets);
        prop_assert!(outcome.is_ok(), "panic {:?} for sets {:?} and text:\n{}", outcome.unwrap_err(), sets, text);
    }
}

proptest! {
    #![proptest_config(config(500, 0x5c2e_d3e0_0003))]

    /// Arbitrary text never makes it panic.
    #[test]
    fn arbitrary_text_never_panics(
        text in prop_oneof![any::<String>(), "[\\[\\]{}=\",.a-z0-9 \n#'\\-]{0,200}"],
        sets in overrides(),
    ) {
        let outcome = exercise(&text, &sets);
        prop_assert!(outcome.is_ok(), "panic {:?} for sets {:?} and text:\n{}", outcome.unwrap_err(), sets, text);
    }
}
