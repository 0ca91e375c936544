//! No two files of a crate import each other, directly or round a circle (ARCHITECTURE.md:
//! dependencies point down). Every crate's `src/` is read with `syn`; a file depends on
//! the file each of its `crate::`, `super::`, `self::` and child-module paths (in `use`
//! items and in code) names, a directory module's re-exports (`pub use`) followed to the file that
//! defines the name. `mod` declarations are structure, not dependencies, and
//! `#[cfg(test)]` items are left out: a test may reach anywhere.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use syn::visit::Visit;

/// A module path from the crate root (`[]` is lib.rs or main.rs).
type ModPath = Vec<String>;

/// One source file: its module path, whether it is a directory module (lib.rs, main.rs,
/// mod.rs, whose children are below it), its re-exports and the paths it uses.
struct File {
    rel: String,
    module: ModPath,
    dir: bool,
    /// Re-exported name -> the path it comes from (`pub use a::B as C`: C -> a::B).
    reexports: BTreeMap<String, Vec<String>>,
    /// Paths used, as written (those that lead to no file of the crate are dropped later).
    uses: Vec<Vec<String>>,
}

fn is_test(attrs: &[syn::Attribute]) -> bool {
    attrs
        .iter()
        .any(|a| a.path().is_ident("cfg") && a.meta.require_list().is_ok_and(|l| l.tokens.to_string().contains("test")))
}

/// Collects every path of a file outside `#[cfg(test)]` items.
#[derive(Default)]
struct Paths {
    uses: Vec<Vec<String>>,
    reexports: BTreeMap<String, Vec<String>>,
}

fn flatten(tree: &syn::UseTree, prefix: &mut Vec<String>, out: &mut Vec<(Vec<String>, Option<String>)>) {
    match tree {
        syn::UseTree::Path(p) => {
            prefix.push(p.ident.to_string());
            flatten(&p.tree, prefix, out);
            prefix.pop();
        }
        syn::UseTree::Name(n) => {
            let name = n.ident.to_string();
            let mut full = prefix.clone();
            if name != "self" {
                full.push(name.clone());
            }
            let alias = if name == "self" { prefix.last().cloned() } else { Some(name) };
            out.push((full, alias));
        }
        syn::UseTree::Rename(r) => {
            let mut full = prefix.clone();
            full.push(r.ident.to_string());
            out.push((full, Some(r.rename.to_string())));
        }
        syn::UseTree::Glob(_) => out.push((prefix.clone(), None)),
        syn::UseTree::Group(g) => g.items.iter().for_each(|t| flatten(t, prefix, out)),
    }
}

impl<'ast> Visit<'ast> for Paths {
    fn visit_item(&mut self, item: &'ast syn::Item) {
        let attrs: &[syn::Attribute] = match item {
            syn::Item::Mod(m) => &m.attrs,
            syn::Item::Fn(f) => &f.attrs,
            syn::Item::Use(u) => &u.attrs,
            syn::Item::Impl(i) => &i.attrs,
            syn::Item::Struct(s) => &s.attrs,
            syn::Item::Enum(e) => &e.attrs,
            syn::Item::Const(c) => &c.attrs,
            syn::Item::Static(s) => &s.attrs,
            syn::Item::Trait(t) => &t.attrs,
            _ => &[],
        };
        if is_test(attrs) {
            return;
        }
        if let syn::Item::Use(u) = item {
            let mut flat = Vec::new();
            flatten(&u.tree, &mut Vec::new(), &mut flat);
            let public = !matches!(u.vis, syn::Visibility::Inherited);
            for (path, alias) in flat {
                if public {
                    if let Some(alias) = alias {
                        self.reexports.insert(alias, path.clone());
                    }
                }
                self.uses.push(path);
            }
            return;
        }
        syn::visit::visit_item(self, item);
    }

    fn visit_path(&mut self, p: &'ast syn::Path) {
        // One segment names a local item, never another file.
        if p.segments.len() > 1 {
            self.uses.push(p.segments.iter().map(|s| s.ident.to_string()).collect());
        }
        syn::visit::visit_path(self, p);
    }
}

/// Every `.rs` file under `src`, with its module path.
fn files(src: &Path) -> Vec<File> {
    let mut found = Vec::new();
    let mut stack = vec![src.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                found.push(path);
            }
        }
    }
    found.sort();
    found
        .into_iter()
        .map(|path| {
            let rel = path.strip_prefix(src).unwrap();
            let mut module: ModPath = rel.iter().map(|c| c.to_string_lossy().into_owned()).collect();
            let last = module.pop().unwrap();
            let dir = matches!(last.as_str(), "lib.rs" | "main.rs" | "mod.rs");
            if !dir {
                module.push(last.trim_end_matches(".rs").to_string());
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let ast = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let mut paths = Paths::default();
            paths.visit_file(&ast);
            File {
                rel: rel.display().to_string(),
                module,
                dir,
                reexports: paths.reexports,
                uses: paths.uses.into_iter().filter(|p| !p.is_empty()).collect(),
            }
        })
        .collect()
}

/// The file a path used in `from` leads to, following directory modules' re-exports.
fn resolve(files: &[File], by_module: &BTreeMap<ModPath, usize>, from: usize, path: &[String]) -> Option<usize> {
    let f = &files[from];
    // The module the path starts in.
    let here = f.module.clone();
    let child_of_here = {
        let mut c = here.clone();
        c.push(path[0].clone());
        by_module.contains_key(&c)
    };
    let (mut module, rest): (ModPath, &[String]) = match path[0].as_str() {
        "crate" => (Vec::new(), &path[1..]),
        "self" => (here, &path[1..]),
        // A child module by its bare name (`pub use reach::Arm` in a mod.rs).
        _ if child_of_here => (here, path),
        "super" => {
            let mut m = here;
            let mut rest = path;
            // `super` from a file module is its parent directory module; from a directory
            // module, that module's parent.
            while rest.first().is_some_and(|s| s == "super") {
                m.pop();
                rest = &rest[1..];
            }
            (m, rest)
        }
        // Another crate, a local name or a type's associated item.
        _ => return None,
    };
    let mut rest = rest.to_vec();
    for _ in 0..32 {
        // Descend while the next segment is a file of its own.
        while let Some(next) = rest.first() {
            let mut child = module.clone();
            child.push(next.clone());
            if by_module.contains_key(&child) {
                module = child;
                rest.remove(0);
            } else {
                break;
            }
        }
        let at = *by_module.get(&module)?;
        // A name re-exported by a directory module leads on to where it comes from.
        match rest.first().and_then(|name| files[at].reexports.get(name)) {
            Some(source) if files[at].dir && source.first().is_some_and(|s| s != "std") => {
                let source = source.clone();
                let (base, tail): (ModPath, &[String]) = match source[0].as_str() {
                    "crate" => (Vec::new(), &source[1..]),
                    "self" => (files[at].module.clone(), &source[1..]),
                    "super" => {
                        let mut m = files[at].module.clone();
                        m.pop();
                        (m, &source[1..])
                    }
                    // A child module of this directory module, by its bare name.
                    _ => (files[at].module.clone(), &source[..]),
                };
                let within = tail.first().is_some_and(|s| {
                    let mut c = base.clone();
                    c.push(s.clone());
                    by_module.contains_key(&c)
                });
                if !within {
                    return Some(at);
                }
                module = base;
                rest = tail.iter().chain(&rest[1..]).cloned().collect();
            }
            _ => return Some(at),
        }
    }
    None
}

/// The import graph of the crate whose sources are in `src`: file -> files it imports.
fn graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let files = files(src);
    let by_module: BTreeMap<ModPath, usize> = files.iter().enumerate().map(|(i, f)| (f.module.clone(), i)).collect();
    let mut edges = BTreeMap::new();
    for (i, f) in files.iter().enumerate() {
        let to: BTreeSet<String> = f
            .uses
            .iter()
            .filter_map(|p| resolve(&files, &by_module, i, p))
            .filter(|&j| j != i)
            .map(|j| files[j].rel.clone())
            .collect();
        edges.insert(f.rel.clone(), to);
    }
    edges
}

/// Every circle of the graph, each once (as the files of a strongly connected set, with
/// one path round it).
fn cycles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Tarjan's strongly connected components: small graphs, recursion is fine.
    struct State<'a> {
        edges: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a str) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in s.edges.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if s.on_stack.contains(w) {
                let iw = s.index[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut component = Vec::new();
            loop {
                let w = s.stack.pop().unwrap();
                s.on_stack.remove(w);
                component.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.out.push(component);
            }
        }
    }
    let mut s = State {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !s.index.contains_key(v.as_str()) {
            visit(&mut s, v);
        }
    }
    s.out
}

/// Each crate's sources: the binary's and every workspace member's.
fn crate_sources() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut dirs = vec![root.join("src")];
    let mut members: Vec<PathBuf> =
        std::fs::read_dir(root.join("crates")).unwrap().map(|e| e.unwrap().path().join("src")).collect();
    members.sort();
    dirs.extend(members.into_iter().filter(|d| d.is_dir()));
    dirs
}

#[test]
fn no_file_imports_one_that_imports_it_back() {
    let mut found = Vec::new();
    for src in crate_sources() {
        let edges = graph(&src);
        assert!(!edges.is_empty(), "{}: no sources read", src.display());
        for c in cycles(&edges) {
            found.push(format!("{}: {}", src.display(), c.join(" <-> ")));
        }
    }
    assert!(found.is_empty(), "import cycles (files that import each other, round a circle):\n{}", found.join("\n"));
}

/// The checker itself, on a made-up crate: it finds a two-file cycle through a directory
/// module's re-export and a three-file circle through `super::` and code paths, and
/// nothing once the circle is broken.
#[test]
fn the_checker_finds_made_up_cycles() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    let write = |rel: &str, text: &str| {
        let p = src.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    };
    write("lib.rs", "mod a; mod b; pub mod arm; pub use arm::Arm;");
    write("arm/mod.rs", "mod reach; mod motion; pub use reach::Arm;");
    // a -> Arm (re-exported by arm/mod.rs, defined in arm/reach.rs) -> a.
    write("a.rs", "use crate::arm::Arm; pub struct A;");
    write("arm/reach.rs", "pub struct Arm(crate::a::A);");
    // b -> arm/motion (a code path) -> (super::) arm/mod.rs, which only declares: no cycle.
    write("b.rs", "fn f() { crate::arm::motion::go(); }");
    write("arm/motion.rs", "pub fn go() { let _ = super::reach::Arm; } #[cfg(test)] mod t { use crate::b; }");
    let found = cycles(&graph(src));
    assert_eq!(found, vec![vec!["a.rs".to_string(), "arm/reach.rs".to_string()]]);
    // A three-file circle: b -> arm/motion -> arm/reach -> b.
    write("a.rs", "pub struct A;");
    write("arm/reach.rs", "pub struct Arm(crate::a::A); fn g() { crate::b::h(); }");
    write("b.rs", "fn f() { crate::arm::motion::go(); } pub fn h() {}");
    let found = cycles(&graph(src));
    assert_eq!(found, vec![vec!["arm/motion.rs".to_string(), "arm/reach.rs".to_string(), "b.rs".to_string()]]);
    write("arm/reach.rs", "pub struct Arm(crate::a::A);");
    assert!(cycles(&graph(src)).is_empty());
}
