//! Opening an FMU and describing it independently of its FMI version: what
//! `mannhil fmu inspect` prints and what the mapping is checked against.

use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi3::import::Fmi3Import;
use fmi::traits::FmiImport;

use super::{FmuError, FmuOrigin};

mod binary;
mod versions;
use versions::{describe2, describe3};

/// The FMI major version of an FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.
    V2,
    /// FMI 3.0.
    V3,
}

/// The scalar type of a variable, as far as the mapping cares.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum VarType {
    /// FMI 2 `Real` / FMI 3 `Float64`.
    Real,
    /// FMI 2 `Integer` / FMI 3 `Int32`.
    Integer,
    /// Any other type, by its model-description name.
    Other(String),
}

impl VarType {
    /// The model-description name of the type in FMI version `v`.
    pub fn name(&self, v: FmiVersion) -> &str {
        match (self, v) {
            (VarType::Real, FmiVersion::V2) => "Real",
            (VarType::Real, FmiVersion::V3) => "Float64",
            (VarType::Integer, FmiVersion::V2) => "Integer",
            (VarType::Integer, FmiVersion::V3) => "Int32",
            (VarType::Other(name), _) => name,
        }
    }
}

/// One model variable.
#[derive(Debug, Clone)]
pub struct VarInfo {
    /// Its name.
    pub name: String,
    /// Its value reference.
    pub vr: u32,
    /// `parameter`, `input`, `output`, `local`, … (lower case, as in the XML).
    pub causality: String,
    /// `constant`, `fixed`, `tunable`, `discrete` or `continuous`.
    pub variability: String,
    /// `exact`, `approx` or `calculated`, when given.
    pub initial: Option<String>,
    /// Its type.
    pub ty: VarType,
    /// Its start value, formatted, when given.
    pub start: Option<String>,
}

impl VarInfo {
    /// Whether its value may be set before initialisation (a start value that is not calculated).
    pub fn settable_start(&self) -> bool {
        self.start.is_some() && self.initial.as_deref() != Some("calculated")
    }
}

/// What an FMU's model description says, in version-independent terms.
#[derive(Debug, Clone)]
pub struct FmuDescription {
    /// FMI 2.0 or 3.0.
    pub version: FmiVersion,
    /// The `fmiVersion` attribute.
    pub fmi_version: String,
    /// The `modelName` attribute.
    pub model_name: String,
    /// The Co-Simulation model identifier, when the FMU has that interface.
    pub cs_identifier: Option<String>,
    /// Whether it also offers Model Exchange.
    pub model_exchange: bool,
    /// Whether it offers Scheduled Execution (FMI 3).
    pub scheduled_execution: bool,
    /// `canGetAndSetFMUState` of the Co-Simulation interface.
    pub can_get_set_state: bool,
    /// `providesDirectionalDerivative(s)` of the Co-Simulation interface.
    pub directional_derivatives: bool,
    /// `canHandleVariableCommunicationStepSize`.
    pub variable_step: Option<bool>,
    /// `fixedInternalStepSize` (FMI 3), s.
    pub fixed_internal_step: Option<f64>,
    /// The default experiment's step size, s.
    pub default_step: Option<f64>,
    /// Every model variable, in model-description order.
    pub variables: Vec<VarInfo>,
}

impl FmuDescription {
    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&VarInfo> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Up to three variable names closest to `name` (edit distance), for error messages.
    pub fn nearest(&self, name: &str) -> Vec<&str> {
        let mut scored: Vec<(usize, &str)> = self
            .variables
            .iter()
            .map(|v| {
                (
                    edit_distance(&name.to_lowercase(), &v.name.to_lowercase()),
                    &*v.name,
                )
            })
            .collect();
        scored.sort();
        scored.into_iter().take(3).map(|(_, n)| n).collect()
    }
}

/// Levenshtein distance of two strings (by chars).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// An FMU unpacked into its own temporary directory (removed when dropped).
pub enum Import {
    /// An FMI 2.0 FMU.
    V2(Fmi2Import),
    /// An FMI 3.0 FMU.
    V3(Fmi3Import),
}

/// An opened FMU: the unpacked archive and its description.
pub struct Fmu {
    /// Where it was read from.
    pub path: PathBuf,
    /// Where that path was given, for messages.
    pub origin: FmuOrigin,
    /// The unpacked archive.
    pub import: Import,
    /// Its description.
    pub description: FmuDescription,
}

impl Fmu {
    /// Unpacks `path` into a fresh temporary directory and reads its model description.
    /// Fails with a message naming the file (as `origin` gave it) when it is
    /// missing, not a zip, has no modelDescription.xml, or is not FMI 2.0 or 3.0.
    pub fn open(path: &Path, origin: FmuOrigin) -> Result<Fmu, FmuError> {
        let fail = |message: String| FmuError::File {
            origin,
            path: path.to_path_buf(),
            message,
        };
        if !path.is_file() {
            return Err(fail("no such file".into()));
        }
        let peek = fmi::import::peek_descr_path(path).map_err(|e| match e {
            fmi::Error::Zip(z) => fail(format!("is not an FMU: not a zip archive ({z})")),
            fmi::Error::ArchiveStructure(_) => fail(no_description(path)),
            other => fail(format!("is not an FMU: {other}")),
        })?;
        let import = match peek.fmi_version.split('.').next() {
            Some("2") => Import::V2(fmi::import::from_path(path).map_err(|e| fail(e.to_string()))?),
            Some("3") => Import::V3(fmi::import::from_path(path).map_err(|e| fail(e.to_string()))?),
            _ => {
                return Err(fail(format!(
                    "has fmiVersion {:?}; only FMI 2.0 and 3.0 are supported",
                    peek.fmi_version
                )));
            }
        };
        let description = match &import {
            Import::V2(i) => describe2(i),
            Import::V3(i) => describe3(i),
        };
        Ok(Fmu {
            path: path.to_path_buf(),
            origin,
            import,
            description,
        })
    }

    /// Checks that the FMU has a Co-Simulation interface with a binary for this platform.
    pub fn require_cs_binary(&self) -> Result<&str, FmuError> {
        let fail = |message: String| FmuError::File {
            origin: self.origin,
            path: self.path.clone(),
            message,
        };
        let d = &self.description;
        let Some(id) = d.cs_identifier.as_deref() else {
            let has = if d.model_exchange {
                "only Model Exchange"
            } else {
                "no Co-Simulation interface"
            };
            return Err(fail(format!(
                "has {has}; mannhil runs FMUs for Co-Simulation (CoSimulation element in modelDescription.xml)"
            )));
        };
        let lib = match &self.import {
            Import::V2(i) => i.shared_lib_path(id),
            Import::V3(i) => i.shared_lib_path(id),
        };
        let lib = lib.map_err(|e| fail(e.to_string()))?;
        binary::check(self.unpacked(), &lib).map_err(fail)?;
        Ok(id)
    }

    /// The temporary directory the archive is unpacked in.
    pub fn unpacked(&self) -> &Path {
        match &self.import {
            Import::V2(i) => i.archive_path(),
            Import::V3(i) => i.archive_path(),
        }
    }
}

/// Why a zip without a top-level modelDescription.xml is not an FMU, naming
/// one found in a subfolder (an archive of the FMU's folder rather than its contents).
fn no_description(path: &Path) -> String {
    let nested = std::fs::File::open(path)
        .ok()
        .and_then(|f| zip::ZipArchive::new(f).ok())
        .and_then(|zip| {
            zip.file_names()
                .filter(|n| n.ends_with("/modelDescription.xml"))
                .min_by_key(|n| n.len())
                .map(str::to_string)
        });
    let mut message =
        "is not an FMU: modelDescription.xml is missing from the top of the archive".to_string();
    if let Some(nested) = nested {
        message += &format!(" (it holds {nested}: zip the folder's contents, not the folder)");
    }
    message
}

#[cfg(test)]
mod tests {
    use super::edit_distance;

    #[test]
    fn edit_distance_counts_insertions_deletions_and_substitutions() {
        assert_eq!(edit_distance("alpha", "alpha"), 0);
        assert_eq!(edit_distance("alpah", "alpha"), 2);
        assert_eq!(edit_distance("alph", "alpha"), 1);
        assert_eq!(edit_distance("", "q"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }
}
