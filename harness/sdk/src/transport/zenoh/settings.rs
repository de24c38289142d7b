//! What a Zenoh session of one side is told: mode, endpoints, lease, TLS.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::transport::error::OpenError;

/// Zenoh's session mode.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ZenohMode {
    /// Talks to its peers directly (default).
    #[default]
    Peer,
    /// Talks through a Zenoh router it connects to.
    Client,
}

impl ZenohMode {
    fn json5(self) -> &'static str {
        match self {
            ZenohMode::Peer => "\"peer\"",
            ZenohMode::Client => "\"client\"",
        }
    }
}

/// TLS on Zenoh's `tls/…` links (and `quic/…`, which is always TLS).
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TlsSettings {
    /// The certificate authority that signed the peer's certificate (PEM).
    pub root_ca: PathBuf,
    /// This side's certificate (PEM): needed to listen, and to connect with mutual TLS.
    pub certificate: Option<PathBuf>,
    /// This side's private key (PEM), with `certificate`.
    pub private_key: Option<PathBuf>,
    /// Mutual TLS: a listener refuses a peer without a certificate signed by `root_ca`.
    #[serde(default)]
    pub mutual: bool,
}

/// One side's Zenoh session settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ZenohSettings {
    /// Peer (default) or client.
    pub mode: ZenohMode,
    /// Endpoints to listen on, e.g. `tcp/10.0.0.1:7447` (none: do not listen).
    pub listen: Vec<String>,
    /// Endpoints to connect to, e.g. `tcp/10.0.0.1:7447`.
    pub connect: Vec<String>,
    /// A Zenoh JSON5 config file read first; the keys above override it.
    pub config_file: Option<PathBuf>,
    /// How long a link may stay silent before Zenoh closes it, ms (Zenoh's
    /// own default is 10 000; four keep-alives go out per lease).
    pub lease_ms: u64,
    /// TLS certificates, for `tls/…` and `quic/…` endpoints.
    pub tls: Option<TlsSettings>,
}

impl Default for ZenohSettings {
    fn default() -> Self {
        ZenohSettings {
            mode: ZenohMode::Peer,
            listen: Vec::new(),
            connect: Vec::new(),
            config_file: None,
            lease_ms: 1_000,
            tls: None,
        }
    }
}

/// A JSON string literal of `value`.
fn json_string(value: &str) -> String {
    let mut out = String::with_capacity(value.len() + 2);
    out.push('"');
    for c in value.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn json_list(values: &[String]) -> String {
    let items: Vec<String> = values.iter().map(|v| json_string(v)).collect();
    format!("[{}]", items.join(","))
}

impl ZenohSettings {
    /// Every endpoint parses as a Zenoh endpoint and the lease is not 0;
    /// else `(key, value, what is wrong)`.
    pub fn check(&self) -> Result<(), (&'static str, String, String)> {
        for (key, list) in [("listen", &self.listen), ("connect", &self.connect)] {
            for e in list {
                if let Err(why) = e.parse::<zenoh::config::EndPoint>() {
                    let why = format!("must be Zenoh endpoints like \"tcp/10.0.0.1:7447\" ({why})");
                    return Err((key, format!("{e:?}"), why));
                }
            }
        }
        if self.lease_ms == 0 {
            return Err(("lease_ms", "0".into(), "must be > 0 ms".into()));
        }
        if let Some(tls) = &self.tls {
            match (&tls.certificate, &tls.private_key) {
                (Some(_), None) => {
                    let value = format!("{:?}", tls.certificate.as_ref().unwrap());
                    return Err(("tls.certificate", value, "needs tls.private_key".into()));
                }
                (None, Some(key)) => {
                    let value = format!("{key:?}");
                    return Err(("tls.private_key", value, "needs tls.certificate".into()));
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The files the settings name, each with its key (`config_file`,
    /// `tls.root_ca`, `tls.certificate`, `tls.private_key`).
    pub fn files(&self) -> Vec<(&'static str, &Path)> {
        let mut files = Vec::new();
        if let Some(p) = &self.config_file {
            files.push(("config_file", p.as_path()));
        }
        if let Some(tls) = &self.tls {
            files.push(("tls.root_ca", tls.root_ca.as_path()));
            for (key, p) in [
                ("tls.certificate", &tls.certificate),
                ("tls.private_key", &tls.private_key),
            ] {
                if let Some(p) = p {
                    files.push((key, p.as_path()));
                }
            }
        }
        files
    }

    /// The Zenoh config: the file (if any), then mode, endpoints, lease,
    /// TLS, and scouting off.
    pub fn session_config(&self) -> Result<zenoh::Config, OpenError> {
        let mut config = match &self.config_file {
            Some(path) => zenoh::Config::from_file(path).map_err(|e| OpenError::Zenoh {
                what: format!("reading the Zenoh config file {}", path.display()),
                message: e.to_string(),
            })?,
            None => zenoh::Config::default(),
        };
        let mut entries = vec![
            ("mode", self.mode.json5().to_string()),
            ("listen/endpoints", json_list(&self.listen)),
            ("connect/endpoints", json_list(&self.connect)),
            ("scouting/multicast/enabled", "false".into()),
            ("scouting/gossip/enabled", "false".into()),
            ("transport/link/tx/lease", self.lease_ms.to_string()),
            // A peer that is not up yet is tried again soon and for ever
            // (the run's startup time-out bounds the wait).
            (
                "connect/retry",
                "{period_init_ms: 100, period_max_ms: 500}".into(),
            ),
        ];
        if let Some(tls) = &self.tls {
            let path = |p: &PathBuf| json_string(&p.display().to_string());
            entries.push(("transport/link/tls/root_ca_certificate", path(&tls.root_ca)));
            if let (Some(cert), Some(key)) = (&tls.certificate, &tls.private_key) {
                entries.push(("transport/link/tls/listen_certificate", path(cert)));
                entries.push(("transport/link/tls/listen_private_key", path(key)));
                entries.push(("transport/link/tls/connect_certificate", path(cert)));
                entries.push(("transport/link/tls/connect_private_key", path(key)));
            }
            entries.push(("transport/link/tls/enable_mtls", tls.mutual.to_string()));
        }
        for (key, value) in entries {
            config
                .insert_json5(key, &value)
                .map_err(|e| OpenError::Zenoh {
                    what: format!("setting {key} = {value}"),
                    message: e.to_string(),
                })?;
        }
        Ok(config)
    }
}

/// The environment variables of [`ZenohSettings::to_env`], by field.
const ENV: [&str; 9] = [
    "MANNHIL_ZENOH_MODE",
    "MANNHIL_ZENOH_LISTEN",
    "MANNHIL_ZENOH_CONNECT",
    "MANNHIL_ZENOH_CONFIG",
    "MANNHIL_ZENOH_LEASE_MS",
    "MANNHIL_ZENOH_TLS_ROOT_CA",
    "MANNHIL_ZENOH_TLS_CERTIFICATE",
    "MANNHIL_ZENOH_TLS_PRIVATE_KEY",
    "MANNHIL_ZENOH_TLS_MUTUAL",
];

impl ZenohSettings {
    /// The settings as environment variables (`MANNHIL_ZENOH_*`, endpoint
    /// lists comma-separated), for a plant process `mannhil run` starts.
    pub fn to_env(&self) -> Vec<(String, String)> {
        let mode = match self.mode {
            ZenohMode::Peer => "peer",
            ZenohMode::Client => "client",
        };
        let path = |p: &Option<PathBuf>| p.as_ref().map(|p| p.display().to_string());
        let tls = self.tls.as_ref();
        let values = [
            Some(mode.to_string()),
            Some(self.listen.join(",")),
            Some(self.connect.join(",")),
            path(&self.config_file),
            Some(self.lease_ms.to_string()),
            tls.map(|t| t.root_ca.display().to_string()),
            tls.and_then(|t| path(&t.certificate)),
            tls.and_then(|t| path(&t.private_key)),
            tls.map(|t| t.mutual.to_string()),
        ];
        ENV.iter()
            .zip(values)
            .filter_map(|(k, v)| v.map(|v| (k.to_string(), v)))
            .collect()
    }

    /// The settings [`to_env`](Self::to_env) wrote; an unreadable value is an
    /// error naming the variable.
    pub fn from_env() -> Result<ZenohSettings, String> {
        let var = |i: usize| std::env::var(ENV[i]).ok().filter(|v| !v.is_empty());
        let list =
            |i: usize| var(i).map_or_else(Vec::new, |v| v.split(',').map(str::to_owned).collect());
        let mode = match var(0).as_deref() {
            None | Some("peer") => ZenohMode::Peer,
            Some("client") => ZenohMode::Client,
            Some(other) => return Err(format!("{} = {other:?}: peer or client", ENV[0])),
        };
        let lease_ms = match var(4) {
            None => ZenohSettings::default().lease_ms,
            Some(v) => v
                .parse()
                .map_err(|_| format!("{} = {v:?}: not a whole number of ms", ENV[4]))?,
        };
        let tls = var(5).map(|root_ca| TlsSettings {
            root_ca: root_ca.into(),
            certificate: var(6).map(PathBuf::from),
            private_key: var(7).map(PathBuf::from),
            mutual: var(8).as_deref() == Some("true"),
        });
        Ok(ZenohSettings {
            mode,
            listen: list(1),
            connect: list(2),
            config_file: var(3).map(PathBuf::from),
            lease_ms,
            tls,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_default_session_listens_nowhere_and_scouts_nothing() {
        let config = ZenohSettings::default().session_config().unwrap();
        let text = format!("{config}");
        assert!(text.contains("\"multicast\":{") || text.contains("multicast"));
        let listen = config.get_json("listen/endpoints").unwrap();
        assert!(!listen.contains("tcp"), "listen endpoints: {listen}");
        assert_eq!(
            config.get_json("scouting/multicast/enabled").unwrap(),
            "false"
        );
        assert_eq!(config.get_json("transport/link/tx/lease").unwrap(), "1000");
    }

    #[test]
    fn endpoints_and_tls_reach_the_config() {
        let settings = ZenohSettings {
            listen: vec!["tls/127.0.0.1:7448".into()],
            tls: Some(TlsSettings {
                root_ca: "ca \"x\".pem".into(),
                certificate: Some("c.pem".into()),
                private_key: Some("k.pem".into()),
                mutual: true,
            }),
            ..ZenohSettings::default()
        };
        let config = settings.session_config().unwrap();
        assert!(
            config
                .get_json("listen/endpoints")
                .unwrap()
                .contains("tls/127.0.0.1:7448")
        );
        assert_eq!(
            config.get_json("transport/link/tls/enable_mtls").unwrap(),
            "true"
        );
        assert!(
            config
                .get_json("transport/link/tls/root_ca_certificate")
                .unwrap()
                .contains("ca \\\"x\\\".pem")
        );
    }

    #[test]
    fn a_bad_endpoint_is_named() {
        let settings = ZenohSettings {
            connect: vec!["carrier-pigeon/somewhere".into()],
            ..ZenohSettings::default()
        };
        let e = match super::super::open_session(&settings) {
            Ok(_) => panic!("a session opened on an unknown protocol"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains("carrier-pigeon"), "{e}");
    }
}
