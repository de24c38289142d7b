//! `[controller]`: one flat table on disk, two owners in memory. The
//! controller library's own gains and options are its [`ControllerParams`]
//! (its serde names are the keys); the harness adds what it needs to build
//! and run one ([`ControllerOptions`]: the LQR weights, the seed, initial
//! weights, error integration, the wind-up limit). Each key is read straight
//! into the part that owns it, so an error names `controller.<key>`; a knob
//! added to either struct is a key with no other edit.

use std::fmt;
use std::path::PathBuf;
use std::sync::OnceLock;

use controller::ControllerParams;
use serde::de::{DeserializeOwned, DeserializeSeed, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize, de};
use serde_aux::serde_introspection::serde_introspect;

/// `[controller]`: docs/model.md §2's knobs.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ControllerSection {
    /// The library's gains and options (`kind`, `N`, `n_s`, `c_w`, `w_q`,
    /// `w_regressor`, `gamma_w`, `gamma_v`, `kappa`, `k_z`, `Z_m`, `u_min`,
    /// `u_max`, `hedge`).
    #[serde(flatten)]
    pub params: ControllerParams,
    /// The harness's keys.
    #[serde(flatten)]
    pub options: ControllerOptions,
}

/// The `[controller]` keys the harness owns.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerOptions {
    /// LQR state weight: `Q = K_v I`.
    #[serde(rename = "K_v")]
    pub k_v: f64,
    /// LQR input weight: `R = K_r I`.
    #[serde(rename = "K_r")]
    pub k_r: f64,
    /// Seed of the initial weights.
    pub seed: u64,
    /// Initial weights in the docs/model.md §2 JSON schema, replacing the seeded ones.
    pub init_weights: Option<PathBuf>,
    /// The controller integrates the tracking error `e_I` (state 0 of the
    /// model) itself from the plant's tracked output; the plant sends the
    /// other states only (docs/protocol.md §4).
    pub integrate_error: bool,
    /// The run ends as diverged when any `|u_ad|` exceeds this (the adaptive
    /// term winding up, e.g. against the plant's input limits). Absent: never.
    pub u_ad_limit: Option<f64>,
}

impl Default for ControllerOptions {
    /// `K_v = K_r = 1`, seed 0, seeded weights, no integration, no limit.
    fn default() -> ControllerOptions {
        ControllerOptions {
            k_v: 1.0,
            k_r: 1.0,
            seed: 0,
            init_weights: None,
            integrate_error: false,
            u_ad_limit: None,
        }
    }
}

/// Which part owns a key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Owner {
    Params,
    Options,
}

impl Owner {
    fn of(key: &str) -> Option<Owner> {
        if serde_introspect::<ControllerParams>().contains(&key) {
            Some(Owner::Params)
        } else if serde_introspect::<ControllerOptions>().contains(&key) {
            Some(Owner::Options)
        } else {
            None
        }
    }
}

/// Every key of the section, for the unknown-key error.
fn all_keys() -> &'static [&'static str] {
    static KEYS: OnceLock<Vec<&'static str>> = OnceLock::new();
    KEYS.get_or_init(|| {
        let params = serde_introspect::<ControllerParams>();
        [params, serde_introspect::<ControllerOptions>()].concat()
    })
}

impl<'de> Deserialize<'de> for ControllerSection {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_map(SectionVisitor)
    }
}

struct SectionVisitor;

impl<'de> Visitor<'de> for SectionVisitor {
    type Value = ControllerSection;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("the [controller] table")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ControllerSection, A::Error> {
        let (mut params, mut options) = (toml::Table::new(), toml::Table::new());
        while let Some(key) = map.next_key::<String>()? {
            let Some(owner) = Owner::of(&key) else {
                return Err(de::Error::unknown_field(&key, all_keys()));
            };
            let value = match owner {
                Owner::Params => map.next_value_seed(Checked::<ControllerParams>::new(&key))?,
                Owner::Options => map.next_value_seed(Checked::<ControllerOptions>::new(&key))?,
            };
            match owner {
                Owner::Params => params.insert(key, value),
                Owner::Options => options.insert(key, value),
            };
        }
        Ok(ControllerSection {
            params: whole(params)?,
            options: whole(options)?,
        })
    }
}

/// The part `T` of the keys read, each already checked on its own.
fn whole<T: DeserializeOwned, E: de::Error>(table: toml::Table) -> Result<T, E> {
    T::deserialize(toml::Value::Table(table)).map_err(|e| E::custom(e.message()))
}

/// Reads one key's value and checks it as the part `T` would, so that a
/// wrong value fails while its key is the current path.
struct Checked<'k, T> {
    key: &'k str,
    part: std::marker::PhantomData<T>,
}

impl<'k, T> Checked<'k, T> {
    fn new(key: &'k str) -> Self {
        Checked {
            key,
            part: std::marker::PhantomData,
        }
    }
}

impl<'de, T: DeserializeOwned> DeserializeSeed<'de> for Checked<'_, T> {
    type Value = toml::Value;

    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<toml::Value, D::Error> {
        let value = toml::Value::deserialize(deserializer)?;
        let mut alone = toml::Table::new();
        alone.insert(self.key.to_owned(), value.clone());
        whole::<T, D::Error>(alone)?;
        Ok(value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section(text: &str) -> Result<ControllerSection, String> {
        let table: toml::Table = text.parse().unwrap();
        serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let path = e.path().to_string();
            format!("{path}: {}", e.into_inner().message())
        })
    }

    #[test]
    fn every_key_goes_to_its_owner_and_the_rest_keep_their_defaults() {
        let c = section("N = 8\nZ_m = 2.5\nK_v = 3.0\nseed = 9\nhedge = true").unwrap();
        assert_eq!(c.params.n_hidden, 8);
        assert_eq!(c.params.z_m, 2.5);
        assert!(c.params.hedge);
        assert_eq!((c.options.k_v, c.options.seed), (3.0, 9));
        let d = ControllerSection::default();
        assert_eq!(c.params.gamma_w, d.params.gamma_w);
        assert_eq!(c.options.k_r, d.options.k_r);
    }

    #[test]
    fn a_wrong_value_is_named_by_its_key_and_an_unknown_key_lists_them_all() {
        let why = section("gamma_w = \"fast\"").unwrap_err();
        assert!(why.starts_with("gamma_w: invalid type: string"), "{why}");
        let why = section("K_r = true").unwrap_err();
        assert!(why.starts_with("K_r: invalid type: boolean"), "{why}");
        let why = section("gama_w = 1.0").unwrap_err();
        assert!(why.contains("unknown field `gama_w`"), "{why}");
        assert!(why.contains("`gamma_w`") && why.contains("`K_v`"), "{why}");
    }

    #[test]
    fn the_section_writes_back_flat_and_reads_back_equal() {
        let mut c = ControllerSection::default();
        c.params.n_hidden = 6;
        c.params.u_max = Some(0.5);
        c.options.u_ad_limit = Some(2.0);
        let text = toml::to_string(&c).unwrap();
        assert!(
            text.contains("N = 6") && text.contains("u_ad_limit = 2.0"),
            "{text}"
        );
        assert_eq!(section(&text).unwrap(), c);
    }
}
