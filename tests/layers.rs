//! The library's modules import each other without cycles, and every layer
//! imports only from the layers below it (docs/architecture.md).
//!
//! The imports are read from the sources: every `use` declaration (its tree
//! expanded) and every path written inline in code (`crate::a::b::f(…)`,
//! `super::x`), with comments and string literals stripped first, so a doc
//! link or a message naming a module is not an import. Each path resolves to
//! the deepest module it names; `mod x;` declarations are not imports.
//! The command line (`src/main.rs`, `src/cli/`) is another crate over the
//! library and is not part of the graph.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first: a module may import from its own layer's
/// modules and from the layers before it. A module belongs to the longest
/// prefix listed. `time::scheme` (the weights of a time scheme, a value)
/// sits below the water, whose operator is factored for those weights;
/// the rest of `time` (what is fixed for a run, the step) above it.
const LAYERS: [&str; 11] = [
    "config",
    "numerics",
    "structure",
    "time::scheme",
    "water",
    "plan",
    "time",
    "observe",
    "archive",
    "tools",
    "",
];

/// Library sources: (module path, text).
fn library_sources() -> Vec<(String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    let mut out = Vec::new();
    for f in files {
        let rel = f
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if rel == "main.rs" || rel.starts_with("cli/") || rel.starts_with("bin/") {
            continue;
        }
        out.push((module_of(&rel), std::fs::read_to_string(&f).unwrap()));
    }
    out
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// `lib.rs` → ``, `a/mod.rs` → `a`, `a/b.rs` → `a::b`.
fn module_of(rel: &str) -> String {
    let rel = rel.trim_end_matches(".rs");
    let rel = rel.strip_suffix("/mod").unwrap_or(rel);
    if rel == "lib" {
        String::new()
    } else {
        rel.replace('/', "::")
    }
}

/// The code without comments, string literals and character literals
/// (each replaced by a space, so tokens stay apart).
fn strip(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if c == 'r' && (next == Some('"') || next == Some('#')) && !ident_before(&b, i) {
            // r"…", r#"…"#: find the hashes, then the matching close.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            'raw: while j < b.len() {
                if b[j] == '"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break 'raw;
                }
                j += 1;
            }
            i = j;
            out.push(' ');
        } else if c == '"' {
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push(' ');
        } else if c == '\'' {
            // A character literal ('a', '\n', '\u{1F}') or a lifetime ('a).
            if next == Some('\\') {
                let mut j = i + 2;
                while j < b.len() && b[j] != '\'' {
                    j += 1;
                }
                i = j + 1;
                out.push(' ');
            } else if b.get(i + 2) == Some(&'\'') {
                i += 3;
                out.push(' ');
            } else {
                out.push(c);
                i += 1;
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident_before(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

/// Every path a `use` declaration names, its braces expanded
/// (`use a::{b, c::{d, e}}` → a::b, a::c::d, a::c::e).
fn use_paths(tree: &str) -> Vec<Vec<String>> {
    fn expand(prefix: &[String], tree: &str, out: &mut Vec<Vec<String>>) {
        let tree = tree.trim();
        if tree.is_empty() {
            return;
        }
        // Split off a leading path up to a top-level `{`.
        if let Some(open) = top_level_brace(tree) {
            let head: Vec<String> = segments(&tree[..open]);
            let inner = &tree[open + 1..tree.rfind('}').expect("closing brace")];
            let mut p = prefix.to_vec();
            p.extend(head);
            for part in split_top_level(inner) {
                expand(&p, part, out);
            }
        } else {
            let mut p = prefix.to_vec();
            let path = tree.split(" as ").next().unwrap();
            p.extend(segments(path));
            // `a::b::self` is `a::b`; a glob names the module itself.
            while p.last().is_some_and(|s| s == "self" || s == "*") {
                p.pop();
            }
            out.push(p);
        }
    }
    let mut out = Vec::new();
    expand(&[], tree, &mut out);
    out
}

fn segments(path: &str) -> Vec<String> {
    path.split("::")
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

fn top_level_brace(s: &str) -> Option<usize> {
    s.find('{')
}

fn split_top_level(s: &str) -> Vec<&str> {
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in s.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&s[start..]);
    parts
}

/// The paths of one module's code: `use` trees and inline `crate::`,
/// `super::` and `self::` paths.
fn paths_in(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let toks: Vec<char> = code.chars().collect();
    let text: String = toks.iter().collect();
    // `use …;` declarations (also `pub use`, `pub(crate) use`).
    let mut rest = text.as_str();
    let mut consumed = String::new();
    while let Some(i) = find_keyword(rest, "use") {
        let after = &rest[i + 3..];
        let end = after.find(';').expect("use ends with ;");
        out.extend(use_paths(&after[..end]));
        consumed.push_str(&rest[..i]);
        consumed.push(' ');
        rest = &after[end + 1..];
    }
    consumed.push_str(rest);
    // Inline paths in what is left.
    for root in ["crate", "super", "self"] {
        let mut s = consumed.as_str();
        while let Some(i) = find_keyword(s, root) {
            let tail = &s[i..];
            let path: String = tail
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            if path.starts_with(&format!("{root}::")) {
                out.push(segments(&path));
            }
            s = &s[i + root.len()..];
        }
    }
    out
}

/// The next occurrence of `word` as a whole word.
fn find_keyword(s: &str, word: &str) -> Option<usize> {
    let mut from = 0;
    while let Some(i) = s[from..].find(word) {
        let at = from + i;
        let before = s[..at].chars().next_back();
        let after = s[at + word.len()..].chars().next();
        let boundary = |c: Option<char>| c.is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
        if boundary(before) && boundary(after) {
            return Some(at);
        }
        from = at + word.len();
    }
    None
}

/// The module a path from `module` names: the deepest known module that
/// prefixes it; None for another crate's path.
fn resolve(module: &str, path: &[String], known: &BTreeSet<String>) -> Option<String> {
    let here: Vec<String> = segments(module);
    let mut abs: Vec<String> = match path.first().map(String::as_str) {
        Some("crate") => path[1..].to_vec(),
        Some("super") => {
            let mut base = here.clone();
            let mut k = 0;
            while path.get(k).map(String::as_str) == Some("super") {
                base.pop();
                k += 1;
            }
            base.extend_from_slice(&path[k..]);
            base
        }
        Some("self") => {
            let mut base = here.clone();
            base.extend_from_slice(&path[1..]);
            base
        }
        Some(first) => {
            // A path relative to this module's children (`use parse::x`).
            let mut child = here.clone();
            child.push(first.to_string());
            if known.contains(&child.join("::")) {
                let mut base = here.clone();
                base.extend_from_slice(path);
                base
            } else {
                return None;
            }
        }
        None => return None,
    };
    while !abs.is_empty() && !known.contains(&abs.join("::")) {
        abs.pop();
    }
    Some(abs.join("::"))
}

/// module → the modules it imports.
fn import_graph(sources: &[(String, String)]) -> BTreeMap<String, BTreeSet<String>> {
    let known: BTreeSet<String> = sources.iter().map(|(m, _)| m.clone()).collect();
    let mut graph = BTreeMap::new();
    for (m, text) in sources {
        let code = strip(text);
        // An inline `mod tests { … }` is scanned as `m::tests`, so that its
        // `super::` is `m`; its imports are `m`'s.
        let (outer, inner) = inline_modules(&code);
        let mut paths: Vec<(String, Vec<String>)> = paths_in(&outer)
            .into_iter()
            .map(|p| (m.clone(), p))
            .collect();
        for (name, body) in inner {
            let nested = format!("{m}::{name}");
            paths.extend(paths_in(&body).into_iter().map(|p| (nested.clone(), p)));
        }
        let targets: BTreeSet<String> = paths
            .iter()
            .filter_map(|(from, p)| resolve(from, p, &known))
            .filter(|t| t != m)
            .collect();
        graph.insert(m.clone(), targets);
    }
    graph
}

/// Splits `mod name { … }` blocks (one level) out of a module's code: the
/// code without them, and each block's name and body.
fn inline_modules(code: &str) -> (String, Vec<(String, String)>) {
    let mut outer = String::new();
    let mut inner = Vec::new();
    let mut rest = code;
    while let Some(i) = find_keyword(rest, "mod") {
        let after = &rest[i + 3..];
        let name: String = after
            .trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let tail = after.trim_start()[name.len()..].trim_start();
        if name.is_empty() || !tail.starts_with('{') {
            // `mod x;` or something else: keep it and go on.
            outer.push_str(&rest[..i + 3]);
            rest = after;
            continue;
        }
        let open = rest.len() - tail.len();
        let mut depth = 0usize;
        let mut close = rest.len();
        for (k, c) in rest[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        close = open + k;
                        break;
                    }
                }
                _ => {}
            }
        }
        outer.push_str(&rest[..i]);
        inner.push((name, rest[open + 1..close].to_string()));
        rest = &rest[(close + 1).min(rest.len())..];
    }
    outer.push_str(rest);
    (outer, inner)
}

/// Every import cycle, each as the modules around it.
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Tarjan's strongly connected components; a component of more than one
    // module holds a cycle.
    struct T<'g> {
        g: &'g BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        on: BTreeSet<&'g str>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    impl<'g> T<'g> {
        fn visit(&mut self, v: &'g str) {
            self.index.insert(v, self.next);
            self.low.insert(v, self.next);
            self.next += 1;
            self.stack.push(v);
            self.on.insert(v);
            for w in self.g.get(v).into_iter().flatten() {
                let w = w.as_str();
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let l = self.low[w].min(self.low[v]);
                    self.low.insert(v, l);
                } else if self.on.contains(w) {
                    let l = self.index[w].min(self.low[v]);
                    self.low.insert(v, l);
                }
            }
            if self.low[v] == self.index[v] {
                let mut comp = Vec::new();
                loop {
                    let w = self.stack.pop().unwrap();
                    self.on.remove(w);
                    comp.push(w.to_string());
                    if w == v {
                        break;
                    }
                }
                if comp.len() > 1 {
                    comp.sort();
                    self.out.push(comp);
                }
            }
        }
    }
    let mut t = T {
        g: graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !t.index.contains_key(v.as_str()) {
            t.visit(v);
        }
    }
    t.out
}

/// The layer of a module: the index in [`LAYERS`] of its longest prefix.
fn layer(module: &str) -> usize {
    let prefix = |p: &str| p.is_empty() || module == p || module.starts_with(&format!("{p}::"));
    LAYERS
        .iter()
        .enumerate()
        .filter(|(_, p)| prefix(p))
        .max_by_key(|(_, p)| p.len())
        .map(|(i, _)| i)
        .unwrap()
}

/// Imports from a lower layer to a higher one: (from, to).
fn upward(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (m, targets) in graph {
        for t in targets {
            if layer(t) > layer(m) {
                out.push((m.clone(), t.clone()));
            }
        }
    }
    out
}

#[test]
fn the_library_has_no_import_cycle_and_its_layers_point_down() {
    let sources = library_sources();
    let graph = import_graph(&sources);
    let edges: usize = graph.values().map(BTreeSet::len).sum();
    println!("{} modules, {edges} imports between them", graph.len());
    // The graph is not empty by accident: the stepper does import the water.
    assert!(
        graph["time::stepper"].contains("water"),
        "{:?}",
        graph["time::stepper"]
    );
    assert!(graph.len() > 40 && edges > 100);
    let c = cycles(&graph);
    assert!(c.is_empty(), "import cycles: {c:?}");
    let up = upward(&graph);
    assert!(
        up.is_empty(),
        "imports from a lower layer to a higher one (layers, lowest first: {LAYERS:?}): {up:?}"
    );
    // Every module is in a layer, and config (the ground) imports nothing of
    // the crate.
    assert!(
        graph["config"].iter().all(|t| t.starts_with("config")),
        "{:?}",
        graph["config"]
    );
}

/// The checker itself finds a cycle through a parent's re-export, an upward
/// import written inline, and ignores comments and strings.
#[test]
fn the_checker_sees_cycles_and_upward_imports() {
    let src = |m: &str, t: &str| (m.to_string(), t.to_string());
    let sources = vec![
        src(
            "",
            "pub mod config; pub mod water; pub mod observe; pub mod tools;",
        ),
        src(
            "config",
            "//! links [`crate::water`]\nconst S: &str = \"crate::water::x\";",
        ),
        src("water", "pub mod a; pub mod b; pub use a::X;"),
        src(
            "water::a",
            "use crate::water::X as Y; fn f() { super::b::g(); }",
        ),
        src(
            "water::b",
            "pub fn g() { let _ = crate::observe::run::h(); }",
        ),
        src("observe", "pub mod run;"),
        src(
            "observe::run",
            "pub fn h() -> char { '\\'' }\n#[cfg(test)] mod tests { use super::*; }",
        ),
        src("tools", "use crate::{config::Config, water::{a::X, b}};"),
    ];
    let graph = import_graph(&sources);
    assert!(graph["config"].is_empty(), "{:?}", graph["config"]);
    assert!(
        graph["observe::run"].is_empty(),
        "{:?}",
        graph["observe::run"]
    );
    assert_eq!(
        graph["tools"],
        ["config", "water::a", "water::b"].map(String::from).into()
    );
    assert_eq!(
        cycles(&graph),
        vec![vec!["water".to_string(), "water::a".to_string()]]
    );
    assert_eq!(
        upward(&graph),
        vec![("water::b".to_string(), "observe::run".to_string())]
    );
}
