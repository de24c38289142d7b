//! The config keys that hold file paths, made absolute once, while the config
//! is loaded: a path written in the config file against the file's directory,
//! one given with `--set` against the working directory. Every path of a
//! loaded [`ScenarioConfig`](super::ScenarioConfig) is absolute, so it means
//! the same in every process and in the `config.toml` of the run.

use std::path::Path;

/// The keys that hold file paths (every `PathBuf` of the config's sections).
pub const PATH_KEYS: [&str; 7] = [
    "controller.init_weights",
    "command.file",
    "plant.fmu",
    "run.zenoh.config_file",
    "run.zenoh.tls.root_ca",
    "run.zenoh.tls.certificate",
    "run.zenoh.tls.private_key",
];

/// Makes the value of every path key in `table` absolute against `base`, a
/// directory that is itself absolute or relative to the working directory
/// (`""`: the working directory). An existing file's path is made canonical
/// (no `..`, no symlinks), a missing one's only absolute, for its error.
pub(super) fn make_absolute(table: &mut toml::Table, base: &Path) {
    for key in PATH_KEYS {
        if let Some(toml::Value::String(path)) = value_mut(table, key) {
            let joined = base.join(&*path);
            let absolute = std::fs::canonicalize(&joined)
                .or_else(|_| std::path::absolute(&joined))
                .unwrap_or(joined);
            *path = absolute.to_string_lossy().into_owned();
        }
    }
}

/// The value of the dotted `key` in `table`, if every section on the way is a table.
fn value_mut<'t>(table: &'t mut toml::Table, key: &str) -> Option<&'t mut toml::Value> {
    let mut parts = key.split('.');
    let last = parts.next_back()?;
    let mut node = table;
    for section in parts {
        node = node.get_mut(section)?.as_table_mut()?;
    }
    node.get_mut(last)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table_with_every_path_key(value: &str) -> toml::Table {
        let mut table = toml::Table::new();
        for key in PATH_KEYS {
            crate::config::apply_override(&mut table, &format!("{key}={value:?}")).unwrap();
        }
        table
    }

    #[test]
    fn every_path_key_becomes_absolute_against_the_base() {
        let mut table = table_with_every_path_key("sub/file.txt");
        make_absolute(&mut table, Path::new("/cfg/dir"));
        for key in PATH_KEYS {
            let value = value_mut(&mut table, key).unwrap();
            assert_eq!(value.as_str(), Some("/cfg/dir/sub/file.txt"), "{key}");
        }
    }

    #[test]
    fn a_relative_base_is_the_working_directory_s_and_absolute_paths_stay() {
        let cwd = std::env::current_dir().unwrap();
        let mut table = table_with_every_path_key("f.csv");
        make_absolute(&mut table, Path::new(""));
        let got = value_mut(&mut table, "plant.fmu")
            .unwrap()
            .as_str()
            .unwrap();
        assert_eq!(Path::new(got), cwd.join("f.csv"));
        let mut table = table_with_every_path_key("/abs/f.csv");
        make_absolute(&mut table, Path::new("/elsewhere"));
        let got = value_mut(&mut table, "command.file").unwrap();
        assert_eq!(got.as_str(), Some("/abs/f.csv"));
    }
}
