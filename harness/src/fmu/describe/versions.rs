//! Reading each FMI version's model description into the version-independent
//! [`FmuDescription`].

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi3::import::Fmi3Import;
use fmi::schema::fmi3::{AbstractVariableTrait, InitializableVariableTrait, Variable};
use fmi::traits::FmiImport;

use super::{FmiVersion, FmuDescription, VarInfo, VarType};

/// The description of an FMI 2.0 FMU, read from its modelDescription.xml.
pub(super) fn describe2(import: &Fmi2Import) -> FmuDescription {
    let md = import.model_description();
    let cs = md.co_simulation.as_ref();
    let variables = md
        .model_variables
        .variables
        .iter()
        .map(|v| {
            use fmi::schema::fmi2::ScalarVariableElement as E;
            let (ty, start) = match &v.elem {
                E::Real(r) => (VarType::Real, r.start.map(|s| s.to_string())),
                E::Integer(i) => (VarType::Integer, i.start.map(|s| s.to_string())),
                E::Boolean(b) => (
                    VarType::Other("Boolean".into()),
                    b.start.map(|s| s.to_string()),
                ),
                E::String => (VarType::Other("String".into()), None),
                E::Enumeration => (VarType::Other("Enumeration".into()), None),
            };
            let default_variability = if ty == VarType::Real {
                "continuous"
            } else {
                "discrete"
            };
            VarInfo {
                name: v.name.clone(),
                vr: v.value_reference,
                causality: v.causality.to_string(),
                variability: v
                    .variability
                    .map_or(default_variability.to_string(), |x| x.to_string()),
                initial: v.initial.as_ref().map(|i| i.to_string()),
                ty,
                start,
            }
        })
        .collect();
    FmuDescription {
        version: FmiVersion::V2,
        fmi_version: md.fmi_version.clone(),
        model_name: md.model_name.clone(),
        cs_identifier: cs.map(|c| c.model_identifier.clone()),
        model_exchange: md.model_exchange.is_some(),
        scheduled_execution: false,
        can_get_set_state: cs
            .and_then(|c| c.can_get_and_set_fmu_state)
            .unwrap_or(false),
        directional_derivatives: cs
            .and_then(|c| c.provides_directional_derivative)
            .unwrap_or(false),
        variable_step: cs.and_then(|c| c.can_handle_variable_communication_step_size),
        fixed_internal_step: None,
        default_step: md.default_experiment.as_ref().and_then(|d| d.step_size),
        variables,
    }
}

/// The type and formatted start value of an FMI 3 variable.
fn type_and_start3(v: &Variable) -> (VarType, Option<String>, Option<String>) {
    fn fmt<T: ToString>(s: Option<&[T]>) -> Option<String> {
        s.map(|s| s.iter().map(T::to_string).collect::<Vec<_>>().join(" "))
    }
    let initial = |i: Option<fmi::schema::fmi3::Initial>| i.map(|i| i.to_string());
    match v {
        Variable::Float64(x) => (VarType::Real, fmt(x.start()), initial(x.initial())),
        Variable::Int32(x) => (VarType::Integer, fmt(x.start()), initial(x.initial())),
        Variable::Float32(x) => (
            VarType::Other("Float32".into()),
            fmt(x.start()),
            initial(x.initial()),
        ),
        Variable::Int64(x) => (
            VarType::Other("Int64".into()),
            fmt(x.start()),
            initial(x.initial()),
        ),
        Variable::Boolean(x) => (
            VarType::Other("Boolean".into()),
            fmt(x.start()),
            initial(x.initial()),
        ),
        other => (
            VarType::Other(format!("{:?}", abstract3(other).data_type())),
            None,
            None,
        ),
    }
}

/// The description of an FMI 3.0 FMU, read from its modelDescription.xml.
pub(super) fn describe3(import: &Fmi3Import) -> FmuDescription {
    let md = import.model_description();
    let cs = md.co_simulation.as_ref();
    let variables = md
        .model_variables
        .variables
        .iter()
        .map(|v| {
            let a = abstract3(v);
            let (ty, start, initial) = type_and_start3(v);
            VarInfo {
                name: a.name().to_string(),
                vr: a.value_reference(),
                causality: a.causality().to_string(),
                variability: a.variability().to_string(),
                initial,
                ty,
                start,
            }
        })
        .collect();
    FmuDescription {
        version: FmiVersion::V3,
        fmi_version: md.fmi_version.clone(),
        model_name: md.model_name.clone(),
        cs_identifier: cs.map(|c| c.model_identifier.clone()),
        model_exchange: md.model_exchange.is_some(),
        scheduled_execution: md.scheduled_execution.is_some(),
        can_get_set_state: cs
            .and_then(|c| c.can_get_and_set_fmu_state)
            .unwrap_or(false),
        directional_derivatives: cs
            .and_then(|c| c.provides_directional_derivatives)
            .unwrap_or(false),
        variable_step: cs.and_then(|c| c.can_handle_variable_communication_step_size),
        fixed_internal_step: cs.and_then(|c| c.fixed_internal_step_size),
        default_step: md.default_experiment.as_ref().and_then(|d| d.step_size),
        variables,
    }
}

/// The version-independent view of an FMI 3 variable.
fn abstract3(v: &Variable) -> &dyn AbstractVariableTrait {
    match v {
        Variable::Int8(x) => x,
        Variable::UInt8(x) => x,
        Variable::Int16(x) => x,
        Variable::UInt16(x) => x,
        Variable::Int32(x) => x,
        Variable::UInt32(x) => x,
        Variable::Int64(x) => x,
        Variable::UInt64(x) => x,
        Variable::Float32(x) => x,
        Variable::Float64(x) => x,
        Variable::Boolean(x) => x,
        Variable::String(x) => x,
        Variable::Binary(x) => x,
        Variable::Clock(x) => x,
    }
}
