//! Reading modelDescription.xml tolerantly with `roxmltree` (a read-only DOM):
//! every element and attribute of the FMI 2.0 and 3.0 standards is accepted,
//! and vendor annotations and attributes mannhil does not use are skipped.
//!
//! The `fmi` crate's own parser (`fmi-schema` 0.8) refuses any attribute it
//! does not model, such as `unit` and `nominal` on FMI 3.0 variables, so it is
//! not used for reading. A value mannhil uses that does not parse is an error
//! naming the element, the attribute and the value.

use roxmltree::{Document, Node};

use super::variables;
use super::{FmiVersion, FmuDescription};

/// The element `node` for messages: `<Float64 name="alpha">` (line 12).
pub(super) fn at(node: Node) -> String {
    let line = node.document().text_pos_at(node.range().start).row;
    match node.attribute("name") {
        Some(name) => format!("<{} name={name:?}> (line {line})", node.tag_name().name()),
        None => format!("<{}> (line {line})", node.tag_name().name()),
    }
}

/// The attribute `key` of `node`, which must be there.
pub(super) fn required<'a>(node: Node<'a, '_>, key: &str) -> Result<&'a str, String> {
    node.attribute(key).ok_or_else(|| missing(node, key))
}

/// Says that `node` lacks the required attribute `key`.
pub(super) fn missing(node: Node, key: &str) -> String {
    format!("modelDescription.xml: {} has no {key} attribute", at(node))
}

/// The attribute `key` of `node` parsed as a `T` (`what` names the type for the message).
pub(super) fn parsed<T: std::str::FromStr>(
    node: Node,
    key: &str,
    what: &str,
) -> Result<Option<T>, String> {
    node.attribute(key)
        .map(|text| {
            text.trim().parse().map_err(|_| {
                format!(
                    "modelDescription.xml: {} has {key} = {text:?}, not {what}",
                    at(node)
                )
            })
        })
        .transpose()
}

/// The boolean attribute `key` of `node` (`true`, `false`, `1` or `0`, as XML Schema allows).
fn boolean(node: Node, key: &str) -> Result<Option<bool>, String> {
    match node.attribute(key).map(str::trim) {
        None => Ok(None),
        Some("true" | "1") => Ok(Some(true)),
        Some("false" | "0") => Ok(Some(false)),
        Some(other) => Err(format!(
            "modelDescription.xml: {} has {key} = {other:?}, not true or false",
            at(node)
        )),
    }
}

/// The first child element of `node` called `tag`.
pub(super) fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|c| c.has_tag_name(tag))
}

/// Reads a whole model description (either FMI version).
pub(super) fn parse(xml: &str) -> Result<FmuDescription, String> {
    let doc = Document::parse(xml)
        .map_err(|e| format!("modelDescription.xml is not well-formed XML: {e}"))?;
    let root = doc.root_element();
    if !root.has_tag_name("fmiModelDescription") {
        return Err(format!(
            "modelDescription.xml: the root element is <{}>, not <fmiModelDescription>",
            root.tag_name().name()
        ));
    }
    let fmi_version = required(root, "fmiVersion")?.to_string();
    let version = match fmi_version.split('.').next() {
        Some("2") => FmiVersion::V2,
        Some("3") => FmiVersion::V3,
        _ => {
            return Err(format!(
                "has fmiVersion {fmi_version:?}; only FMI 2.0 and 3.0 are supported"
            ));
        }
    };
    let token_key = match version {
        FmiVersion::V2 => "guid",
        FmiVersion::V3 => "instantiationToken",
    };
    let cs = child(root, "CoSimulation");
    let me = child(root, "ModelExchange");
    // The flags are those of the interface mannhil uses: Co-Simulation when offered.
    let used = cs.or(me);
    let flag = |key: &str| {
        used.map(|c| boolean(c, key))
            .transpose()
            .map(Option::flatten)
    };
    // The two versions spell these flags differently (FMI 2 `FMUstate`, FMI 3 `FMUState`).
    let (state_key, directional_key) = match version {
        FmiVersion::V2 => ("canGetAndSetFMUstate", "providesDirectionalDerivative"),
        FmiVersion::V3 => ("canGetAndSetFMUState", "providesDirectionalDerivatives"),
    };
    let experiment = child(root, "DefaultExperiment");
    Ok(FmuDescription {
        version,
        fmi_version,
        model_name: required(root, "modelName")?.to_string(),
        token: required(root, token_key)?.to_string(),
        cs_identifier: cs
            .map(|c| required(c, "modelIdentifier").map(str::to_string))
            .transpose()?,
        me_identifier: me
            .map(|c| required(c, "modelIdentifier").map(str::to_string))
            .transpose()?,
        continuous_states: structure_count(
            root,
            version,
            "Derivatives",
            "ContinuousStateDerivative",
        ),
        event_indicators: event_indicators(root, version)?,
        scheduled_execution: child(root, "ScheduledExecution").is_some(),
        can_get_set_state: flag(state_key)?.unwrap_or(false),
        directional_derivatives: flag(directional_key)?.unwrap_or(false),
        variable_step: cs
            .map(|c| boolean(c, "canHandleVariableCommunicationStepSize"))
            .transpose()?
            .flatten(),
        fixed_internal_step: cs
            .map(|c| parsed(c, "fixedInternalStepSize", "a number"))
            .transpose()?
            .flatten(),
        default_step: experiment
            .map(|e| parsed(e, "stepSize", "a number"))
            .transpose()?
            .flatten(),
        variables: variables::read(root, version)?,
    })
}

/// How many entries the model structure lists: FMI 2 `<fmi2>`'s `<Unknown>`
/// children, FMI 3 `<fmi3>` elements.
fn structure_count(root: Node, version: FmiVersion, fmi2: &str, fmi3: &str) -> usize {
    let Some(structure) = child(root, "ModelStructure") else {
        return 0;
    };
    match version {
        FmiVersion::V2 => child(structure, fmi2).map_or(0, |list| {
            list.children()
                .filter(|c| c.has_tag_name("Unknown"))
                .count()
        }),
        FmiVersion::V3 => structure
            .children()
            .filter(|c| c.has_tag_name(fmi3))
            .count(),
    }
}

/// The number of event indicators: FMI 2 `numberOfEventIndicators`, FMI 3 `<EventIndicator>`s.
fn event_indicators(root: Node, version: FmiVersion) -> Result<usize, String> {
    Ok(match version {
        FmiVersion::V2 => {
            parsed(root, "numberOfEventIndicators", "a non-negative integer")?.unwrap_or(0)
        }
        FmiVersion::V3 => structure_count(root, version, "", "EventIndicator"),
    })
}
