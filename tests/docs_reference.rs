//! `docs/detector-toml.md` is the settings' key tables as Markdown
//! (`tauwatch::settings::reference`): the page a user reads is what the library writes beside
//! every key. It fails when the page is stale; `TAUWATCH_BLESS=1` writes it anew.

use std::path::PathBuf;

#[test]
fn the_detector_toml_reference_is_the_key_tables() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/detector-toml.md");
    let made = tauwatch::settings::reference::detector_reference();
    if std::env::var_os("TAUWATCH_BLESS").is_some() {
        std::fs::write(&path, &made).unwrap();
    }
    let page = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        page == made,
        "{} is stale: run `TAUWATCH_BLESS=1 cargo test --test docs_reference`",
        path.display()
    );
    // Every key of the table is on the page, under its section or at the top level.
    for (key, _) in tauwatch::settings::docs::DETECTOR_FILE {
        let shown = match key.split_once('.') {
            Some((_, rest)) => format!("| `{rest}` |"),
            None => format!("`{key}`"), // `dt`, or a section's heading `[robot]`
        };
        let heading = format!("`[{key}]`");
        assert!(
            page.contains(&shown) || page.contains(&heading),
            "{key} is not on the page"
        );
    }
}
