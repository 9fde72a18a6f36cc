//! Docs that cannot rot: what the user-facing documents cite exists, and what users read
//! carries no project history.
//!
//! The documents are `README.md`, `ARCHITECTURE.md`, `docs/*.md` and `clients/README.md`.
//! Each test checks one kind of citation and prints what it checked
//! (`cargo test --release --test docs -- --nocapture`):
//!
//! - **paths** ([`cited_paths_exist`]): a word (in code, prose, tables or fenced blocks)
//!   whose first segment is a top-level entry of the repository (`src/…`, `tests/…`,
//!   `.ci/…`) exists, as does a code span whose first segment is an entry of the
//!   document's own folder (`lib/glb.mjs` in `clients/README.md`) or of `src/`
//!   (`cli/flags.rs`); a code span naming a Rust file or folder by its tail (`glb/sun.rs`,
//!   `max_error/`) is the tail of one under `src/`; a code span naming a file (`kernel.rs`,
//!   `blender_sky.py`) names one in the repository, and `NAME.md` one at the root or beside
//!   the document; relative link and image targets exist. Generated folders (`out/`,
//!   `target/`) are not checked. Comments in the Rust sources and the text of the scripts
//!   (`tests/`, `benches/`, `clients/`, `.ci/`) are held to the first rule.
//! - **items** ([`cited_items_exist`]): a code span `a::b::c` whose first segment is a
//!   module of the crate (a folder or `.rs` file under `src/`) names a `fn`, `struct`,
//!   `enum`, `const`, `static`, `mod`, `type`, `trait` or macro `c` defined under that module.
//! - **targets and test names** ([`cited_cargo_targets_and_test_names_exist`]): every
//!   `cargo run/test/bench --example/--test/--bench X` in the documents and the Rust
//!   sources names a target, with its test filter (`--test models physical::reference`) or
//!   bench filter (`-- dome/`) naming tests or benchmarks of that target; test names cited
//!   in a table column headed "test" (with the header's file as default), as
//!   `module::name` where `module` is a test module, or as `item_N_…`, exist as `fn name`
//!   under `tests/`.
//! - **flags** ([`cited_flags_are_real`]): every `--flag` is a long flag of `domegen` or
//!   `domegen timelapse` (from the built binary's `--help`), or one of
//!   [`OTHER_TOOLS_FLAGS`], each named with its tool (and, for the repository's own
//!   scripts, found in that script).
//! - **history** ([`no_history_in_user_facing_text`]): the documents, both `--help` texts,
//!   the doc comments under `src/` and the module docs of `examples/` contain no issue
//!   number, no "the issue", no commit hash, no "before (", no "load average" and no
//!   "other users of this machine": they describe domegen as it is, for its users.
//! - **recipes** ([`every_readme_recipe_runs`]): every `domegen …` line of README's
//!   "Recipes" section runs, exits 0 and prints no warning; `sh` blocks as they are, the
//!   job scripts in `bash` and `yaml` blocks through bash with the scheduler's variables set.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::Path;
use std::process::Command;

/// Flags the documents quote that belong to other tools, each with its tool. Where the
/// tool is one of the repository's scripts (or a program a script launches), the script
/// named must contain the flag, so this list cannot rot either.
const OTHER_TOOLS_FLAGS: &[(&str, &str)] = &[
    // cargo and the libtest harness.
    ("--release", "cargo"),
    ("--example", "cargo run"),
    ("--test", "cargo test"),
    ("--bench", "cargo bench"),
    ("--path", "cargo install"),
    ("--nocapture", "the libtest harness, after `cargo test --`"),
    // Chromium's command line, as the browser checks launch it.
    ("--headless", "Chromium, from clients/browser_test.mjs"),
    ("--no-sandbox", "Chromium, from clients/browser_test.mjs"),
    ("--disable-gpu", "Chromium, from clients/browser_test.mjs"),
    (
        "--disable-background-networking",
        "Chromium, from clients/browser_test.mjs",
    ),
    (
        "--disable-component-update",
        "Chromium, from clients/browser_test.mjs",
    ),
    ("--disable-sync", "Chromium, from clients/browser_test.mjs"),
    ("--no-first-run", "Chromium, from clients/browser_test.mjs"),
    ("--disable-quic", "Chromium, from clients/browser_test.mjs"),
    ("--user-data-dir", "Chromium, from clients/browser_test.mjs"),
    // The real-client checks (clients/README.md, "What each check asserts").
    ("--expect", "clients/validate.mjs and the other checks"),
    ("--reports", "clients/validate.mjs"),
    ("--no-negative", "clients/animate_check.mjs"),
    ("--samples", "clients/env_check.mjs"),
    ("--shots", "clients/browser_test.mjs"),
    ("--frames", "clients/animate_check.mjs"),
    ("--env-expect", "clients/blender_check.py"),
    ("--render", "clients/blender_check.py"),
    ("--rotate-world-deg", "clients/blender_check.py"),
    ("--sky-type", "clients/blender_sky.py"),
    ("--sun-elevation-deg", "clients/blender_sky.py"),
    ("--sun-azimuth-deg", "clients/blender_sky.py"),
    ("--air-density", "clients/blender_sky.py"),
    ("--aerosol-density", "clients/blender_sky.py"),
    ("--ozone-density", "clients/blender_sky.py"),
    ("--tolerance", "clients/blender_sky.py"),
    ("--chroma-tolerance", "clients/blender_sky.py"),
    ("--info", "clients/blender_sky.py"),
    ("--match", "clients/blender_sky.py"),
    ("--screenshot", "clients/osg_check.sh"),
    ("--self-test", "clients/osg_check.sh"),
    // Slurm, in README's recipe for a year of frames.
    ("--array", "sbatch"),
    ("--dependency", "sbatch"),
    // The numpy references (README.md and clients/README.md quote their command lines).
    ("--sun-elevation", "tests/reference/physical_montecarlo.py"),
];

/// Files the documents name that are not in the repository, and whose they are.
const OTHER_FILES: &[(&str, &str)] = &[
    // clients/README.md, on the Blender 5.0.1 glTF importer's weights channel.
    ("animation_weight.py", "Blender's glTF importer"),
];

/// Words that look like repository paths in the scripts but belong to another package.
const OTHER_PATHS: &[(&str, &str)] = &[
    // clients/browser_test.mjs serves three.js's own `examples/jsm/` folder.
    ("examples/jsm/", "the three.js package"),
];

/// Commit hashes of other projects that user-facing text may cite (provenance of data).
const OTHER_COMMITS: &[(&str, &str)] = &[
    // src/sky/hosek_wilkie/data.rs: the commit of `andrewwillmott/sun-sky` the
    // Hosek–Wilkie dataset was converted from.
    (
        "e9b471a8eac6908c7f9e81a3b349e3f1555a26cc",
        "andrewwillmott/sun-sky",
    ),
];

/// Top-level folders that hold what builds and runs produce, not sources: cited paths
/// under them are outputs and are not checked.
const GENERATED: &[&str] = &["out", "target", "node_modules"];

/// This file: its examples of what the rules read are not citations.
const THIS_FILE: &str = "tests/docs.rs";

/// Extensions of files a bare code span may name (`kernel.rs`, `three_check.mjs`).
const FILE_EXTENSIONS: &[&str] = &["rs", "py", "mjs", "js", "sh", "h", "md", "toml", "html"];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("reading {rel}: {e}"))
}

/// Every file and folder under `dir` (repository-relative, '/'-separated), generated
/// folders and `.git` left out.
fn walk(dir: &str, files: &mut Vec<String>, dirs: &mut Vec<String>) {
    let Ok(entries) = fs::read_dir(root().join(dir)) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name == ".git" || GENERATED.contains(&name.as_str()) {
            continue;
        }
        let rel = if dir.is_empty() {
            name
        } else {
            format!("{dir}/{name}")
        };
        if entry.path().is_dir() {
            dirs.push(rel.clone());
            walk(&rel, files, dirs);
        } else {
            files.push(rel);
        }
    }
}

/// What the checks need to know about the repository.
struct Repo {
    files: Vec<String>,
    dirs: Vec<String>,
}

impl Repo {
    fn load() -> Repo {
        let (mut files, mut dirs) = (Vec::new(), Vec::new());
        walk("", &mut files, &mut dirs);
        files.sort();
        dirs.sort();
        Repo { files, dirs }
    }

    fn exists(&self, rel: &str) -> bool {
        let rel = rel.trim_end_matches('/');
        let path = root().join(rel);
        rel.is_empty() || path.exists()
    }

    /// Names directly inside `dir` ("" = the root).
    fn entries(&self, dir: &str) -> BTreeSet<String> {
        let prefix = if dir.is_empty() {
            String::new()
        } else {
            format!("{dir}/")
        };
        self.files
            .iter()
            .chain(&self.dirs)
            .filter_map(|p| p.strip_prefix(&prefix))
            .filter(|rest| !rest.is_empty() && !rest.contains('/'))
            .map(str::to_string)
            .collect()
    }

    fn files_under<'a>(&'a self, dir: &'a str, ext: &'a str) -> impl Iterator<Item = &'a String> {
        self.files
            .iter()
            .filter(move |f| f.starts_with(&format!("{dir}/")) && f.ends_with(ext))
    }

    /// The modules of the crate: every folder and `.rs` stem under `src/`.
    fn src_modules(&self) -> BTreeSet<String> {
        let mut mods = BTreeSet::new();
        for d in self.dirs.iter().filter(|d| d.starts_with("src/")) {
            mods.insert(d.rsplit('/').next().unwrap().to_string());
        }
        for f in self.files_under("src", ".rs") {
            let stem = f.rsplit('/').next().unwrap().trim_end_matches(".rs");
            if !["mod", "lib", "main"].contains(&stem) {
                mods.insert(stem.to_string());
            }
        }
        mods
    }
}

/// A user-facing document, split the way Markdown reads it.
struct Doc {
    path: String,
    /// The document's folder ("" for the root).
    dir: String,
    /// Its lines (index i is line i + 1).
    lines: Vec<String>,
    /// Inline code spans outside fenced blocks: (line, text).
    spans: Vec<(usize, String)>,
    /// Lines of fenced code blocks.
    fences: Vec<(usize, String)>,
    /// Targets of links and images: (line, target).
    links: Vec<(usize, String)>,
}

fn docs() -> Vec<Doc> {
    let mut paths = vec![
        "README.md".to_string(),
        "ARCHITECTURE.md".to_string(),
        "clients/README.md".to_string(),
    ];
    let mut extra: Vec<String> = fs::read_dir(root().join("docs"))
        .expect("docs/")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".md"))
        .map(|n| format!("docs/{n}"))
        .collect();
    extra.sort();
    paths.extend(extra);
    paths.into_iter().map(|p| parse_doc(&p)).collect()
}

fn parse_doc(path: &str) -> Doc {
    let text = read(path);
    let lines: Vec<String> = text.lines().map(str::to_string).collect();
    let dir = path.rsplit_once('/').map_or("", |(d, _)| d).to_string();
    let (mut spans, mut fences, mut links) = (Vec::new(), Vec::new(), Vec::new());
    // Paragraphs outside fences: code spans may wrap across lines inside one.
    let mut in_fence = false;
    let mut paragraph: Vec<(usize, &str)> = Vec::new();
    let flush = |paragraph: &mut Vec<(usize, &str)>, spans: &mut Vec<(usize, String)>| {
        code_spans(paragraph, spans);
        paragraph.clear();
    };
    for (i, line) in lines.iter().enumerate() {
        let n = i + 1;
        if line.trim_start().starts_with("```") {
            flush(&mut paragraph, &mut spans);
            in_fence = !in_fence;
            continue;
        }
        if in_fence {
            fences.push((n, line.clone()));
            continue;
        }
        if line.trim().is_empty() {
            flush(&mut paragraph, &mut spans);
            continue;
        }
        let mut rest = line.as_str();
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let end = after.find(')').unwrap_or(after.len());
            let target = after[..end].split_whitespace().next().unwrap_or("");
            links.push((n, target.to_string()));
            rest = &after[end..];
        }
        paragraph.push((n, line.as_str()));
    }
    flush(&mut paragraph, &mut spans);
    Doc {
        path: path.to_string(),
        dir,
        lines,
        spans,
        fences,
        links,
    }
}

/// The inline code spans of one paragraph (CommonMark: a run of n backticks up to the
/// next run of exactly n; line ends inside become spaces), `\|` read as `|` (tables).
fn code_spans(paragraph: &[(usize, &str)], spans: &mut Vec<(usize, String)>) {
    let mut chars: Vec<(usize, char)> = Vec::new();
    for (n, line) in paragraph {
        chars.extend(line.chars().map(|c| (*n, c)));
        chars.push((*n, '\n'));
    }
    let run_at = |i: usize| chars[i..].iter().take_while(|(_, c)| *c == '`').count();
    let mut i = 0;
    while i < chars.len() {
        if chars[i].1 != '`' {
            i += 1;
            continue;
        }
        let open = run_at(i);
        let start = i + open;
        let mut j = start;
        let mut close = None;
        while j < chars.len() {
            if chars[j].1 == '`' {
                let run = run_at(j);
                if run == open {
                    close = Some(j);
                    break;
                }
                j += run;
            } else {
                j += 1;
            }
        }
        let Some(end) = close else {
            i = start;
            continue;
        };
        let text: String = chars[start..end]
            .iter()
            .map(|&(_, c)| if c == '\n' { ' ' } else { c })
            .collect();
        spans.push((chars[i].0, text.replace("\\|", "|").trim().to_string()));
        i = end + open;
    }
}

/// Words of free text that could be paths: runs of ASCII letters, digits and `_ . - / :`,
/// without trailing punctuation.
fn path_words(text: &str) -> impl Iterator<Item = &str> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || "_.-/:".contains(c)))
        .map(|w| w.trim_end_matches(['.', ':', '-']))
        .filter(|w| !w.is_empty())
}

/// `path` and an optional `::item` after it.
fn split_item(word: &str) -> (&str, Option<&str>) {
    match word.split_once("::") {
        Some((p, item)) => (p, Some(item)),
        None => (word, None),
    }
}

fn is_path_word(w: &str) -> bool {
    !w.is_empty()
        && w.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_.-/".contains(c))
}

/// Definitions in Rust source: (keyword, name) for `fn`, `struct`, `enum`, `const`,
/// `static`, `mod`, `type`, `trait`, `union` and `macro_rules!`.
fn definitions(source: &str) -> BTreeSet<(String, String)> {
    const KEYWORDS: &[&str] = &[
        "fn",
        "struct",
        "enum",
        "const",
        "static",
        "mod",
        "type",
        "trait",
        "union",
        "macro_rules!",
    ];
    let mut defs = BTreeSet::new();
    for line in source.lines() {
        let code = line.trim_start();
        if code.starts_with("//") {
            continue;
        }
        let words: Vec<&str> = code
            .split(|c: char| c.is_whitespace() || "(<{;:=".contains(c))
            .filter(|w| !w.is_empty())
            .collect();
        for pair in words.windows(2) {
            if KEYWORDS.contains(&pair[0]) {
                let name: String = pair[1]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    defs.insert((pair[0].to_string(), name));
                }
            }
        }
    }
    defs
}

fn defines(source: &str, name: &str) -> bool {
    definitions(source).iter().any(|(_, n)| n == name)
}

fn defines_fn(source: &str, name: &str) -> bool {
    definitions(source)
        .iter()
        .any(|(k, n)| k == "fn" && n == name)
}

/// Prints a check's summary past libtest's capture and fails with every finding at once.
fn finish(title: &str, summary: &str, failures: &[String]) {
    eprintln!("\n== docs: {title}\n{summary}");
    assert!(
        failures.is_empty(),
        "{title}: {} problem(s):\n  {}",
        failures.len(),
        failures.join("\n  ")
    );
}

fn list(items: &BTreeSet<String>) -> String {
    items.iter().cloned().collect::<Vec<_>>().join(", ")
}

/// How a cited path was resolved, for the summary.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum PathKind {
    Root,
    DocFolder,
    Src,
    SrcTail,
    FileName,
    Link,
    Source,
}

#[test]
fn cited_paths_exist() {
    let repo = Repo::load();
    let top: BTreeSet<String> = repo.entries("");
    let src_top = repo.entries("src");
    let mut checked: BTreeMap<PathKind, BTreeSet<String>> = BTreeMap::new();
    let mut outputs = BTreeSet::new();
    let mut failures = Vec::new();
    let mut check = |kind: PathKind, place: String, shown: String, ok: bool| {
        checked.entry(kind).or_default().insert(shown.clone());
        if !ok {
            failures.push(format!("{place}: cites `{shown}`, which does not exist"));
        }
    };
    // A word anchored at the repository root: Some(exists) if it is one.
    let anchored = |word: &str, outputs: &mut BTreeSet<String>| -> Option<bool> {
        let (path, _) = split_item(word);
        if path.starts_with('/') || !path.contains('/') || !is_path_word(path) {
            return None;
        }
        let first = path.split('/').next().unwrap();
        if GENERATED.contains(&first) {
            outputs.insert(path.to_string());
            return None;
        }
        if path.split('/').any(|s| s == "node_modules") {
            return None;
        }
        top.contains(first).then(|| repo.exists(path))
    };

    for doc in docs() {
        let doc_top = if doc.dir.is_empty() {
            BTreeSet::new()
        } else {
            repo.entries(&doc.dir)
        };
        // Anywhere in the text: paths from the root.
        for (i, line) in doc.lines.iter().enumerate() {
            for word in path_words(line) {
                if let Some(ok) = anchored(word, &mut outputs) {
                    let path = split_item(word).0.to_string();
                    check(PathKind::Root, format!("{}:{}", doc.path, i + 1), path, ok);
                }
            }
        }
        for (n, span) in &doc.spans {
            let place = format!("{}:{n}", doc.path);
            let words: Vec<&str> = span.split_whitespace().collect();
            let Some(&first_word) = words.first() else {
                continue;
            };
            let (path, _) = split_item(first_word);
            if !is_path_word(path) || path.starts_with('/') || path.starts_with('.') {
                continue;
            }
            let alone = words.len() == 1;
            if path.contains('/') {
                if !alone || anchored(path, &mut outputs).is_some() {
                    continue;
                }
                let first = path.split('/').next().unwrap();
                if GENERATED.contains(&first) {
                    continue;
                }
                if doc_top.contains(first) {
                    let rel = format!("{}/{path}", doc.dir);
                    check(PathKind::DocFolder, place, rel.clone(), repo.exists(&rel));
                } else if src_top.contains(first) {
                    let rel = format!("src/{path}");
                    check(PathKind::Src, place, rel.clone(), repo.exists(&rel));
                } else if path.ends_with(".rs") || path.ends_with('/') {
                    let tail = format!("/{}", path.trim_end_matches('/'));
                    let ok = repo
                        .files
                        .iter()
                        .chain(&repo.dirs)
                        .any(|p| p.starts_with("src/") && p.ends_with(&tail));
                    check(PathKind::SrcTail, place, path.to_string(), ok);
                }
            } else if let Some((_, ext)) = path.rsplit_once('.') {
                if !FILE_EXTENSIONS.contains(&ext) || OTHER_FILES.iter().any(|(f, _)| *f == path) {
                    continue;
                }
                let beside = |dir: &str| {
                    repo.exists(&if dir.is_empty() {
                        path.to_string()
                    } else {
                        format!("{dir}/{path}")
                    })
                };
                let ok = if ext == "md" {
                    beside("") || beside(&doc.dir)
                } else {
                    let tail = format!("/{path}");
                    repo.files.iter().any(|f| f == path || f.ends_with(&tail))
                };
                check(PathKind::FileName, place, path.to_string(), ok);
            }
        }
        for (n, target) in &doc.links {
            if target.contains(':') || target.starts_with('#') || target.is_empty() {
                continue;
            }
            let target = target.split('#').next().unwrap();
            let rel = if doc.dir.is_empty() {
                target.to_string()
            } else {
                format!("{}/{target}", doc.dir)
            };
            check(
                PathKind::Link,
                format!("{}:{n}", doc.path),
                rel.clone(),
                repo.exists(&rel),
            );
        }
    }

    // Comments of the Rust sources, and the scripts' text: paths from the root.
    let mut sources = 0;
    for file in &repo.files {
        let rust = file.ends_with(".rs");
        let script = [".py", ".mjs", ".js", ".sh"]
            .iter()
            .any(|e| file.ends_with(e))
            || file.starts_with(".ci/");
        let scanned = [
            "src/",
            "tests/",
            "examples/",
            "benches/",
            "clients/",
            ".ci/",
        ]
        .iter()
        .any(|d| file.starts_with(d));
        if !scanned || !(rust || script) || file == THIS_FILE {
            continue;
        }
        sources += 1;
        for (i, line) in read(file).lines().enumerate() {
            let text = if !rust {
                line
            } else if let Some(at) = line.find("//") {
                &line[at..]
            } else {
                continue;
            };
            for word in path_words(text) {
                if OTHER_PATHS.iter().any(|(p, _)| *p == word) {
                    continue;
                }
                if let Some(ok) = anchored(word, &mut outputs) {
                    let path = split_item(word).0.to_string();
                    check(PathKind::Source, format!("{file}:{}", i + 1), path, ok);
                }
            }
        }
    }

    let count = |k: PathKind| checked.get(&k).map_or(0, BTreeSet::len);
    let mut summary = format!(
        "{} distinct paths checked: {} from the root, {} beside their document, {} under src/, \
         {} by their tail under src/, {} file names, {} link and image targets; {} cited in \
         the comments and scripts of {sources} source files; {} outputs under {} not checked",
        checked.values().map(BTreeSet::len).sum::<usize>(),
        count(PathKind::Root),
        count(PathKind::DocFolder),
        count(PathKind::Src),
        count(PathKind::SrcTail),
        count(PathKind::FileName),
        count(PathKind::Link),
        count(PathKind::Source),
        outputs.len(),
        GENERATED.join("/, ") + "/",
    );
    for (kind, paths) in &checked {
        summary += &format!("\n  {kind:?}: {}", list(paths));
    }
    finish("cited paths", &summary, &failures);
}

/// A code span `module::…::name`: an item of the crate or a test.
enum Citation {
    Item { found: bool },
    Test { found: bool },
}

/// Reads a code span `a::…::z` whose first segment is a module of the crate or a test
/// module: a test (`fn z` in test module `a`) if it is one, else an item (`z` defined in
/// crate module `a`). Other spans, and paths of other crates, give None.
fn citation(repo: &Repo, span: &str) -> Option<Citation> {
    let segments: Vec<&str> = span.split("::").collect();
    if segments.len() < 2 || !segments.iter().all(|s| is_identifier(s)) {
        return None;
    }
    let (first, name) = (segments[0], segments[segments.len() - 1]);
    let test_files = test_modules(repo).remove(first);
    let is_module = repo.src_modules().contains(first);
    let in_tests = segments.len() == 2
        && test_files
            .as_ref()
            .is_some_and(|files| files.iter().any(|f| defines_fn(&read(f), name)));
    if in_tests {
        return Some(Citation::Test { found: true });
    }
    if is_module {
        // The files of module `first`: `first.rs`, or everything in a folder `first`.
        let found = repo.files_under("src", ".rs").any(|f| {
            let in_module = f.split('/').any(|s| s == first)
                || f.rsplit('/').next() == Some(&format!("{first}.rs"));
            in_module && defines(&read(f), name)
        });
        return Some(Citation::Item { found });
    }
    test_files.map(|_| Citation::Test { found: false })
}

#[test]
fn cited_items_exist() {
    let repo = Repo::load();
    let mut checked = BTreeSet::new();
    let mut failures = Vec::new();
    for doc in docs() {
        for (n, span) in &doc.spans {
            if let Some(Citation::Item { found }) = citation(&repo, span) {
                checked.insert(span.clone());
                if !found {
                    let (module, name) = (
                        span.split("::").next().unwrap(),
                        span.rsplit("::").next().unwrap(),
                    );
                    failures.push(format!(
                        "{}:{n}: cites `{span}`, but no `{name}` is defined in module `{module}` under src/",
                        doc.path
                    ));
                }
            }
        }
    }
    let summary = format!(
        "{} distinct items checked (`module::…::name`, `name` defined in that module under src/): {}",
        checked.len(),
        list(&checked)
    );
    finish("cited items", &summary, &failures);
}

/// Test modules (a `.rs` stem or folder under `tests/`) and their files.
fn test_modules(repo: &Repo) -> BTreeMap<String, Vec<String>> {
    let mut mods: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for f in repo.files_under("tests", ".rs") {
        let stem = f.rsplit('/').next().unwrap().trim_end_matches(".rs");
        if !["main", "mod"].contains(&stem) {
            mods.entry(stem.to_string()).or_default().push(f.clone());
        }
    }
    mods
}

/// The source files of cargo target `kind` `name`, or None if there is no such target.
fn target_files(repo: &Repo, kind: &str, name: &str) -> Option<Vec<String>> {
    let dir = match kind {
        "--example" => "examples",
        "--test" => "tests",
        "--bench" => "benches",
        _ => unreachable!(),
    };
    let single = format!("{dir}/{name}.rs");
    if repo.exists(&single) {
        return Some(vec![single]);
    }
    if kind != "--bench" && repo.exists(&format!("{dir}/{name}/main.rs")) {
        return Some(
            repo.files_under(&format!("{dir}/{name}"), ".rs")
                .cloned()
                .collect(),
        );
    }
    None
}

/// The `cargo run/test/bench` commands in `text`: everything after `cargo` up to the end
/// of the code span or line, a comment, a quote or a closing parenthesis.
fn cargo_commands(text: &str) -> Vec<String> {
    let mut commands = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("cargo ") {
        let after = &rest[at + "cargo ".len()..];
        let end = after.find(['`', '"', ')', '#', ';']).unwrap_or(after.len());
        let command = after[..end].trim();
        if ["run", "test", "bench"]
            .iter()
            .any(|s| command.split_whitespace().next() == Some(s))
        {
            commands.push(command.to_string());
        }
        rest = &after[end..];
    }
    commands
}

#[test]
fn cited_cargo_targets_and_test_names_exist() {
    let repo = Repo::load();
    let mut targets: BTreeSet<String> = BTreeSet::new();
    let mut filters: BTreeSet<String> = BTreeSet::new();
    let mut tests: BTreeSet<String> = BTreeSet::new();
    let mut failures = Vec::new();

    // Every place a command may be written: code spans and fenced lines of the documents,
    // and every line of the Rust sources (comments and printed messages).
    let mut texts: Vec<(String, String)> = Vec::new();
    let documents = docs();
    for doc in &documents {
        for (n, t) in doc.spans.iter().chain(&doc.fences) {
            texts.push((format!("{}:{n}", doc.path), t.clone()));
        }
    }
    for dir in ["src", "tests", "examples", "benches"] {
        for f in repo.files_under(dir, ".rs").filter(|f| *f != THIS_FILE) {
            for (i, line) in read(f).lines().enumerate() {
                if line.contains("cargo ") {
                    texts.push((format!("{f}:{}", i + 1), line.to_string()));
                }
            }
        }
    }
    for (place, text) in &texts {
        for command in cargo_commands(text) {
            let words: Vec<&str> = command.split_whitespace().collect();
            let mut k = 0;
            while k < words.len() {
                let kind = words[k];
                if !["--example", "--test", "--bench"].contains(&kind) {
                    k += 1;
                    continue;
                }
                let Some(name) = words.get(k + 1) else {
                    failures.push(format!("{place}: `cargo {command}`: {kind} without a name"));
                    break;
                };
                let shown = format!("{kind} {name}");
                targets.insert(shown.clone());
                let Some(files) = target_files(&repo, kind, name) else {
                    failures.push(format!("{place}: `cargo {command}`: no target {shown}"));
                    k += 2;
                    continue;
                };
                // The filter: the next word for a test, the first after `--` for a bench.
                let filter = match kind {
                    "--test" => words.get(k + 2).filter(|w| !w.starts_with('-')),
                    "--bench" => words
                        .iter()
                        .position(|w| *w == "--")
                        .and_then(|p| words.get(p + 1))
                        .filter(|w| !w.starts_with('-')),
                    _ => None,
                };
                if let Some(filter) = filter {
                    let sources: String = files.iter().map(|f| read(f)).collect();
                    let ok = if kind == "--test" {
                        let names: Vec<String> =
                            definitions(&sources).into_iter().map(|(_, n)| n).collect();
                        filter
                            .split("::")
                            .all(|seg| names.iter().any(|n| n.contains(seg)))
                    } else {
                        let group = filter.split('/').next().unwrap();
                        sources.contains(&format!("\"{group}"))
                    };
                    filters.insert(format!("{shown} {filter}"));
                    if !ok {
                        failures.push(format!(
                            "{place}: `cargo {command}`: the filter `{filter}` names nothing in {shown}"
                        ));
                    }
                }
                k += 2;
            }
        }
    }

    // Test names: `module::name` of a test module, `tests/….rs::name`, `item_N_…`, and the
    // cells of a column headed "test".
    let has_fn = |files: &[String], name: &str| {
        files.iter().any(|f| {
            let source = fs::read_to_string(root().join(f)).unwrap_or_default();
            defines_fn(&source, name)
        })
    };
    let all_tests: Vec<String> = repo.files_under("tests", ".rs").cloned().collect();
    for doc in &documents {
        for (n, span) in &doc.spans {
            let place = format!("{}:{n}", doc.path);
            if let Some((path, name)) = span.split_once(".rs::") {
                if path.starts_with("tests/") && is_identifier(name) {
                    tests.insert(span.clone());
                    if !has_fn(&[format!("{path}.rs")], name) {
                        failures.push(format!(
                            "{place}: cites the test `{span}`, which does not exist"
                        ));
                    }
                }
            } else if let Some(Citation::Test { found }) = citation(&repo, span) {
                tests.insert(span.clone());
                if !found {
                    failures.push(format!(
                        "{place}: cites the test `{span}`, which does not exist"
                    ));
                }
            } else if is_item_test_name(span) {
                tests.insert(span.clone());
                if !has_fn(&all_tests, span) {
                    failures.push(format!(
                        "{place}: cites the test `{span}`, which does not exist"
                    ));
                }
            }
        }
        for (n, default, cell) in test_column_cells(doc) {
            let place = format!("{}:{n}", doc.path);
            for name in cell_code(&cell) {
                if name.contains("::") {
                    // Checked with the other code spans above; it must be a test.
                    if !matches!(citation(&repo, &name), Some(Citation::Test { found: true })) {
                        failures.push(format!(
                            "{place}: `{name}` in a test column is no test of a test module"
                        ));
                    }
                    continue;
                }
                if !is_identifier(&name) {
                    failures.push(format!(
                        "{place}: `{name}` in a test column is not a test name"
                    ));
                    continue;
                }
                let files = default
                    .clone()
                    .map_or_else(|| all_tests.clone(), |d| vec![d]);
                tests.insert(name.clone());
                if !has_fn(&files, &name) {
                    failures.push(format!(
                        "{place}: cites the test `{name}`, but there is no `fn {name}` in {}",
                        default.as_deref().unwrap_or("tests/")
                    ));
                }
            }
        }
    }
    let summary = format!(
        "{} distinct cargo targets checked: {}\n{} test and bench filters: {}\n{} test names: {}",
        targets.len(),
        list(&targets),
        filters.len(),
        list(&filters),
        tests.len(),
        list(&tests),
    );
    finish("cargo targets and test names", &summary, &failures);
}

fn is_identifier(s: &str) -> bool {
    !s.is_empty()
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !s.starts_with(|c: char| c.is_ascii_digit())
}

/// `item_N_…`: the hostile-input tests are named after the items they cover.
fn is_item_test_name(s: &str) -> bool {
    s.strip_prefix("item_").is_some_and(|rest| {
        is_identifier(s) && rest.starts_with(|c: char| c.is_ascii_digit()) && rest.contains('_')
    })
}

/// The code spans of a table cell.
fn cell_code(cell: &str) -> Vec<String> {
    let mut spans = Vec::new();
    code_spans(&[(0, cell)], &mut spans);
    spans.into_iter().map(|(_, s)| s).collect()
}

/// The cells of every table column whose header starts with "test": (line, the file the
/// header names as the default, cell).
fn test_column_cells(doc: &Doc) -> Vec<(usize, Option<String>, String)> {
    let split = |row: &str| -> Vec<String> {
        let row = row.trim().trim_start_matches('|').trim_end_matches('|');
        let mut cells = vec![String::new()];
        let mut prev = ' ';
        for c in row.chars() {
            if c == '|' && prev != '\\' {
                cells.push(String::new());
            } else {
                cells.last_mut().unwrap().push(c);
            }
            prev = c;
        }
        cells
    };
    let mut out = Vec::new();
    let mut column: Option<(usize, Option<String>)> = None;
    let mut previous_was_table = false;
    for (i, line) in doc.lines.iter().enumerate() {
        let is_table = line.trim_start().starts_with('|');
        if !is_table {
            column = None;
        } else if !previous_was_table {
            column = split(line).iter().enumerate().find_map(|(c, cell)| {
                cell.trim().to_lowercase().starts_with("test").then(|| {
                    let default = cell_code(cell).into_iter().find(|s| s.ends_with(".rs"));
                    (c, default)
                })
            });
        } else if let Some((c, default)) = &column {
            let cells = split(line);
            let cell = cells.get(*c).cloned().unwrap_or_default();
            if !cell.trim().chars().all(|ch| "-: ".contains(ch)) {
                out.push((i + 1, default.clone(), cell));
            }
        }
        previous_was_table = is_table;
    }
    out
}

/// The long flags of `domegen` and `domegen timelapse`, and the two help texts.
fn help() -> (BTreeSet<String>, Vec<(String, String)>) {
    let mut flags = BTreeSet::new();
    let mut texts = Vec::new();
    for args in [&["--help"][..], &["timelapse", "--help"][..]] {
        let out = Command::new(env!("CARGO_BIN_EXE_domegen"))
            .args(args)
            .output()
            .expect("running domegen --help");
        assert!(out.status.success(), "domegen {args:?} failed");
        let text = String::from_utf8(out.stdout).expect("help is UTF-8");
        for line in text.lines().filter(|l| l.starts_with(' ')) {
            let line = line.trim_start();
            let line = line
                .strip_prefix('-')
                .filter(|l| l.chars().next().is_some_and(|c| c.is_ascii_alphabetic()))
                .and_then(|l| l.get(3..))
                .unwrap_or(line);
            if let Some(name) = line.strip_prefix("--") {
                let name: String = name
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                    .collect();
                flags.insert(format!("--{name}"));
            }
        }
        texts.push((format!("domegen {}", args.join(" ")), text));
    }
    (flags, texts)
}

/// Every `--flag` in `text`: two dashes after a non-word character, then a letter.
fn flags_in(text: &str) -> Vec<String> {
    let bytes = text.as_bytes();
    let mut flags = Vec::new();
    let mut i = 0;
    while let Some(at) = text[i..].find("--") {
        let start = i + at;
        let before_ok = start == 0 || {
            let b = bytes[start - 1];
            !(b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
        };
        let name: String = text[start + 2..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
            .collect();
        let name = name.trim_end_matches('-');
        if before_ok && name.starts_with(|c: char| c.is_ascii_lowercase()) {
            flags.push(format!("--{name}"));
        }
        i = start + 2 + name.len();
    }
    flags
}

#[test]
fn cited_flags_are_real() {
    let (real, _) = help();
    assert!(
        real.len() > 40 && real.contains("--sun") && real.contains("--utc-offset"),
        "the help texts' flags were not read: {real:?}"
    );
    let mut failures = Vec::new();
    for (flag, tool) in OTHER_TOOLS_FLAGS {
        if real.contains(*flag) {
            failures.push(format!(
                "{flag} ({tool}) is a domegen flag: drop it from the list"
            ));
        }
        for script in path_words(tool).filter(|w| w.contains('/')) {
            if !read(script).contains(flag) {
                failures.push(format!(
                    "{flag} is listed as {tool}'s, but {script} has no {flag}"
                ));
            }
        }
    }
    let mut domegen = BTreeSet::new();
    let mut other = BTreeSet::new();
    for doc in docs() {
        for (i, line) in doc.lines.iter().enumerate() {
            for flag in flags_in(line) {
                if real.contains(&flag) {
                    domegen.insert(flag);
                } else if let Some((_, tool)) = OTHER_TOOLS_FLAGS.iter().find(|(f, _)| *f == flag) {
                    other.insert(format!("{flag} ({tool})"));
                } else {
                    failures.push(format!(
                        "{}:{}: `{flag}` is no flag of domegen or domegen timelapse (nor of a tool \
                         in OTHER_TOOLS_FLAGS)",
                        doc.path,
                        i + 1
                    ));
                }
            }
        }
    }
    let unused: BTreeSet<String> = OTHER_TOOLS_FLAGS
        .iter()
        .map(|(f, _)| f.to_string())
        .filter(|f| !other.iter().any(|o| o.split(' ').next() == Some(f)))
        .collect();
    let summary = format!(
        "{} distinct flags checked: {} of domegen's {} ({}); {} of other tools: {}; listed for \
         other tools but not cited now: {}",
        domegen.len() + other.len(),
        domegen.len(),
        real.len(),
        list(&domegen),
        other.len(),
        list(&other),
        list(&unused),
    );
    finish("cited flags", &summary, &failures);
}

/// History in `text`: what a user reading it cannot use, as (byte offset, what matched).
fn history(text: &str) -> Vec<(usize, String)> {
    // ASCII lower case keeps every byte offset of `text`.
    let lower = text.to_ascii_lowercase();
    let mut found = Vec::new();
    for phrase in ["before (", "load average", "other users of this machine"] {
        for (at, _) in lower.match_indices(phrase) {
            found.push((at, format!("\"{phrase}\"")));
        }
    }
    // "issue 12", "issues 6, 8", "issue #12", "issue-6", and "the issue('s)".
    let word_start = |at: usize| {
        !lower[..at]
            .chars()
            .next_back()
            .is_some_and(|c| c.is_alphanumeric())
    };
    for (at, _) in lower.match_indices("issue") {
        if !word_start(at) {
            continue;
        }
        let rest = &lower[at + "issue".len()..];
        let rest = rest.strip_prefix('s').unwrap_or(rest);
        let numbered = rest
            .strip_prefix([' ', '-'])
            .map(|r| r.strip_prefix('#').unwrap_or(r))
            .is_some_and(|r| r.starts_with(|c: char| c.is_ascii_digit()));
        let the = lower[..at].ends_with("the ") && word_start(at - 4);
        if numbered || the {
            let start = if the { at - 4 } else { at };
            let end = (at + 12).min(text.len());
            let end = (end..=text.len())
                .find(|&e| text.is_char_boundary(e))
                .unwrap();
            found.push((start, format!("\"{}\"", text[start..end].trim_end())));
        }
    }
    for (at, hash) in commit_hashes(text) {
        found.push((at, format!("commit {hash}")));
    }
    found.sort();
    found
}

/// [`history`] over consecutive lines of one text, each read with the next one joined to
/// it, so that a phrase broken across two lines is found; each hit is reported once, at
/// the line it starts on.
fn history_in_lines(lines: &[(String, String)]) -> Vec<String> {
    let mut hits = Vec::new();
    for (i, (place, text)) in lines.iter().enumerate() {
        let next = lines.get(i + 1).map_or("", |(_, t)| t.trim_start());
        let joined = format!("{text} {next}");
        for (at, hit) in history(&joined) {
            if at < text.len() {
                hits.push(format!("{place}: {hit}"));
            }
        }
    }
    hits
}

/// Words that look like abbreviated or full git commit hashes, with their byte offsets:
/// 7–40 lowercase hex digits with at least one letter and one digit, not part of a longer
/// word (so not SHA-256 digests), a number (`1.117001e-2`, `3e10`) or a colour
/// (`#ffaa0011`), and not one of [`OTHER_COMMITS`].
fn commit_hashes(text: &str) -> Vec<(usize, String)> {
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let word = |c: char| c.is_alphanumeric() || c == '_';
    let at = |k: usize| chars.get(k).map(|&(_, c)| c);
    let mut found = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        if !word(chars[i].1) {
            i += 1;
            continue;
        }
        let start = i;
        while i < chars.len() && word(chars[i].1) {
            i += 1;
        }
        let token: String = chars[start..i].iter().map(|&(_, c)| c).collect();
        let hex = token.chars().all(|c| matches!(c, '0'..='9' | 'a'..='f'));
        let letters = token.chars().filter(|c| c.is_ascii_alphabetic()).count();
        let digits = token.chars().filter(|c| c.is_ascii_digit()).count();
        if !hex || !(7..=40).contains(&token.len()) || letters == 0 || digits == 0 {
            continue;
        }
        let before = |k: usize| start.checked_sub(k).and_then(at);
        let colour = before(1) == Some('#');
        let fraction = before(1) == Some('.') && before(2).is_some_and(|c| c.is_ascii_digit());
        // A decimal exponent: digits, one `e`, then digits or a sign and digits.
        let mantissa = token.trim_end_matches(|c: char| c.is_ascii_digit());
        let exponent = mantissa
            .strip_suffix('e')
            .is_some_and(|m| !m.is_empty() && m.chars().all(|c| c.is_ascii_digit()))
            && (mantissa.len() < token.len()
                || (matches!(at(i), Some('-' | '+'))
                    && at(i + 1).is_some_and(|c| c.is_ascii_digit())));
        if colour || fraction || exponent || OTHER_COMMITS.iter().any(|(h, _)| *h == token) {
            continue;
        }
        found.push((chars[start].0, token));
    }
    found
}

#[test]
fn no_history_in_user_facing_text() {
    let repo = Repo::load();
    let mut failures = Vec::new();
    let mut scanned = Vec::new();
    let documents = docs();
    for doc in &documents {
        let lines: Vec<(String, String)> = doc
            .lines
            .iter()
            .enumerate()
            .map(|(i, l)| (format!("{}:{}", doc.path, i + 1), l.clone()))
            .collect();
        failures.extend(history_in_lines(&lines));
    }
    scanned.push(format!(
        "{} documents ({})",
        documents.len(),
        documents
            .iter()
            .map(|d| d.path.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    ));
    let (_, helps) = help();
    for (name, text) in &helps {
        let lines: Vec<(String, String)> = text
            .lines()
            .enumerate()
            .map(|(i, l)| (format!("`{name}` line {}", i + 1), l.to_string()))
            .collect();
        failures.extend(history_in_lines(&lines));
    }
    scanned.push(format!("{} help texts", helps.len()));
    for (dir, markers) in [("src", &["//!", "///"][..]), ("examples", &["//!"][..])] {
        let mut count = 0;
        let files: Vec<String> = repo.files_under(dir, ".rs").cloned().collect();
        for f in &files {
            // Runs of doc-comment lines, their markers taken off.
            let mut block: Vec<(String, String)> = Vec::new();
            for (i, line) in read(f).lines().chain([""]).enumerate() {
                let code = line.trim_start();
                match markers.iter().find_map(|m| code.strip_prefix(m)) {
                    Some(text) => block.push((format!("{f}:{}", i + 1), text.to_string())),
                    None => {
                        count += block.len();
                        failures.extend(history_in_lines(&block));
                        block.clear();
                    }
                }
            }
        }
        scanned.push(format!(
            "{count} doc-comment lines ({}) in {} files under {dir}/",
            markers.join(", "),
            files.len()
        ));
    }
    finish(
        "history in user-facing text",
        &format!("scanned {}", scanned.join("; ")),
        &failures,
    );
}

#[test]
fn the_rules_read_what_they_should() {
    // Code spans wrap across lines and keep escaped table pipes.
    let mut spans = Vec::new();
    code_spans(
        &[
            (1, "see `cargo test --release --test"),
            (2, "models x` and ``a`b``, `x\\|y`"),
        ],
        &mut spans,
    );
    let texts: Vec<&str> = spans.iter().map(|(_, s)| s.as_str()).collect();
    assert_eq!(
        texts,
        ["cargo test --release --test models x", "a`b", "x|y"]
    );
    assert_eq!(spans[0].0, 1);
    // Commit hashes, and what only looks like one.
    assert_eq!(
        commit_hashes("commit f52f8a2 built"),
        [(7, "f52f8a2".to_string())]
    );
    assert_eq!(
        commit_hashes("(commit 0123456789abcdef0123456789abcdef01234567)").len(),
        1
    );
    for not_a_hash in [
        "1.117001e-2",
        "4.5e10 and 3e-10",
        "1234567e-3",
        "#ffaa0011",
        "a SHA-256 of 9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08",
        "1234567 and 20260621",
        "deadbeef",
        "x_abc1234 abc1234_y",
        "e9b471a8eac6908c7f9e81a3b349e3f1555a26cc",
    ] {
        assert!(commit_hashes(not_a_hash).is_empty(), "{not_a_hash}");
    }
    // Issue numbers and the other history phrases.
    for text in [
        "Speed (issue 16)",
        "Issues 13–15",
        "see issue #4",
        "the issue-6 grid",
        "as the issue asks",
        "the issue's bar",
        "before (see below)",
        "load average 6",
        "other users of this machine",
    ] {
        assert!(!history(text).is_empty(), "{text}");
    }
    for text in ["tissue 12", "a known issue", "before: 7", "the load was 6"] {
        assert!(history(text).is_empty(), "{text}: {:?}", history(text));
    }
    // A phrase broken across two lines is found once, where it starts.
    let lines = [
        ("a:1", "the limit the"),
        ("a:2", "  issue allows, the"),
        ("a:3", "issue 4"),
    ];
    let lines: Vec<(String, String)> = lines
        .iter()
        .map(|(p, t)| (p.to_string(), t.to_string()))
        .collect();
    assert_eq!(
        history_in_lines(&lines),
        [
            "a:1: \"the issue allows\"",
            "a:2: \"the issue 4\"",
            "a:3: \"issue 4\""
        ]
    );
    // Flags, and test names.
    assert_eq!(
        flags_in("`--sun 30,90`, --max-error; a—-b, x--y, -- knobs, --Foo, ---"),
        ["--sun", "--max-error"]
    );
    assert!(is_item_test_name("item_12_a_thing"));
    assert!(!is_item_test_name("item_budget"));
    // Definitions.
    let defs =
        definitions("pub(crate) fn a_b<T>() {}\n    pub const fn c() {}\nstruct D;\n// fn e()");
    for (kind, name) in [("fn", "a_b"), ("fn", "c"), ("struct", "D")] {
        assert!(
            defs.contains(&(kind.to_string(), name.to_string())),
            "{kind} {name}"
        );
    }
    assert!(!defs.iter().any(|(_, n)| n == "e"));
}

/// The options of one `--help` text: each option's first line (e.g. `--sun <THETA,PHI>`)
/// with its default (`[default: …]`) and its "Range: …" sentence, if any.
fn help_options(text: &str) -> Vec<(String, Option<String>, Option<String>)> {
    let mut options: Vec<(String, String)> = Vec::new();
    // Options are listed under "Options:" and headings such as "Sky model:"; other
    // sections (usage, arguments, commands, the footer) are not options.
    let is_heading = |l: &str| {
        l.strip_suffix(':').is_some_and(|h| {
            !["Usage", "Arguments", "Commands", "Examples"].contains(&h)
                && h.chars().all(|c| c.is_alphabetic() || c == ' ' || c == '&')
        })
    };
    let mut inside = false;
    for line in text.lines() {
        if !line.is_empty() && !line.starts_with(' ') {
            inside = is_heading(line);
            continue;
        }
        if !inside {
            continue;
        }
        let t = line.trim();
        if line.starts_with("  -") || line.starts_with("      --") {
            options.push((t.to_string(), String::new()));
        } else if let Some((_, body)) = options.last_mut() {
            body.push(' ');
            body.push_str(t);
        }
    }
    options
        .into_iter()
        .map(|(head, body)| {
            let body = body.split_whitespace().collect::<Vec<_>>().join(" ");
            let default = body
                .split("[default: ")
                .nth(1)
                .and_then(|d| d.split(']').next())
                .map(str::to_string);
            let range = body
                .split("Range: ")
                .nth(1)
                .map(|r| r.split(" [default:").next().unwrap_or(r).trim().to_string());
            (head, default, range)
        })
        .collect()
}

/// docs/cli.md covers every option of both commands: a table row that starts with the
/// option's line as `--help` prints it, with the same default and the same range.
#[test]
fn the_cli_reference_lists_every_flag_with_its_default_and_range() {
    let reference = read("docs/cli.md");
    let rows: Vec<&str> = reference.lines().filter(|l| l.starts_with("| `")).collect();
    let (_, texts) = help();
    let (mut checked, mut failures) = (0, Vec::new());
    for (command, text) in &texts {
        for (head, default, range) in help_options(text) {
            checked += 1;
            let cell = format!("| `{}` |", head.replace('|', "\\|"));
            let Some(row) = rows.iter().find(|r| r.starts_with(&cell)) else {
                failures.push(format!("{command}: {head} has no row in docs/cli.md"));
                continue;
            };
            let shown = default
                .as_ref()
                .map_or("—".to_string(), |d| format!("`{d}`"));
            if !row[cell.len()..].trim_start().starts_with(&shown) {
                failures.push(format!(
                    "{command}: {head}: the default is {shown} in --help"
                ));
            }
            if let Some(r) = range.filter(|r| !row.contains(r.as_str())) {
                failures.push(format!(
                    "{command}: {head}: docs/cli.md lacks the range {r}"
                ));
            }
        }
    }
    finish(
        "docs/cli.md",
        &format!("{checked} options of both commands checked against --help"),
        &failures,
    );
    assert!(checked > 60, "{checked} options found in --help");
}

/// README's library example is the body of `examples/library.rs`, which the test suite
/// builds: every line of the README's `rust` block appears in the example, in order.
#[test]
fn the_readme_library_example_is_a_built_example() {
    let readme = read("README.md");
    let example = read("examples/library.rs");
    let block: Vec<&str> = readme
        .split("```rust\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("README has a rust block")
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let mut lines = example.lines().map(str::trim);
    let missing: Vec<String> = block
        .iter()
        .filter(|want| !lines.any(|l| l == **want))
        .map(|l| format!("not in examples/library.rs (in this order): {l}"))
        .collect();
    finish(
        "README library example",
        &format!("{} lines checked against examples/library.rs", block.len()),
        &missing,
    );
    assert!(block.len() >= 3, "{block:?}");
}

/// A command of README's "Recipes" section: the fence's language (`sh` runs as it is;
/// `bash` and `yaml` are job scripts), the line it starts on, and the command with its
/// continuation lines (`\` at the end) joined.
struct Recipe {
    lang: String,
    line: usize,
    command: String,
}

/// Every line starting with `domegen ` inside a fenced block of README's "## Recipes"
/// section, continuation lines joined.
fn readme_recipes() -> Vec<Recipe> {
    let readme = read("README.md");
    let mut recipes = Vec::new();
    let mut in_section = false;
    let mut fence: Option<String> = None;
    let mut pending: Option<Recipe> = None;
    for (i, line) in readme.lines().enumerate() {
        if fence.is_none() && line.starts_with("## ") {
            in_section = line == "## Recipes";
            continue;
        }
        if !in_section {
            continue;
        }
        let t = line.trim();
        if let Some(lang) = t.strip_prefix("```") {
            fence = match fence {
                None => Some(lang.trim().to_string()),
                Some(_) => None,
            };
            continue;
        }
        let Some(lang) = &fence else {
            continue;
        };
        let (text, continued) = match t.strip_suffix('\\') {
            Some(head) => (head.trim_end(), true),
            None => (t, false),
        };
        match pending.as_mut() {
            Some(recipe) => {
                recipe.command.push(' ');
                recipe.command.push_str(text);
            }
            None if text.starts_with("domegen ") => {
                pending = Some(Recipe {
                    lang: lang.clone(),
                    line: i + 1,
                    command: text.to_string(),
                })
            }
            None => continue,
        }
        if !continued {
            recipes.extend(pending.take());
        }
    }
    recipes
}

/// Creates the folders a recipe writes into: the parent of `--out-dir` and of every path
/// with a file extension (`out/sky.glb`, `"shared/golden/$date"` → `shared/golden`).
fn make_output_folders(work: &Path, command: &str) {
    for word in command.split_whitespace() {
        let word = word.trim_matches(|c| c == '"' || c == '\'');
        if word.starts_with('-') || !word.contains('/') {
            continue;
        }
        if let Some((parent, _)) = word.rsplit_once('/') {
            if !parent.contains('$') {
                fs::create_dir_all(work.join(parent)).unwrap();
            }
        }
    }
}

/// Every command in README's recipes runs: each exits 0 and prints no warning. `sh`
/// blocks run as they are, with the built binary for `domegen`. The job scripts (`bash`,
/// `yaml`) run their `domegen` lines through bash with the scheduler's variables set
/// (`SLURM_ARRAY_TASK_ID=1`, `JOB_COMPLETION_INDEX=0`, one `date` of the loop) and the
/// shared folder `/shared/` inside the test's folder.
#[test]
fn every_readme_recipe_runs() {
    let recipes = readme_recipes();
    let binary = env!("CARGO_BIN_EXE_domegen");
    let dir = tempfile::tempdir().unwrap();
    let work = dir.path().join("work");
    let bin = dir.path().join("bin");
    fs::create_dir_all(work.join("out")).unwrap();
    fs::create_dir_all(&bin).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(binary, bin.join("domegen")).unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let (mut failures, mut ran) = (Vec::new(), Vec::new());
    let (mut plain, mut scripts) = (0, 0);
    let started = std::time::Instant::now();
    for recipe in &recipes {
        let place = format!("README.md:{} ({})", recipe.line, recipe.lang);
        let t0 = std::time::Instant::now();
        let output = match recipe.lang.as_str() {
            "sh" => {
                plain += 1;
                make_output_folders(&work, &recipe.command);
                let words: Vec<&str> = recipe.command.split_whitespace().collect();
                if words.iter().any(|w| w.contains(['$', '"', '\'', '*'])) {
                    failures.push(format!(
                        "{place}: a sh recipe is run word by word; put shell syntax in a bash block"
                    ));
                    continue;
                }
                Command::new(binary)
                    .args(&words[1..])
                    .current_dir(&work)
                    .output()
            }
            "bash" | "yaml" if cfg!(unix) => {
                scripts += 1;
                let command = recipe.command.replace("/shared/", "shared/");
                make_output_folders(&work, &command);
                Command::new("bash")
                    .args(["-c", &command])
                    .current_dir(&work)
                    .env("PATH", &path)
                    .env("SLURM_ARRAY_TASK_ID", "1")
                    .env("JOB_COMPLETION_INDEX", "0")
                    .env("date", "2026-06-21")
                    .output()
            }
            other => {
                failures.push(format!("{place}: recipes in ```{other} blocks are not run"));
                continue;
            }
        };
        let output = output.unwrap_or_else(|e| panic!("{place}: cannot start: {e}"));
        let stderr = String::from_utf8_lossy(&output.stderr);
        if !output.status.success() {
            failures.push(format!(
                "{place}: `{}` exited with {}: {}",
                recipe.command,
                output.status,
                stderr.trim()
            ));
        } else if stderr.to_lowercase().contains("warning") {
            failures.push(format!(
                "{place}: `{}` printed a warning: {}",
                recipe.command,
                stderr.trim()
            ));
        }
        ran.push(format!(
            "  {place} {:.2} s: {}",
            t0.elapsed().as_secs_f64(),
            recipe.command
        ));
    }
    finish(
        "README recipes",
        &format!(
            "{} recipes ran in {:.1} s ({plain} as they are, {scripts} from job scripts):\n{}",
            ran.len(),
            started.elapsed().as_secs_f64(),
            ran.join("\n")
        ),
        &failures,
    );
    assert!(
        plain >= 12,
        "only {plain} sh recipes found in README's Recipes section"
    );
    assert!(
        !cfg!(unix) || scripts >= 3,
        "only {scripts} job-script recipes found in README's Recipes section"
    );
}

/// README.md is the manual a new user reads first: at most 350 lines (the rest lives in
/// docs/, which it links).
#[test]
fn the_readme_stays_a_manual_of_at_most_350_lines() {
    let lines = read("README.md").lines().count();
    println!("README.md: {lines} lines");
    assert!(
        lines <= 350,
        "README.md has {lines} lines; move detail into docs/"
    );
}
