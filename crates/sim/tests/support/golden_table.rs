//! A golden table compared row by row: shared by the simulator's goldens (`../golden.rs`) and
//! the lab's (`crates/lab/tests/golden.rs` includes this file). With `DECLUTTER_BLESS` set it
//! writes the table instead; otherwise a change fails with the rows that moved.

use std::path::Path;

/// Compare `got` with the table at `path` (header line, then rows), or write it when
/// blessing; `bless` is the command that regenerates it.
pub fn check(path: &Path, header: &str, got: &[String], bless: &str) {
    if std::env::var_os("DECLUTTER_BLESS").is_some() {
        let mut text = format!("{header}\n");
        for r in got {
            text.push_str(r);
            text.push('\n');
        }
        std::fs::write(path, text).unwrap();
        return;
    }
    let name = path.display();
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{name}: {e} (bless with `{bless}`)"));
    let want: Vec<&str> = text.lines().skip(1).collect();
    let mut diff = Vec::new();
    for (i, g) in got.iter().enumerate() {
        match want.get(i) {
            Some(w) if w == g => {}
            Some(w) => diff.push(format!("- {w}\n+ {g}")),
            None => diff.push(format!("+ {g}")),
        }
    }
    for w in want.iter().skip(got.len()) {
        diff.push(format!("- {w}"));
    }
    assert!(
        diff.is_empty(),
        "{} golden rows of {name} moved ({header}); regenerate with `{bless}` if intended:\n{}",
        diff.len(),
        diff.join("\n")
    );
}
