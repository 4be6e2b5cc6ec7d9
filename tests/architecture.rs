//! docs/architecture.md's picture of the workspace matches the folders and the manifests: every
//! crate under `crates/` is in its list, nothing else is, and each crate's normal dependencies
//! on the workspace lie above it in the list.

use std::path::Path;

/// The crate names of the list in docs/architecture.md, in order (`dynaplan` for `src/lib.rs`).
fn pictured() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("docs/architecture.md")).unwrap();
    let start = text
        .find("```\ncrates/\n")
        .expect("the picture's code block");
    let block = &text[start + 4..];
    let block = &block[..block.find("```").unwrap()];
    block
        .lines()
        .filter_map(|l| {
            let first = l.split_whitespace().next()?;
            if l.starts_with("src/lib.rs") {
                Some("dynaplan".to_string())
            } else if l.starts_with("  dynaplan-") {
                Some(first.trim_end_matches('/').to_string())
            } else {
                None
            }
        })
        .collect()
}

/// The workspace crates a manifest's `[dependencies]` name.
fn normal_dependencies(manifest: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(manifest).unwrap();
    let mut in_deps = false;
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_deps = line == "[dependencies]";
            continue;
        }
        if in_deps && line.starts_with("dynaplan") {
            let name: String = line
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '-')
                .collect();
            out.push(name);
        }
    }
    out
}

#[test]
fn every_crate_folder_is_pictured_and_nothing_else() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut folders: Vec<String> = std::fs::read_dir(root.join("crates"))
        .unwrap()
        .filter_map(|e| {
            let e = e.ok()?;
            e.path()
                .join("Cargo.toml")
                .is_file()
                .then(|| e.file_name().to_string_lossy().into_owned())
        })
        .collect();
    folders.sort();
    let mut listed: Vec<String> = pictured().into_iter().filter(|n| n != "dynaplan").collect();
    listed.sort();
    assert_eq!(
        folders, listed,
        "docs/architecture.md's list against crates/"
    );
}

#[test]
fn every_crate_depends_only_on_crates_above_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let order = pictured();
    for (i, name) in order.iter().enumerate() {
        let manifest = if name == "dynaplan" {
            root.join("Cargo.toml")
        } else {
            root.join("crates").join(name).join("Cargo.toml")
        };
        for dep in normal_dependencies(&manifest) {
            let at = order.iter().position(|n| *n == dep);
            assert!(
                at.is_some_and(|j| j < i),
                "{name} depends on {dep}, which docs/architecture.md does not list above it"
            );
        }
    }
}
