//! The module layers: each module imports only modules below it, so that the file tree shows
//! the data flow (ARCHITECTURE.md). The core never imports the command line, the window or the
//! renderer; the window never imports the command line.
//!
//! From the bottom: `trial` → `io`, `session`, `samples`, `kinematics`, `plot` (which writes
//! through `io`'s atomic writer) → `model` →
//! `events` → `dynamics` → `adapt` → `report` → `cli`, `ui`, `render`.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn rank(module: &str) -> Option<u32> {
    Some(match module {
        "trial" => 0,
        "io" | "session" | "samples" | "kinematics" | "plot" => 1,
        "model" => 2,
        "events" => 3,
        "dynamics" => 4,
        "adapt" => 5,
        "report" => 6,
        "render" => 7,
        "ui" => 8,
        "cli" => 9,
        _ => return None,
    })
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level modules a source file names through `crate::…` paths (including
/// `use crate::{a, b::c}` lists).
fn imports(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut rest = text;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(list) = rest.strip_prefix('{') {
            let end = list.find('}').unwrap_or(list.len());
            for item in list[..end].split(',') {
                let name: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.insert(name);
                }
            }
        } else {
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            out.insert(name);
        }
    }
    out
}

#[test]
fn every_module_imports_only_what_is_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    assert!(files.len() > 30, "{} source files", files.len());
    let mut wrong = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if top == "lib" || top == "main" {
            continue;
        }
        let mine =
            rank(&top).unwrap_or_else(|| panic!("{}: module {top} has no layer", rel.display()));
        // Code only: doc and line comments may name any module.
        let text: String = std::fs::read_to_string(f)
            .unwrap()
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .collect::<Vec<_>>()
            .join("\n");
        for m in imports(&text) {
            let Some(theirs) = rank(&m) else { continue };
            let allowed = if top == "cli" {
                true
            } else if top == "ui" {
                m != "cli"
            } else {
                theirs <= mine
            };
            if !allowed {
                wrong.push(format!("{} ({top}) imports {m}", rel.display()));
            }
        }
    }
    assert!(wrong.is_empty(), "back-edges:\n{}", wrong.join("\n"));
}

/// The check itself catches an import from above.
#[test]
fn the_check_sees_an_import_from_above() {
    let found = imports("use crate::{trial::Trial, dynamics};\nlet x = crate::ui::scene::build;");
    assert!(found.contains("trial") && found.contains("dynamics") && found.contains("ui"));
    assert!(rank("io") < rank("dynamics"));
}

/// The core (every module below `report`) returns typed errors (`thiserror`): `anyhow`, which
/// adds context for a person to read, is for the edges (`report`, `cli`, `ui`). Comments may
/// name it.
#[test]
fn the_core_never_uses_anyhow() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut found = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if rank(&top).is_none_or(|r| r >= rank("report").unwrap()) {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        for (i, l) in text.lines().enumerate() {
            if l.split("//").next().unwrap_or("").contains("anyhow") {
                found.push(format!("{}:{}: {}", rel.display(), i + 1, l.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "anyhow in the core:\n{}",
        found.join("\n")
    );
}

/// Functions longer than `max` lines (from `fn` to its closing brace) in the files under `dir`.
fn long_functions(dir: &Path, max: usize) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(dir, &mut files);
    let mut long = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let t = l.trim_start();
            if !(t.starts_with("fn ") || t.starts_with("pub fn ")) || l.ends_with(';') {
                continue;
            }
            let indent = l.len() - t.len();
            let close = format!("{}}}", " ".repeat(indent));
            let end = lines[i + 1..]
                .iter()
                .position(|x| x.trim_end() == close)
                .map_or(lines.len(), |k| i + 1 + k);
            if end - i + 1 > max {
                long.push(format!("{}:{} {} lines", f.display(), i + 1, end - i + 1));
            }
        }
    }
    long
}

/// The command line stays thin: no function in `src/cli/` is longer than 80 lines.
#[test]
fn command_functions_are_short() {
    let long = long_functions(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src/cli"), 80);
    assert!(
        long.is_empty(),
        "functions over 80 lines:\n{}",
        long.join("\n")
    );
}

/// The readers, the trial, the event detectors and the adaptations read as named steps: no
/// function in `src/io`, `src/trial`, `src/events` or `src/adapt` is longer than 120 lines.
#[test]
fn reader_and_core_functions_are_named_steps() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let long: Vec<String> = ["io", "trial", "events", "adapt"]
        .iter()
        .flat_map(|d| long_functions(&src.join(d), 120))
        .collect();
    assert!(
        long.is_empty(),
        "functions over 120 lines:\n{}",
        long.join("\n")
    );
}

/// The verdict decides on types, never on strings: no check is found by its identifier's text,
/// and no decision reads a check's detail or name (`CheckId`, `Family` and the `Physics` result
/// carry what the verdict needs).
#[test]
fn the_verdict_never_matches_strings() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/dynamics/verdict");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    assert!(files.len() >= 5, "{} verdict files", files.len());
    let mut found = Vec::new();
    for f in &files {
        for (i, line) in std::fs::read_to_string(f).unwrap().lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            let hit = [
                "id == \"",
                "id != \"",
                ".id, \"",
                "detail.ends_with(",
                "detail.contains(",
                "detail.starts_with(",
                "name.contains(",
                "name == \"",
            ]
            .iter()
            .any(|p| code.contains(p))
                || (code.contains("matches!(") && code.contains(".id") && code.contains('"'));
            if hit {
                found.push(format!("{}:{}: {}", f.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "string matching in the verdict:\n{}",
        found.join("\n")
    );
}

/// No cycle among the files of one core folder: a file names its siblings through `super::x`
/// or `crate::folder::x`; the imports between siblings form no loop (the folder's `mod.rs` is
/// its root, which the others may use). The window's `ui` folder is not yet held to it (its
/// panels share `App`: issue 28's decomposition is not done).
#[test]
fn no_cycle_inside_a_core_folder() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut cycles = Vec::new();
    for e in std::fs::read_dir(&src).unwrap().flatten() {
        let dir = e.path();
        let folder = dir.file_name().unwrap().to_string_lossy().to_string();
        if !dir.is_dir() || folder == "ui" {
            continue;
        }
        // Sibling files (not mod.rs) and sub-folders, by name.
        let mut names: Vec<String> = Vec::new();
        let mut texts: Vec<String> = Vec::new();
        for f in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = f.path();
            let name = p.file_stem().unwrap().to_string_lossy().to_string();
            if name == "mod" {
                continue;
            }
            let mut files = Vec::new();
            if p.is_dir() {
                rust_files(&p, &mut files);
            } else if p.extension().is_some_and(|x| x == "rs") {
                files.push(p.clone());
            } else {
                continue;
            }
            let text: String = files
                .iter()
                .map(|f| {
                    std::fs::read_to_string(f)
                        .unwrap()
                        .lines()
                        .map(|l| l.split("//").next().unwrap_or(""))
                        .collect::<Vec<_>>()
                        .join("\n")
                })
                .collect();
            names.push(name);
            texts.push(text);
        }
        let uses = |a: usize, b: usize| {
            let n = &names[b];
            let t = &texts[a];
            t.contains(&format!("super::{n}::"))
                || t.contains(&format!("super::{n};"))
                || t.contains(&format!("super::{{{n}"))
                || t.contains(&format!("crate::{folder}::{n}::"))
                || t.contains(&format!("crate::{folder}::{n};"))
        };
        // Depth-first search for a loop.
        let k = names.len();
        let edges: Vec<Vec<usize>> = (0..k)
            .map(|a| (0..k).filter(|&b| b != a && uses(a, b)).collect())
            .collect();
        fn visit(
            v: usize,
            edges: &[Vec<usize>],
            state: &mut [u8],
            path: &mut Vec<usize>,
        ) -> Option<Vec<usize>> {
            state[v] = 1;
            path.push(v);
            for &w in &edges[v] {
                if state[w] == 1 {
                    let at = path.iter().position(|&x| x == w).unwrap();
                    return Some(path[at..].to_vec());
                }
                if state[w] == 0 {
                    if let Some(c) = visit(w, edges, state, path) {
                        return Some(c);
                    }
                }
            }
            path.pop();
            state[v] = 2;
            None
        }
        let mut state = vec![0u8; k];
        for v in 0..k {
            if state[v] == 0 {
                if let Some(c) = visit(v, &edges, &mut state, &mut Vec::new()) {
                    let c: Vec<&str> = c.iter().map(|&i| names[i].as_str()).collect();
                    cycles.push(format!("{folder}: {}", c.join(" → ")));
                    break;
                }
            }
        }
    }
    assert!(
        cycles.is_empty(),
        "cycles inside folders:\n{}",
        cycles.join("\n")
    );
}
