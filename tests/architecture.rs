//! The one-way house (docs/architecture.md), checked on the source text.
//!
//! Every path a file names in src/ is resolved to the file that defines it:
//! `use` statements with their groups expanded (`use crate::{a, b::{c, d}}`),
//! `super::` and `self::` paths (relative to the file's module and the inline
//! `mod tests { … }` it sits in), a child module named by its bare name, and
//! paths written inline in code (`crate::tally::Layout::new`). A name
//! re-exported by a `pub use` resolves to where it is defined, so a facade
//! `mod.rs` is not a dependency of what goes through it. On that graph:
//! - a module may name only modules that come before it in the flow
//!   (`ORDER`);
//! - no two files name each other, directly or around a circle;
//! - the writers (report/) read results and the CLI hands options on and
//!   prints results: neither reaches into the passes or the scene
//!   (`FORBIDDEN`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Upstream first. Leaves, then the device and what is built from it, the
/// passes and their tallies, the results, and the drivers on top.
const ORDER: &[&str] = &[
    "geometry",
    "spectral",
    "sampling",
    "stats",
    "polarization",
    "optics",
    "media",
    "photometry",
    "sources",
    "hash",
    "progress",
    "device",
    "error",
    "scene",
    "tally",
    "transport",
    "checkpoint",
    "plan",
    "run",
    "warnings",
    "results",
    "report",
    "sweep",
    "optimize",
    "distributed",
    "bench",
    "cli",
];

type Module = Vec<String>;

/// One source file: its module path and its text with comments and the
/// insides of string and character literals blanked (newlines kept).
struct Source {
    rel: PathBuf,
    code: Vec<char>,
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

fn module_of(rel: &Path) -> Module {
    let mut m: Module = rel
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if m.last().is_some_and(|l| l == "mod") {
        m.pop();
    }
    if m == ["lib"] {
        m.clear();
    }
    m
}

/// Comments and literal contents replaced by spaces, line breaks kept.
fn blank(text: &str) -> Vec<char> {
    let c: Vec<char> = text.chars().collect();
    let mut out = c.clone();
    let mut i = 0;
    let clear = |out: &mut Vec<char>, a: usize, b: usize| {
        for ch in &mut out[a..b.min(c.len())] {
            if *ch != '\n' {
                *ch = ' ';
            }
        }
    };
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            let e = (i..c.len()).find(|&k| c[k] == '\n').unwrap_or(c.len());
            clear(&mut out, i, e);
            i = e;
        } else if c[i] == '/' && next == Some('*') {
            let (mut depth, mut k) = (1, i + 2);
            while k < c.len() && depth > 0 {
                if c[k] == '/' && c.get(k + 1) == Some(&'*') {
                    depth += 1;
                    k += 1;
                } else if c[k] == '*' && c.get(k + 1) == Some(&'/') {
                    depth -= 1;
                    k += 1;
                }
                k += 1;
            }
            clear(&mut out, i, k);
            i = k;
        } else if c[i] == 'r'
            && (next == Some('"') || next == Some('#'))
            && (i == 0 || !is_ident(c[i - 1]))
        {
            let hashes = (i + 1..c.len()).take_while(|&k| c[k] == '#').count();
            let open = i + 1 + hashes;
            if c.get(open) != Some(&'"') {
                i += 1;
                continue;
            }
            let mut k = open + 1;
            while k < c.len() && !(c[k] == '"' && (1..=hashes).all(|h| c.get(k + h) == Some(&'#')))
            {
                k += 1;
            }
            clear(&mut out, open + 1, k);
            i = k + 1 + hashes;
        } else if c[i] == '"' {
            let mut k = i + 1;
            while k < c.len() && c[k] != '"' {
                k += if c[k] == '\\' { 2 } else { 1 };
            }
            clear(&mut out, i + 1, k);
            i = k + 1;
        } else if c[i] == '\'' {
            // A character literal ('x', '\n', '\u{..}'); otherwise a lifetime.
            let end = if next == Some('\\') {
                (i + 2..c.len()).find(|&k| c[k] == '\'')
            } else if c.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => {
                    clear(&mut out, i + 1, e);
                    i = e + 1;
                }
                None => i += 1,
            }
        } else {
            i += 1;
        }
    }
    out
}

fn is_ident(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

fn word_at(code: &[char], at: usize, w: &str) -> bool {
    let n = w.chars().count();
    at + n <= code.len()
        && code[at..at + n].iter().copied().eq(w.chars())
        && (at == 0 || !is_ident(code[at - 1]))
        && code.get(at + n).is_none_or(|&c| !is_ident(c))
}

/// Depth of inline modules (`mod tests { … }`) at each position.
fn inline_depths(code: &[char]) -> Vec<u16> {
    let mut depths = vec![0u16; code.len() + 1];
    let (mut braces, mut opened): (u32, Vec<u32>) = (0, Vec::new());
    let mut pending = false;
    let mut i = 0;
    while i < code.len() {
        if word_at(code, i, "mod") {
            pending = true;
            i += 3;
            continue;
        }
        match code[i] {
            '{' => {
                if pending {
                    opened.push(braces);
                }
                pending = false;
                braces += 1;
            }
            '}' => {
                braces = braces.saturating_sub(1);
                if opened.last() == Some(&braces) {
                    opened.pop();
                }
            }
            ';' => pending = false,
            _ => {}
        }
        depths[i] = opened.len() as u16;
        i += 1;
    }
    depths
}

/// `a::{b, c::{d, e as f}}` → a::b, a::c::d, a::c::e (renames dropped, `self`
/// in a group naming the group's prefix).
fn expand(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        return vec![tree.split(" as ").next().unwrap_or("").trim().to_string()];
    };
    let prefix = &tree[..open];
    let body = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let (mut parts, mut depth, mut cur) = (Vec::new(), 0, String::new());
    for ch in body.chars() {
        match ch {
            '{' => depth += 1,
            '}' => depth -= 1,
            _ => {}
        }
        if ch == ',' && depth == 0 {
            parts.push(std::mem::take(&mut cur));
        } else {
            cur.push(ch);
        }
    }
    parts.push(cur);
    let mut out = Vec::new();
    for p in parts.iter().filter(|p| !p.trim().is_empty()) {
        for q in expand(p) {
            if q == "self" {
                out.push(prefix.trim_end_matches("::").to_string());
            } else {
                out.push(format!("{prefix}{q}"));
            }
        }
    }
    out
}

fn segments(path: &str) -> Vec<String> {
    path.split("::")
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty() && s != "*")
        .collect()
}

/// One path a file names: where, what, and whether it is a re-export.
struct Named {
    line: usize,
    depth: u16,
    path: Vec<String>,
    public: bool,
}

fn named_paths(code: &[char]) -> Vec<Named> {
    let depths = inline_depths(code);
    let line_of = |at: usize| code[..at].iter().filter(|&&c| c == '\n').count() + 1;
    let mut out = Vec::new();
    let mut in_use = vec![false; code.len()];
    let mut i = 0;
    while i < code.len() {
        if word_at(code, i, "use") && code.get(i + 3).is_some_and(|c| c.is_whitespace()) {
            let Some(end) = (i..code.len()).find(|&k| code[k] == ';') else {
                break;
            };
            let before: String = code[i.saturating_sub(16)..i].iter().collect();
            let before = before.trim_end();
            let public =
                before.ends_with("pub") || before.ends_with(')') && before.contains("pub(");
            let tree: String = code[i + 3..end].iter().collect();
            for p in expand(&tree) {
                out.push(Named {
                    line: line_of(i),
                    depth: depths[i],
                    path: segments(&p),
                    public,
                });
            }
            in_use[i..end].iter_mut().for_each(|u| *u = true);
            i = end;
            continue;
        }
        if !in_use[i] && (word_at(code, i, "crate") || word_at(code, i, "super")) {
            // Both words are five letters long.
            if code.get(i + 5) == Some(&':') && code.get(i + 6) == Some(&':') {
                let mut k = i;
                while k < code.len() && (is_ident(code[k]) || code[k] == ':') {
                    k += 1;
                }
                let p: String = code[i..k].iter().collect();
                out.push(Named {
                    line: line_of(i),
                    depth: depths[i],
                    path: segments(&p),
                    public: false,
                });
                i = k;
                continue;
            }
        }
        i += 1;
    }
    out
}

struct House {
    files: BTreeMap<Module, Source>,
    /// Per module, the names it re-exports and the paths they stand for.
    reexports: BTreeMap<Module, BTreeMap<String, Module>>,
}

impl House {
    fn load() -> House {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut paths = Vec::new();
        rust_files(&src, &mut paths);
        let mut files = BTreeMap::new();
        for p in paths {
            let rel = p.strip_prefix(&src).unwrap().to_path_buf();
            if rel == Path::new("main.rs") {
                continue;
            }
            let code = blank(&std::fs::read_to_string(&p).unwrap());
            let module = module_of(&rel);
            files.insert(module, Source { rel, code });
        }
        let mut house = House {
            files,
            reexports: BTreeMap::new(),
        };
        let mut reexports = BTreeMap::new();
        for (m, s) in &house.files {
            for n in named_paths(&s.code).into_iter().filter(|n| n.public) {
                if let (Some(last), Some(abs)) =
                    (n.path.last(), house.absolute(m, &n.path, n.depth))
                {
                    reexports
                        .entry(m.clone())
                        .or_insert_with(BTreeMap::new)
                        .insert(last.clone(), abs);
                }
            }
        }
        house.reexports = reexports;
        house
    }

    fn is_child(&self, m: &Module, name: &str) -> bool {
        let mut c = m.clone();
        c.push(name.to_string());
        self.files.contains_key(&c)
    }

    /// The crate-absolute path of `path` named in module `m` at inline depth
    /// `depth`; None for external crates and for what stays in the file.
    fn absolute(&self, m: &Module, path: &[String], depth: u16) -> Option<Module> {
        let first = path.first()?;
        if first == "crate" {
            return Some(path[1..].to_vec());
        }
        if first == "super" || first == "self" {
            let ups = path.iter().take_while(|s| *s == "super").count();
            let rest: Vec<String> = path
                .iter()
                .skip_while(|s| *s == "super" || *s == "self")
                .cloned()
                .collect();
            let depth = usize::from(depth);
            if ups < depth {
                return None;
            }
            let above = ups - depth;
            let mut base = m[..m.len().checked_sub(above)?].to_vec();
            base.extend(rest);
            return Some(base);
        }
        if depth == 0 && self.is_child(m, first) {
            let mut base = m.clone();
            base.extend(path.iter().cloned());
            return Some(base);
        }
        None
    }

    /// The file that defines what `path` names, following re-exports.
    fn resolve(&self, path: &[String], hops: u32) -> Option<Module> {
        for k in (0..=path.len()).rev() {
            let m: Module = path[..k].to_vec();
            if !self.files.contains_key(&m) {
                continue;
            }
            if let Some(item) = path.get(k) {
                if let Some(to) = self.reexports.get(&m).and_then(|r| r.get(item)) {
                    if hops < 8 {
                        let mut p = to.clone();
                        p.extend(path[k + 1..].iter().cloned());
                        return self.resolve(&p, hops + 1);
                    }
                }
            }
            return Some(m);
        }
        None
    }

    /// Every file each file names (its own excepted), with the first line.
    fn edges(&self) -> BTreeMap<Module, BTreeMap<Module, usize>> {
        let mut out: BTreeMap<Module, BTreeMap<Module, usize>> = BTreeMap::new();
        for (m, s) in &self.files {
            for n in named_paths(&s.code) {
                let Some(abs) = self.absolute(m, &n.path, n.depth) else {
                    continue;
                };
                let Some(to) = self.resolve(&abs, 0) else {
                    continue;
                };
                if &to != m && !to.is_empty() {
                    let e = out
                        .entry(m.clone())
                        .or_default()
                        .entry(to)
                        .or_insert(n.line);
                    *e = (*e).min(n.line);
                }
            }
        }
        out
    }

    fn name(&self, m: &Module) -> String {
        format!("src/{}", self.files[m].rel.display())
    }
}

fn rank(top: &str) -> Option<usize> {
    ORDER.iter().position(|o| *o == top)
}

#[test]
fn imports_follow_the_flow() {
    let house = House::load();
    let edges = house.edges();
    let mut wrong = Vec::new();
    let mut checked = 0;
    for m in house.files.keys().filter(|m| !m.is_empty()) {
        let Some(me) = rank(&m[0]) else {
            wrong.push(format!(
                "{}: module {:?} is not in the declared order (tests/architecture.rs)",
                house.name(m),
                m[0]
            ));
            continue;
        };
        for (to, line) in edges.get(m).into_iter().flatten() {
            if to[0] == m[0] {
                continue;
            }
            checked += 1;
            if !rank(&to[0]).is_some_and(|them| them < me) {
                wrong.push(format!(
                    "{}:{line}: {} names {}, which is not upstream of it",
                    house.name(m),
                    m[0],
                    house.name(to)
                ));
            }
        }
    }
    assert!(checked > 300, "only {checked} imports between modules seen");
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// Strongly connected components of more than one file (Tarjan).
fn circles(edges: &BTreeMap<Module, BTreeMap<Module, usize>>, all: &[Module]) -> Vec<Vec<Module>> {
    struct T<'a> {
        edges: &'a BTreeMap<Module, BTreeMap<Module, usize>>,
        index: BTreeMap<Module, usize>,
        low: BTreeMap<Module, usize>,
        stack: Vec<Module>,
        on: BTreeSet<Module>,
        out: Vec<Vec<Module>>,
    }
    fn visit(t: &mut T, v: &Module) {
        let i = t.index.len();
        t.index.insert(v.clone(), i);
        t.low.insert(v.clone(), i);
        t.stack.push(v.clone());
        t.on.insert(v.clone());
        let next: Vec<Module> = t
            .edges
            .get(v)
            .map(|e| e.keys().cloned().collect())
            .unwrap_or_default();
        for w in &next {
            if !t.index.contains_key(w) {
                visit(t, w);
                let l = t.low[v].min(t.low[w]);
                t.low.insert(v.clone(), l);
            } else if t.on.contains(w) {
                let l = t.low[v].min(t.index[w]);
                t.low.insert(v.clone(), l);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(&w);
                let done = &w == v;
                comp.push(w);
                if done {
                    break;
                }
            }
            if comp.len() > 1 {
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in all {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

#[test]
fn no_two_files_name_each_other() {
    let house = House::load();
    let edges = house.edges();
    let total: usize = edges.values().map(|e| e.len()).sum();
    assert!(total > 600, "only {total} imports between files seen");
    let all: Vec<Module> = house.files.keys().cloned().collect();
    let mut wrong = Vec::new();
    for comp in circles(&edges, &all) {
        let set: BTreeSet<&Module> = comp.iter().collect();
        let mut lines = Vec::new();
        for a in &comp {
            for (b, line) in edges.get(a).into_iter().flatten() {
                if set.contains(b) {
                    lines.push(format!(
                        "  {}:{line} names {}",
                        house.name(a),
                        house.name(b)
                    ));
                }
            }
        }
        lines.sort();
        wrong.push(format!(
            "a circle of {} files:\n{}",
            comp.len(),
            lines.join("\n")
        ));
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The checker sees what a line scan missed: a grouped import, a `super::`
/// path and a path written inline, and it follows a re-export to its file.
#[test]
fn the_checker_sees_grouped_and_relative_paths() {
    let code = blank(
        "use crate::{a::{b, c as d}, e};\nfn f() { super::g::h(); let s = \"crate::x\"; }\n// crate::y\nmod tests { use super::*; use super::super::k; }\n",
    );
    let n = named_paths(&code);
    let paths: Vec<(usize, u16, String)> = n
        .iter()
        .map(|n| (n.line, n.depth, n.path.join("::")))
        .collect();
    assert_eq!(
        paths,
        [
            (1, 0, "crate::a::b".to_string()),
            (1, 0, "crate::a::c".to_string()),
            (1, 0, "crate::e".to_string()),
            (2, 0, "super::g::h".to_string()),
            (4, 1, "super".to_string()),
            (4, 1, "super::super::k".to_string()),
        ]
    );
    let house = House::load();
    // tally/mod.rs re-exports Layout from tally/layout.rs.
    let to = house.resolve(&segments("tally::Layout"), 0);
    assert_eq!(to, Some(vec!["tally".to_string(), "layout".to_string()]));
    // `use super::*` in a file's tests stays in the file.
    let m = vec!["tally".to_string(), "layout".to_string()];
    assert_eq!(house.absolute(&m, &segments("super"), 1), Some(m.clone()));
    assert_eq!(
        house.absolute(&m, &segments("super::super::k"), 1),
        Some(vec!["tally".to_string(), "k".to_string()])
    );
}

/// The circle finder on a small graph: a → b → c → a is one circle, d → a
/// stands outside it.
#[test]
fn a_circle_is_found() {
    let m = |s: &str| vec![s.to_string()];
    let mut edges: BTreeMap<Module, BTreeMap<Module, usize>> = BTreeMap::new();
    for (a, b) in [("a", "b"), ("b", "c"), ("c", "a"), ("d", "a")] {
        edges.entry(m(a)).or_default().insert(m(b), 1);
    }
    let all: Vec<Module> = ["a", "b", "c", "d"].iter().map(|s| m(s)).collect();
    let mut found = circles(&edges, &all);
    assert_eq!(found.len(), 1);
    found[0].sort();
    assert_eq!(found[0], vec![m("a"), m("b"), m("c")]);
}

/// Every `fn` with a body: its name, first line and length in lines (from
/// the `fn` to its closing brace).
fn function_lengths(code: &[char]) -> Vec<(String, usize, usize)> {
    let line_of = |at: usize| code[..at].iter().filter(|&&c| c == '\n').count() + 1;
    let mut out = Vec::new();
    for at in 0..code.len() {
        if !word_at(code, at, "fn") {
            continue;
        }
        let name: String = code[at + 2..]
            .iter()
            .skip_while(|c| c.is_whitespace())
            .take_while(|&&c| is_ident(c))
            .collect();
        if name.is_empty() {
            continue; // `fn(` in a type
        }
        // The body opens at the first `{` outside the signature's brackets;
        // a `;` first is a declaration without a body.
        let mut depth = 0i32;
        let mut open = None;
        for (k, &c) in code.iter().enumerate().skip(at) {
            match c {
                '(' | '[' | '<' => depth += 1,
                ')' | ']' | '>' => depth -= 1,
                '{' if depth <= 0 => {
                    open = Some(k);
                    break;
                }
                ';' if depth <= 0 => break,
                _ => {}
            }
        }
        let Some(open) = open else { continue };
        let mut braces = 0;
        let close = (open..code.len()).find(|&k| {
            match code[k] {
                '{' => braces += 1,
                '}' => braces -= 1,
                _ => {}
            }
            braces == 0
        });
        if let Some(close) = close {
            out.push((name, line_of(at), line_of(close) - line_of(at) + 1));
        }
    }
    out
}

/// Rooms stay small enough to read: no file over 700 lines, no function
/// over 150 (docs/architecture.md).
#[test]
fn files_and_functions_stay_small() {
    let house = House::load();
    let mut wrong = Vec::new();
    let mut functions = 0;
    for (m, s) in &house.files {
        let lines = s.code.iter().filter(|&&c| c == '\n').count();
        if lines > 700 {
            wrong.push(format!("{}: {lines} lines (at most 700)", house.name(m)));
        }
        for (name, line, len) in function_lengths(&s.code) {
            functions += 1;
            if len > 150 {
                wrong.push(format!(
                    "{}:{line}: fn {name} is {len} lines (at most 150)",
                    house.name(m)
                ));
            }
        }
    }
    assert!(functions > 1000, "only {functions} functions seen");
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The length counter on a small text: a signature over several lines, a
/// nested function, a declaration without a body.
#[test]
fn function_lengths_are_counted_from_fn_to_its_brace() {
    let code = blank(
        "fn a(\n    x: u32,\n) -> Vec<u8> {\n    fn b() {}\n    vec![]\n}\ntrait T { fn c(&self); }\n",
    );
    assert_eq!(
        function_lengths(&code),
        [("a".to_string(), 1, 6), ("b".to_string(), 4, 1)]
    );
}

/// What a writer or the command line may not reach into, whatever the flow
/// order allows: report/ reads results (and the device's definitions), the
/// CLI hands options to the plan and the run and prints results.
const FORBIDDEN: &[(&str, &[&str])] = &[
    (
        "report",
        &[
            "tally",
            "transport",
            "run",
            "scene",
            "sources",
            "media",
            "optics",
            "sampling",
        ],
    ),
    ("cli", &["tally", "transport", "scene"]),
];

#[test]
fn writers_read_results_and_the_cli_reads_the_plan() {
    let house = House::load();
    let edges = house.edges();
    let mut wrong = Vec::new();
    for (from, banned) in FORBIDDEN {
        for (m, to) in edges
            .iter()
            .filter(|(m, _)| m.first().is_some_and(|t| t == from))
        {
            for (t, line) in to {
                if banned.contains(&t[0].as_str()) {
                    wrong.push(format!(
                        "{}:{line}: {from} names {}",
                        house.name(m),
                        house.name(t)
                    ));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
