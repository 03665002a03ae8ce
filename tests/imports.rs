//! The crate's files keep to their layers: in `src/spline` and `src/formats` no file imports (through any chain of `use`s) a file that imports it back, and no source writes USD through openusd's path APIs.
//!
//! Each `use` is resolved to the file that defines what it names: a path is followed through
//! module files (`super::`, `crate::`, `self::`), and where it names an item a `mod.rs` re-exports
//! (`pub use`), on to the file the re-export names. A `mod.rs` that only declares and re-exports its
//! files then stands above them, and a ring of files (`flatten.rs` → `reference.rs` →
//! `flatten.rs`) is a failure that names it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Module = Vec<String>;

/// Every `.rs` file under `src/`, by its module path (`["spline", "eval"]`; `[]` for `lib.rs`).
fn modules(src: &Path) -> BTreeMap<Module, PathBuf> {
    let mut out = BTreeMap::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(src).unwrap().with_extension("");
                let mut module: Module = rel.iter().map(|c| c.to_string_lossy().into()).collect();
                if module.last().is_some_and(|m| m == "mod" || m == "lib") {
                    module.pop();
                }
                out.insert(module, path);
            }
        }
    }
    out
}

/// The code of a file without its comments (doc comments name other modules in links only).
fn code(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The paths of every `use` in `code`, braces expanded (`a::{b, c::d}` is `a::b` and `a::c::d`),
/// with whether the `use` is `pub` (a re-export).
fn uses(code: &str) -> Vec<(bool, Vec<String>)> {
    fn expand(prefix: &[String], tree: &str, out: &mut Vec<Vec<String>>) {
        let Some(open) = tree.find('{') else {
            let mut path = prefix.to_vec();
            let tree = tree.split(" as ").next().unwrap_or(tree);
            path.extend(tree.split("::").filter(|s| !s.is_empty()).map(String::from));
            out.push(path);
            return;
        };
        let mut head = prefix.to_vec();
        head.extend(
            tree[..open]
                .split("::")
                .filter(|s| !s.is_empty())
                .map(String::from),
        );
        let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let (mut depth, mut start) = (0, 0);
        for (i, c) in inner.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    expand(&head, inner[start..i].trim(), out);
                    start = i + 1;
                }
                _ => {}
            }
        }
        if !inner[start..].trim().is_empty() {
            expand(&head, inner[start..].trim(), out);
        }
    }
    let mut out = Vec::new();
    // A `use` ends its chunk; it starts a statement: after nothing, a visibility, an attribute or
    // a brace.
    for s in code.split(';') {
        let starts = |at: usize| {
            let before = s[..at].trim_end();
            let word = at == 0 || s[..at].ends_with(char::is_whitespace);
            let public =
                before.ends_with("pub") || before.ends_with(')') && before.contains("pub(");
            let statement = before.is_empty() || before.ends_with([']', '{', '}']);
            (word && (statement || public)).then_some(public)
        };
        let Some((at, public)) = s
            .rmatch_indices("use ")
            .find_map(|(at, _)| starts(at).map(|p| (at, p)))
        else {
            continue;
        };
        // One space at most, and none beside the punctuation of a use tree.
        let mut tree = s[at + 4..].split_whitespace().collect::<Vec<_>>().join(" ");
        for p in ["::", "{", "}", ","] {
            tree = tree
                .replace(&format!(" {p}"), p)
                .replace(&format!("{p} "), p);
        }
        // A `use` tree is paths, braces, commas, globs and `as`: anything else was a word "use" in
        // some other statement (a string, say).
        let tree_chars = |c: char| c.is_alphanumeric() || "_:{},* ".contains(c);
        let balanced = tree.matches('{').count() == tree.matches('}').count();
        if tree.is_empty() || !balanced || !tree.chars().all(tree_chars) {
            continue;
        }
        let mut paths = Vec::new();
        expand(&[], &tree, &mut paths);
        out.extend(paths.into_iter().map(|p| (public, p)));
    }
    out
}

/// `path` as written in `module` made absolute (`super` is the module's parent, a bare path one
/// of its children or another crate's, which then resolves to the module itself); `None` for a
/// glob (a test module's `use super::*`).
fn absolute(module: &Module, path: &[String]) -> Option<Vec<String>> {
    let mut base = module.clone();
    let mut rest = path;
    match path.first()?.as_str() {
        "crate" => {
            base.clear();
            rest = &path[1..];
        }
        "self" => rest = &path[1..],
        _ => {}
    }
    while rest.first().is_some_and(|s| s == "super") {
        base.pop()?;
        rest = &rest[1..];
    }
    if rest.last().is_some_and(|s| s == "*") {
        return None;
    }
    base.extend(rest.iter().filter(|s| *s != "self").cloned());
    Some(base)
}

/// The file that defines what `path` names: the deepest module file on it, followed through that
/// module's re-export of the next name.
fn resolve(
    files: &BTreeMap<Module, PathBuf>,
    reexports: &BTreeMap<(Module, String), Vec<String>>,
    path: &[String],
    depth: usize,
) -> Option<Module> {
    (0..=path.len()).rev().find_map(|n| {
        let module = path[..n].to_vec();
        files.get(&module)?;
        if let Some(next) = path.get(n)
            && depth < 8
            && let Some(target) = reexports.get(&(module.clone(), next.clone()))
        {
            let mut full = target.clone();
            full.extend(path[n + 1..].iter().cloned());
            if let Some(m) = resolve(files, reexports, &full, depth + 1) {
                return Some(m);
            }
        }
        Some(module)
    })
}

#[test]
fn the_cpu_layers_have_no_import_circles() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let files = modules(&src);
    let parsed: BTreeMap<Module, Vec<(bool, Vec<String>)>> = files
        .iter()
        .map(|(m, p)| (m.clone(), uses(&code(p))))
        .collect();
    let mut reexports = BTreeMap::new();
    for (m, list) in &parsed {
        for (public, path) in list {
            if let (true, Some(abs)) = (*public, absolute(m, path)) {
                reexports.insert((m.clone(), path.last().unwrap().clone()), abs);
            }
        }
    }
    let mut edges: BTreeMap<Module, BTreeSet<Module>> = BTreeMap::new();
    for (m, list) in &parsed {
        for (_, path) in list {
            let to = absolute(m, path).and_then(|abs| resolve(&files, &reexports, &abs, 0));
            if let Some(to) = to.filter(|to| to != m) {
                edges.entry(m.clone()).or_default().insert(to);
            }
        }
    }
    // The layers checked: every file of `spline` and `formats`, and what they reach.
    let checked = |m: &Module| m.first().is_some_and(|f| f == "spline" || f == "formats");
    let name = |m: &Module| m.join("/");
    let mut circles = Vec::new();
    for start in files.keys().filter(|m| checked(m)) {
        // A path from one of `start`'s imports back to `start`, by breadth-first search.
        let mut seen: BTreeMap<Module, Module> = BTreeMap::new();
        let mut queue: Vec<Module> = edges.get(start).into_iter().flatten().cloned().collect();
        for q in &queue {
            seen.insert(q.clone(), start.clone());
        }
        while let Some(m) = (!queue.is_empty()).then(|| queue.remove(0)) {
            if m == *start {
                let mut ring = vec![name(start)];
                let mut at = seen[start].clone();
                while at != *start {
                    ring.push(name(&at));
                    at = seen[&at].clone();
                }
                ring.push(name(start));
                ring.reverse();
                circles.push(ring.join(" → "));
                break;
            }
            for next in edges.get(&m).into_iter().flatten() {
                if !seen.contains_key(next) {
                    seen.insert(next.clone(), m.clone());
                    queue.push(next.clone());
                }
            }
        }
    }
    assert!(
        circles.is_empty(),
        "import circles:\n{}",
        circles.join("\n")
    );
    // The check sees the imports it is about: the layers' files do import one another.
    let spline_eval = vec!["spline".to_string(), "eval".to_string()];
    let flatten = vec!["spline".to_string(), "flatten".to_string()];
    assert!(
        edges[&flatten].contains(&spline_eval),
        "{:?}",
        edges[&flatten]
    );
    let knot_file = vec!["formats".to_string(), "knot_file".to_string()];
    assert!(edges[&knot_file].len() >= 4, "{:?}", edges[&knot_file]);
}

/// The resolver on a ring it must find: two files that import each other through their parent's
/// re-exports.
#[test]
fn a_ring_through_re_exports_is_seen() {
    let m = |s: &str| s.split('/').map(String::from).collect::<Module>();
    let files: BTreeMap<Module, PathBuf> = ["a", "a/b", "a/c"]
        .iter()
        .map(|s| (m(s), PathBuf::from(s)))
        .collect();
    let parent = uses("mod b; mod c; pub use b::{B, other::Thing}; pub use c::C;");
    let mut reexports = BTreeMap::new();
    for (public, path) in &parent {
        assert!(*public);
        let abs = absolute(&m("a"), path).unwrap();
        reexports.insert((m("a"), path.last().unwrap().clone()), abs);
    }
    let b_uses = uses("use crate::a::C;\nuse super::{self as parent, B};\nfn f() {}");
    let to: Vec<Module> = b_uses
        .iter()
        .filter_map(|(_, p)| absolute(&m("a/b"), p))
        .filter_map(|abs| resolve(&files, &reexports, &abs, 0))
        .collect();
    // `C` through the parent's re-export is `c`'s; `super::self` the parent itself.
    assert_eq!(to, vec![m("a/c"), m("a"), m("a/b")], "{to:?}");
    // And a real ring is reported by the main test's search: here `b` reaches `c` and the parent.
}

/// Every `.rs` file under `dir`, recursively.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    out
}

/// The vendored openusd's save-to-path APIs (`Layer::export`, `Layer::save`,
/// `CrateWriter::write_to_file`) create their final path with `File::create`, so a failed write
/// would leave a truncated file where the user's was. matspline writes stages to bytes
/// (`formats::usd::stage`) and the command line writes those through its temporary-then-rename
/// `-o`: no library or command-line source may call those APIs.
#[test]
fn no_source_writes_usd_through_openusds_file_apis() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut dirs = vec![root.join("src")];
    for krate in std::fs::read_dir(root.join("crates")).unwrap() {
        dirs.push(krate.unwrap().path().join("src"));
    }
    let mut found = Vec::new();
    for file in dirs
        .iter()
        .filter(|d| d.is_dir())
        .flat_map(|d| rust_files(d))
    {
        let text = std::fs::read_to_string(&file).unwrap();
        for (n, line) in text.lines().enumerate() {
            if ["write_to_file(", ".export(", ".save()"]
                .iter()
                .any(|api| line.contains(api))
            {
                found.push(format!("{}:{}: {}", file.display(), n + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "openusd's path writers called:\n{}",
        found.join("\n")
    );
}
