//! The `<ModelVariables>` of either FMI version, with what `<TypeDefinitions>`
//! gives a variable through its `declaredType` (unit, display unit, enumeration items).

use std::collections::HashMap;

use roxmltree::Node;

use super::xml::{at, child, missing, parsed, required};
use super::{Dim, FmiVersion, VarInfo, VarType};

/// What a variable inherits from the type it declares.
#[derive(Debug, Default)]
struct TypeDef {
    unit: Option<String>,
    display_unit: Option<String>,
    /// Enumeration items: value and name.
    items: Vec<(String, String)>,
}

/// The named types of `<TypeDefinitions>`: FMI 3 `<Float64Type name=…>` and
/// the like, FMI 2 `<SimpleType name=…><Real …/></SimpleType>`.
fn type_definitions(root: Node, version: FmiVersion) -> HashMap<String, TypeDef> {
    let Some(defs) = child(root, "TypeDefinitions") else {
        return HashMap::new();
    };
    let mut types = HashMap::new();
    for t in defs.children().filter(Node::is_element) {
        let body = match version {
            FmiVersion::V2 => t.children().find(Node::is_element),
            FmiVersion::V3 => Some(t),
        };
        let (Some(name), Some(body)) = (t.attribute("name"), body) else {
            continue;
        };
        let items = (body.children().filter(|i| i.has_tag_name("Item")))
            .filter_map(|i| Some((i.attribute("value")?.into(), i.attribute("name")?.into())))
            .collect();
        let def = TypeDef {
            unit: body.attribute("unit").map(str::to_string),
            display_unit: body.attribute("displayUnit").map(str::to_string),
            items,
        };
        types.insert(name.to_string(), def);
    }
    types
}

/// Every variable of the model description, in order; FMI 3 `<Alias>`es
/// follow the variable they alias.
pub(super) fn read(root: Node, version: FmiVersion) -> Result<Vec<VarInfo>, String> {
    let types = type_definitions(root, version);
    let Some(list) = child(root, "ModelVariables") else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for el in list.children().filter(Node::is_element) {
        match version {
            FmiVersion::V2 if el.has_tag_name("ScalarVariable") => {
                let v = read2(el, &types)?;
                let alias_of = (out.iter())
                    .find(|o: &&VarInfo| o.vr == v.vr && o.ty == v.ty && o.alias_of.is_none())
                    .map(|o| o.name.clone());
                out.push(VarInfo { alias_of, ..v });
            }
            FmiVersion::V3 => {
                if let Some(ty) = VarType::from_fmi3_tag(el.tag_name().name()) {
                    out.extend(read3(el, ty, &types)?);
                }
            }
            FmiVersion::V2 => {}
        }
    }
    Ok(out)
}

/// The attributes FMI 2 and 3 variables share, with the type-specific ones empty.
fn common(el: Node, ty: VarType, default_variability: &str) -> Result<VarInfo, String> {
    Ok(VarInfo {
        name: required(el, "name")?.to_string(),
        vr: parsed(el, "valueReference", "an unsigned 32-bit integer")?
            .ok_or_else(|| missing(el, "valueReference"))?,
        causality: el.attribute("causality").unwrap_or("local").to_string(),
        variability: (el.attribute("variability").unwrap_or(default_variability)).to_string(),
        initial: el.attribute("initial").map(str::to_string),
        ty,
        start: None,
        unit: None,
        display_unit: None,
        dims: Vec::new(),
        alias_of: None,
    })
}

/// Its unit and display unit: its own attributes, else its declared type's.
fn units(el: Node, types: &HashMap<String, TypeDef>) -> (Option<String>, Option<String>) {
    let declared = el.attribute("declaredType").and_then(|t| types.get(t));
    let own = |key: &str| el.attribute(key).map(str::to_string);
    (
        own("unit").or_else(|| declared.and_then(|d| d.unit.clone())),
        own("displayUnit").or_else(|| declared.and_then(|d| d.display_unit.clone())),
    )
}

/// The start value(s) as printed: words separated by single spaces, each
/// enumeration value followed by its item's name, e.g. `2 (Climb)`.
fn start_text(el: Node, words: &[&str], types: &HashMap<String, TypeDef>) -> String {
    let items = el.attribute("declaredType").and_then(|t| types.get(t));
    let word = |w: &&str| match items.and_then(|d| d.items.iter().find(|(v, _)| v == w)) {
        Some((_, name)) => format!("{w} ({name})"),
        None => w.to_string(),
    };
    words.iter().map(word).collect::<Vec<_>>().join(" ")
}

/// An FMI 2 `<ScalarVariable>`: its type is its one type element.
fn read2(sv: Node, types: &HashMap<String, TypeDef>) -> Result<VarInfo, String> {
    let typed = sv
        .children()
        .filter(Node::is_element)
        .find_map(|t| Some((t, VarType::from_fmi2_tag(t.tag_name().name())?)))
        .ok_or_else(|| {
            format!(
                "modelDescription.xml: {} has no Real, Integer, Boolean, String or Enumeration element",
                at(sv)
            )
        })?;
    let (t, ty) = typed;
    let default_variability = if ty == VarType::Real {
        "continuous"
    } else {
        "discrete"
    };
    let start = t.attribute("start").map(|s| match ty {
        VarType::String => format!("{s:?}"),
        _ => start_text(t, &s.split_whitespace().collect::<Vec<_>>(), types),
    });
    let (unit, display_unit) = units(t, types);
    Ok(VarInfo {
        start,
        unit,
        display_unit,
        ..common(sv, ty, default_variability)?
    })
}

/// An FMI 3 variable element and its `<Alias>`es.
fn read3(el: Node, ty: VarType, types: &HashMap<String, TypeDef>) -> Result<Vec<VarInfo>, String> {
    let default_variability = if matches!(ty, VarType::Real | VarType::Float32) {
        "continuous"
    } else {
        "discrete"
    };
    let start = match ty {
        VarType::String | VarType::Binary => {
            let values: Vec<String> = (el.children().filter(|c| c.has_tag_name("Start")))
                .map(|s| {
                    let value = s.attribute("value").unwrap_or("");
                    if ty == VarType::String {
                        format!("{value:?}")
                    } else {
                        value.to_string()
                    }
                })
                .collect();
            (!values.is_empty()).then(|| values.join(" "))
        }
        _ => (el.attribute("start"))
            .map(|s| start_text(el, &s.split_whitespace().collect::<Vec<_>>(), types)),
    };
    let (unit, display_unit) = units(el, types);
    let v = VarInfo {
        start,
        unit,
        display_unit,
        dims: dimensions(el)?,
        ..common(el, ty, default_variability)?
    };
    let mut all = Vec::new();
    for alias in el.children().filter(|c| c.has_tag_name("Alias")) {
        all.push(VarInfo {
            name: required(alias, "name")?.to_string(),
            start: None,
            display_unit: (alias.attribute("displayUnit").map(str::to_string))
                .or_else(|| v.display_unit.clone()),
            alias_of: Some(v.name.clone()),
            ..v.clone()
        });
    }
    all.insert(0, v);
    Ok(all)
}

/// An FMI 3 array's `<Dimension>`s: a fixed `start` or a structural parameter's `valueReference`.
fn dimensions(el: Node) -> Result<Vec<Dim>, String> {
    (el.children().filter(|c| c.has_tag_name("Dimension")))
        .map(|d| {
            if let Some(n) = parsed(d, "start", "an unsigned integer")? {
                Ok(Dim::Fixed(n))
            } else if let Some(vr) = parsed(d, "valueReference", "an unsigned 32-bit integer")? {
                Ok(Dim::Structural(vr))
            } else {
                Err(format!(
                    "modelDescription.xml: {} of {} has neither start nor valueReference",
                    at(d),
                    at(el)
                ))
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::xml::parse;
    use super::super::{Dim, FmiVersion, VarType};

    const FMI3: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="{t}" vendorAttr="x">
  <CoSimulation modelIdentifier="m" canGetAndSetFMUState="true" fixedInternalStepSize="0.01">
    <Annotations><Annotation type="com.vendor"><Anything deep="1"/></Annotation></Annotations>
  </CoSimulation>
  <UnitDefinitions><Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.3"/></Unit></UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Angle" unit="rad" displayUnit="deg"/>
    <EnumerationType name="E"><Item name="A" value="1"/><Item name="B" value="2"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="x" valueReference="1" causality="output" start="0" declaredType="Angle" nominal="2" unit="rad" relativeQuantity="false">
      <Alias name="x_view" displayUnit="deg"/>
    </Float64>
    <Enumeration name="e" valueReference="2" causality="parameter" variability="fixed" declaredType="E" start="2"/>
    <UInt64 name="n" valueReference="3" causality="structuralParameter" variability="fixed" start="2"/>
    <Float32 name="v" valueReference="4" start="1 2  3"><Dimension start="3"/><Dimension valueReference="3"/></Float32>
    <String name="s" valueReference="5" causality="parameter" variability="fixed"><Start value="a b"/></String>
    <Clock name="c" valueReference="6" causality="input"/>
    <VendorThing name="skipped" valueReference="7"/>
  </ModelVariables>
  <Annotations><Annotation type="com.vendor"/></Annotations>
</fmiModelDescription>"#;

    #[test]
    fn an_fmi3_description_with_units_aliases_enumerations_and_arrays_is_read_whole() {
        let d = parse(FMI3).unwrap();
        assert_eq!((d.version, d.token.as_str()), (FmiVersion::V3, "{t}"));
        assert!(d.can_get_set_state);
        assert_eq!(d.fixed_internal_step, Some(0.01));
        let names: Vec<&str> = d.variables.iter().map(|v| &*v.name).collect();
        assert_eq!(names, ["x", "x_view", "e", "n", "v", "s", "c"]);
        let x = d.variable("x").unwrap();
        assert_eq!(
            (x.unit.as_deref(), x.display_unit.as_deref()),
            (Some("rad"), Some("deg"))
        );
        assert_eq!(
            (x.causality.as_str(), x.variability.as_str()),
            ("output", "continuous")
        );
        let alias = d.variable("x_view").unwrap();
        assert_eq!((alias.vr, alias.alias_of.as_deref()), (1, Some("x")));
        assert_eq!(d.variable("e").unwrap().start.as_deref(), Some("2 (B)"));
        assert_eq!(d.variable("e").unwrap().ty.name(d.version), "Enumeration");
        assert_eq!(d.variable("n").unwrap().ty, VarType::UInt64);
        let v = d.variable("v").unwrap();
        assert_eq!(v.dims, [Dim::Fixed(3), Dim::Structural(3)]);
        assert_eq!(v.start.as_deref(), Some("1 2 3"));
        assert_eq!(d.variable("s").unwrap().start.as_deref(), Some("\"a b\""));
        let c = d.variable("c").unwrap();
        assert_eq!(
            (c.ty.name(d.version), c.variability.as_str()),
            ("Clock", "discrete")
        );
    }

    #[test]
    fn an_fmi2_alias_shares_value_reference_and_type_and_types_give_units() {
        let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{g}">
  <CoSimulation modelIdentifier="m" providesDirectionalDerivative="true" canGetAndSetFMUstate="true"/>
  <TypeDefinitions>
    <SimpleType name="Angle"><Real unit="rad" displayUnit="deg"/></SimpleType>
    <SimpleType name="E"><Enumeration><Item name="A" value="1"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <VendorAnnotations><Tool name="t"><X/></Tool></VendorAnnotations>
  <ModelVariables>
    <ScalarVariable name="a" valueReference="1" causality="output"><Real declaredType="Angle" start="0" nominal="1"/></ScalarVariable>
    <ScalarVariable name="b" valueReference="1"><Real/><Annotations><Tool name="t"/></Annotations></ScalarVariable>
    <ScalarVariable name="i" valueReference="1"><Integer start="4"/></ScalarVariable>
    <ScalarVariable name="e" valueReference="2" causality="parameter" variability="fixed"><Enumeration declaredType="E" start="1"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="3" causality="parameter" variability="fixed"><String start="hi"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let d = parse(xml).unwrap();
        assert!(d.directional_derivatives);
        assert!(d.can_get_set_state, "FMI 2 spells it canGetAndSetFMUstate");
        let a = d.variable("a").unwrap();
        assert_eq!(
            (a.unit.as_deref(), a.display_unit.as_deref()),
            (Some("rad"), Some("deg"))
        );
        assert_eq!(d.variable("b").unwrap().alias_of.as_deref(), Some("a"));
        assert_eq!(d.variable("i").unwrap().alias_of, None, "another type");
        assert_eq!(d.variable("i").unwrap().variability, "discrete");
        assert_eq!(d.variable("e").unwrap().start.as_deref(), Some("1 (A)"));
        assert_eq!(d.variable("s").unwrap().start.as_deref(), Some("\"hi\""));
    }

    #[test]
    fn a_bad_value_is_named_with_its_element_attribute_and_line() {
        let fmi3 = |body: &str| {
            format!(
                r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
<ModelVariables>{body}</ModelVariables></fmiModelDescription>"#
            )
        };
        let cases = [
            (
                fmi3(r#"<Float64 name="a" valueReference="x1"/>"#),
                r#"<Float64 name="a"> (line 2) has valueReference = "x1", not an unsigned 32-bit integer"#,
            ),
            (
                fmi3(r#"<Float64 name="a"/>"#),
                r#"<Float64 name="a"> (line 2) has no valueReference attribute"#,
            ),
            (
                fmi3(r#"<Float64 name="a" valueReference="1"><Dimension/></Float64>"#),
                "<Dimension> (line 2) of <Float64 name=\"a\"> (line 2) has neither start nor valueReference",
            ),
            (
                fmi3(r#"<Float64 name="a" valueReference="1"><Dimension start="-1"/></Float64>"#),
                r#"has start = "-1", not an unsigned integer"#,
            ),
            (
                r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><ModelVariables>
<ScalarVariable name="a" valueReference="1"/></ModelVariables></fmiModelDescription>"#
                    .to_string(),
                r#"<ScalarVariable name="a"> (line 2) has no Real, Integer, Boolean, String or Enumeration element"#,
            ),
            (
                r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
<CoSimulation modelIdentifier="m" canGetAndSetFMUState="yes"/></fmiModelDescription>"#
                    .to_string(),
                r#"<CoSimulation> (line 2) has canGetAndSetFMUState = "yes", not true or false"#,
            ),
            (
                r#"<fmiModelDescription fmiVersion="1.0" modelName="m"/>"#.to_string(),
                r#"has fmiVersion "1.0"; only FMI 2.0 and 3.0 are supported"#,
            ),
            (
                r#"<fmiModelDescription fmiVersion="3.0" modelName="m"/>"#.to_string(),
                "<fmiModelDescription> (line 1) has no instantiationToken attribute",
            ),
            (
                "<fmiModelDescription".to_string(),
                "modelDescription.xml is not well-formed XML",
            ),
        ];
        for (xml, expected) in cases {
            let message = parse(&xml).unwrap_err();
            assert!(
                message.contains(expected),
                "{message}\nexpected: {expected}"
            );
        }
    }
}
