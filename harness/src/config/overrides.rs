//! `--set section.key=value` overrides applied to the raw TOML table.

use super::ConfigError;

/// The keys that hold file paths. In a config file they are relative to the
/// file's directory; given with `--set` they are relative to the working
/// directory, as any path on a command line, and are made absolute here.
pub const PATH_KEYS: [&str; 7] = [
    "controller.init_weights",
    "command.file",
    "plant.fmu",
    "run.zenoh.config_file",
    "run.zenoh.tls.root_ca",
    "run.zenoh.tls.certificate",
    "run.zenoh.tls.private_key",
];

/// Sets `section.key` in `table` to `value`, parsed as a TOML value (`5`,
/// `0.5`, `true`, `[1, 2]`, `"text"`) or, when it does not parse as one, taken
/// as a bare string (`--set controller.kind=nn`).
pub fn apply_override(table: &mut toml::Table, item: &str) -> Result<(), ConfigError> {
    let (key, raw) = item
        .split_once('=')
        .ok_or_else(|| ConfigError::Override(item.to_string()))?;
    let path: Vec<&str> = key.trim().split('.').collect();
    if path.iter().any(|part| part.is_empty()) {
        return Err(ConfigError::Override(item.to_string()));
    }
    let raw = raw.trim();
    let mut value = format!("v = {raw}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
    if PATH_KEYS.contains(&key.trim())
        && let toml::Value::String(path) = &value
        && let Ok(cwd) = std::env::current_dir()
    {
        value = toml::Value::String(cwd.join(path).to_string_lossy().into_owned());
    }
    let (last, sections) = path.split_last().expect("split yields at least one part");
    let mut node = table;
    for (depth, section) in sections.iter().enumerate() {
        let entry = node
            .entry(section.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = entry.as_table_mut().ok_or_else(|| ConfigError::Key {
            key: path[..=depth].join("."),
            message: "is not a table, cannot set a key inside it".into(),
        })?;
    }
    node.insert(last.to_string(), value);
    Ok(())
}
