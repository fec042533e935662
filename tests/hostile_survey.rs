//! Issue 29, items 1, 2 and 6, through the real binary on real trials copied to a temporary
//! folder: every file a command reads is protected from every output (the ExternalLoads XML of
//! an explicit `--grf`, the static trial found beside the trial, a glTF's external buffer, and
//! for `survey` the `NAME_grf.mot`, its XML and the sessions read with each trial); `survey` on a
//! folder of pipes, sockets, devices, loops of links and a name that is not UTF-8 ends, each
//! trial once, its rows on the disk as they finish; a FIFO where a session would be is not
//! opened; `sweep --values` and `survey --jobs` within sense. Linux only (FIFOs, sockets, /dev).
#![cfg(target_os = "linux")]

use std::ffi::{OsStr, OsString};
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn data(name: &str) -> PathBuf {
    let t = root().join("tests/data").join(name);
    if t.exists() {
        t
    } else {
        root().join("assets/samples").join(name)
    }
}

/// A fresh directory for one test, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!(
            "locoproof-hostile-survey-{name}-{}-{}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos())
        ));
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }
    fn path(&self, name: impl AsRef<OsStr>) -> PathBuf {
        self.0.join(name.as_ref())
    }
    fn copy(&self, from: &str, to: impl AsRef<OsStr>) -> PathBuf {
        let p = self.path(to);
        std::fs::copy(data(from), &p).unwrap();
        p
    }
    fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
        let p = self.path(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_locoproof")
}

fn os(args: &[&dyn AsRef<OsStr>]) -> Vec<OsString> {
    args.iter().map(|a| a.as_ref().to_os_string()).collect()
}

/// Runs the binary, killed after `limit_s` (a hang fails the test instead of stalling it).
fn run_within(args: &[OsString], limit_s: u32) -> Output {
    let out = Command::new("timeout")
        .args(["-s", "KILL", &limit_s.to_string()])
        .arg(bin())
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .stdin(Stdio::null())
        .output()
        .expect("run the binary");
    assert!(
        out.status.code().is_some_and(|c| c != 101),
        "{args:?}: crashed or killed after {limit_s} s ({:?}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn run(args: &[OsString]) -> Output {
    run_within(args, 180)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn succeeds(args: &[OsString]) -> Output {
    let o = run(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    o
}

/// subject01_walk1.trc with its GRF and ExternalLoads beside it, as OpenSim lays them out.
fn walk(s: &Scratch) -> PathBuf {
    s.copy("subject01_walk1_grf.mot", "walk_grf.mot");
    s.copy("subject01_walk1_grf.xml", "walk_grf.xml");
    s.copy("subject01_walk1.trc", "walk.trc")
}

/// The command is refused as writing onto `input`, and `input` keeps its bytes.
fn refused_onto(args: &[OsString], input: &Path) {
    let before = std::fs::read(input).unwrap();
    let o = run(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
    assert!(e.contains("also an input"), "{args:?}: {e}");
    assert_eq!(
        std::fs::read(input).unwrap(),
        before,
        "{args:?} changed {}",
        input.display()
    );
}

/// The rows of a JSON-lines file.
fn rows(p: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

/// A skinned animation whose buffer is the file `uri` beside it (two joints, two keyframes).
fn gltf_with_buffer(dir: &Path, name: &str, uri: &str) -> PathBuf {
    let mut bin = Vec::new();
    for t in [0.0f32, 0.1] {
        bin.extend(t.to_le_bytes());
    }
    for v in [[0.0f32, 1.0, 0.0], [0.1, 1.0, 0.0]] {
        v.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    for q in [[0.0f32, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0]] {
        q.iter().for_each(|x| bin.extend(x.to_le_bytes()));
    }
    let doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "nodes": [
            {"name": "root", "children": [1]},
            {"name": "knee", "translation": [0.0, 0.5, 0.0]}
        ],
        "skins": [{"joints": [0, 1]}],
        "buffers": [{"byteLength": bin.len(), "uri": uri}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 8},
            {"buffer": 0, "byteOffset": 8, "byteLength": 24},
            {"buffer": 0, "byteOffset": 32, "byteLength": 32}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR"},
            {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 2, "type": "VEC4"}
        ],
        "animations": [{
            "samplers": [{"input": 0, "output": 1}, {"input": 0, "output": 2}],
            "channels": [
                {"sampler": 0, "target": {"node": 0, "path": "translation"}},
                {"sampler": 1, "target": {"node": 1, "path": "rotation"}}
            ]
        }]
    });
    std::fs::write(dir.join(uri), &bin).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, doc.to_string()).unwrap();
    p
}

// ---- Item 1: every input protected from every output ----

/// The ExternalLoads XML beside an explicit `--grf` file was overwritten by `analyze --json-out`
/// (exit 0): it is read with the `.mot`, so it is refused as an output, for `analyze` and
/// `events`.
#[test]
fn the_xml_of_an_explicit_grf_is_an_input() {
    let s = Scratch::new("grf-xml");
    let t = s.copy("subject01_walk1.trc", "walk.trc");
    let g = s.copy("subject01_walk1_grf.mot", "other_grf.mot");
    let xml = s.copy("subject01_walk1_grf.xml", "other_grf.xml");
    refused_onto(
        &os(&[&"analyze", &t, &"--grf", &g, &"--json-out", &xml]),
        &xml,
    );
    refused_onto(
        &os(&[&"events", &t, &"--grf", &g, &"--json-out", &xml]),
        &xml,
    );
}

/// The static trial found automatically beside the trial was overwritten by `analyze
/// --json-out` and `model --save-markerset`: it is an input of every command on that trial.
#[test]
fn the_static_trial_found_beside_is_an_input() {
    let s = Scratch::new("static");
    let t = walk(&s);
    let st = s.copy("subject01_static.trc", "subject01_static.trc");
    refused_onto(&os(&[&"analyze", &t, &"--json-out", &st]), &st);
    refused_onto(&os(&[&"model", &t, &"--save-markerset", &st]), &st);
    refused_onto(&os(&[&"inspect", &t, &"--json-out", &st]), &st);
    refused_onto(&os(&[&"survey", &s.0, &"--csv", &st]), &st);
}

/// A `.gltf` file's external buffer was overwritten by `inspect`, `analyze`, `sweep --out` and
/// `survey --jsonl`: the buffers a glTF names beside it are inputs.
#[test]
fn a_gltf_buffer_is_an_input() {
    let s = Scratch::new("gltf-buffer");
    let g = gltf_with_buffer(&s.0, "anim.gltf", "anim.bin");
    let buffer = s.path("anim.bin");
    refused_onto(&os(&[&"inspect", &g, &"--json-out", &buffer]), &buffer);
    refused_onto(&os(&[&"analyze", &g, &"--json-out", &buffer]), &buffer);
    refused_onto(&os(&[&"survey", &s.0, &"--jsonl", &buffer]), &buffer);
    // `sweep --out DIR` writes DIR/grf.csv among its files: a buffer of that name in DIR.
    let sub = s.path("sweep");
    std::fs::create_dir(&sub).unwrap();
    let g2 = gltf_with_buffer(&sub, "anim.gltf", "grf.csv");
    refused_onto(
        &os(&[&"sweep", &g2, &"--param", &"scale", &"--out", &sub]),
        &sub.join("grf.csv"),
    );
    // The glTF itself reads (its buffer beside it): the refusals are the outputs', not the file's.
    assert!(succeeds(&os(&[&"inspect", &g])).status.success());
}

/// `survey` checked its outputs against the trials only: the `NAME_grf.mot` and the XML it reads
/// with each trial, and each trial's hand-label session, were overwritten.
#[test]
fn what_survey_reads_with_each_trial_is_an_input() {
    let s = Scratch::new("survey-inputs");
    walk(&s);
    let session = s.write(
        "walk.trc.locoproof.json",
        "{\"version\": 1, \"labels\": []}",
    );
    for input in [s.path("walk_grf.mot"), s.path("walk_grf.xml"), session] {
        refused_onto(&os(&[&"survey", &s.0, &"--jsonl", &input]), &input);
        refused_onto(&os(&[&"survey", &s.0, &"--csv", &input]), &input);
    }
}

/// A static trial was found beside the trial through a symlink to a file in another folder,
/// where a glTF's buffers refuse that: a static beside the trial must be in its folder once
/// links are followed (a link to a file in the same folder still is).
#[test]
fn a_static_trial_is_not_followed_out_of_its_folder() {
    let s = Scratch::new("static-link");
    let trials = s.path("trials");
    let elsewhere = s.path("elsewhere");
    std::fs::create_dir(&trials).unwrap();
    std::fs::create_dir(&elsewhere).unwrap();
    let t = trials.join("subject01_walk1.trc");
    std::fs::copy(data("subject01_walk1.trc"), &t).unwrap();
    std::fs::copy(
        data("subject01_static.trc"),
        elsewhere.join("subject01_static.trc"),
    )
    .unwrap();
    let link = trials.join("subject01_static.trc");
    std::os::unix::fs::symlink(elsewhere.join("subject01_static.trc"), &link).unwrap();
    assert_eq!(locoproof::model::pipeline::static_beside(&t), None);
    std::fs::remove_file(&link).unwrap();
    std::fs::copy(data("subject01_static.trc"), trials.join("kept.trc")).unwrap();
    std::os::unix::fs::symlink("kept.trc", &link).unwrap();
    assert_eq!(locoproof::model::pipeline::static_beside(&t), Some(link));
}

// ---- Item 2: survey on any folder ----

/// A folder with a FIFO (survey hung for ever, nothing written), two symlinks to `.` (each
/// trial surveyed 41 times), a link from a subfolder to its parent, a socket, links to
/// /dev/null and /dev/zero, and a trial whose name is not UTF-8 (the whole `--jsonl/--csv` failed
/// at the end): the survey ends, each trial has one row (the non-UTF-8 one with its name shown
/// lossily and said so), and every other entry is listed with why, never opened.
#[test]
fn survey_ends_on_any_folder_each_trial_once() {
    let s = Scratch::new("folder");
    walk(&s);
    let odd = OsStr::from_bytes(b"caf\xe9 walking2.c3d");
    s.copy("walking2.c3d", odd);
    assert!(Command::new("mkfifo")
        .arg(s.path("pipe.trc"))
        .status()
        .unwrap()
        .success());
    let _listener = std::os::unix::net::UnixListener::bind(s.path("sock.c3d")).unwrap();
    std::os::unix::fs::symlink("/dev/null", s.path("null.trc")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", s.path("zero.c3d")).unwrap();
    std::os::unix::fs::symlink(".", s.path("loop1")).unwrap();
    std::os::unix::fs::symlink(".", s.path("loop2")).unwrap();
    std::fs::create_dir(s.path("sub")).unwrap();
    std::os::unix::fs::symlink("..", s.path("sub/up")).unwrap();
    let out = Scratch::new("folder-out");
    let (jsonl, csv) = (out.path("rows.jsonl"), out.path("rows.csv"));
    let t0 = Instant::now();
    let o = run_within(
        &os(&[&"survey", &s.0, &"--jsonl", &jsonl, &"--csv", &csv]),
        240,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(t0.elapsed() < Duration::from_secs(240));
    let rows = rows(&jsonl);
    let files: Vec<&str> = rows.iter().map(|r| r["file"].as_str().unwrap()).collect();
    assert_eq!(files.len(), 2, "{files:?}");
    assert!(files.iter().any(|f| f.ends_with("/walk.trc")), "{files:?}");
    let lossy = files
        .iter()
        .find(|f| f.ends_with("caf\u{fffd} walking2.c3d"))
        .unwrap_or_else(|| panic!("the non-UTF-8 trial's row: {files:?}"));
    let r = rows.iter().find(|r| r["file"] == *lossy).unwrap();
    assert!(r["verdict"].is_string(), "analysed: {r}");
    assert!(
        r["warnings"][0].as_str().unwrap().contains("not UTF-8"),
        "{r}"
    );
    // One CSV line per row, after the header.
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 3);
    let text = stdout(&o);
    for (name, why) in [
        ("pipe.trc", "a FIFO"),
        ("sock.c3d", "a socket"),
        ("null.trc", "a device"),
        ("zero.c3d", "a device"),
        ("loop1", "already surveyed"),
        ("loop2", "already surveyed"),
        ("up", "already surveyed"),
    ] {
        assert!(
            text.lines()
                .any(|l| l.contains("not surveyed") && l.contains(name) && l.contains(why)),
            "{name} ({why}) in:\n{text}"
        );
    }
    // The FIFO was never opened, and nobody holds it open now: a writer finds no reader.
    let fifo = std::fs::OpenOptions::new()
        .write(true)
        .custom_flags_nonblock()
        .open(s.path("pipe.trc"));
    assert!(fifo.is_err(), "a reader holds the FIFO open");
    // No partial file is left once the survey ends.
    let left: Vec<_> = std::fs::read_dir(&out.0).unwrap().flatten().collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

/// `O_NONBLOCK` on an `OpenOptions` (opening a FIFO for writing then fails at once when nothing
/// reads it).
trait NonBlock {
    fn custom_flags_nonblock(&mut self) -> &mut Self;
}

impl NonBlock for std::fs::OpenOptions {
    fn custom_flags_nonblock(&mut self) -> &mut Self {
        use std::os::unix::fs::OpenOptionsExt;
        // O_NONBLOCK on Linux.
        self.custom_flags(0o4000)
    }
}

/// `analyze F --json-out` failed (exit 1, nothing written) when F's name is not UTF-8.
#[test]
fn a_trial_whose_name_is_not_utf8_is_analysed_into_json() {
    let s = Scratch::new("analyze-utf8");
    let t = s.copy("subject01_walk1.trc", OsStr::from_bytes(b"w\xe9lk.trc"));
    let out = s.path("out.json");
    succeeds(&os(&[&"analyze", &t, &"--summary", &"--json-out", &out]));
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&out).unwrap()).expect("whole JSON");
    assert!(doc["validation"]["verdict"].is_string(), "{doc}");
}

/// Rows are on the disk as they finish: a survey killed (SIGKILL) after its first row leaves
/// that row whole in `NAME.locoproof-partial`, and the previous `NAME` untouched; the next run
/// replaces the partial file and ends with every row in `NAME`.
#[test]
fn a_killed_survey_keeps_the_rows_it_finished() {
    // A hundred trials on one thread: about a second of work, so that the kill comes while
    // most rows are still to do.
    let s = Scratch::new("kill");
    let n = 100;
    for k in 0..n {
        s.copy("subject01_walk1.trc", format!("t{k:03}.trc"));
    }
    let out = Scratch::new("kill-out");
    let jsonl = out.write("rows.jsonl", "old\n");
    let partial = out.path("rows.jsonl.locoproof-partial");
    let args = os(&[&"survey", &s.0, &"--jobs", &"1", &"--jsonl", &jsonl]);
    let mut child = Command::new(bin())
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        let done = std::fs::read_to_string(&partial).map_or(0, |t| t.matches('\n').count());
        if done >= 1 {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the survey ended before a row was seen"
        );
        assert!(
            t0.elapsed() < Duration::from_secs(180),
            "no row after 180 s"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(std::fs::read_to_string(&jsonl).unwrap(), "old\n");
    let kept = rows(&partial);
    assert!(!kept.is_empty() && kept.len() < n, "{} rows", kept.len());
    assert!(kept.iter().all(|r| r["file"].is_string()));
    succeeds(&args);
    assert_eq!(rows(&jsonl).len(), n);
    assert!(!partial.exists());
}

// ---- Item 6: values within sense ----

/// `sweep --values 1e9` and `1e308` were accepted (RMS errors of 5e28 N): each parameter takes
/// values within its range, refused before any analysis with a message that names the range and
/// prints the number shortly (not 300 digits).
#[test]
fn sweep_values_out_of_range_are_refused_shortly() {
    let s = Scratch::new("sweep-values");
    let t = walk(&s);
    let out = s.path("sweep");
    for (param, value, want) in [
        ("scale", "1e9", "between 0.2 and 5"),
        ("scale", "1e308", "between 0.2 and 5"),
        ("scale", "-1", "between 0.2 and 5"),
        ("speed", "0", "between 0.1 and 10"),
        ("style", "3", "between 0.5 and 1.5"),
        ("step-length", "NaN", "between 0.1 and 3"),
        ("femur-tibia", "100", "between 0.25 and 4"),
        ("dof", "30", "38 or 26"),
    ] {
        let t0 = Instant::now();
        let values = format!("--values={value}");
        let o = run(&os(&[
            &"sweep", &t, &"--param", &param, &values, &"--out", &out,
        ]));
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{param} {value}: {e}");
        assert!(e.contains(want), "{param} {value}: {e}");
        let longest_digits = e
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(longest_digits <= 12, "{param} {value}: {e}");
        assert!(!out.exists(), "nothing written");
        // Refused at the edge, not after the original's analysis (which takes seconds).
        assert!(t0.elapsed() < Duration::from_secs(5), "{param} {value}");
    }
}

/// `survey --jobs 10000` failed with the OS's error text repeated: the threads are capped to the
/// cores, said once, and the survey runs.
#[test]
fn survey_jobs_are_capped_to_the_cores() {
    let s = Scratch::new("jobs");
    let t = walk(&s);
    let o = succeeds(&os(&[&"survey", &t, &"--jobs", &"10000"]));
    let e = stderr(&o);
    assert_eq!(e.matches("capped at").count(), 1, "{e}");
    assert!(stdout(&o).contains("1 files: 1 analysed"), "{}", stdout(&o));
}

/// A FIFO where a trial's hand-label session would be (`NAME.EXT.locoproof.json`) made the
/// visual reference wait for ever for a writer: a session that is not a regular file is not
/// read, and the commands end (here without labels: the trial has no events either).
#[test]
fn a_session_that_is_a_fifo_is_never_opened() {
    let s = Scratch::new("session-fifo");
    let t = walk(&s);
    assert!(Command::new("mkfifo")
        .arg(s.path("walk.trc.locoproof.json"))
        .status()
        .unwrap()
        .success());
    for args in [
        os(&[&"analyze", &t, &"--events", &"visual"]),
        os(&[&"events", &t, &"--method", &"visual"]),
    ] {
        let o = run_within(&args, 60);
        assert!(o.status.code().is_some(), "{args:?} ended");
    }
}
