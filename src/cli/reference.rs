//! The command-line reference of the book (`docs/cli-reference.md`), generated from the
//! clap definitions so that it cannot drift: the test below regenerates it and fails on
//! any difference; `DECLUTTER_BLESS=1 cargo test --bin declutter reference` rewrites it.

use clap::CommandFactory;

/// Where the generated reference lives, from the package root.
const PATH: &str = "docs/cli-reference.md";

/// The reference: every command's `--help` text, as clap prints it.
fn markdown() -> String {
    let mut cmd = super::Cli::command();
    cmd.build();
    let mut out = String::from(
        "# Command-line reference\n\n\
         Generated from the command-line definitions (`src/cli/`) by `DECLUTTER_BLESS=1 cargo \
         test --bin declutter reference`; a test fails when it is out of date. What the \
         commands do and print is described in [Command line](command-line.md).\n",
    );
    section(&mut out, &mut cmd.clone(), "declutter");
    for sub in cmd.get_subcommands_mut() {
        let name = format!("declutter {}", sub.get_name());
        section(&mut out, sub, &name);
    }
    out
}

/// One command's heading and long help.
fn section(out: &mut String, cmd: &mut clap::Command, name: &str) {
    let help = cmd.render_long_help().to_string();
    out.push_str(&format!(
        "\n## `{name}`\n\n```text\n{}\n```\n",
        help.trim_end()
    ));
}

#[test]
fn the_reference_in_the_book_is_the_one_clap_prints() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(PATH);
    let want = markdown();
    if std::env::var_os("DECLUTTER_BLESS").is_some() {
        std::fs::write(&path, &want).expect("write the reference");
        return;
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        have == want,
        "{PATH} is out of date: run `DECLUTTER_BLESS=1 cargo test --bin declutter reference` \
         and review the diff"
    );
}
