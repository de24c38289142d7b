//! Every config key the docs name (`` `section.key` `` in the README, docs/,
//! configs/README.md and the examples' and SDK's READMEs) is a key the
//! config accepts: a renamed or misspelt key in a doc fails here, as
//! `controller.integral` for `controller.integrate_error` once did.

use std::collections::BTreeSet;
use std::time::Duration;

use mannhil_e2e::{config, repo, run, text};

/// Names of that shape that are not config keys: files, and fields of
/// `report.json`, which the docs name the same way.
const NOT_KEYS: [&str; 3] = ["controller.json", "plant.json", "plant.fmu_warnings"];

/// The sections of a config file.
const SECTIONS: [&str; 5] = ["run", "controller", "plant", "command", "budget"];

/// The `section.key` names in backticks in `text`.
fn named_keys(text: &str, into: &mut BTreeSet<String>) {
    for chunk in text.split('`').skip(1).step_by(2) {
        let Some((section, key)) = chunk.split_once('.') else {
            continue;
        };
        let key: String = key
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect();
        if SECTIONS.contains(&section) && !key.is_empty() {
            into.insert(format!("{section}.{key}"));
        }
    }
}

#[test]
fn every_key_the_docs_name_is_a_config_key() {
    let mut docs = vec![
        repo().join("README.md"),
        repo().join("configs/README.md"),
        repo().join("examples/python/README.md"),
        repo().join("plant/python/README.md"),
    ];
    for entry in std::fs::read_dir(repo().join("docs")).unwrap().flatten() {
        if entry.path().extension().is_some_and(|e| e == "md") {
            docs.push(entry.path());
        }
    }
    let mut keys = BTreeSet::new();
    for doc in &docs {
        named_keys(&std::fs::read_to_string(doc).unwrap(), &mut keys);
    }
    keys.retain(|k| !NOT_KEYS.contains(&k.as_str()));
    assert!(keys.len() >= 30, "the docs name many keys: {keys:?}");
    let cfg = config("ex1_mann_n4.toml");
    let unknown: Vec<&String> = keys
        .iter()
        .filter(|key| {
            let set = format!("{key}=0");
            let args = ["simulate", cfg.to_str().unwrap(), "--set", &set];
            let output = run(
                &[&args[..], &["--out", "/dev/null/never"]].concat(),
                Duration::from_secs(30),
            );
            text(&output).1.contains("unknown field")
        })
        .collect();
    assert!(
        unknown.is_empty(),
        "keys the docs name that the config does not have: {unknown:?}"
    );
}
