//! The settings files' key-by-key reference as Markdown, made from the same key → doc tables
//! that comment the written files ([`super::docs`]), so the page and the files cannot disagree:
//! `docs/detector-toml.md` is [`detector_reference`], and a test fails when it is stale.

use super::docs::{DETECTOR_FILE, FRICTION_FILE};

/// `docs/detector-toml.md`: every key of `detector.toml`, then of `friction.toml`.
pub fn detector_reference() -> String {
    let mut out = String::from(
        "# detector.toml and friction.toml, key by key\n\n\
         Generated from the library's key tables (`tauwatch::settings::docs`), which also write\n\
         the comment beside every key of the files: do not edit by hand. `cargo test --test\n\
         docs_reference` fails when this page is stale; `TAUWATCH_BLESS=1 cargo test --test\n\
         docs_reference` writes it anew.\n\n\
         Per-joint values are arrays of one number per joint. A key marked optional may be left\n\
         out; every other key is written by `calibrate` and required when the file is read.\n",
    );
    section(&mut out, "detector.toml", DETECTOR_FILE);
    section(&mut out, "friction.toml", FRICTION_FILE);
    out
}

/// One file's keys, a table per top-level section (keys at the top level first).
fn section(out: &mut String, file: &str, docs: &[(&str, &str)]) {
    out.push_str(&format!("\n## {file}\n"));
    let top: Vec<&(&str, &str)> = docs.iter().filter(|(k, _)| !k.contains('.')).collect();
    let plain: Vec<&(&str, &str)> = top
        .iter()
        .copied()
        .filter(|(k, _)| !docs.iter().any(|(c, _)| c.starts_with(&format!("{k}."))))
        .collect();
    if !plain.is_empty() {
        out.push_str("\n| key | meaning |\n| --- | --- |\n");
        for (k, d) in &plain {
            out.push_str(&format!("| `{k}` | {} |\n", cell(d)));
        }
    }
    for (name, doc) in top.iter().filter(|t| !plain.contains(t)) {
        out.push_str(&format!("\n### `[{name}]`\n\n{}\n\n", sentence(doc)));
        out.push_str("| key | meaning |\n| --- | --- |\n");
        let prefix = format!("{name}.");
        for (k, d) in docs.iter().filter(|(k, _)| k.starts_with(&prefix)) {
            out.push_str(&format!("| `{}` | {} |\n", &k[prefix.len()..], cell(d)));
        }
    }
}

/// A doc as a table cell: a `|` would end the cell, and `<robot name>` would be taken for HTML.
fn cell(doc: &str) -> String {
    doc.replace('|', "\\|").replace('<', "&lt;")
}

/// A section's doc as a sentence.
fn sentence(doc: &str) -> String {
    let mut s = doc.to_string();
    if let Some(first) = s.get(..1) {
        let upper = first.to_uppercase();
        s.replace_range(..1, &upper);
    }
    if !s.ends_with('.') {
        s.push('.');
    }
    s
}
