//! Open-loop replay of the independent implementation's trajectory (tests/fixtures/README.md).

use std::path::PathBuf;

use controller::{AdaptiveControl, Controller, ControllerParams, Design, Weights};

const TOL: f64 = 1e-9;

/// `tests/fixtures/oracle/<name>` of the repository (provenance in its README).
fn fixture(name: &str) -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/oracle")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "oracle fixture {} is required but could not be read: {e}",
            path.display()
        )
    })
}

#[test]
fn replays_the_oracle_trajectory_to_1e_9() {
    let init = fixture("ex1_mann_N4_init.json");
    let csv = fixture("ex1_mann_N4_12s.csv");
    let weights = Weights::from_json_str(&init, 3, 1, 4, 1).expect("fixture weights");
    let design = Design::b747(1.0, 1.0, 0.001).expect("paper design");
    let params = ControllerParams::default();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let (xs, xrefs) = (
        ["x_0", "x_1", "x_2"].map(col),
        ["xref_0", "xref_1", "xref_2"].map(col),
    );
    let (c_s, c_u, c_uad, c_fhat) = (col("s"), col("u_0"), col("u_ad_0"), col("f_hat_0"));
    let x0: Vec<f64> = {
        let first: Vec<f64> = csv
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        xrefs.iter().map(|&c| first[c]).collect()
    };
    let mut ctrl = Controller::new(&params, design, weights, &x0).expect("controller");
    let mut rows = 0;
    let mut worst = [0.0f64; 4];
    for (k, line) in lines.enumerate() {
        let row: Vec<f64> = line
            .split(',')
            .map(|v| v.parse().expect("number"))
            .collect();
        let x = xs.map(|c| row[c]);
        for (i, &c) in xrefs.iter().enumerate() {
            let d = (ctrl.x_ref()[i] - row[c]).abs();
            worst[0] = worst[0].max(d);
            assert!(
                d <= TOL,
                "row {k}: xref_{i} {} vs oracle {} (diff {d:e})",
                ctrl.x_ref()[i],
                row[c]
            );
        }
        let u = ctrl.step(&x, row[c_s])[0];
        let u_ad = ctrl.u_ad()[0];
        for (slot, (name, got, want)) in [
            ("u_0", u, row[c_u]),
            ("u_ad_0", u_ad, row[c_uad]),
            ("f_hat_0", -u_ad, row[c_fhat]),
        ]
        .into_iter()
        .enumerate()
        {
            let d = (got - want).abs();
            worst[slot + 1] = worst[slot + 1].max(d);
            assert!(
                d <= TOL,
                "row {k}: {name} {got} vs oracle {want} (diff {d:e})"
            );
        }
        rows += 1;
    }
    assert_eq!(
        rows, 12_000,
        "the fixture should hold 12 s at 1 ms (t = 0 … 11.999)"
    );
    eprintln!(
        "max |diff| over {rows} rows: xref {:e}, u {:e}, u_ad {:e}, f_hat {:e}",
        worst[0], worst[1], worst[2], worst[3]
    );
}
