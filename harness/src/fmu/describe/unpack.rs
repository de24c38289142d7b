//! Reading an FMU archive and unpacking it for the `fmi` crate, which loads
//! the binary and calls it.
//!
//! `fmi::import::from_path` would parse modelDescription.xml again with
//! `fmi-schema` 0.8, which refuses every attribute it does not model (`unit`,
//! `nominal`, …). Its loader reads only the model identifier and the
//! instantiation token (FMI 2: `guid`) from the description. So the archive
//! is unpacked here, and the import is given a description holding just these,
//! written by `fmi-schema` itself; mannhil reads the real one with [`super::xml`].

use std::fs::File;
use std::io::Read as _;
use std::path::Path;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi3::import::Fmi3Import;
use fmi::schema::traits::FmiModelDescription as _;
use fmi::traits::FmiImport as _;
use zip::ZipArchive;
use zip::result::ZipError;

use super::{FmiVersion, FmuDescription, Import};

/// The text of the archive's modelDescription.xml, or why there is none.
pub(super) fn read_description(path: &Path) -> Result<String, String> {
    let file = File::open(path).map_err(|e| format!("cannot be read: {e}"))?;
    let mut zip =
        ZipArchive::new(file).map_err(|z| format!("is not an FMU: not a zip archive ({z})"))?;
    let nested = nested_description(&zip);
    let mut entry = match zip.by_name("modelDescription.xml") {
        Ok(entry) => entry,
        Err(ZipError::FileNotFound) => return Err(no_description(nested)),
        Err(e) => return Err(format!("cannot read modelDescription.xml: {e}")),
    };
    let mut xml = String::new();
    entry
        .read_to_string(&mut xml)
        .map_err(|e| format!("cannot read modelDescription.xml as UTF-8 text: {e}"))?;
    Ok(xml)
}

/// The shallowest `…/modelDescription.xml` in a subfolder of the archive.
fn nested_description(zip: &ZipArchive<File>) -> Option<String> {
    zip.file_names()
        .filter(|n| n.ends_with("/modelDescription.xml"))
        .min_by_key(|n| n.len())
        .map(str::to_string)
}

/// Why a zip without a top-level modelDescription.xml is not an FMU, naming
/// one found in a subfolder (an archive of the FMU's folder rather than its contents).
fn no_description(nested: Option<String>) -> String {
    let mut message =
        "is not an FMU: modelDescription.xml is missing from the top of the archive".to_string();
    if let Some(nested) = nested {
        message += &format!(" (it holds {nested}: zip the folder's contents, not the folder)");
    }
    message
}

/// Unpacks `path` into a fresh temporary directory (removed when the import is dropped).
pub(super) fn unpack(path: &Path, d: &FmuDescription) -> Result<Import, String> {
    let file = File::open(path).map_err(|e| format!("cannot be read: {e}"))?;
    let mut zip =
        ZipArchive::new(file).map_err(|z| format!("is not an FMU: not a zip archive ({z})"))?;
    let dir = tempfile::Builder::new()
        .prefix("fmi-rs")
        .tempdir()
        .map_err(|e| format!("cannot make a temporary directory to unpack it: {e}"))?;
    zip.extract(dir.path())
        .map_err(|e| format!("cannot be unpacked into {}: {e}", dir.path().display()))?;
    let loader = |e: fmi::schema::Error| format!("the fmi crate refuses its identity: {e}");
    Ok(match d.version {
        FmiVersion::V2 => {
            let xml = loader_description2(d).serialize().map_err(loader)?;
            Import::V2(Fmi2Import::new(dir, &xml).map_err(|e| e.to_string())?)
        }
        FmiVersion::V3 => {
            let xml = loader_description3(d).serialize().map_err(loader)?;
            Import::V3(Fmi3Import::new(dir, &xml).map_err(|e| e.to_string())?)
        }
    })
}

/// The FMI 2 description the loader needs: version, name, guid, interface identifiers.
fn loader_description2(d: &FmuDescription) -> fmi::schema::fmi2::Fmi2ModelDescription {
    use fmi::schema::fmi2::{CoSimulation, Fmi2ModelDescription, ModelExchange};
    Fmi2ModelDescription {
        fmi_version: d.fmi_version.clone(),
        model_name: d.model_name.clone(),
        guid: d.token.clone(),
        co_simulation: d
            .cs_identifier
            .clone()
            .map(|model_identifier| CoSimulation {
                model_identifier,
                ..Default::default()
            }),
        model_exchange: d
            .me_identifier
            .clone()
            .map(|model_identifier| ModelExchange {
                model_identifier,
                ..Default::default()
            }),
        ..Default::default()
    }
}

/// The FMI 3 description the loader needs: version, name, token, interface identifiers.
fn loader_description3(d: &FmuDescription) -> fmi::schema::fmi3::Fmi3ModelDescription {
    use fmi::schema::fmi3::{Fmi3CoSimulation, Fmi3ModelDescription, Fmi3ModelExchange};
    Fmi3ModelDescription {
        fmi_version: d.fmi_version.clone(),
        model_name: d.model_name.clone(),
        instantiation_token: d.token.clone(),
        co_simulation: d
            .cs_identifier
            .clone()
            .map(|model_identifier| Fmi3CoSimulation {
                model_identifier,
                ..Default::default()
            }),
        model_exchange: d
            .me_identifier
            .clone()
            .map(|model_identifier| Fmi3ModelExchange {
                model_identifier,
                ..Default::default()
            }),
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::super::xml::parse;
    use super::{loader_description2, loader_description3};
    use fmi::schema::traits::FmiModelDescription;

    #[test]
    fn the_loader_reads_back_the_identity_with_markup_in_it() {
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="a&amp;b" instantiationToken="{&lt;1&quot;}">
            <CoSimulation modelIdentifier="m"/></fmiModelDescription>"#;
        let d = parse(xml).unwrap();
        let back = fmi::schema::fmi3::Fmi3ModelDescription::deserialize(
            &loader_description3(&d).serialize().unwrap(),
        )
        .unwrap();
        assert_eq!(back.instantiation_token, "{<1\"}");
        assert_eq!(back.model_name, "a&b");
        assert_eq!(back.co_simulation.unwrap().model_identifier, "m");
        let xml2 = r#"<fmiModelDescription fmiVersion="2.0" modelName="n" guid="{g&amp;}">
            <CoSimulation modelIdentifier="m2"/></fmiModelDescription>"#;
        let d2 = parse(xml2).unwrap();
        let back2 = fmi::schema::fmi2::Fmi2ModelDescription::deserialize(
            &loader_description2(&d2).serialize().unwrap(),
        )
        .unwrap();
        assert_eq!(back2.guid, "{g&}");
        assert_eq!(back2.co_simulation.unwrap().model_identifier, "m2");
    }
}
