//! The docs that this crate's owner writes are checked here:
//!
//! - `docs/tutorial.md` shows exactly the code of `examples/tutorial.rs`
//!   (every ```rust block is the region named in the comment before it,
//!   and every region is shown),
//!   and that program runs and checks its own result;
//! - `docs/README.md` links every page of `docs/`, and the relative links
//!   of the pages checked here resolve.

#[path = "../../../examples/tutorial.rs"]
mod tutorial;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The `// ANCHOR: name` .. `// ANCHOR_END: name` regions, dedented.
fn regions(src: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut current: Option<(String, Vec<&str>)> = None;
    for line in src.lines() {
        let t = line.trim();
        if let Some(name) = t.strip_prefix("// ANCHOR: ") {
            assert!(current.is_none(), "nested anchor {name}");
            current = Some((name.to_string(), Vec::new()));
        } else if let Some(name) = t.strip_prefix("// ANCHOR_END: ") {
            let (open, lines) = current
                .take()
                .unwrap_or_else(|| panic!("ANCHOR_END {name} without ANCHOR"));
            assert_eq!(open, name, "anchors do not match");
            let indent = lines
                .iter()
                .filter(|l| !l.trim().is_empty())
                .map(|l| l.len() - l.trim_start().len())
                .min()
                .unwrap_or(0);
            let text: Vec<&str> = lines
                .iter()
                .map(|l| {
                    if l.len() >= indent {
                        &l[indent..]
                    } else {
                        l.trim()
                    }
                })
                .collect();
            assert!(
                out.insert(name.to_string(), text.join("\n")).is_none(),
                "anchor {name} twice"
            );
        } else if let Some((_, lines)) = current.as_mut() {
            lines.push(line);
        }
    }
    assert!(current.is_none(), "unclosed anchor");
    out
}

/// The ```rust blocks of a page with the region named before each.
fn rust_blocks(md: &str) -> Vec<(Option<String>, String)> {
    let mut out = Vec::new();
    let mut lines = md.lines().peekable();
    let mut last_marker: Option<String> = None;
    while let Some(line) = lines.next() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("<!-- examples/tutorial.rs: ") {
            last_marker = rest.strip_suffix("-->").map(|s| s.trim().to_string());
            continue;
        }
        if t.starts_with("```rust") {
            let mut body = Vec::new();
            for l in lines.by_ref() {
                if l.trim_start().starts_with("```") {
                    break;
                }
                body.push(l);
            }
            out.push((last_marker.take(), body.join("\n")));
        } else if !t.is_empty() {
            last_marker = None;
        }
    }
    out
}

#[test]
fn the_tutorial_shows_the_code_of_the_example() {
    let md = read("docs/tutorial.md");
    let src = read("examples/tutorial.rs");
    let regions = regions(&src);
    let blocks = rust_blocks(&md);
    assert!(blocks.len() >= 10, "only {} rust blocks", blocks.len());
    let mut shown = Vec::new();
    for (marker, body) in &blocks {
        let name = marker
            .as_ref()
            .unwrap_or_else(|| panic!("a ```rust block without its region comment:\n{body}"));
        let region = regions.get(name).unwrap_or_else(|| {
            panic!("the tutorial shows region '{name}', which examples/tutorial.rs lacks")
        });
        assert_eq!(
            body.trim_end(),
            region.trim_end(),
            "region '{name}' differs between the page and the program"
        );
        shown.push(name.clone());
    }
    let missing: Vec<&String> = regions.keys().filter(|k| !shown.contains(k)).collect();
    assert!(
        missing.is_empty(),
        "regions of the program the page does not show: {missing:?}"
    );
}

#[test]
fn the_tutorial_program_runs_and_checks_itself() {
    tutorial::main().expect("examples/tutorial.rs failed");
}

/// Relative link targets of a page (markdown `](target)`), without anchors.
fn links(md: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = md;
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        if let Some(j) = rest.find(')') {
            let target = rest[..j].split('#').next().unwrap_or("").to_string();
            if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
                out.push(target);
            }
            rest = &rest[j..];
        }
    }
    out
}

#[test]
fn the_docs_index_links_every_page_and_the_links_resolve() {
    let docs = root().join("docs");
    let index = read("docs/README.md");
    let linked = links(&index);
    for entry in std::fs::read_dir(&docs).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().to_string();
        if name.ends_with(".md") && name != "README.md" {
            assert!(
                linked.iter().any(|l| l == &name),
                "docs/README.md does not link {name}"
            );
        }
    }
    for page in ["docs/README.md", "docs/tutorial.md", "docs/viewer.md"] {
        let text = read(page);
        for target in links(&text) {
            let path = root().join(page).parent().unwrap().join(&target);
            assert!(path.exists(), "{page} links {target}, which does not exist");
        }
    }
    for needle in ["make demo", "make test"] {
        assert!(
            index.contains(needle),
            "docs/README.md does not mention `{needle}`"
        );
    }
}
