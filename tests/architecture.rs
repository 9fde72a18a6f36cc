//! ARCHITECTURE.md's folder table against the code: every top-level module of the
//! library is in the table, every `crate::` path in a module's source names only modules
//! its "depends on" column allows, and no two top-level modules depend on each other.
//! Paths inside one top-level module (`pipeline/dome.rs` naming `pipeline/sun.rs`) are
//! not checked here.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The backticked words of one table cell, without a trailing `/`.
fn names(cell: &str) -> Vec<String> {
    cell.split('`')
        .skip(1)
        .step_by(2)
        .map(|w| w.trim_end_matches('/').to_string())
        .collect()
}

/// The table's rows in order: (modules of the row, what they may depend on). "everything
/// below" is every module of the later rows; the command's row (`cli/`) is left out.
fn allowed() -> Vec<(Vec<String>, BTreeSet<String>)> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let table = text
        .split("## Folders")
        .nth(1)
        .expect("ARCHITECTURE.md has a Folders section");
    let mut rows: Vec<(Vec<String>, String)> = Vec::new();
    for line in table.lines().skip_while(|l| !l.starts_with('|')) {
        if !line.starts_with('|') {
            break;
        }
        let cells: Vec<&str> = line.trim_matches('|').split('|').collect();
        if cells.len() != 3 || cells[0].contains("---") || cells[0].contains("folder / module") {
            continue;
        }
        if cells[0].contains("`cli/`") {
            continue;
        }
        rows.push((names(cells[0]), cells[2].to_string()));
    }
    let mut out = Vec::new();
    for (i, (modules, depends)) in rows.iter().enumerate() {
        let allowed: BTreeSet<String> = if depends.contains("everything below") {
            rows[i + 1..].iter().flat_map(|r| r.0.clone()).collect()
        } else {
            names(depends).into_iter().collect()
        };
        out.push((modules.clone(), allowed));
    }
    out
}

/// The library's top-level modules: `src/*.rs` and `src/*/` but `lib.rs`, `main.rs` and
/// the command's `cli/` (which names the library `domegen::`, as a user would).
fn top_level() -> BTreeSet<String> {
    std::fs::read_dir(root().join("src"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .map(|n| n.trim_end_matches(".rs").to_string())
        .filter(|n| !["lib", "main", "cli"].contains(&n.as_str()))
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level modules named by `crate::x`, `$crate::x` and `crate::{x::…, y}` in
/// `source`, comments (and doc comments) left out.
fn crate_paths(source: &str) -> BTreeSet<String> {
    let code: String = source
        .lines()
        .map(|l| l.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = BTreeSet::new();
    for (i, _) in code.match_indices("crate::") {
        if i > 0 {
            let before = code[..i].chars().next_back().unwrap();
            if before.is_alphanumeric() || before == '_' {
                continue; // e.g. `mycrate::`
            }
        }
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // One level of braces: each entry's first segment.
            let mut depth = 0;
            let mut entry = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        out.insert(first_segment(&entry));
                        entry.clear();
                        continue;
                    }
                    _ => {}
                }
                entry.push(c);
            }
            out.insert(first_segment(&entry));
        } else {
            out.insert(first_segment(rest));
        }
    }
    out.remove("");
    out
}

fn first_segment(path: &str) -> String {
    path.trim()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// (from, to) → the files of `from` that name `to`.
fn edges(modules: &BTreeSet<String>) -> BTreeMap<(String, String), BTreeSet<String>> {
    let src = root().join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut edges: BTreeMap<(String, String), BTreeSet<String>> = BTreeMap::new();
    for file in files {
        let rel = file
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let from = rel
            .split('/')
            .next()
            .unwrap()
            .trim_end_matches(".rs")
            .to_string();
        if !modules.contains(&from) {
            continue;
        }
        for to in crate_paths(&std::fs::read_to_string(&file).unwrap()) {
            if to != from && modules.contains(&to) {
                edges
                    .entry((from.clone(), to))
                    .or_default()
                    .insert(rel.clone());
            }
        }
    }
    edges
}

#[test]
fn the_parser_reads_crate_paths() {
    let got = crate_paths(
        "use crate::sky::SkyModel;\nuse crate::{colour::Display, error};\n\
         // crate::commented::Out\nlet x = $crate::simd::BASE; mycrate::not::This;",
    );
    let want: BTreeSet<String> = ["sky", "colour", "error", "simd"].map(String::from).into();
    assert_eq!(got, want);
}

#[test]
fn every_library_module_is_in_the_table() {
    let table: BTreeSet<String> = allowed().into_iter().flat_map(|r| r.0).collect();
    let missing: Vec<_> = top_level().difference(&table).cloned().collect();
    assert!(
        missing.is_empty(),
        "top-level modules missing from ARCHITECTURE.md's table: {missing:?}"
    );
    let stale: Vec<_> = table.difference(&top_level()).cloned().collect();
    assert!(
        stale.is_empty(),
        "ARCHITECTURE.md's table names modules that do not exist: {stale:?}"
    );
}

#[test]
fn dependencies_are_the_tables_and_point_one_way() {
    let modules = top_level();
    let edges = edges(&modules);
    // The parser sees the crate at all: the sky models take the frame from `frame`.
    assert!(
        edges.contains_key(&("sky".into(), "frame".into())),
        "{edges:?}"
    );
    let rows = allowed();
    let allowed_of = |m: &str| {
        rows.iter()
            .find(|r| r.0.iter().any(|n| n == m))
            .map(|r| &r.1)
    };
    let mut failures = Vec::new();
    for ((from, to), files) in &edges {
        if !allowed_of(from).is_some_and(|a| a.contains(to)) {
            failures.push(format!(
                "{from} -> {to} ({}) is not in ARCHITECTURE.md's \"depends on\" column",
                files.iter().cloned().collect::<Vec<_>>().join(", ")
            ));
        }
    }
    // Circles, whatever the table says: a module reaching itself through others.
    let next = |m: &String| -> Vec<String> {
        edges
            .keys()
            .filter(|(a, _)| a == m)
            .map(|(_, b)| b.clone())
            .collect()
    };
    for start in &modules {
        let mut seen = BTreeSet::new();
        let mut stack = next(start);
        while let Some(m) = stack.pop() {
            if &m == start {
                failures.push(format!("{start} depends on itself through other modules"));
                break;
            }
            if seen.insert(m.clone()) {
                stack.extend(next(&m));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
