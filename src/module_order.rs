//! The library's folders in the order the data flows, checked: a module may import
//! (`use crate::…`, or a `crate::…` path in code) only modules listed before it.
//! Doc comments may link anywhere.

/// Top-level modules, lowest first: from the units and kernels through particles,
/// operators and scenes to stepping, runs, files of operators and the studies.
const ORDER: &[&str] = &[
    "units",
    "error",
    "memory",
    "kernel",
    "particles",
    "neighbours",
    "operator",
    "maxwell",
    "io",
    "geometry",
    "source",
    "reference",
    "scene",
    "materials",
    "boundary",
    "stepper",
    "scan",
    "model",
    "store",
    "metrics",
    "simulation",
    "plot",
    "perf",
    "analysis",
];

/// First path segments of every `crate::` path in `code` (comment lines skipped),
/// including each item of a `crate::{a::…, b}` group.
fn crate_imports(code: &str) -> Vec<String> {
    let text: String = code
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let mut found = Vec::new();
    let mut rest = text.as_str();
    while let Some(k) = rest.find("crate::") {
        let after = &rest[k + "crate::".len()..];
        if let Some(group) = after.strip_prefix('{') {
            let (mut depth, mut item) = (0usize, String::new());
            for ch in group.chars() {
                match ch {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        found.push(first_segment(&item));
                        item.clear();
                        continue;
                    }
                    _ => {}
                }
                if depth == 0 {
                    item.push(ch);
                }
            }
            found.push(first_segment(&item));
        } else {
            found.push(first_segment(after));
        }
        rest = after;
    }
    found.retain(|s| !s.is_empty());
    found
}

fn first_segment(path: &str) -> String {
    path.trim()
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect()
}

/// The items `lib.rs` re-exports at the crate root (`pub use error::{Error, …};`), each
/// with the module it comes from.
fn root_reexports(lib: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for line in lib.lines() {
        let Some(rest) = line.strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, items)) = rest.trim_end_matches(';').split_once("::") else {
            continue;
        };
        for item in items.trim_matches(|c| c == '{' || c == '}').split(',') {
            out.push((item.trim().to_string(), module.to_string()));
        }
    }
    out
}

#[test]
fn no_module_imports_a_module_above_it() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let reexports = root_reexports(include_str!("lib.rs"));
    let mut upward = Vec::new();
    let mut files = 0;
    for (rank, module) in ORDER.iter().enumerate() {
        let mut stack = vec![src.join(module), src.join(format!("{module}.rs"))];
        while let Some(p) = stack.pop() {
            if p.is_dir() {
                stack.extend(std::fs::read_dir(&p).unwrap().map(|e| e.unwrap().path()));
            } else if p.is_file() && p.extension().is_some_and(|e| e == "rs") {
                files += 1;
                let code = std::fs::read_to_string(&p).unwrap();
                for mut target in crate_imports(&code) {
                    if let Some((_, m)) = reexports.iter().find(|(item, _)| *item == target) {
                        target = m.clone();
                    }
                    let at = ORDER.iter().position(|m| *m == target);
                    if at.is_none_or(|t| t > rank) {
                        upward.push(format!("{} -> {target}", p.display()));
                    }
                }
            }
        }
    }
    assert!(files > 100, "read only {files} files");
    upward.sort();
    upward.dedup();
    assert!(
        upward.is_empty(),
        "imports above their module:\n{}",
        upward.join("\n")
    );
}

#[test]
fn every_library_module_has_a_place_in_the_order() {
    let lib = include_str!("lib.rs");
    for line in lib.lines() {
        if let Some(m) = line
            .strip_prefix("pub mod ")
            .and_then(|m| m.strip_suffix(';'))
        {
            assert!(ORDER.contains(&m), "`{m}` is not in ORDER");
        }
    }
}

#[test]
fn root_reexports_map_to_their_module() {
    let lib = "pub mod error;\npub use error::{show_number, Error, Result};\npub use units::C0;";
    let got = root_reexports(lib);
    assert!(got.contains(&("Result".into(), "error".into())), "{got:?}");
    assert!(got.contains(&("C0".into(), "units".into())), "{got:?}");
}

#[test]
fn grouped_and_nested_imports_are_all_seen() {
    let code = "use crate::{error::Result, io::{a, b}, units};\n// crate::analysis\nlet x = crate::plot::f();";
    assert_eq!(crate_imports(code), ["error", "io", "units", "plot"]);
}
