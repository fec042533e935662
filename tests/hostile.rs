//! Issue 16, case by case, through the real binary: hostile or unlucky inputs and outputs
//! (an output that is an input, panicking files, small files that ask for gigabytes, writes
//! killed half-way, nonsense values, byte-order marks, repeated causes, files outside a glTF's
//! folder). Each test names the numbered case of the issue it reproduces.
//!
//! Where memory is the point, the binary runs under a 2 GiB address-space cap (`prlimit`), so
//! that a file asking for gigabytes fails the test instead of the machine. Linux only (`prlimit`,
//! `/dev/full`, symlinks, FIFOs).
#![cfg(target_os = "linux")]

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
            "locoproof-hostile-{name}-{}-{}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos())
        ));
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }
    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
    /// Copies a file of tests/data (or assets/samples) into the scratch directory.
    fn copy(&self, from: &str, to: &str) -> PathBuf {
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

fn os(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Vec<std::ffi::OsString> {
    args.iter().map(|a| a.as_ref().to_os_string()).collect()
}

/// Runs the binary under a 2 GiB address-space cap and a 60 s limit.
fn run(args: &[std::ffi::OsString]) -> Output {
    let out = Command::new("timeout")
        .args(["-s", "KILL", "60", "prlimit", "--as=2147483648", "--"])
        .arg(bin())
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("run the binary");
    let code = out.status.code();
    assert!(
        code != Some(101) && code.is_some(),
        "{args:?}: crashed ({:?}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The command fails (exit 1) with a message that contains `want`.
fn fails_with(args: &[std::ffi::OsString], want: &str) -> String {
    let o = run(args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
    assert!(e.contains(want), "{args:?}: expected '{want}' in: {e}");
    assert!(!e.contains("panicked"), "{args:?}: {e}");
    e
}

fn succeeds(args: &[std::ffi::OsString]) -> Output {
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

// ---- 1. An output path equal to an input ----

/// Case 1: `analyze T --json=T`, `analyze C --glb C`, `forces C --csv C`, `blend B --out B`,
/// `model S --save-markerset S`, `--json` onto the GRF read automatically (and onto its
/// ExternalLoads XML and the trial's session, also read), and the same through a symlink and a
/// hard link: each is refused before anything is written, the input intact.
#[test]
fn outputs_onto_inputs_are_refused_and_the_input_is_kept() {
    let s = Scratch::new("inputs");
    let t = walk(&s);
    let t2 = s.copy("subject01_walk1.trc", "walk2.trc");
    let grf = s.path("walk_grf.mot");
    let c = s.copy("walking2.c3d", "w.c3d");
    let st = s.copy("subject01_static.trc", "static.trc");
    let m = root().join("assets/markersets/opensim-gait2354.json");
    let m = {
        let p = s.path("set.json");
        std::fs::copy(m, &p).unwrap();
        p
    };
    let session = s.write(
        "walk.trc.locoproof.json",
        r#"{"version": 1, "trial": "walk.trc", "labels": []}"#,
    );
    let loads = s.path("walk_grf.xml");
    let link = s.path("link.json");
    std::os::unix::fs::symlink(&t, &link).unwrap();
    let hard = s.path("hard.json");
    std::fs::hard_link(&t, &hard).unwrap();
    let cases: Vec<(Vec<std::ffi::OsString>, &Path)> = vec![
        (
            os(&[&"analyze", &t, &format!("--json={}", t.display())]),
            &t,
        ),
        (os(&[&"analyze", &t, &"--json-out", &t]), &t),
        (os(&[&"analyze", &c, &"--glb", &c]), &c),
        (os(&[&"forces", &c, &"--csv", &c]), &c),
        (os(&[&"blend", &t, &t2, &"--out", &t]), &t),
        (os(&[&"model", &t, &"--save-markerset", &t]), &t),
        (
            os(&[&"model", &t, &"--markerset", &m, &"--save-markerset", &m]),
            &m,
        ),
        (
            os(&[&"model", &t, &"--static", &st, &"--json-out", &st]),
            &st,
        ),
        (os(&[&"analyze", &t, &"--json-out", &grf]), &grf),
        (os(&[&"analyze", &t, &"--json-out", &link]), &t),
        (os(&[&"analyze", &t, &"--json-out", &hard]), &t),
        (os(&[&"inspect", &c, &"--json-out", &c]), &c),
        (os(&[&"events", &t, &"--json-out", &t]), &t),
        (os(&[&"compare", &t, &t2, &"--json-out", &t2]), &t2),
        // Files read along with the trial: its GRF, their ExternalLoads, its hand labels.
        (os(&[&"events", &t, &"--json-out", &grf]), &grf),
        (os(&[&"analyze", &t, &"--json-out", &loads]), &loads),
        (os(&[&"events", &t, &"--json-out", &session]), &session),
        (os(&[&"blend", &t, &t2, &"--out", &session]), &session),
    ];
    for (args, kept) in cases {
        let before = std::fs::read(kept).unwrap();
        fails_with(&args, "also an input");
        assert_eq!(
            std::fs::read(kept).unwrap(),
            before,
            "{args:?} changed {}",
            kept.display()
        );
    }
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
}

// ---- 2. Panics ----

/// A minimal skinned animation: a root and a child joint, two keyframes of translation and
/// rotation, the buffer embedded as a `data:` URI (or named by `uri`).
fn gltf_doc(path: &str, rotation_component: u32, uri: Option<&str>) -> (String, Vec<u8>) {
    let mut bin = Vec::new();
    for t in [0.0f32, 0.1] {
        bin.extend(t.to_le_bytes());
    }
    for v in [[0.0f32, 1.0, 0.0], [0.1, 1.0, 0.0]] {
        for x in v {
            bin.extend(x.to_le_bytes());
        }
    }
    for q in [[0.0f32, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0]] {
        for x in q {
            bin.extend(x.to_le_bytes());
        }
    }
    let b64 = base64(&bin);
    let uri = uri.map_or(
        format!("data:application/octet-stream;base64,{b64}"),
        str::to_string,
    );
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
            {"bufferView": 2, "componentType": rotation_component, "count": 2, "type": "VEC4"}
        ],
        "animations": [{
            "samplers": [{"input": 0, "output": 1}, {"input": 0, "output": 2}],
            "channels": [
                {"sampler": 0, "target": {"node": 0, "path": path}},
                {"sampler": 1, "target": {"node": 1, "path": "rotation"}}
            ]
        }]
    });
    (doc.to_string(), bin)
}

fn base64(b: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in b.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                out.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Case 2: the glTF reader on an unknown animation channel path ("bogus") and on a rotation
/// accessor of component type 5125 (both panicked inside the `gltf` crate): clear errors. The
/// same document with a known path and float rotations reads.
#[test]
fn gltf_unknown_channel_path_and_integer_rotations_are_errors() {
    let s = Scratch::new("gltf-panics");
    let good = s.write("good.gltf", gltf_doc("translation", 5126, None).0);
    let o = succeeds(&os(&[&"inspect", &good, &"--json"]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["frames"], 2, "{v}");
    let bogus = s.write("bogus.gltf", gltf_doc("bogus", 5126, None).0);
    let e = fails_with(&os(&[&"inspect", &bogus]), "unknown target path 'bogus'");
    // Where: the file and the channel (a JSON document has no line to name).
    assert!(e.contains("bogus.gltf: glTF: animation channel 0"), "{e}");
    let u32_rot = s.write("u32.gltf", gltf_doc("translation", 5125, None).0);
    fails_with(&os(&[&"inspect", &u32_rot]), "component type 5125");
}

/// Case 2: printing to a closed pipe (`… | head`) ends quietly with exit 0.
#[test]
fn a_closed_pipe_ends_quietly() {
    let s = Scratch::new("pipe");
    let t = walk(&s);
    for args in [
        os(&[&"model", &t, &"--angles", &"--json"]),
        os(&[&"inspect", &t, &"--json"]),
        os(&[&"inspect", &t]),
    ] {
        let mut child = Command::new(bin())
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader goes away at once
        let o = child.wait_with_output().unwrap();
        let e = stderr(&o);
        assert!(o.status.success(), "{args:?}: {:?} {e}", o.status);
        assert!(e.is_empty(), "{args:?}: {e}");
    }
}

// ---- 3. Small files that ask for gigabytes; quadratic readers ----

/// Case 3: a 1 MB TRC whose 100,000 labels and 60,000 rows without fields asked for 24 GB (no
/// bound of labels × frames against the bytes): refused with the numbers, under a 2 GiB cap.
#[test]
fn a_trc_asking_for_gigabytes_is_refused_with_the_numbers() {
    let s = Scratch::new("trc-huge");
    let n = 100_000;
    let mut t = format!(
        "PathFileType\t4\t(X/Y/Z)\tx.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n\
         100\t100\t60000\t{n}\tmm\nFrame#\tTime"
    );
    for i in 0..n {
        t += &format!("\tm{i}\t\t");
    }
    t += "\n\t\tX1\tY1\tZ1\n\n";
    while t.len() < 996_000 {
        t += "1\t0\n";
    }
    let p = s.write("huge.trc", &t);
    let e = fails_with(&os(&[&"inspect", &p]), "marker samples");
    assert!(e.contains("NumMarkers 100000"), "{e}");
}

/// Case 3: a 2 MB GLB whose skin lists a million joints asked for 3.6 GB: refused with the
/// numbers.
#[test]
fn a_gltf_with_a_million_joints_is_refused() {
    let s = Scratch::new("gltf-joints");
    let (doc, _) = gltf_doc("translation", 5126, None);
    let mut v: serde_json::Value = serde_json::from_str(&doc).unwrap();
    v["skins"][0]["joints"] = serde_json::json!(vec![1; 1_000_000]);
    let p = s.write("joints.gltf", v.to_string());
    fails_with(&os(&[&"inspect", &p]), "1000000 joints × 2 frames");
}

/// Case 3: a 128 kB BVH (4,000 joints without channels, 10,000 frames of one channel) asked for
/// 4.8 GB of joint poses: refused, the poses bounded by the bytes.
#[test]
fn a_bvh_asking_for_gigabytes_is_refused() {
    let s = Scratch::new("bvh-huge");
    let mut t = String::from("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n");
    for i in 0..4000 {
        t += &format!("JOINT j{i}\n{{\nOFFSET 0 1 0\n}}\n");
    }
    t += "}\nMOTION\nFrames: 10000\nFrame Time: 0.01\n";
    t += &"0\n".repeat(10_000);
    assert!(t.len() < 140_000, "{}", t.len());
    let p = s.write("poses.bvh", &t);
    fails_with(&os(&[&"inspect", &p]), "joint poses");
}

/// Case 3: `blend --cycles 100000` aborted; the count is checked at the edge.
#[test]
fn blend_cycles_are_bounded() {
    let s = Scratch::new("cycles");
    let t = walk(&s);
    let o = run(&os(&[&"blend", &t, &t, &"--cycles", &"100000"]));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("--cycles") && e.contains("1..=1000"), "{e}");
}

/// Case 3: a 1.9 MB `.mot` with 100,000 force columns took 51 s (each column looked up by a
/// linear search): read in linear time. A regression guard, not a speed figure: a quadratic
/// reader takes tens of seconds, a linear one a fraction of a second.
#[test]
fn a_mot_with_100000_columns_is_not_quadratic() {
    let s = Scratch::new("mot-wide");
    let ids = 33_333;
    let mut labels = String::from("time");
    for i in 0..ids {
        for a in ["x", "y", "z"] {
            labels += &format!("\t{i}_force_v{a}");
        }
    }
    let row = |t: f64| {
        let mut r = format!("{t}");
        for _ in 0..3 * ids {
            r += "\t1";
        }
        r
    };
    let text = format!(
        "wide\nnRows=2\nnColumns={}\nendheader\n{labels}\n{}\n{}\n",
        3 * ids + 1,
        row(0.0),
        row(0.01)
    );
    let p = s.write("wide.mot", &text);
    let t0 = Instant::now();
    succeeds(&os(&[&"inspect", &p]));
    assert!(t0.elapsed() < Duration::from_secs(20), "{:?}", t0.elapsed());
}

// ---- 4. Writes that are not atomic ----

/// Case 4: `--json-out /dev/full` replaced the device node when run as root; a directory or a
/// device is refused as a destination, and left as it was.
#[test]
fn a_device_or_a_directory_is_not_an_output() {
    let s = Scratch::new("devices");
    let t = walk(&s);
    fails_with(
        &os(&[&"inspect", &t, &"--json-out", &"/dev/full"]),
        "not a regular file (a device)",
    );
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata("/dev/full")
        .unwrap()
        .file_type()
        .is_char_device());
    let dir = s.path("out");
    std::fs::create_dir(&dir).unwrap();
    fails_with(
        &os(&[&"inspect", &t, &"--json-out", &dir]),
        "not a regular file (a directory)",
    );
    assert!(dir.is_dir());
}

/// Case 4: a symlinked destination became a regular file and the file mode was lost: the link
/// stays a link, its target gets the new content with its mode.
#[test]
fn a_symlinked_output_stays_a_link_and_keeps_its_mode() {
    use std::os::unix::fs::PermissionsExt;
    let s = Scratch::new("symlink-out");
    let t = walk(&s);
    let target = s.write("target.json", "old");
    std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).unwrap();
    let link = s.path("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    succeeds(&os(&[&"inspect", &t, &"--json-out", &link]));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&target).unwrap()).expect("the target is JSON");
    assert_eq!(v["frames"], 151);
    let mode = std::fs::metadata(&target).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
}

/// Case 4: temporary files left by a killed write were never cleaned: the next write removes
/// those of processes that no longer run.
#[test]
fn temporaries_of_killed_writes_are_removed_by_the_next_write() {
    let s = Scratch::new("stale");
    let t = walk(&s);
    let stale = s.write(".out.json.locoproof-tmp-999999999-0", "half");
    succeeds(&os(&[&"inspect", &t, &"--json-out", &s.path("out.json")]));
    assert!(!stale.exists());
    let left: Vec<_> = std::fs::read_dir(&s.0)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains("locoproof-tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// Kills `args` with SIGKILL at `times` evenly spread delays, and after each kill checks every
/// file `check` is given.
fn kill_during(args: &[std::ffi::OsString], kills: usize, check: &dyn Fn()) {
    let t0 = Instant::now();
    succeeds(args);
    let full = t0.elapsed();
    for k in 0..kills {
        let mut child = Command::new(bin())
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(full.mul_f64(k as f64 / kills as f64));
        let _ = child.kill();
        let _ = child.wait();
        check();
    }
}

/// Case 4: a write killed (SIGKILL) at any moment leaves the previous file or the new one,
/// whole, never an empty or partial one.
#[test]
fn a_killed_json_write_leaves_a_whole_file() {
    let s = Scratch::new("kill-json");
    let t = walk(&s);
    let out = s.path("out.json");
    let args = os(&[&"analyze", &t, &"--json-out", &out]);
    kill_during(&args, 12, &|| {
        let b = std::fs::read(&out).expect("the output exists");
        serde_json::from_slice::<serde_json::Value>(&b).expect("the output is whole JSON");
    });
}

/// Case 4: `sweep` wrote its plots in place (17 of 120 kills left an empty or partial PNG):
/// every file of the sweep folder must be whole after a kill at any moment. Ignored: the plots
/// are written by `src/plot.rs` (plotters writes the files itself), which the window work owns.
#[test]
#[ignore = "plot.rs writes its PNG/SVG in place (not this branch's file); run after it is atomic"]
fn a_killed_sweep_leaves_whole_files() {
    let s = Scratch::new("kill-sweep");
    let t = walk(&s);
    let out = s.path("sweep");
    let args = os(&[
        &"sweep",
        &t,
        &"--param",
        &"scale",
        &"--values",
        &"0.9,1.1",
        &"--out",
        &out,
    ]);
    kill_during(&args, 60, &|| {
        for e in std::fs::read_dir(&out).unwrap().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let b = std::fs::read(e.path()).unwrap();
            let whole = match name.rsplit('.').next() {
                Some("png") => b.len() > 12 && b[b.len() - 8..b.len() - 4] == *b"IEND",
                Some("svg") => String::from_utf8_lossy(&b).trim_end().ends_with("</svg>"),
                Some("json") => serde_json::from_slice::<serde_json::Value>(&b).is_ok(),
                Some("csv") => b.ends_with(b"\n"),
                // A temporary left by the kill (removed by the next write) is not an output.
                _ => true,
            };
            assert!(whole, "{name} is not whole ({} bytes)", b.len());
        }
    });
}

// ---- 5. Nonsense values ----

/// Case 5: `--mass` 0, −70, NaN, inf, 1e9 and `--height` −1.8, 0, NaN, 180 exited 0 with NaN
/// or absurd models: each is refused at the edge, with a message naming the flag and the range.
#[test]
fn nonsense_mass_and_height_are_refused_naming_the_flag() {
    let s = Scratch::new("values");
    let t = walk(&s);
    for (flag, values, range) in [
        (
            "--mass",
            &["0", "-70", "NaN", "inf", "1e9"][..],
            "between 20 and 300",
        ),
        (
            "--height",
            &["-1.8", "0", "NaN", "180"][..],
            "between 0.5 and 2.5",
        ),
    ] {
        for v in values {
            for args in [
                os(&[&"model", &t, &format!("{flag}={v}")]),
                os(&[&"model", &t, &flag, v]),
            ] {
                let o = run(&args);
                let e = stderr(&o);
                assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
                assert!(e.contains(flag) && e.contains(range), "{args:?}: {e}");
            }
        }
    }
}

// ---- 6. Byte-order marks; causes said once ----

fn with_bom(s: &Scratch, from: &Path, to: &str) -> PathBuf {
    let mut b = b"\xef\xbb\xbf".to_vec();
    b.extend(std::fs::read(from).unwrap());
    s.write(to, b)
}

/// Case 6: a UTF-8 byte-order mark was refused by the TRC, BVH, marker-set and session
/// readers: each reads the same with and without it.
#[test]
fn a_byte_order_mark_is_accepted_everywhere() {
    let s = Scratch::new("bom");
    let t = with_bom(&s, &data("subject01_walk1.trc"), "walk.trc");
    s.copy("subject01_walk1_grf.mot", "walk_grf.mot");
    let o = succeeds(&os(&[&"inspect", &t, &"--json"]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["frames"], 151);
    let b = with_bom(&s, &data("131_01.bvh"), "walk.bvh");
    let o = succeeds(&os(&[&"inspect", &b, &"--json"]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["frames"], 994);
    let mot = with_bom(&s, &data("subject01_walk1_ik.mot"), "ik.mot");
    succeeds(&os(&[&"inspect", &mot]));
    let set = with_bom(
        &s,
        &root().join("assets/markersets/opensim-gait2354.json"),
        "set.json",
    );
    succeeds(&os(&[&"model", &t, &"--markerset", &set]));
    let session = serde_json::json!({
        "version": 1,
        "trial": "walk.trc",
        "labels": [
            {"event": "heel_strike", "side": "right", "time_s": 0.6},
            {"event": "toe_off", "side": "left", "time_s": 0.7}
        ]
    });
    let mut sb = b"\xef\xbb\xbf".to_vec();
    sb.extend(session.to_string().bytes());
    s.write("walk.trc.locoproof.json", sb);
    let o = succeeds(&os(&[&"events", &t, &"--method", &"visual", &"--json"]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["methods"]["visual"].is_object(), "{v}");
    let osim = with_bom(&s, &data("subject01_simbody.osim"), "model.osim");
    succeeds(&os(&[&"model", &t, &"--osim", &osim]));
}

fn count(hay: &str, needle: &str) -> usize {
    hay.matches(needle).count()
}

/// Case 6: "No such file or directory (os error 2): No such file or directory (os error 2)":
/// every message names the file and says its cause once.
#[test]
fn messages_say_their_cause_once_and_name_the_file() {
    let s = Scratch::new("messages");
    let t = walk(&s);
    let missing = s.path("missing.trc");
    let enoent = "No such file or directory";
    for args in [
        os(&[&"inspect", &missing]),
        os(&[&"model", &t, &"--markerset", &s.path("missing.json")]),
        os(&[&"model", &t, &"--osim", &s.path("missing.osim")]),
        os(&[&"model", &t, &"--static", &missing]),
        os(&[&"analyze", &t, &"--grf", &s.path("missing.mot")]),
    ] {
        let e = fails_with(&args, enoent);
        assert_eq!(count(&e, enoent), 1, "{args:?}: {e}");
        assert_eq!(count(&e, "missing."), 1, "{args:?}: {e}");
    }
    let short = s.write("short.c3d", [0u8, 0x50, 1, 2]);
    let e = fails_with(
        &os(&[&"inspect", &short]),
        "short.c3d: C3D: file is 4 bytes",
    );
    assert_eq!(count(&e, "file is 4 bytes"), 1, "{e}");
    let bad = s.write(
        "bad.trc",
        std::fs::read_to_string(&t)
            .unwrap()
            .replacen("\t-", "\tx-", 1),
    );
    let e = fails_with(&os(&[&"inspect", &bad]), "bad.trc: TRC: line 7");
    assert_eq!(count(&e, "line 7"), 1, "{e}");
    assert_eq!(count(&e, "is not a number"), 1, "{e}");
}

// ---- 8. A glTF reaching out of its folder ----

/// Case 8: a buffer `uri` of `../../../../etc/hostname` was read, and `/dev/zero` until the
/// memory cap: a buffer resolves only to a regular file inside the glTF's folder (after
/// symlinks), a `data:` URI and a file beside read, everything else is refused.
#[test]
fn gltf_buffers_resolve_only_inside_their_folder() {
    let s = Scratch::new("gltf-uri");
    let dir = s.path("download");
    std::fs::create_dir(&dir).unwrap();
    let (_, bin) = gltf_doc("translation", 5126, None);
    std::fs::write(dir.join("motion data.bin"), &bin).unwrap();
    std::fs::write(s.path("outside.bin"), &bin).unwrap();
    std::os::unix::fs::symlink(s.path("outside.bin"), dir.join("escape.bin")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.bin")).unwrap();
    let fifo = dir.join("fifo.bin");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let open = |uri: &str| {
        let p = dir.join("x.gltf");
        std::fs::write(&p, gltf_doc("translation", 5126, Some(uri)).0).unwrap();
        run(&os(&[&"inspect", &p]))
    };
    for ok in ["motion%20data.bin", "./motion%20data.bin"] {
        let o = open(ok);
        assert!(o.status.success(), "{ok}: {}", stderr(&o));
    }
    for bad in [
        "../../../../etc/hostname",
        "../outside.bin",
        "/etc/hostname",
        "/dev/zero",
        "file:///etc/hostname",
        "http://example.org/x.bin",
        "escape.bin",
        "zero.bin",
        "fifo.bin",
        "sub/../../outside.bin",
        "%2e%2e/outside.bin",
    ] {
        let o = open(bad);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{bad}: {e}");
        assert!(e.contains("only files beside the glTF"), "{bad}: {e}");
    }
}

/// Case 8 (and item 2 of the issue): ExternalLoads beside a .mot is read only when it is a
/// regular file; an input that is a device or a directory is refused, not read.
#[test]
fn devices_and_directories_are_not_inputs() {
    let s = Scratch::new("device-in");
    fails_with(
        &os(&[&"inspect", &"/dev/zero"]),
        "not a regular file (a device)",
    );
    fails_with(&os(&[&"inspect", &s.0]), "not a regular file (a directory)");
    let mot = s.copy("subject01_walk1_grf.mot", "g.mot");
    std::os::unix::fs::symlink("/dev/zero", s.path("g.xml")).unwrap();
    succeeds(&os(&[&"inspect", &mot]));
    let trc = s.path("z.trc");
    std::os::unix::fs::symlink("/dev/zero", &trc).unwrap();
    fails_with(&os(&[&"inspect", &trc]), "a device");
}

// ---- 7. Long captures: the reader side ----

/// Peak resident memory (kB) and wall time (s) of a run, from `/usr/bin/time -v`.
fn peak_rss_and_wall(args: &[std::ffi::OsString]) -> (u64, f64, Output) {
    let o = Command::new("/usr/bin/time")
        .arg("-v")
        .arg(bin())
        .args(args)
        .output()
        .expect("/usr/bin/time (apt-get install time)");
    let e = stderr(&o);
    let field = |name: &str| {
        e.lines()
            .find_map(|l| l.trim().strip_prefix(name))
            .map(str::trim)
            .unwrap_or_default()
            .to_string()
    };
    let rss: u64 = field("Maximum resident set size (kbytes):")
        .parse()
        .unwrap_or(0);
    let wall = field("Elapsed (wall clock) time (h:mm:ss or m:ss):");
    let secs = wall
        .split(':')
        .fold(0.0, |acc, x| acc * 60.0 + x.parse::<f64>().unwrap_or(0.0));
    (rss, secs, o)
}

/// Case 7 (the reader's part): an hour at 100 Hz (360,000 frames, 41 markers) read from a TRC
/// (about 450 MB of text) and from a C3D holds the markers (354 MB) and a bounded buffer, not
/// the file: under 1 GB peak for `inspect`. Ignored (it writes 700 MB of files); its figures
/// are printed (`--nocapture`) and recorded in fuzz/README.md. Run it on a release build.
#[test]
#[ignore = "writes an hour of capture (700 MB); run with --release --ignored --nocapture"]
fn an_hour_at_100_hz_is_read_in_bounded_memory() {
    let s = Scratch::new("hour");
    let walk = locoproof::samples::sample().unwrap().without_plates();
    let mut hour = locoproof::cli::bench::repeat_trial(&walk, 360_000);
    hour.point_rate_hz = 100.0;
    let markers_mb = hour.markers.positions_m.len() * 24 / 1_000_000;
    type Writer = fn(&locoproof::trial::Trial, &mut dyn std::io::Write) -> std::io::Result<()>;
    let writers: [(&str, Writer); 2] = [
        ("hour.trc", locoproof::io::trc::write_to),
        ("hour.c3d", locoproof::io::c3d::write_points),
    ];
    for (name, write) in writers {
        let p = s.path(name);
        let mut w = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
        write(&hour, &mut w).unwrap();
        std::io::Write::flush(&mut w).unwrap();
        drop(w);
        let size_mb = std::fs::metadata(&p).unwrap().len() / 1_000_000;
        let (rss_kb, wall_s, o) = peak_rss_and_wall(&os(&[&"inspect", &p, &"--json"]));
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["frames"], 360_000, "{name}");
        println!(
            "inspect {name} ({size_mb} MB, markers {markers_mb} MB): peak RSS {} MB, {wall_s:.2} s",
            rss_kb / 1000
        );
        assert!(rss_kb < 1_000_000, "{name}: peak {rss_kb} kB");
        std::fs::remove_file(&p).unwrap();
    }
}
