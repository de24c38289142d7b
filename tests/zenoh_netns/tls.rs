//! TLS on the Zenoh link, with certificates this test makes (a CA, the plant
//! node's server certificate for host A's address, the controller's client
//! certificate): mutual TLS carries a run, and a controller without a client
//! certificate is refused.

use std::path::Path;

use mannhil_e2e::netns::{TwoHosts, two_hosts_or_skip};
use mannhil_e2e::{read_json, text, wait_bounded};
use rcgen::{
    BasicConstraints, CertificateParams, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair,
    KeyUsagePurpose,
};
use serial_test::file_serial;

use super::{LIMIT, common, on_a, plant_node_on, start_controller_to};

/// Writes `name.pem` and `name.key` for a certificate of `names` signed by
/// `issuer`, for `purpose`.
fn leaf(
    dir: &Path,
    name: &str,
    names: &[String],
    purpose: ExtendedKeyUsagePurpose,
    issuer: &Issuer<'_, KeyPair>,
) {
    let mut params = CertificateParams::new(names.to_vec()).unwrap();
    params.extended_key_usages.push(purpose);
    params.use_authority_key_identifier_extension = true;
    let key = KeyPair::generate().unwrap();
    let cert = params.signed_by(&key, issuer).unwrap();
    std::fs::write(dir.join(format!("{name}.pem")), cert.pem()).unwrap();
    std::fs::write(dir.join(format!("{name}.key")), key.serialize_pem()).unwrap();
}

/// A CA (`ca.pem`), the node's certificate for A's address (`node.*`) and
/// the controller's (`controller.*`).
fn certificates(dir: &Path, hosts: &TwoHosts) {
    let mut ca = CertificateParams::new(Vec::new()).unwrap();
    ca.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    ca.key_usages = vec![
        KeyUsagePurpose::KeyCertSign,
        KeyUsagePurpose::DigitalSignature,
    ];
    let ca_key = KeyPair::generate().unwrap();
    let ca_cert = ca.self_signed(&ca_key).unwrap();
    std::fs::write(dir.join("ca.pem"), ca_cert.pem()).unwrap();
    let issuer = Issuer::new(ca, ca_key);
    let node = vec![hosts.addr_a.clone()];
    leaf(
        dir,
        "node",
        &node,
        ExtendedKeyUsagePurpose::ServerAuth,
        &issuer,
    );
    let controller = vec!["controller.mannhil.test".to_string()];
    leaf(
        dir,
        "controller",
        &controller,
        ExtendedKeyUsagePurpose::ClientAuth,
        &issuer,
    );
}

/// The `--set`s of one side's TLS: the CA, and `own` certificate if any.
fn tls_sets(dir: &Path, own: Option<&str>) -> Vec<String> {
    let path = |f: &str| dir.join(f).display().to_string();
    let mut sets = common("lockstep", 1.0);
    sets.push("run.startup_timeout_s=5".into());
    sets.push(format!("run.zenoh.tls.root_ca={}", path("ca.pem")));
    sets.push("run.zenoh.tls.mutual=true".into());
    if let Some(own) = own {
        sets.push(format!(
            "run.zenoh.tls.certificate={}",
            path(&format!("{own}.pem"))
        ));
        sets.push(format!(
            "run.zenoh.tls.private_key={}",
            path(&format!("{own}.key"))
        ));
    }
    sets
}

#[test]
#[file_serial(rt)]
fn mutual_tls_carries_a_run_and_refuses_a_controller_without_a_certificate() {
    let Some(hosts) = two_hosts_or_skip(6) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    certificates(dir.path(), &hosts);
    let endpoint = on_a(&hosts, "tls");
    let node_sets = tls_sets(dir.path(), Some("node"));

    let out_ok = dir.path().join("ok");
    let node = plant_node_on(
        &hosts,
        &node_sets,
        "5eed07",
        &dir.path().join("a1"),
        &endpoint,
    );
    let controller_sets = tls_sets(dir.path(), Some("controller"));
    let out = wait_bounded(
        start_controller_to(&hosts, &controller_sets, "5eed07", &out_ok, &endpoint),
        LIMIT,
    );
    let node = wait_bounded(node, LIMIT);
    assert!(
        out.status.success(),
        "controller over mTLS: {:?}",
        text(&out)
    );
    assert!(
        node.status.success(),
        "plant-node over mTLS: {:?}",
        text(&node)
    );
    let report = read_json(&out_ok.join("report.json"));
    assert_eq!(
        (report["complete"].clone(), report["steps"].clone()),
        (true.into(), 1000.into())
    );

    let out_refused = dir.path().join("refused");
    let node = plant_node_on(
        &hosts,
        &node_sets,
        "5eed08",
        &dir.path().join("a2"),
        &endpoint,
    );
    let bare = tls_sets(dir.path(), None);
    let out = wait_bounded(
        start_controller_to(&hosts, &bare, "5eed08", &out_refused, &endpoint),
        LIMIT,
    );
    let node = wait_bounded(node, LIMIT);
    let (stdout, stderr) = text(&out);
    eprintln!("a controller without a certificate: {}", stderr.trim());
    assert!(
        !out.status.success(),
        "refused controller: {stdout}\n{stderr}"
    );
    assert!(
        !node.status.success(),
        "the node never had a controller: {:?}",
        text(&node)
    );
    assert!(
        stderr.contains("plant") && (stderr.contains("time") || stderr.contains("waited")),
        "the controller says it never reached the plant: {stderr}"
    );
}
