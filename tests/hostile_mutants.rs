//! The mutation corpus of issue 16: mutants of real files of every format the program reads
//! (C3D, TRC, MOT/STO, BVH, glTF/GLB, .osim, marker-set JSON, session JSON), made by our own
//! generator — byte flips, truncations, huge counts, NaN/inf/1e308 numbers, repeated labels,
//! CRLF line ends, byte-order marks, bytes that are not UTF-8, very long lines, repeated
//! ranges — and read.
//!
//! - `mutants_read_without_panic` (CI): a small sample per format read in the test process; a
//!   panic fails the test and saves the mutant under `target/mutants/` for replay.
//! - `replay_mutants_through_the_binary` (ignored; `LOCOPROOF_MUTANTS`, default 1000 per
//!   format; `LOCOPROOF_MUTANT_FORMATS=c3d,trc` for some; `LOCOPROOF_MUTANT_JOBS`, default 2
//!   processes at a time): each mutant read by the real binary in a child process under a 2 GiB
//!   address-space cap (`prlimit --as`) and a 20 s timeout; the figures are printed and must
//!   show no panic, no abort (a signal: an allocation failure, a stack overflow) and no
//!   timeout. Run it with `cargo test --release --test hostile_mutants -- --ignored
//!   --nocapture`; its last figures are in fuzz/README.md.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use locoproof::io::{read_bytes, OpenOptions};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// SplitMix64: a small deterministic generator (mutants are reproducible from their number).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

/// The kinds of mutation (issue 16, "What to build" 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Flip,
    Truncate,
    HugeCount,
    SpecialNumber,
    DuplicateLabel,
    Crlf,
    Bom,
    NonUtf8,
    LongLine,
    DuplicateRange,
}

const KINDS: [Kind; 10] = [
    Kind::Flip,
    Kind::Truncate,
    Kind::HugeCount,
    Kind::SpecialNumber,
    Kind::DuplicateLabel,
    Kind::Crlf,
    Kind::Bom,
    Kind::NonUtf8,
    Kind::LongLine,
    Kind::DuplicateRange,
];

const HUGE_TEXT: [&str; 9] = [
    "99999999999",
    "4294967296",
    "18446744073709551616",
    "-1",
    "2147483647",
    "65535",
    "1e18",
    "1000000",
    "0",
];
const SPECIAL_TEXT: [&str; 11] = [
    "NaN", "nan", "inf", "-inf", "Infinity", "1e308", "-1e308", "1e309", "1e-320", "0x10", "1.#IND",
];

/// Byte ranges of the numbers in a text (digits with sign, point and exponent).
fn numbers(b: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() {
            let mut s = i;
            if s > 0 && (b[s - 1] == b'-' || b[s - 1] == b'+') {
                s -= 1;
            }
            let mut e = i;
            while e < b.len() && (b[e].is_ascii_digit() || b"eE.-+".contains(&b[e])) {
                e += 1;
            }
            out.push((s, e));
            i = e;
        } else {
            i += 1;
        }
    }
    out
}

/// Start offsets of the lines of a text.
fn line_starts(b: &[u8]) -> Vec<usize> {
    std::iter::once(0)
        .chain(
            b.iter()
                .enumerate()
                .filter(|(_, &c)| c == b'\n')
                .map(|(i, _)| i + 1),
        )
        .filter(|&i| i < b.len())
        .collect()
}

/// Applies one mutation of `kind`; `binary` chooses numbers as stored words rather than text.
fn apply(b: &mut Vec<u8>, kind: Kind, binary: bool, rng: &mut Rng, long_max: usize) {
    let len = b.len().max(1);
    match kind {
        Kind::Flip => {
            for _ in 0..1 + rng.below(16) {
                let i = rng.below(b.len());
                if let Some(x) = b.get_mut(i) {
                    *x ^= 1 << rng.below(8);
                }
            }
        }
        Kind::Truncate => b.truncate(rng.below(len)),
        Kind::HugeCount if binary => {
            // A 16-bit word of the header or the parameter section (counts, block numbers).
            let i = rng.below(b.len().min(16384) / 2) * 2;
            let w: u16 = *rng.pick(&[0xffff, 0x7fff, 0x8000, 0, 1, 0xff00]);
            if i + 2 <= b.len() {
                b[i..i + 2].copy_from_slice(&w.to_le_bytes());
            }
        }
        Kind::SpecialNumber if binary => {
            let i = rng.below(b.len() / 4) * 4;
            let v: f32 = *rng.pick(&[f32::NAN, f32::INFINITY, -f32::INFINITY, 1e30, -1e30, 3.4e38]);
            if i + 4 <= b.len() {
                b[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
        Kind::HugeCount | Kind::SpecialNumber => {
            let nums = numbers(b);
            if nums.is_empty() {
                return;
            }
            // Counts sit in headers: favour the first numbers half of the time.
            let k = if rng.below(2) == 0 {
                rng.below(nums.len().min(40))
            } else {
                rng.below(nums.len())
            };
            let (s, e) = nums[k];
            let with = if kind == Kind::HugeCount {
                *rng.pick(&HUGE_TEXT)
            } else {
                *rng.pick(&SPECIAL_TEXT)
            };
            b.splice(s..e, with.bytes());
        }
        Kind::DuplicateLabel => {
            // A field of one of the first lines (where labels are) repeated, or any line
            // repeated after itself (a repeated JSON key, a repeated XML element).
            let starts = line_starts(b);
            if starts.is_empty() {
                return;
            }
            let l = if rng.below(2) == 0 {
                rng.below(starts.len().min(12))
            } else {
                rng.below(starts.len())
            };
            let s = starts[l];
            let e = starts.get(l + 1).copied().unwrap_or(b.len());
            let line = b[s..e].to_vec();
            if rng.below(2) == 0 {
                b.splice(e..e, line);
            } else {
                let fields: Vec<usize> = line
                    .iter()
                    .enumerate()
                    .filter(|(_, &c)| c == b'\t' || c == b' ' || c == b',')
                    .map(|(i, _)| i)
                    .collect();
                if fields.len() >= 2 {
                    let k = rng.below(fields.len() - 1);
                    let field = line[fields[k]..fields[k + 1]].to_vec();
                    let at = s + fields[k + 1];
                    b.splice(at..at, field);
                }
            }
        }
        Kind::Crlf => {
            let mut out = Vec::with_capacity(b.len() + b.len() / 20);
            for &c in b.iter() {
                if c == b'\n' {
                    out.push(b'\r');
                }
                out.push(c);
            }
            *b = out;
        }
        Kind::Bom => {
            let at = if rng.below(4) == 0 { rng.below(len) } else { 0 };
            b.splice(at..at, *b"\xef\xbb\xbf");
        }
        Kind::NonUtf8 => {
            for _ in 0..1 + rng.below(4) {
                let at = rng.below(len);
                const BAD: [&[u8]; 5] = [b"\xff", b"\xfe\xfe", b"\xc3", b"\x80", b"\xed\xa0\x80"];
                let bad = *rng.pick(&BAD);
                b.splice(at..at, bad.iter().copied());
            }
        }
        Kind::LongLine => {
            let starts = line_starts(b);
            let at = starts.get(rng.below(starts.len())).copied().unwrap_or(0);
            let n = *rng.pick(&[10_000usize, 200_000, 1_000_000, 8_000_000, 70_000_000]);
            let n = n.min(long_max);
            const UNITS: [&[u8]; 5] = [b"1\t", b"9", b"a", b"\t", b"0 "];
            let unit = *rng.pick(&UNITS);
            let mut line: Vec<u8> = unit.iter().copied().cycle().take(n).collect();
            line.push(b'\n');
            b.splice(at..at, line);
        }
        Kind::DuplicateRange => {
            let s = rng.below(len);
            let e = (s + 1 + rng.below(65536)).min(b.len());
            let range = b[s.min(e)..e].to_vec();
            let at = rng.below(len);
            b.splice(at.min(b.len())..at.min(b.len()), range);
        }
    }
}

/// Mutant `i` of `seed`: its first mutation is of kind `i % 10` (every kind equally often),
/// then up to two more of any kind.
fn mutant(seed: &[u8], binary: bool, i: u64, salt: u64, long_max: usize) -> (Vec<u8>, Vec<Kind>) {
    let mut rng = Rng(i.wrapping_mul(0x2545_f491_4f6c_dd1d) ^ salt);
    let mut b = seed.to_vec();
    let mut kinds = vec![KINDS[(i % KINDS.len() as u64) as usize]];
    for _ in 0..rng.below(3) {
        kinds.push(*rng.pick(&KINDS));
    }
    for &k in &kinds {
        apply(&mut b, k, binary, &mut rng, long_max);
    }
    (b, kinds)
}

/// One format: its seeds, whether they are binary, the file name a mutant is saved as, and
/// how it is read.
struct Format {
    name: &'static str,
    seeds: Vec<Vec<u8>>,
    binary: bool,
    file: &'static str,
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn seeds_in(dir: &str, ext: &str) -> Vec<Vec<u8>> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    paths.sort();
    paths.iter().map(|p| read(p)).collect()
}

fn session_seed() -> Vec<u8> {
    serde_json::to_vec_pretty(&serde_json::json!({
        "version": 1,
        "trial": "walk.trc",
        "labels": [
            {"event": "heel_strike", "side": "right", "time_s": 0.6},
            {"event": "toe_off", "side": "left", "time_s": 0.75},
            {"event": "heel_strike", "side": "left", "time_s": 1.2}
        ],
        "settings": {"zoom": 2}
    }))
    .unwrap()
}

fn formats() -> Vec<Format> {
    let data = |n: &str| read(&root().join("tests/data").join(n));
    let sample = |n: &str| read(&root().join("assets/samples").join(n));
    let mut c3d = seeds_in("fuzz/seeds/c3d", "c3d");
    c3d.push(data("walking2.c3d"));
    let mut gltf_text = seeds_in("fuzz/seeds/gltf", "gltf");
    gltf_text.extend(seeds_in("fuzz/seeds/gltf", "glb"));
    vec![
        Format {
            name: "c3d",
            seeds: c3d,
            binary: true,
            file: "x.c3d",
        },
        Format {
            name: "trc",
            seeds: vec![sample("subject01_walk1.trc"), data("subject01_static.trc")],
            binary: false,
            file: "x.trc",
        },
        Format {
            name: "mot",
            seeds: vec![
                sample("subject01_walk1_grf.mot"),
                data("subject01_walk1_ik.mot"),
                data("std_walking2_grfs.sto"),
            ],
            binary: false,
            file: "x.mot",
        },
        Format {
            name: "bvh",
            seeds: vec![data("131_01.bvh")],
            binary: false,
            file: "x.bvh",
        },
        Format {
            name: "gltf",
            seeds: gltf_text,
            binary: false,
            file: "x.gltf",
        },
        Format {
            name: "osim",
            seeds: vec![data("subject01_simbody.osim")],
            binary: false,
            file: "x.osim",
        },
        Format {
            name: "markerset",
            seeds: seeds_in("assets/markersets", "json"),
            binary: false,
            file: "x.json",
        },
        Format {
            name: "session",
            seeds: vec![session_seed()],
            binary: false,
            file: "walk.trc.locoproof.json",
        },
    ]
}

/// Reads a mutant in this process with the reader of its format.
fn read_in_process(format: &str, file: &str, bytes: &[u8]) {
    let text = || std::str::from_utf8(bytes).ok();
    match format {
        "osim" => {
            if let Some(t) = text() {
                let _ = locoproof::io::osim::parse(t);
            }
        }
        "markerset" => {
            if let Some(t) = text() {
                let _ = locoproof::model::markerset::MarkerSet::parse(t, "x.json");
            }
        }
        "session" => {
            if let Some(t) = text() {
                let _ = locoproof::session::parse(Path::new(file), t);
            }
        }
        "gltf" => {
            let _ = locoproof::io::gltf::read(bytes, &|_, _| Err("no files".into()));
        }
        _ => {
            let _ = read_bytes(Path::new(file), bytes, &OpenOptions::default());
        }
    }
}

/// CI: a small sample of every kind for every format, read in this process.
#[test]
fn mutants_read_without_panic() {
    let per_format = 50;
    for f in formats() {
        assert!(!f.seeds.is_empty(), "{}: no seeds", f.name);
        for i in 0..per_format {
            let seed = &f.seeds[i as usize % f.seeds.len()];
            let (m, kinds) = mutant(seed, f.binary, i, 0x16, 300_000);
            let r = std::panic::catch_unwind(|| read_in_process(f.name, f.file, &m));
            if r.is_err() {
                let dir = root().join("target/mutants");
                std::fs::create_dir_all(&dir).unwrap();
                let p = dir.join(format!("{}-{i}-{}", f.name, f.file));
                std::fs::write(&p, &m).unwrap();
                panic!(
                    "{} mutant {i} ({kinds:?}) panicked; saved as {}",
                    f.name,
                    p.display()
                );
            }
        }
    }
}

#[derive(Default, Debug)]
struct Tally {
    ok: usize,
    refused: usize,
    panics: Vec<String>,
    aborts: Vec<String>,
    timeouts: Vec<String>,
}

/// Ignored: at least 1,000 mutants per format through the binary, each in a child process
/// under a 2 GiB address-space cap and a 20 s timeout.
#[test]
#[ignore = "long: minutes per format; run with --release --ignored --nocapture"]
fn replay_mutants_through_the_binary() {
    let n: u64 = std::env::var("LOCOPROOF_MUTANTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    let only = std::env::var("LOCOPROOF_MUTANT_FORMATS").ok();
    let jobs: usize = std::env::var("LOCOPROOF_MUTANT_JOBS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2);
    let work = std::env::temp_dir().join(format!("locoproof-mutants-{}", std::process::id()));
    std::fs::create_dir_all(&work).unwrap();
    let trial = work.join("walk.trc");
    std::fs::copy(root().join("assets/samples/subject01_walk1.trc"), &trial).unwrap();
    let keep = root().join("target/mutants");
    let mut report = Vec::new();
    for f in formats() {
        if only
            .as_deref()
            .is_some_and(|o| !o.split(',').any(|x| x == f.name))
        {
            continue;
        }
        let t0 = std::time::Instant::now();
        let tally = std::sync::Mutex::new(Tally::default());
        let next = std::sync::atomic::AtomicU64::new(0);
        std::thread::scope(|s| {
            for worker in 0..jobs {
                let (f, tally, next, work, trial, keep) = (&f, &tally, &next, &work, &trial, &keep);
                s.spawn(move || {
                    let dir = work.join(format!("{}-{worker}", f.name));
                    std::fs::create_dir_all(&dir).unwrap();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if i >= n {
                            break;
                        }
                        let seed = &f.seeds[i as usize % f.seeds.len()];
                        let (m, kinds) = mutant(seed, f.binary, i, 0x16, usize::MAX);
                        let file = dir.join(f.file);
                        std::fs::write(&file, &m).unwrap();
                        let args: Vec<std::ffi::OsString> = match f.name {
                            "osim" => vec![
                                "model".into(),
                                trial.into(),
                                "--osim".into(),
                                file.clone().into(),
                            ],
                            "markerset" => vec![
                                "model".into(),
                                trial.into(),
                                "--markerset".into(),
                                file.clone().into(),
                            ],
                            "session" => {
                                let t = dir.join("walk.trc");
                                if !t.exists() {
                                    std::fs::copy(trial, &t).unwrap();
                                }
                                vec![
                                    "events".into(),
                                    t.into(),
                                    "--method".into(),
                                    "visual".into(),
                                ]
                            }
                            _ => vec!["inspect".into(), file.clone().into()],
                        };
                        let out = Command::new("timeout")
                            .args(["-s", "KILL", "20", "prlimit", "--as=2147483648", "--"])
                            .arg(env!("CARGO_BIN_EXE_locoproof"))
                            .args(&args)
                            .env("RUST_BACKTRACE", "0")
                            .output()
                            .unwrap();
                        let what = format!("{} mutant {i} {kinds:?}", f.name);
                        let mut t = tally.lock().unwrap();
                        let save = |kind: &str| {
                            std::fs::create_dir_all(keep).unwrap();
                            let p = keep.join(format!("{kind}-{}-{i}-{}", f.name, f.file));
                            std::fs::write(&p, &m).unwrap();
                            format!(
                                "{what}: {} ({})",
                                p.display(),
                                String::from_utf8_lossy(&out.stderr)
                                    .lines()
                                    .last()
                                    .unwrap_or("")
                            )
                        };
                        match out.status.code() {
                            Some(0) => t.ok += 1,
                            Some(1) | Some(2) => t.refused += 1,
                            Some(101) => t.panics.push(save("panic")),
                            Some(137) | Some(124) => t.timeouts.push(save("timeout")),
                            _ => t.aborts.push(save("abort")),
                        }
                    }
                });
            }
        });
        let t = tally.into_inner().unwrap();
        let line = format!(
            "{:<10} {n:>6} mutants: {:>6} read, {:>6} refused, {} panics, {} aborts, {} timeouts ({:.0} s)",
            f.name,
            t.ok,
            t.refused,
            t.panics.len(),
            t.aborts.len(),
            t.timeouts.len(),
            t0.elapsed().as_secs_f64()
        );
        println!("{line}");
        for p in t.panics.iter().chain(&t.aborts).chain(&t.timeouts) {
            println!("  {p}");
        }
        report.push((line, t));
    }
    let _ = std::fs::remove_dir_all(&work);
    let bad: Vec<&String> = report
        .iter()
        .flat_map(|(_, t)| t.panics.iter().chain(&t.aborts).chain(&t.timeouts))
        .collect();
    assert!(bad.is_empty(), "{} failures:\n{bad:#?}", bad.len());
}

/// The inputs the second round added, mutated and used, not only read (the review of issue 24
/// found them outside the campaign): a static trial that calibrates clusters (CAST: mutants of
/// Hamner's static, each one that reads used as the static of his run's clusters, 0.5 s of it)
/// and a session's plate choices (mutants of a session holding `plates`, each one that parses
/// applied to walking2's analysis). Neither panics; the counts show the mutants reached the
/// model and the analysis, not only the readers.
#[test]
fn mutant_statics_and_plate_choices_are_used_without_panic() {
    const N: u64 = 60;
    use locoproof::dynamics::analysis::{analyze, AnalysisOptions};
    use locoproof::model::pipeline::{self, ModelOptions};
    let data = root().join("tests/data");
    let opts = OpenOptions::default();
    let mut run = locoproof::io::open(&data.join("hamner/subject02_running.trc"), &opts).unwrap();
    common::rename_shanks(&mut run);
    run.path = None;
    let keep = (0.5 * run.point_rate_hz) as usize;
    let mut short = locoproof::trial::Markers::new(run.markers.labels.clone(), keep);
    for f in 0..keep {
        for k in 0..run.markers.count() {
            short.set(f, k, run.markers.at(f, k));
        }
    }
    run.markers = short;
    let run = run.without_plates();
    let static_seed = read(&data.join("hamner/subject02_static.trc"));
    let (mut statics_read, mut modelled) = (0, 0);
    for i in 0..N {
        let (m, kinds) = mutant(&static_seed, false, i, 0x25, 100_000);
        let r = std::panic::catch_unwind(|| {
            let Ok(mut st) = read_bytes(Path::new("x_static.trc"), &m, &opts) else {
                return (false, false);
            };
            common::rename_shanks(&mut st);
            let built = pipeline::build(
                &run,
                &ModelOptions {
                    static_trial: Some(st),
                    static_beside: false,
                    ..Default::default()
                },
            );
            (true, built.is_ok())
        });
        let Ok((read_ok, built)) = r else {
            panic!("static mutant {i} ({kinds:?}) panicked");
        };
        statics_read += read_ok as usize;
        modelled += built as usize;
    }
    let walking2 = locoproof::io::open(&data.join("walking2.c3d"), &opts).unwrap();
    let session_seed = serde_json::to_vec_pretty(&serde_json::json!({
        "version": 1,
        "trial": "walking2.c3d",
        "labels": [{"event": "heel_strike", "side": "right", "time_s": 2.7}],
        "plates": [
            {"series": "fp1", "start_s": 2.672, "end_s": 3.248, "foot": "left"},
            {"series": "fp2", "start_s": 2.248, "end_s": 2.756, "foot": "invalid"}
        ]
    }))
    .unwrap();
    let (mut parsed, mut analysed) = (0, 0);
    for i in 0..N {
        let (m, kinds) = mutant(&session_seed, false, i, 0x27, 10_000);
        let r = std::panic::catch_unwind(|| {
            let Some(s) = std::str::from_utf8(&m).ok().and_then(|t| {
                locoproof::session::parse(Path::new("walking2.c3d.locoproof.json"), t).ok()
            }) else {
                return (false, false);
            };
            let a = analyze(
                &walking2,
                &AnalysisOptions {
                    plate_choices: s.plates,
                    ..Default::default()
                },
            );
            (true, a.is_ok())
        });
        let Ok((p, a)) = r else {
            panic!("session mutant {i} ({kinds:?}) panicked");
        };
        parsed += p as usize;
        analysed += a as usize;
    }
    // Choices no parser lets through, given to the analysis directly: NaN and infinite spans,
    // a span that ends before it starts, an unknown series, ten thousand of them.
    use locoproof::session::{PlateAssignment, PlateChoice};
    let choice = |series: &str, start_s: f64, end_s: f64, foot| PlateAssignment {
        series: series.into(),
        start_s,
        end_s,
        foot,
    };
    let hostile = vec![
        vec![choice("fp1", f64::NAN, f64::NAN, PlateChoice::Left)],
        vec![choice(
            "fp1",
            f64::NEG_INFINITY,
            f64::INFINITY,
            PlateChoice::Right,
        )],
        vec![choice("fp2", 3.0, 2.0, PlateChoice::Left)],
        vec![choice("no such plate", 0.0, 10.0, PlateChoice::Invalid)],
        (0..10_000)
            .map(|k| {
                choice(
                    if k % 2 == 0 { "fp1" } else { "fp2" },
                    0.0,
                    1e308,
                    PlateChoice::Left,
                )
            })
            .collect(),
    ];
    for (k, plates) in hostile.into_iter().enumerate() {
        let r = std::panic::catch_unwind(|| {
            analyze(
                &walking2,
                &AnalysisOptions {
                    plate_choices: plates,
                    ..Default::default()
                },
            )
            .is_ok()
        });
        assert!(r.is_ok(), "hostile plate choices {k} panicked");
    }
    eprintln!(
        "statics: {statics_read} of {N} read, {modelled} modelled; sessions: {parsed} of {N} parsed, {analysed} analysed"
    );
    assert!(
        modelled >= 3,
        "too few static mutants reached the model: {modelled}"
    );
    assert!(
        analysed >= 3,
        "too few session mutants reached the analysis: {analysed}"
    );
}
