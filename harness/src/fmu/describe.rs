//! Opening an FMU and describing it independently of its FMI version: what
//! `mannhil fmu inspect` prints and what the mapping is checked against.

use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi3::import::Fmi3Import;
use fmi::traits::FmiImport;

use super::{FmuError, FmuOrigin};

mod binary;
mod unpack;
mod variables;
mod xml;

/// The FMI major version of an FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0.
    V2,
    /// FMI 3.0.
    V3,
}

/// The FMI interface mannhil runs an FMU through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// Co-Simulation: the FMU integrates itself, one `doStep` per period.
    CoSimulation,
    /// Model Exchange: mannhil integrates the FMU's continuous states (fmu/me.rs).
    ModelExchange,
}

impl Interface {
    /// The interface as the standard names it, e.g. `Model Exchange`.
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}

/// The type of a variable: every type of FMI 2.0 and 3.0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// FMI 2 `Real` / FMI 3 `Float64`.
    Real,
    /// FMI 2 `Integer` / FMI 3 `Int32`.
    Integer,
    /// FMI 3 `Float32`.
    Float32,
    /// FMI 3 `Int8`.
    Int8,
    /// FMI 3 `UInt8`.
    UInt8,
    /// FMI 3 `Int16`.
    Int16,
    /// FMI 3 `UInt16`.
    UInt16,
    /// FMI 3 `UInt32`.
    UInt32,
    /// FMI 3 `Int64`.
    Int64,
    /// FMI 3 `UInt64`.
    UInt64,
    /// `Boolean`.
    Boolean,
    /// `String`.
    String,
    /// FMI 3 `Binary`.
    Binary,
    /// FMI 3 `Clock`.
    Clock,
    /// `Enumeration`.
    Enumeration,
}

/// The FMI 3 element names of the types, Float64 and Int32 first.
const FMI3_TYPES: [(&str, VarType); 15] = [
    ("Float64", VarType::Real),
    ("Int32", VarType::Integer),
    ("Float32", VarType::Float32),
    ("Int8", VarType::Int8),
    ("UInt8", VarType::UInt8),
    ("Int16", VarType::Int16),
    ("UInt16", VarType::UInt16),
    ("UInt32", VarType::UInt32),
    ("Int64", VarType::Int64),
    ("UInt64", VarType::UInt64),
    ("Boolean", VarType::Boolean),
    ("String", VarType::String),
    ("Binary", VarType::Binary),
    ("Clock", VarType::Clock),
    ("Enumeration", VarType::Enumeration),
];

impl VarType {
    /// The standard's name of the type in FMI version `v` (`Real` in 2.0 is `Float64` in 3.0).
    pub fn name(self, v: FmiVersion) -> &'static str {
        match (self, v) {
            (VarType::Real, FmiVersion::V2) => "Real",
            (VarType::Integer, FmiVersion::V2) => "Integer",
            _ => FMI3_TYPES
                .iter()
                .find(|(_, t)| *t == self)
                .map_or("?", |(n, _)| n),
        }
    }

    /// The type of an FMI 3 variable element, e.g. `UInt64` (none for other elements).
    fn from_fmi3_tag(tag: &str) -> Option<VarType> {
        FMI3_TYPES.iter().find(|(n, _)| *n == tag).map(|(_, t)| *t)
    }

    /// The type of an FMI 2 `<ScalarVariable>`'s type element, e.g. `Real`.
    fn from_fmi2_tag(tag: &str) -> Option<VarType> {
        match tag {
            "Real" => Some(VarType::Real),
            "Integer" => Some(VarType::Integer),
            "Boolean" => Some(VarType::Boolean),
            "String" => Some(VarType::String),
            "Enumeration" => Some(VarType::Enumeration),
            _ => None,
        }
    }
}

/// One dimension of an FMI 3 array variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dim {
    /// A fixed size (`<Dimension start="3"/>`).
    Fixed(u64),
    /// The size held by the structural parameter with this value reference.
    Structural(u32),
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
    /// Its start value, formatted, when given (array elements separated by spaces).
    pub start: Option<String>,
    /// Its unit, its own or its declared type's.
    pub unit: Option<String>,
    /// The unit it is shown in by default, its own or its declared type's.
    pub display_unit: Option<String>,
    /// Its dimensions; empty for a scalar.
    pub dims: Vec<Dim>,
    /// The variable it aliases: it is an FMI 3 `<Alias>`, or an FMI 2 variable
    /// with an earlier one's value reference and type.
    pub alias_of: Option<String>,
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
    /// The `instantiationToken` (FMI 3) or `guid` (FMI 2) the binary checks.
    pub token: String,
    /// The Co-Simulation model identifier, when the FMU has that interface.
    pub cs_identifier: Option<String>,
    /// The Model Exchange model identifier, when the FMU has that interface.
    pub me_identifier: Option<String>,
    /// The number of continuous states (`<Derivatives>` in the model structure).
    pub continuous_states: usize,
    /// The number of event indicators (Model Exchange).
    pub event_indicators: usize,
    /// Whether it offers Scheduled Execution (FMI 3).
    pub scheduled_execution: bool,
    /// `canGetAndSetFMUstate` (FMI 2) / `canGetAndSetFMUState` (FMI 3) of the interface used.
    pub can_get_set_state: bool,
    /// `providesDirectionalDerivative(s)` of the interface used.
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

    /// The variable `v` aliases, or `v` itself: the one whose start value and `initial` count.
    pub fn aliased<'a>(&'a self, v: &'a VarInfo) -> &'a VarInfo {
        (v.alias_of.as_deref())
            .and_then(|name| self.variable(name))
            .unwrap_or(v)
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
    /// The description is read tolerantly (describe/xml.rs); the `fmi` crate only loads the binary.
    pub fn open(path: &Path, origin: FmuOrigin) -> Result<Fmu, FmuError> {
        let fail = |message: String| FmuError::File {
            origin,
            path: path.to_path_buf(),
            message,
        };
        if !path.is_file() {
            return Err(fail("no such file".into()));
        }
        let xml = unpack::read_description(path).map_err(&fail)?;
        let description = xml::parse(&xml).map_err(&fail)?;
        let import = unpack::unpack(path, &description).map_err(&fail)?;
        Ok(Fmu {
            path: path.to_path_buf(),
            origin,
            import,
            description,
        })
    }

    /// The interface mannhil uses: Co-Simulation when offered, else Model Exchange.
    pub fn interface(&self) -> Option<Interface> {
        let d = &self.description;
        match (&d.cs_identifier, &d.me_identifier) {
            (Some(_), _) => Some(Interface::CoSimulation),
            (None, Some(_)) => Some(Interface::ModelExchange),
            (None, None) => None,
        }
    }

    /// Checks that the FMU has an interface mannhil runs (Co-Simulation or
    /// Model Exchange) with a binary for this platform; returns it and its model identifier.
    pub fn require_binary(&self) -> Result<(Interface, &str), FmuError> {
        let fail = |message: String| FmuError::File {
            origin: self.origin,
            path: self.path.clone(),
            message,
        };
        let d = &self.description;
        let (interface, id) = match (self.interface(), &d.cs_identifier, &d.me_identifier) {
            (Some(Interface::CoSimulation), Some(id), _) => (Interface::CoSimulation, id),
            (Some(Interface::ModelExchange), _, Some(id)) => (Interface::ModelExchange, id),
            _ => {
                return Err(fail(
                    "has neither a Co-Simulation nor a Model Exchange interface; mannhil runs \
                     FMUs through one of them (CoSimulation or ModelExchange element in \
                     modelDescription.xml)"
                        .into(),
                ));
            }
        };
        let lib = match &self.import {
            Import::V2(i) => i.shared_lib_path(id),
            Import::V3(i) => i.shared_lib_path(id),
        };
        let lib = lib.map_err(|e| fail(e.to_string()))?;
        binary::check(self.unpacked(), &lib).map_err(fail)?;
        Ok((interface, id))
    }

    /// The temporary directory the archive is unpacked in.
    pub fn unpacked(&self) -> &Path {
        match &self.import {
            Import::V2(i) => i.archive_path(),
            Import::V3(i) => i.archive_path(),
        }
    }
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
