//! House rules of the source tree, checked on the text of `src/`: no function longer than
//! [`MAX_FUNCTION_LINES`], no circle among the library's modules at any depth (module `a`
//! naming `crate::b`, `super::b` or its own child `b::` is an arrow a → b; comments do not
//! count), and no arrow from the core up to the report layer or the interface (the report
//! may name the core, the interface both).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The longest function allowed, in lines from its signature to its closing brace.
const MAX_FUNCTION_LINES: usize = 80;

/// Files of the binary, which are not modules of the library.
const BINARY: &[&str] = &["main", "commands", "cli"];

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn src_files() -> Vec<(String, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&root, &mut files);
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let rel = p.strip_prefix(&root).unwrap().display().to_string();
            (rel, std::fs::read_to_string(&p).expect("a source file"))
        })
        .collect()
}

/// (name, first line, length) of every function whose body spans lines.
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        let sig = trimmed
            .trim_start_matches("pub ")
            .trim_start_matches("pub(crate) ")
            .trim_start_matches("pub(super) ")
            .trim_start_matches("const ");
        let Some(rest) = sig.strip_prefix("fn ") else {
            continue;
        };
        if line.trim_end().ends_with(';') {
            continue;
        }
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let close = format!("{}}}", " ".repeat(indent));
        if let Some(end) = lines[i..].iter().position(|l| l.trim_end() == close) {
            out.push((name, i + 1, end + 1));
        }
    }
    out
}

#[test]
fn no_function_is_longer_than_the_limit() {
    let mut long = Vec::new();
    for (file, text) in src_files() {
        for (name, line, len) in functions(&text) {
            if len > MAX_FUNCTION_LINES {
                long.push(format!("src/{file}:{line} {name}: {len} lines"));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines:\n{}",
        long.join("\n")
    );
}

/// The module path of a source file: `tui/view/history.rs` → `tui::view::history`,
/// `tui/mod.rs` → `tui`.
fn module_of(file: &str) -> String {
    let path = file.trim_end_matches(".rs").trim_end_matches("/mod");
    path.replace('/', "::")
}

/// The module a path in `module`'s text names, as the longest known module that prefixes
/// it: `crate::a::b::Item`, `super::x::Item` and `self::x` are resolved; `super::Item`
/// names the parent itself.
fn target_of(module: &str, path: &str, modules: &BTreeSet<String>) -> Option<String> {
    let mut parts: Vec<&str> = path.split("::").collect();
    let mut base: Vec<&str> = module.split("::").collect();
    match parts.first() {
        Some(&"crate") => {
            base.clear();
            parts.remove(0);
        }
        Some(&"super") => {
            while parts.first() == Some(&"super") {
                parts.remove(0);
                base.pop();
            }
        }
        Some(&"self") => {
            parts.remove(0);
        }
        _ => return None,
    }
    let mut best = (!base.is_empty()).then(|| base.join("::"));
    let mut name = base.clone();
    for part in parts {
        name.push(part);
        let candidate = name.join("::");
        if modules.contains(&candidate) {
            best = Some(candidate);
        } else {
            break;
        }
    }
    best
}

/// The code lines of `text` with each `use` statement on one line and its brace groups
/// expanded (`use super::{a::X, b}` → `super::a::X super::b`).
fn statements(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut pending = String::new();
    for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
        let t = line.trim();
        if pending.is_empty() && !(t.starts_with("use ") || t.starts_with("pub use ")) {
            out.push(line.to_string());
            continue;
        }
        pending.push_str(t);
        if t.ends_with(';') {
            out.push(expand_groups(&std::mem::take(&mut pending)).join(" "));
        }
    }
    out
}

/// `a::{b::c, d}` → `a::b::c`, `a::d`, at any depth of braces.
fn expand_groups(path: &str) -> Vec<String> {
    let Some(open) = path.find('{') else {
        return vec![path.to_string()];
    };
    let prefix = &path[..open];
    let mut depth = 0;
    let mut items = vec![String::new()];
    let mut rest = "";
    for (i, c) in path[open + 1..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                rest = &path[open + 1 + i + 1..];
                break;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(String::new());
                continue;
            }
            _ => {}
        }
        items.last_mut().unwrap().push(c);
    }
    items
        .iter()
        .filter(|i| !i.trim().is_empty())
        .flat_map(|i| expand_groups(&format!("{prefix}{}{rest}", i.trim())))
        .collect()
}

/// Every path in `line` that starts at `start` (`crate::`, `child::`) where a path can
/// start: `$crate::` in a macro, and the inside of a longer word or path, are not paths.
fn paths_from(line: &str, start: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(i) = line[from..].find(start) {
        let at = from + i;
        from = at + start.len();
        let before = line[..at].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$' || c == ':') {
            continue;
        }
        let path: String = line[at..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
            .collect();
        out.push(path.trim_end_matches(':').to_string());
    }
    out
}

/// Every path in `line` that starts at `crate::`, `super::` or `self::`.
fn paths_in(line: &str) -> Vec<String> {
    ["crate::", "super::", "self::"]
        .iter()
        .flat_map(|start| paths_from(line, start))
        .collect()
}

/// Every path in `line` that starts at one of `children` (a module's own submodules, which
/// it names without a prefix: `use value::format;`), written from `self::`.
fn child_paths_in(line: &str, children: &BTreeSet<String>) -> Vec<String> {
    children
        .iter()
        .flat_map(|child| paths_from(line, &format!("{child}::")))
        .map(|path| format!("self::{path}"))
        .collect()
}

/// The direct submodules of `module` among `modules`, by their last name.
fn children_of(module: &str, modules: &BTreeSet<String>) -> BTreeSet<String> {
    let prefix = format!("{module}::");
    modules
        .iter()
        .filter_map(|m| m.strip_prefix(&prefix))
        .filter(|rest| !rest.contains("::"))
        .map(str::to_string)
        .collect()
}

/// Module → the modules it names, at every depth of `src/`: `crate::` and `super::` paths
/// count, and so does a parent naming its child (`use child::Item`, `child::f()`). A module naming one of its own ancestors is no arrow (a parent's items are
/// the common ground of its children, and a parent names its children by declaring them).
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let files: Vec<(String, String)> = src_files()
        .into_iter()
        .filter(|(file, _)| {
            let top = file.split(['/', '.']).next().unwrap();
            !BINARY.contains(&top) && top != "lib"
        })
        .collect();
    let modules: BTreeSet<String> = files.iter().map(|(f, _)| module_of(f)).collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (file, text) in &files {
        let module = module_of(file);
        let children = children_of(&module, &modules);
        let arrows = graph.entry(module.clone()).or_default();
        for line in statements(text) {
            let paths = paths_in(&line)
                .into_iter()
                .chain(child_paths_in(&line, &children));
            for path in paths {
                let Some(target) = target_of(&module, &path, &modules) else {
                    continue;
                };
                let ancestor = module == target || module.starts_with(&format!("{target}::"));
                if !ancestor {
                    arrows.insert(target);
                }
            }
        }
    }
    graph
}

/// A circle through `start`, if there is one.
fn circle_from(graph: &BTreeMap<String, BTreeSet<String>>, start: &str) -> Option<Vec<String>> {
    let mut stack = vec![(start.to_string(), vec![start.to_string()])];
    let mut seen = BTreeSet::new();
    while let Some((node, path)) = stack.pop() {
        for next in graph.get(&node).into_iter().flatten() {
            if next == start {
                return Some([path.clone(), vec![start.to_string()]].concat());
            }
            if seen.insert(next.clone()) {
                stack.push((next.clone(), [path.clone(), vec![next.clone()]].concat()));
            }
        }
    }
    None
}

#[test]
fn the_library_modules_have_no_import_circle() {
    let graph = module_graph();
    let circles: Vec<String> = graph
        .keys()
        .filter_map(|m| circle_from(&graph, m))
        .map(|c| c.join(" → "))
        .collect();
    assert!(
        circles.is_empty(),
        "import circles:\n{}",
        circles.join("\n")
    );
}

/// The layers above the core: they may name the core, never the reverse.
const ABOVE_THE_CORE: &[&str] = &["report", "tui"];

/// Whether `module` is `layer` or inside it.
fn in_layer(module: &str, layer: &str) -> bool {
    module == layer || module.starts_with(&format!("{layer}::"))
}

/// The layer of `module` among [`ABOVE_THE_CORE`] (its index), None for the core.
fn layer_of(module: &str) -> Option<usize> {
    ABOVE_THE_CORE.iter().position(|l| in_layer(module, l))
}

/// Every arrow of `graph` that goes up: from the core to a layer above it, or from a layer
/// to one listed after it.
fn upward_arrows(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<String> {
    let mut upward = Vec::new();
    for (module, arrows) in graph {
        let own = layer_of(module);
        for target in arrows {
            let up = match (own, layer_of(target)) {
                (_, None) => false,
                (None, Some(_)) => true,
                (Some(a), Some(b)) => b > a,
            };
            if up {
                upward.push(format!("{module} → {target}"));
            }
        }
    }
    upward
}

#[test]
fn the_core_names_neither_the_report_layer_nor_the_interface() {
    let upward = upward_arrows(&module_graph());
    assert!(
        upward.is_empty(),
        "modules naming a layer above their own:\n{}",
        upward.join("\n")
    );
}

#[test]
fn the_checks_themselves_find_what_they_look_for() {
    let text = "fn short() {\n}\n\npub fn long() {\n".to_string() + &"    x;\n".repeat(120) + "}\n";
    let found = functions(&text);
    assert_eq!(found, vec![("short".into(), 1, 2), ("long".into(), 4, 122)]);
    let mut g = BTreeMap::new();
    g.insert("a".to_string(), BTreeSet::from(["b".to_string()]));
    g.insert("b".to_string(), BTreeSet::from(["a".to_string()]));
    assert_eq!(
        circle_from(&g, "a"),
        Some(vec!["a".into(), "b".into(), "a".into()])
    );
    let mut layered = BTreeMap::new();
    layered.insert(
        "warnings".to_string(),
        BTreeSet::from(["report::format".to_string(), "model".to_string()]),
    );
    layered.insert(
        "tui::view".to_string(),
        BTreeSet::from(["report".to_string()]),
    );
    layered.insert("report".to_string(), BTreeSet::from(["tui".to_string()]));
    assert_eq!(
        upward_arrows(&layered),
        vec![
            "report → tui".to_string(),
            "warnings → report::format".to_string()
        ]
    );
    let modules = BTreeSet::from(["tui".into(), "tui::app".into(), "tui::action".into()]);
    assert_eq!(
        paths_in("use super::action::{Action, x}; let y = crate::tui::app::App;"),
        vec![
            "crate::tui::app::App".to_string(),
            "super::action".to_string()
        ]
    );
    assert_eq!(
        target_of("tui::app", "super::action", &modules),
        Some("tui::action".into())
    );
    assert_eq!(
        target_of("tui::action", "crate::tui::app::Screen", &modules),
        Some("tui::app".into())
    );
    assert_eq!(
        target_of("tui::app", "super::TuiError", &modules),
        Some("tui".into())
    );
    assert_eq!(
        child_paths_in(
            "use app::{App, Pane}; let x = action::run(); crate::z::app::Y;",
            &BTreeSet::from(["app".into(), "action".into()])
        ),
        vec!["self::action::run".to_string(), "self::app".to_string()]
    );
    assert_eq!(
        target_of("tui", "self::app::App", &modules),
        Some("tui::app".into())
    );
    assert_eq!(
        statements("use super::{\n    app::{App, Pane},\n    action,\n};\nfn f() {}"),
        vec![
            "use super::app::App; use super::app::Pane; use super::action;".to_string(),
            "fn f() {}".to_string()
        ]
    );
}
