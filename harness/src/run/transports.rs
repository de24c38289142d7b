//! Each side's transport, resolved once from `run.transport` and
//! `[run.zenoh]` (the controller's Zenoh session).
//!
//! With Zenoh, a plant `mannhil run` starts itself (the built-in plant or a
//! `plant.cmd`) connects to the endpoints the controller listens on, or, when
//! the controller only connects, listens where it connects. A plant on another
//! host (`mannhil plant-node`) brings its own endpoints.

use crate::config::{ScenarioConfig, TransportKind};
use crate::transport::Transport;
use crate::transport::zenoh::ZenohSettings;

/// Where the controller listens when `[run.zenoh]` names no endpoint: loopback only.
pub const DEFAULT_ZENOH_LISTEN: &str = "tcp/127.0.0.1:7447";

/// The controller's transport.
pub fn controller_transport(config: &ScenarioConfig) -> Transport {
    match config.run.transport {
        TransportKind::Iceoryx2 => Transport::Iceoryx2,
        TransportKind::Zenoh => Transport::Zenoh(controller_zenoh(&config.run.zenoh)),
    }
}

/// The transport of a plant that `mannhil run` starts on this host.
pub fn local_plant_transport(config: &ScenarioConfig) -> Transport {
    match config.run.transport {
        TransportKind::Iceoryx2 => Transport::Iceoryx2,
        TransportKind::Zenoh => {
            Transport::Zenoh(plant_facing(&controller_zenoh(&config.run.zenoh)))
        }
    }
}

/// `[run.zenoh]`, listening on [`DEFAULT_ZENOH_LISTEN`] when it names no endpoint.
fn controller_zenoh(settings: &ZenohSettings) -> ZenohSettings {
    let mut own = settings.clone();
    if own.listen.is_empty() && own.connect.is_empty() {
        own.listen.push(DEFAULT_ZENOH_LISTEN.to_string());
    }
    own
}

/// The other end of `controller`: it connects where the controller listens,
/// else listens where the controller connects.
fn plant_facing(controller: &ZenohSettings) -> ZenohSettings {
    let (listen, connect) = if controller.listen.is_empty() {
        (controller.connect.clone(), Vec::new())
    } else {
        (Vec::new(), controller.listen.clone())
    };
    ZenohSettings {
        listen,
        connect,
        ..controller.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zenoh(listen: &[&str], connect: &[&str]) -> ScenarioConfig {
        let mut config = ScenarioConfig::default();
        config.run.transport = TransportKind::Zenoh;
        config.run.zenoh.listen = listen.iter().map(|s| s.to_string()).collect();
        config.run.zenoh.connect = connect.iter().map(|s| s.to_string()).collect();
        config
    }

    fn endpoints(t: Transport) -> (Vec<String>, Vec<String>) {
        match t {
            Transport::Zenoh(z) => (z.listen, z.connect),
            Transport::Iceoryx2 => panic!("not zenoh"),
        }
    }

    #[test]
    fn the_local_plant_meets_the_controller_where_it_listens_or_connects() {
        let c = zenoh(&[], &[]);
        assert_eq!(
            endpoints(controller_transport(&c)).0,
            [DEFAULT_ZENOH_LISTEN]
        );
        assert_eq!(
            endpoints(local_plant_transport(&c)),
            (vec![], vec![DEFAULT_ZENOH_LISTEN.into()])
        );
        let c = zenoh(&[], &["tcp/10.0.0.1:7447"]);
        assert_eq!(
            endpoints(local_plant_transport(&c)),
            (vec!["tcp/10.0.0.1:7447".into()], vec![])
        );
        assert_eq!(
            controller_transport(&ScenarioConfig::default()),
            Transport::Iceoryx2
        );
    }
}
