//! `[plant.mapping]`: which FMU variables are the state, the inputs, the
//! command and the true uncertainty, and the parameters' start values;
//! resolved against the model description with errors that name the key.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::FmuError;
use super::describe::{FmuDescription, VarInfo, VarType};
use super::inspect::dims_text;

/// A parameter's start value: an integer (for Integer/Int32 parameters, or a
/// real one) or a real.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// An integer.
    Int(i64),
    /// A real.
    Real(f64),
}

/// `[plant.mapping]` of a `model = "fmu"` plant (configs/README.md).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FmuMapping {
    /// The state `x`, in order: real outputs or locals.
    pub states: Vec<String>,
    /// The inputs `u`, in order: real inputs.
    pub inputs: Vec<String>,
    /// The real input that takes the command `s`, if any.
    pub command: Option<String>,
    /// The real output that is the true uncertainty `f` (else 0).
    pub uncertainty: Option<String>,
    /// Start values of parameters, by name.
    pub parameters: BTreeMap<String, ParamValue>,
    /// When the FMU's uncertainty changes abruptly, s (for the metrics only).
    pub change_times_s: Vec<f64>,
}

/// The mapping resolved to value references.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// Value references of `x`.
    pub states: Vec<u32>,
    /// Value references of `u`.
    pub inputs: Vec<u32>,
    /// Value reference of `s`.
    pub command: Option<u32>,
    /// Value reference of `f`.
    pub uncertainty: Option<u32>,
    /// Real parameters: value reference and value.
    pub real_params: Vec<(u32, f64)>,
    /// Integer parameters: value reference and value.
    pub int_params: Vec<(u32, i32)>,
    /// Whether every state variable takes a start value (so `plant.x0` can be set).
    pub states_settable: bool,
}

/// The scalar variable `name`: an unknown name or an array is an error naming `key`.
fn lookup<'d>(d: &'d FmuDescription, key: String, name: &str) -> Result<&'d VarInfo, FmuError> {
    let wrong = |message: String| FmuError::Mapping {
        key: key.clone(),
        value: name.to_string(),
        message,
    };
    let v = d.variable(name).ok_or_else(|| {
        wrong(format!(
            "no such variable in the model description; nearest: {}",
            d.nearest(name).join(", ")
        ))
    })?;
    if !v.dims.is_empty() {
        return Err(wrong(format!(
            "is an array (dimensions {}); mannhil maps scalar variables only, \
             one per state, input or parameter",
            dims_text(d, &v.dims)
        )));
    }
    Ok(v)
}

fn expect(
    d: &FmuDescription,
    key: String,
    name: &str,
    causalities: &[&str],
) -> Result<u32, FmuError> {
    let v = lookup(d, key.clone(), name)?;
    let wrong = |message: String| FmuError::Mapping {
        key: key.clone(),
        value: name.to_string(),
        message,
    };
    if !causalities.contains(&v.causality.as_str()) {
        return Err(wrong(format!(
            "has causality {}, needs {}",
            v.causality,
            causalities.join(" or ")
        )));
    }
    if v.ty != VarType::Real {
        return Err(wrong(format!(
            "has type {}, needs {}",
            v.ty.name(d.version),
            VarType::Real.name(d.version)
        )));
    }
    Ok(v.vr)
}

impl FmuMapping {
    /// Resolves every name against `d`.
    pub fn resolve(&self, d: &FmuDescription) -> Result<Resolved, FmuError> {
        if self.states.is_empty() {
            return Err(FmuError::Missing {
                key: "plant.mapping.states",
                hint: " (the FMU variables that form x; `mannhil fmu inspect` lists them)",
            });
        }
        if self.inputs.is_empty() {
            return Err(FmuError::Missing {
                key: "plant.mapping.inputs",
                hint: " (the FMU inputs that take u)",
            });
        }
        let state_kinds = ["output", "local"];
        let mut states = Vec::new();
        let mut states_settable = true;
        for (i, name) in self.states.iter().enumerate() {
            let key = format!("plant.mapping.states[{i}]");
            states.push(expect(d, key, name, &state_kinds)?);
            states_settable &= d
                .variable(name)
                .is_some_and(|v| d.aliased(v).settable_start());
        }
        let inputs = (self.inputs.iter().enumerate())
            .map(|(i, name)| expect(d, format!("plant.mapping.inputs[{i}]"), name, &["input"]))
            .collect::<Result<Vec<_>, _>>()?;
        let command = (self.command.as_ref())
            .map(|name| expect(d, "plant.mapping.command".into(), name, &["input"]))
            .transpose()?;
        let uncertainty = (self.uncertainty.as_ref())
            .map(|name| expect(d, "plant.mapping.uncertainty".into(), name, &state_kinds))
            .transpose()?;
        let (real_params, int_params) = self.resolve_parameters(d)?;
        Ok(Resolved {
            states,
            inputs,
            command,
            uncertainty,
            real_params,
            int_params,
            states_settable,
        })
    }

    #[allow(clippy::type_complexity)]
    fn resolve_parameters(
        &self,
        d: &FmuDescription,
    ) -> Result<(Vec<(u32, f64)>, Vec<(u32, i32)>), FmuError> {
        let (mut reals, mut ints) = (Vec::new(), Vec::new());
        for (name, value) in &self.parameters {
            let key = format!("plant.mapping.parameters.{name}");
            let v = lookup(d, key.clone(), name)?;
            let wrong = |message: String| FmuError::Mapping {
                key: key.clone(),
                value: name.clone(),
                message,
            };
            if v.causality != "parameter" && !d.aliased(v).settable_start() {
                return Err(wrong(format!(
                    "has causality {} and no settable start value; needs a parameter",
                    v.causality
                )));
            }
            match (v.ty, *value) {
                (VarType::Real, ParamValue::Real(x)) => reals.push((v.vr, x)),
                (VarType::Real, ParamValue::Int(x)) => reals.push((v.vr, x as f64)),
                (VarType::Integer, ParamValue::Int(x)) => {
                    let x =
                        i32::try_from(x).map_err(|_| wrong(format!("{x} does not fit Int32")))?;
                    ints.push((v.vr, x));
                }
                (VarType::Integer, ParamValue::Real(x)) => {
                    return Err(wrong(format!("is an integer parameter, got {x}")));
                }
                (other, _) => {
                    return Err(wrong(format!(
                        "has type {}; only real and integer parameters can be set",
                        other.name(d.version)
                    )));
                }
            }
        }
        Ok((reals, ints))
    }
}
