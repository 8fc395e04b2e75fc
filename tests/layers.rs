//! The library's layers: no two top-level modules import each other,
//! directly or through others. The check reads every file under `src/`
//! (but `main.rs`, `alloc.rs` and `cli/`, the binary), follows each `crate::` and
//! `super::` path outside `#[cfg(test)]` items to the top-level module it
//! names, and looks for strongly connected components in that graph.
//!
//! `cargo test layers -- --nocapture` prints the layers, bottom first.

use petgraph::algo::{tarjan_scc, toposort};
use petgraph::graphmap::DiGraphMap;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use syn::visit::Visit;

/// Which top-level modules each top-level module uses (outside tests).
type Uses = BTreeMap<String, BTreeSet<String>>;

/// The module path of a file under `src/`: `dither/bands/avx2.rs` is
/// `["dither", "bands", "avx2"]`, `map/mod.rs` is `["map"]`.
fn module_path(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" && stem != "lib" {
        parts.push(stem.to_string());
    }
    parts
}

fn is_cfg_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| {
        a.path().is_ident("cfg") && {
            let mut test = false;
            // `cfg(test)`, `cfg(all(test, ...))`: any `test` word inside.
            let _ = a.parse_nested_meta(|m| {
                if m.path.is_ident("test") {
                    test = true;
                } else if m.input.peek(syn::token::Paren) {
                    let content;
                    syn::parenthesized!(content in m.input);
                    let t: proc_macro2::TokenStream = content.parse()?;
                    test |= t
                        .to_string()
                        .split(|c: char| !c.is_alphanumeric() && c != '_')
                        .any(|w| w == "test");
                }
                Ok(())
            });
            test
        }
    })
}

/// Collects the top-level modules a file's paths lead to.
struct Collector {
    /// The module this code is in (grows inside inline `mod` blocks).
    here: Vec<String>,
    found: BTreeSet<String>,
}

impl Collector {
    /// The first component of the absolute module path that `segments`
    /// (a path's leading identifiers) names, if it leaves the crate root.
    fn resolve(&mut self, segments: &[String]) {
        let mut at: Vec<String> = match segments.first().map(String::as_str) {
            Some("crate") | Some("$crate") => Vec::new(),
            Some("super") | Some("self") => self.here.clone(),
            _ => return,
        };
        let mut rest = segments;
        if matches!(rest.first().map(String::as_str), Some("crate") | Some("$crate")) {
            rest = &rest[1..];
        }
        for s in rest {
            match s.as_str() {
                "super" => {
                    at.pop();
                }
                "self" => {}
                _ => {
                    at.push(s.clone());
                    break;
                }
            }
        }
        if let Some(top) = at.first() {
            self.found.insert(top.clone());
        }
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree);
                prefix.pop();
            }
            syn::UseTree::Name(n) => {
                prefix.push(n.ident.to_string());
                self.resolve(&prefix.clone());
                prefix.pop();
            }
            syn::UseTree::Rename(r) => {
                prefix.push(r.ident.to_string());
                self.resolve(&prefix.clone());
                prefix.pop();
            }
            syn::UseTree::Glob(_) => self.resolve(&prefix.clone()),
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(prefix, t);
                }
            }
        }
    }

    /// Paths inside macro calls are tokens: `crate :: a`, `$crate :: a`,
    /// `super :: a`.
    fn tokens(&mut self, tokens: proc_macro2::TokenStream) {
        use proc_macro2::TokenTree;
        let list: Vec<TokenTree> = tokens.into_iter().collect();
        let mut i = 0;
        while i < list.len() {
            match &list[i] {
                TokenTree::Group(g) => self.tokens(g.stream()),
                TokenTree::Ident(id) if id == "crate" || id == "super" => {
                    let dollar = i > 0 && matches!(&list[i - 1], TokenTree::Punct(p) if p.as_char() == '$');
                    let mut segs = vec![if dollar {
                        "$crate".to_string()
                    } else {
                        id.to_string()
                    }];
                    let mut j = i + 1;
                    while j + 2 < list.len() + 1 {
                        let colons = matches!(&list.get(j), Some(TokenTree::Punct(p)) if p.as_char() == ':')
                            && matches!(&list.get(j + 1), Some(TokenTree::Punct(p)) if p.as_char() == ':');
                        match (colons, list.get(j + 2)) {
                            (true, Some(TokenTree::Ident(next))) => {
                                segs.push(next.to_string());
                                j += 3;
                            }
                            _ => break,
                        }
                    }
                    if segs.len() > 1 {
                        self.resolve(&segs);
                    }
                }
                _ => {}
            }
            i += 1;
        }
    }
}

impl<'ast> Visit<'ast> for Collector {
    fn visit_item(&mut self, item: &'ast syn::Item) {
        let attrs: &[syn::Attribute] = match item {
            syn::Item::Const(i) => &i.attrs,
            syn::Item::Enum(i) => &i.attrs,
            syn::Item::Fn(i) => &i.attrs,
            syn::Item::Impl(i) => &i.attrs,
            syn::Item::Macro(i) => &i.attrs,
            syn::Item::Mod(i) => &i.attrs,
            syn::Item::Static(i) => &i.attrs,
            syn::Item::Struct(i) => &i.attrs,
            syn::Item::Trait(i) => &i.attrs,
            syn::Item::Type(i) => &i.attrs,
            syn::Item::Use(i) => &i.attrs,
            _ => &[],
        };
        if is_cfg_test(attrs) {
            return;
        }
        syn::visit::visit_item(self, item);
    }

    fn visit_item_mod(&mut self, m: &'ast syn::ItemMod) {
        self.here.push(m.ident.to_string());
        syn::visit::visit_item_mod(self, m);
        self.here.pop();
    }

    fn visit_impl_item_fn(&mut self, f: &'ast syn::ImplItemFn) {
        if !is_cfg_test(&f.attrs) {
            syn::visit::visit_impl_item_fn(self, f);
        }
    }

    fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
        self.use_tree(&mut Vec::new(), &u.tree);
    }

    fn visit_path(&mut self, p: &'ast syn::Path) {
        let segs: Vec<String> = p.segments.iter().map(|s| s.ident.to_string()).collect();
        self.resolve(&segs);
        syn::visit::visit_path(self, p);
    }

    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        self.tokens(m.tokens.clone());
        syn::visit::visit_macro(self, m);
    }

    // `pub(in crate::x)` names the item's own module: not a use.
    fn visit_vis_restricted(&mut self, _: &'ast syn::VisRestricted) {}
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The library's module graph under `src`, leaving out the binary
/// (`main.rs`, `alloc.rs`, `cli/`) and files declared only for tests.
fn uses(src: &Path) -> Uses {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut graph = Uses::new();
    for file in files {
        let path = module_path(src, &file);
        if path.is_empty() || ["main", "alloc", "cli"].contains(&path[0].as_str()) {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap();
        let ast = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let mut c = Collector {
            here: path.clone(),
            found: BTreeSet::new(),
        };
        c.visit_file(&ast);
        let top = path[0].clone();
        let entry = graph.entry(top.clone()).or_default();
        entry.extend(c.found.into_iter().filter(|m| *m != top));
    }
    graph
}

/// The cycles (strongly connected components of more than one module),
/// each sorted, or the layers bottom first: a module's layer is one above
/// the highest layer it uses.
fn layers(graph: &Uses) -> Result<Vec<Vec<String>>, Vec<Vec<String>>> {
    let mut g: DiGraphMap<&str, ()> = DiGraphMap::new();
    for (m, used) in graph {
        g.add_node(m.as_str());
        for u in used {
            if graph.contains_key(u) {
                g.add_edge(m.as_str(), u.as_str(), ());
            }
        }
    }
    let mut cycles: Vec<Vec<String>> = tarjan_scc(&g)
        .into_iter()
        .filter(|c| c.len() > 1)
        .map(|c| {
            let mut c: Vec<String> = c.into_iter().map(String::from).collect();
            c.sort();
            c
        })
        .collect();
    if !cycles.is_empty() {
        cycles.sort();
        return Err(cycles);
    }
    let order = toposort(&g, None).expect("no cycle");
    let mut level: BTreeMap<&str, usize> = BTreeMap::new();
    for m in order.into_iter().rev() {
        let l = g.neighbors(m).map(|u| level[u] + 1).max().unwrap_or(0);
        level.insert(m, l);
    }
    let mut out = vec![Vec::new(); level.values().max().map_or(0, |m| m + 1)];
    for (m, l) in level {
        out[l].push(m.to_string());
    }
    Ok(out)
}

fn describe(graph: &Uses, result: &Result<Vec<Vec<String>>, Vec<Vec<String>>>) -> String {
    match result {
        Ok(layers) => layers
            .iter()
            .enumerate()
            .map(|(i, l)| format!("{i:>2}: {}\n", l.join(", ")))
            .collect(),
        Err(cycles) => cycles
            .iter()
            .map(|c| {
                let edges: Vec<String> = c
                    .iter()
                    .flat_map(|m| {
                        graph[m]
                            .iter()
                            .filter(|u| c.contains(u))
                            .map(move |u| format!("{m} -> {u}"))
                    })
                    .collect();
                format!("a cycle of {}: {}\n", c.len(), edges.join(", "))
            })
            .collect(),
    }
}

#[test]
fn the_library_has_no_cycle() {
    let src = crate::util::root().join("src");
    let graph = uses(&src);
    let result = layers(&graph);
    let text = describe(&graph, &result);
    println!("the library's layers, bottom first:\n{text}");
    assert!(result.is_ok(), "top-level modules import each other:\n{text}");
}

/// docs/layout.md lists every library module once, bottom first: each
/// only after every module it uses.
#[test]
fn docs_layout_lists_the_layers_in_order() {
    let root = crate::util::root();
    let graph = uses(&root.join("src"));
    let readme = std::fs::read_to_string(root.join("docs/layout.md")).unwrap();
    let layout = readme
        .split("\n## Layout\n")
        .nth(1)
        .and_then(|s| s.split("```text\n").nth(1))
        .and_then(|s| s.split("```").next())
        .expect("docs/layout.md: a ## Layout section with a text block");
    let listed: Vec<String> = layout
        .lines()
        .filter_map(|l| l.strip_prefix("src/"))
        .map(|l| {
            let name = l.split([' ', '/']).next().unwrap();
            name.trim_end_matches(".rs").to_string()
        })
        .collect();
    let mut missing: Vec<&String> = graph.keys().filter(|m| !listed.contains(m)).collect();
    missing.sort();
    assert!(missing.is_empty(), "docs/layout.md does not list {missing:?}");
    for (i, m) in listed.iter().enumerate() {
        assert!(
            graph.contains_key(m),
            "docs/layout.md lists {m}, which is not a library module"
        );
        for u in &graph[m] {
            if let Some(j) = listed.iter().position(|x| x == u) {
                assert!(j < i, "docs/layout.md lists {m} above {u}, which it uses");
            }
        }
    }
}

/// The check finds a planted cycle, through a third module, a `super::`
/// path and a macro, and ignores one that only tests close.
#[test]
fn the_check_fails_on_a_planted_cycle() {
    let scratch = crate::util::Scratch::new("layers-planted");
    scratch.write("src/lib.rs", b"pub mod a; pub mod b; pub mod c; pub mod d;");
    scratch.write("src/a.rs", b"use crate::b::B; pub struct A(B);");
    scratch.write("src/b/mod.rs", b"pub mod inner; pub struct B;");
    scratch.write("src/b/inner.rs", b"fn f() { let _ = super::super::c::C; }");
    scratch.write(
        "src/c.rs",
        b"pub struct C;\nmacro_rules! m { () => { $crate::a::A } }",
    );
    scratch.write(
        "src/d.rs",
        b"pub struct D; #[cfg(test)] mod tests { use crate::a::A; }",
    );
    // `c` reaches `a` only in a macro body; `a` reads `d` nowhere.
    let graph = uses(&scratch.path("src"));
    assert_eq!(
        graph["b"],
        BTreeSet::from(["c".to_string()]),
        "super::super:: from b::inner is crate::"
    );
    assert_eq!(
        graph["c"],
        BTreeSet::from(["a".to_string()]),
        "a path in a macro is a use"
    );
    assert!(graph["d"].is_empty(), "#[cfg(test)] items are not uses");
    let result = layers(&graph);
    assert_eq!(
        result,
        Err(vec![vec!["a".into(), "b".into(), "c".into()]]),
        "{}",
        describe(&graph, &result)
    );
    // Without the macro's path the same tree has layers.
    scratch.write("src/c.rs", b"pub struct C;");
    let graph = uses(&scratch.path("src"));
    assert_eq!(
        layers(&graph),
        Ok(vec![
            vec!["c".into(), "d".into()],
            vec!["b".into()],
            vec!["a".into()]
        ])
    );
}
