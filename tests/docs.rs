//! The documentation's links: every relative link in the README, `ARCHITECTURE.md`, the
//! CHANGELOG and the book (`docs/`) names a file that exists and, with `#anchor`, a heading
//! of that file (anchors as mdBook and GitHub make them); every chapter is in the book's
//! `SUMMARY.md`. `.ci/run` also builds the book with mdBook.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The text outside fenced code blocks and inline code spans, line by line.
fn prose(text: &str) -> Vec<String> {
    let mut fenced = false;
    let mut out = Vec::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        let mut kept = String::new();
        for (k, part) in line.split('`').enumerate() {
            if k % 2 == 0 {
                kept.push_str(part);
            }
        }
        out.push(kept);
    }
    out
}

/// The targets of the inline links `[text](target)` of a Markdown text.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in prose(text) {
        let mut rest = line.as_str();
        while let Some(at) = rest.find("](") {
            let tail = &rest[at + 2..];
            let Some(end) = tail.find(')') else { break };
            out.push(tail[..end].trim().to_string());
            rest = &tail[end..];
        }
    }
    out
}

/// A heading's anchor as mdBook makes it (GitHub's agree for these texts): lower case,
/// whitespace to `-`, everything but letters, digits, `-` and `_` dropped.
fn anchor(heading: &str) -> String {
    heading
        .chars()
        .filter_map(|c| {
            if c.is_alphanumeric() || c == '_' || c == '-' {
                Some(c.to_lowercase().next().unwrap_or(c))
            } else if c.is_whitespace() {
                Some('-')
            } else {
                None
            }
        })
        .collect()
}

/// The anchors of a Markdown file's headings (duplicates get `-1`, `-2`, …).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let fenced_text = text.to_string();
    let mut fenced = false;
    for line in fenced_text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        let Some(h) = line.strip_prefix('#') else {
            continue;
        };
        if fenced {
            continue;
        }
        let title = h.trim_start_matches('#').trim().replace('`', "");
        // A link in a heading keeps its text only.
        let title = title.replace("](", " ").replace(['[', ']'], "");
        let base = anchor(&title);
        let mut id = base.clone();
        let mut k = 1;
        while seen.contains(&id) {
            id = format!("{base}-{k}");
            k += 1;
        }
        seen.insert(id);
    }
    seen
}

fn documents() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = ["README.md", "ARCHITECTURE.md", "CHANGELOG.md"]
        .iter()
        .map(|f| root().join(f))
        .collect();
    let mut book: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    book.sort();
    files.extend(book);
    files
}

fn check(file: &Path, target: &str) -> Result<(), String> {
    if target.contains("://") || target.starts_with("mailto:") || target.is_empty() {
        return Ok(());
    }
    let (path, frag) = match target.split_once('#') {
        Some((p, f)) => (p, Some(f)),
        None => (target, None),
    };
    let dest = if path.is_empty() {
        file.to_path_buf()
    } else {
        file.parent().unwrap().join(path)
    };
    if !dest.exists() {
        return Err(format!("no file {}", dest.display()));
    }
    if let Some(frag) = frag.filter(|_| dest.extension().is_some_and(|e| e == "md")) {
        let text = std::fs::read_to_string(&dest).unwrap();
        if !anchors(&text).contains(frag) {
            return Err(format!("no heading #{frag} in {}", dest.display()));
        }
    }
    Ok(())
}

#[test]
fn every_relative_link_names_a_file_and_heading_that_exist() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for file in documents() {
        let text = std::fs::read_to_string(&file).unwrap();
        for target in links(&text) {
            checked += 1;
            if let Err(e) = check(&file, &target) {
                broken.push(format!("{}: ({target}): {e}", file.display()));
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} links found: the scan is broken"
    );
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn every_chapter_is_in_the_summary() {
    let summary = std::fs::read_to_string(root().join("docs/SUMMARY.md")).unwrap();
    let listed: BTreeSet<String> = links(&summary).into_iter().collect();
    for file in documents() {
        if file.parent() == Some(&root().join("docs")) {
            let name = file.file_name().unwrap().to_string_lossy().to_string();
            if name != "SUMMARY.md" {
                assert!(listed.contains(&name), "docs/{name} is not in SUMMARY.md");
            }
        }
    }
}

#[test]
fn anchors_follow_mdbook() {
    assert_eq!(
        anchor("Recordings (crates/record) and Foxglove"),
        "recordings-cratesrecord-and-foxglove"
    );
    assert_eq!(
        anchor("Results: Table II over 1000 seeds"),
        "results-table-ii-over-1000-seeds"
    );
    let a = anchors("# A\n```\n# not a heading\n```\n## A\n");
    assert_eq!(a, ["a", "a-1"].into_iter().map(String::from).collect());
}
