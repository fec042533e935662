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

/// The top module a file under `src/` belongs to (`dynamics` for `dynamics/verdict/mod.rs`).
fn top_module(rel: &Path) -> String {
    rel.components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy()
        .trim_end_matches(".rs")
        .to_string()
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
        let top = top_module(rel);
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
        let top = top_module(rel);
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
fn long_functions_in(dir: &Path, max: usize) -> Vec<String> {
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
    let long = long_functions_in(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src/cli"), 80);
    assert!(
        long.is_empty(),
        "functions over 80 lines:\n{}",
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

/// The sibling files (not `mod.rs`) and sub-folders of a folder, by name, that one file of it
/// names. `module` is the file's module path inside the folder (`["plots"]` for `plots.rs`,
/// `["verdict"]` for `verdict/mod.rs`, `["verdict", "physics"]` for `verdict/physics.rs`):
/// a sibling is named through as many `super::` as the path is long (`super::x` from
/// `a.rs`, `super::super::x` from `sub/y.rs`), or through `crate::folder::x`. A name the
/// folder's `mod.rs` re-exports (`pub use app::App;`) stands for the file it comes from, so
/// that `super::App` is a use of `app`. Lists (`super::{a, b::c}`) name each of their items.
fn siblings_named(
    text: &str,
    folder: &str,
    module: &[String],
    names: &[String],
    reexports: &[(String, String)],
) -> BTreeSet<String> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut prefixes = vec![format!("crate::{folder}::")];
    if !module.is_empty() {
        prefixes.push("super::".repeat(module.len()));
    }
    let mut out = BTreeSet::new();
    let mut add = |item: &str| {
        let name = ident(item.trim());
        if names.contains(&name) {
            out.insert(name);
        } else if let Some((_, from)) = reexports.iter().find(|(n, _)| *n == name) {
            out.insert(from.clone());
        }
    };
    for prefix in &prefixes {
        for (i, _) in text.match_indices(prefix.as_str()) {
            let rest = &text[i + prefix.len()..];
            // `super::super::x` is not `super::x` of a deeper file: the match must not be part
            // of a longer run of `super::`.
            if prefix.starts_with("super")
                && (text[..i].ends_with("super::") || rest.starts_with("super::"))
            {
                continue;
            }
            match rest.strip_prefix('{') {
                Some(list) => top_level_items(list).into_iter().for_each(&mut add),
                None => add(rest),
            }
        }
    }
    out
}

/// The items of a `use` list up to its closing brace, split at its own commas (not at those of
/// a nested list: `a::{B, C}, d` is two items).
fn top_level_items(list: &str) -> Vec<&str> {
    let mut items = Vec::new();
    let (mut depth, mut start) = (0usize, 0usize);
    for (i, c) in list.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                items.push(&list[start..i]);
                return items;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&list[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    items.push(&list[start..]);
    items
}

/// What a folder's `mod.rs` re-exports: (name, the sibling it comes from), from
/// `pub use x::Name;` and `pub use x::{A, B};`.
fn reexports_of(mod_rs: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for line in mod_rs.lines() {
        let Some(rest) = line.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((from, items)) = rest.split_once("::") else {
            continue;
        };
        let items = items.trim_end_matches(';');
        let items = items.trim_start_matches('{').trim_end_matches('}');
        for item in items.split(',') {
            let name = item.trim().rsplit(" as ").next().unwrap_or("").trim();
            if !name.is_empty() && name != "self" && !name.contains("::") {
                out.push((name.to_string(), from.to_string()));
            }
        }
    }
    out
}

/// A loop among `edges` (each node's list of the nodes it uses), as the nodes on it.
fn find_cycle(edges: &[Vec<usize>]) -> Option<Vec<usize>> {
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
    let mut state = vec![0u8; edges.len()];
    (0..edges.len()).find_map(|v| {
        if state[v] == 0 {
            visit(v, edges, &mut state, &mut Vec::new())
        } else {
            None
        }
    })
}

/// Code only: doc and line comments may name any module.
fn code_of(f: &Path) -> String {
    std::fs::read_to_string(f)
        .unwrap()
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The cycle among the sibling files of `dir` (a folder of `src/`), if any, as their names.
fn cycle_in_folder(dir: &Path) -> Option<Vec<String>> {
    let folder = dir.file_name().unwrap().to_string_lossy().to_string();
    let mod_rs = dir.join("mod.rs");
    let reexports = if mod_rs.exists() {
        reexports_of(&code_of(&mod_rs))
    } else {
        Vec::new()
    };
    // Sibling files (not mod.rs) and sub-folders, by name, with each of their files' module
    // path inside the folder.
    let mut names: Vec<String> = Vec::new();
    let mut files_of: Vec<Vec<(Vec<String>, String)>> = Vec::new();
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    entries.sort();
    for p in entries {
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
        let texts = files
            .iter()
            .map(|f| {
                let rel = f.strip_prefix(dir).unwrap().with_extension("");
                let mut module: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().to_string())
                    .collect();
                if module.last().is_some_and(|m| m == "mod") {
                    module.pop();
                }
                (module, code_of(f))
            })
            .collect();
        names.push(name);
        files_of.push(texts);
    }
    let edges: Vec<Vec<usize>> = files_of
        .iter()
        .enumerate()
        .map(|(a, files)| {
            let mut used = BTreeSet::new();
            for (module, text) in files {
                used.extend(siblings_named(text, &folder, module, &names, &reexports));
            }
            used.iter()
                .filter_map(|n| names.iter().position(|x| x == n))
                .filter(|&b| b != a)
                .collect()
        })
        .collect();
    find_cycle(&edges).map(|c| c.iter().map(|&i| names[i].clone()).collect())
}

/// No cycle among the files of one folder (the core's, the window's `ui` and the renderer's):
/// a file names its siblings through `super::x` or `crate::folder::x` (or a name the folder's
/// `mod.rs` re-exports from one); the imports between siblings form no loop (the folder's
/// `mod.rs` is its root, which the others may use). In `ui`, the panels use the shared state
/// (`state`) and never the app (`app`), which holds them.
#[test]
fn no_cycle_inside_a_core_folder() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut cycles = Vec::new();
    let mut seen = Vec::new();
    for e in std::fs::read_dir(&src).unwrap().flatten() {
        let dir = e.path();
        if !dir.is_dir() {
            continue;
        }
        let folder = dir.file_name().unwrap().to_string_lossy().to_string();
        seen.push(folder.clone());
        if let Some(c) = cycle_in_folder(&dir) {
            cycles.push(format!("{folder}: {}", c.join(" → ")));
        }
    }
    for f in ["ui", "render", "dynamics", "io", "model"] {
        assert!(seen.iter().any(|s| s == f), "src/{f} not checked");
    }
    assert!(
        cycles.is_empty(),
        "cycles inside folders:\n{}",
        cycles.join("\n")
    );
}

/// The cycle check sees a loop through a list, through a re-export of the folder's `mod.rs`
/// and from a sub-folder's file, and none where `super::` names a file's own sub-module.
#[test]
fn the_cycle_check_sees_a_loop() {
    let names: Vec<String> = ["app", "plots", "state", "verdict"]
        .map(String::from)
        .to_vec();
    let reexports = reexports_of("pub use app::{App, Settings};\npub use plots::PlotChoice;");
    assert_eq!(reexports[0], ("App".into(), "app".into()));
    let m = |s: &[&str]| s.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let seen =
        |text: &str, module: &[&str]| siblings_named(text, "ui", &m(module), &names, &reexports);
    // `app` uses `state` and `plots`; `plots` uses `App` (re-exported from `app`): a loop.
    let app = seen("use super::{state::Shared, plots::PlotsPanel};", &["app"]);
    let plots = seen("use super::App;\nuse super::state;", &["plots"]);
    assert_eq!(app, ["plots", "state"].map(String::from).into());
    assert_eq!(plots, ["app", "state"].map(String::from).into());
    let index = |n: &str| names.iter().position(|x| x == n).unwrap();
    let edges = |sets: &[&BTreeSet<String>]| -> Vec<Vec<usize>> {
        let mut e = vec![Vec::new(); names.len()];
        for (from, set) in [index("app"), index("plots")].iter().zip(sets) {
            e[*from] = set.iter().map(|n| index(n)).collect();
        }
        e
    };
    assert!(find_cycle(&edges(&[&app, &plots])).is_some());
    let plots_ok = seen("use super::state::Shared;", &["plots"]);
    assert!(find_cycle(&edges(&[&app, &plots_ok])).is_none());
    // From `verdict/physics.rs`, `super::x` is verdict's own `x`; `super::super::app` and
    // `crate::ui::app` are the sibling.
    assert!(seen("use super::plots;", &["verdict", "physics"]).is_empty());
    assert_eq!(
        seen("use super::super::app::X;", &["verdict", "physics"]).len(),
        1
    );
    assert_eq!(
        seen("crate::ui::plots::f()", &["verdict", "physics"]).len(),
        1
    );
    // A nested list names each of its top-level items.
    assert_eq!(
        seen("use super::{plots::{A, B}, app};", &["state"]).len(),
        2
    );
    // From `verdict/mod.rs`, `super::app` is the sibling.
    assert_eq!(seen("use super::app;", &["verdict"]).len(), 1);
}

/// Functions longer than [`MAX_FUNCTION_LINES`] (from the `fn` line to its closing brace, as
/// rustfmt lays them out) in `text`: (name, first line, lines).
fn long_functions(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let mut rest = t;
        for q in [
            "pub(crate) ",
            "pub(super) ",
            "pub ",
            "const ",
            "async ",
            "unsafe ",
            "extern \"C\" ",
        ] {
            rest = rest.strip_prefix(q).unwrap_or(rest);
        }
        let Some(sig) = rest.strip_prefix("fn ") else {
            continue;
        };
        let trimmed = l.trim_end();
        // A declaration (`fn f();` in a trait) or a one-line body.
        if trimmed.ends_with(';') || (trimmed.ends_with('}') && t.contains('{')) {
            continue;
        }
        let name: String = sig
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        let indent = l.len() - t.len();
        let close = format!("{}}}", " ".repeat(indent));
        let Some(k) = lines[i + 1..].iter().position(|x| x.trim_end() == close) else {
            continue;
        };
        let n = k + 2;
        if n > MAX_FUNCTION_LINES {
            out.push((name, i + 1, n));
        }
    }
    out
}

/// The longest a function may be, in lines.
const MAX_FUNCTION_LINES: usize = 120;

/// No function in `src/` is longer than [`MAX_FUNCTION_LINES`]: a long one is split into
/// named steps.
#[test]
fn no_function_is_longer_than_120_lines() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut long = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        for (name, line, n) in long_functions(&std::fs::read_to_string(f).unwrap()) {
            long.push(format!("src/{rel}:{line} {name}: {n} lines"));
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines (split them into named steps):\n{}",
        long.join("\n")
    );
}

/// The length check counts from the `fn` line to its closing brace, passes 120 lines and
/// catches 121, and skips declarations and one-line bodies.
#[test]
fn the_length_check_sees_a_long_function() {
    let body = |n: usize| "        x += 1;\n".repeat(n);
    // 118 body lines + the `fn` line + its closing brace = 120.
    let ok = format!(
        "impl A {{\n    pub(super) fn ok(&self) {{\n{}    }}\n}}\n",
        body(118)
    );
    let long = format!("fn long() {{\n{}}}\nfn f();\nfn g() {{ 1 }}\n", body(119));
    assert!(long_functions(&ok).is_empty());
    assert_eq!(long_functions(&long), vec![("long".to_string(), 1, 121)]);
}
