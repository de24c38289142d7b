//! The FMU's shared library for this platform, checked before it is loaded:
//! a missing library or one built for another machine is named with what the
//! FMU does carry, instead of failing in `dlopen` at a temporary path.

use std::fmt::Write as _;
use std::io::Read as _;
use std::path::Path;

/// This build's ELF machine (`e_machine`) and its name.
const HOST: (u16, &str) = if cfg!(target_arch = "x86_64") {
    (62, "x86-64")
} else if cfg!(target_arch = "aarch64") {
    (183, "aarch64")
} else if cfg!(target_arch = "x86") {
    (3, "x86 (32-bit)")
} else if cfg!(target_arch = "arm") {
    (40, "arm (32-bit)")
} else if cfg!(target_arch = "riscv64") {
    (243, "riscv64")
} else {
    (0, std::env::consts::ARCH)
};

/// What a library file was built for, from its first bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Built {
    /// An ELF file for machine `e_machine`.
    Elf(u16),
    /// Not ELF: a Windows DLL, a macOS library or something else, by name.
    Other(&'static str),
}

impl Built {
    /// Reads the identification of the file at `path` (`None` when there is no such file).
    fn of(path: &Path) -> Option<Built> {
        if !path.is_file() {
            return None;
        }
        let mut head = [0u8; 20];
        let read = std::fs::File::open(path).and_then(|mut f| f.read_exact(&mut head));
        Some(match read {
            Ok(()) => Built::from_head(&head),
            Err(_) => Built::Other("not a shared library"),
        })
    }

    /// Classifies a file by its first 20 bytes (ELF `e_ident` and `e_machine`).
    fn from_head(head: &[u8; 20]) -> Built {
        match head {
            [0x7f, b'E', b'L', b'F', _, 2, ..] => {
                Built::Elf(u16::from_be_bytes([head[18], head[19]]))
            }
            [0x7f, b'E', b'L', b'F', ..] => Built::Elf(u16::from_le_bytes([head[18], head[19]])),
            [b'M', b'Z', ..] => Built::Other("a Windows DLL"),
            [0xcf, 0xfa, 0xed, 0xfe, ..] | [0xca, 0xfe, 0xba, 0xbe, ..] => {
                Built::Other("a macOS library")
            }
            _ => Built::Other("not a shared library"),
        }
    }

    /// The machine's name, e.g. `aarch64`, or what the file is when not ELF.
    fn name(&self) -> String {
        match *self {
            Built::Other(what) => what.to_string(),
            Built::Elf(machine) => machine_name(machine),
        }
    }
}

/// The name of ELF machine `e_machine` (the common ones; else its number).
fn machine_name(machine: u16) -> String {
    match machine {
        3 => "x86 (32-bit)".into(),
        8 => "mips".into(),
        20 => "powerpc".into(),
        21 => "powerpc64".into(),
        22 => "s390x".into(),
        40 => "arm (32-bit)".into(),
        62 => "x86-64".into(),
        183 => "aarch64".into(),
        243 => "riscv".into(),
        258 => "loongarch".into(),
        other => format!("ELF machine {other}"),
    }
}

/// Checks the library `lib` (relative to the unpacked FMU at `root`, e.g.
/// `binaries/x86_64-linux/b747.so`): it must exist and be built for this machine.
/// The error says what was looked for and which binaries the FMU carries.
pub fn check(root: &Path, lib: &Path) -> Result<(), String> {
    let folder = lib.parent().unwrap_or(lib).display();
    let problem = match Built::of(&root.join(lib)) {
        Some(Built::Elf(machine)) if machine == HOST.0 => return Ok(()),
        // Only ELF machines this build knows are judged; the loader judges the rest.
        Some(_) if HOST.0 == 0 || !cfg!(target_os = "linux") => return Ok(()),
        None => format!("{} is missing", lib.display()),
        Some(built @ Built::Elf(_)) => format!(
            "{} is built for {}, not for this {} machine",
            lib.display(),
            built.name(),
            HOST.1
        ),
        Some(built) => format!("{} is {}", lib.display(), built.name()),
    };
    let os = match std::env::consts::OS {
        "linux" => "Linux",
        "macos" => "macOS",
        "windows" => "Windows",
        other => other,
    };
    Err(format!(
        "has no binary for this platform: {problem}; mannhil needs a library for {} {os} \
         in {folder}/ (binaries/ holds: {})",
        HOST.1,
        carried(&root.join("binaries"))
    ))
}

/// Every file under `binaries/`, as `platform/file (machine)`, or `nothing`.
fn carried(binaries: &Path) -> String {
    let mut found = Vec::new();
    for platform in sorted(binaries) {
        let files = sorted(&binaries.join(&platform));
        if files.is_empty() {
            found.push(format!("{platform}/ (empty)"));
        }
        for file in files {
            let mut entry = format!("{platform}/{file}");
            if let Some(built) = Built::of(&binaries.join(&platform).join(&file)) {
                let _ = write!(entry, " ({})", built.name());
            }
            found.push(entry);
        }
    }
    if found.is_empty() {
        "nothing".into()
    } else {
        found.join(", ")
    }
}

/// The names in directory `dir`, sorted (none when it is not a directory).
fn sorted(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

#[cfg(test)]
mod tests {
    use super::Built;

    fn head(prefix: &[u8]) -> [u8; 20] {
        let mut h = [0u8; 20];
        h[..prefix.len()].copy_from_slice(prefix);
        h
    }

    #[test]
    fn the_elf_machine_is_read_in_the_files_byte_order() {
        let mut le = head(&[0x7f, b'E', b'L', b'F', 2, 1]);
        le[18] = 183;
        assert_eq!(Built::from_head(&le), Built::Elf(183));
        assert_eq!(Built::from_head(&le).name(), "aarch64");
        let mut be = head(&[0x7f, b'E', b'L', b'F', 2, 2]);
        be[19] = 21;
        assert_eq!(Built::from_head(&be).name(), "powerpc64");
    }

    #[test]
    fn other_formats_are_named() {
        assert_eq!(Built::from_head(&head(b"MZ")).name(), "a Windows DLL");
        let macho = head(&[0xcf, 0xfa, 0xed, 0xfe]);
        assert_eq!(Built::from_head(&macho).name(), "a macOS library");
        assert_eq!(
            Built::from_head(&head(b"hello")).name(),
            "not a shared library"
        );
    }
}
