//! `--set section.key=value` overrides applied to the raw TOML table.

use super::ConfigError;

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
    let value = format!("v = {raw}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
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
