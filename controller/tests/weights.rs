//! Seeded initialisation (numpy-exact) and the docs/model.md §2 JSON form.

use std::path::PathBuf;

use controller::{Weights, WeightsError};

fn fixture_init() -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/oracle/ex1_mann_N4_init.json");
    std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "oracle fixture {} is required but could not be read: {e}",
            path.display()
        )
    })
}

#[test]
fn seed_zero_equals_the_oracle_init_bit_for_bit() {
    let from_json = Weights::from_json_str(&fixture_init(), 3, 1, 4, 1).unwrap();
    let seeded = Weights::seeded(3, 1, 4, 1, 0);
    let bits = |w: &Weights| -> Vec<u64> {
        [
            w.v.as_slice(),
            w.b_v.as_slice(),
            w.w.as_slice(),
            w.b_w.as_slice(),
            w.mu.as_slice(),
        ]
        .concat()
        .iter()
        .map(|v| v.to_bits())
        .collect()
    };
    assert_eq!(bits(&seeded), bits(&from_json));
    assert_eq!(seeded.v[(0, 0)], 0.6369616873214543);
    assert_eq!(seeded.v[(0, 1)], 0.2697867137638703, "V is drawn row-major");
}

/// `rng = numpy.random.default_rng(seed); V = rng.random((n, N)); b_v = rng.random(N);
/// mu = rng.random((N, n_s))` with numpy 2.4.6: `V[0,0], V[-1,-1], b_v[-1], mu[0,-1], mu[-1,-1]`.
/// `(seed, (n, N, n_s), numpy values)`.
type NumpyCase = (u64, (usize, usize, usize), [f64; 5]);

#[test]
fn matches_numpy_for_other_seeds_and_shapes() {
    let cases: [NumpyCase; 5] = [
        (
            1,
            (2, 3, 2),
            [
                0.5118216247002567,
                0.42332644897257565,
                0.5495936876730595,
                0.7535131086748066,
                0.303194829291645,
            ],
        ),
        (
            42,
            (3, 5, 4),
            [
                0.7739560485559633,
                0.44341419882733113,
                0.6316643991220648,
                0.8931211213221977,
                0.6698139946825103,
            ],
        ),
        (
            4294967301,
            (1, 2, 3),
            [
                0.7742041803738812,
                0.47072268318809307,
                0.8165376458429717,
                0.21022114520689128,
                0.9925888313531304,
            ],
        ),
        (
            u64::MAX,
            (4, 2, 1),
            [
                0.6800266789616931,
                0.18268758618247305,
                0.511563071306515,
                0.6923282798556555,
                0.2675308613624995,
            ],
        ),
        (
            123456789,
            (3, 64, 16),
            [
                0.02771273928251694,
                0.5383321601480928,
                0.22841058619815502,
                0.97943146801982,
                0.43943337444676167,
            ],
        ),
    ];
    for (seed, (n, nh, ns), want) in cases {
        let w = Weights::seeded(n, 2, nh, ns, seed);
        let got = [
            w.v[(0, 0)],
            w.v[(n - 1, nh - 1)],
            w.b_v[nh - 1],
            w.mu[(0, ns - 1)],
            w.mu[(nh - 1, ns - 1)],
        ];
        assert_eq!(got, want, "seed {seed}");
        assert!(w.w.iter().chain(w.b_w.iter()).all(|v| *v == 0.0));
        assert_eq!((w.w.shape(), w.b_w.len()), ((nh, 2), 2));
    }
}

#[test]
fn seeding_is_deterministic_and_seed_dependent() {
    assert_eq!(
        Weights::seeded(3, 1, 16, 4, 7),
        Weights::seeded(3, 1, 16, 4, 7)
    );
    assert_ne!(
        Weights::seeded(3, 1, 16, 4, 7),
        Weights::seeded(3, 1, 16, 4, 8)
    );
    let w = Weights::seeded(5, 2, 32, 8, 99);
    assert!(
        w.v.iter()
            .chain(w.b_v.iter())
            .chain(w.mu.iter())
            .all(|v| (0.0..1.0).contains(v))
    );
}

#[test]
fn json_round_trip_is_exact() {
    let mut w = Weights::seeded(3, 2, 5, 3, 11);
    w.w[(4, 1)] = -1.0 / 3.0;
    w.b_w[1] = 1e-300;
    let text = w.to_json_string();
    assert_eq!(Weights::from_json_str(&text, 3, 2, 5, 3).unwrap(), w);
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        value["V"].as_array().unwrap().len(),
        3,
        "V is a list of n rows"
    );
    assert_eq!(value["V"][0].as_array().unwrap().len(), 5);
    assert_eq!(
        value["W"].as_array().unwrap().len(),
        5,
        "W is a list of N rows"
    );
    assert_eq!(value["W"][4][1].as_f64(), Some(-1.0 / 3.0));
    assert_eq!(value["mu"][0].as_array().unwrap().len(), 3);
}

fn reject(text: &str) -> String {
    match Weights::from_json_str(text, 2, 1, 2, 1) {
        Ok(w) => panic!("accepted {w:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn json_rejections_name_the_key_and_shapes() {
    let ok = r#"{"V": [[1, 2], [3, 4]], "b_v": [0, 0], "W": [[0], [0]], "b_w": [0], "mu": [[0.5], [0.5]]}"#;
    assert!(Weights::from_json_str(ok, 2, 1, 2, 1).is_ok());
    let msg = reject(
        r#"{"V": [[1, 2]], "b_v": [0, 0], "W": [[0], [0]], "b_w": [0], "mu": [[0.5], [0.5]]}"#,
    );
    assert_eq!(
        msg,
        "weights key `V`: expected 2×2 (list of 2 rows of 2), got 1 rows"
    );
    let msg = reject(
        r#"{"V": [[1, 2], [3]], "b_v": [0, 0], "W": [[0], [0]], "b_w": [0], "mu": [[0.5], [0.5]]}"#,
    );
    assert!(
        msg.contains("`V`") && msg.contains("row 1 with 1 entries"),
        "{msg}"
    );
    let msg = reject(
        r#"{"V": [[1, 2], [3, 4]], "b_v": [0], "W": [[0], [0]], "b_w": [0], "mu": [[0.5], [0.5]]}"#,
    );
    assert_eq!(
        msg,
        "weights key `b_v`: expected a list of 2, got a list of 1"
    );
    let msg = reject(
        r#"{"V": [[1, 2], [3, 4]], "b_v": [0, 0], "W": [[0, 1], [0, 1]], "b_w": [0], "mu": [[0.5], [0.5]]}"#,
    );
    assert!(msg.contains("`W`"), "{msg}");
    let msg = reject(
        r#"{"V": [[1, 2], [3, 4]], "b_v": [0, 0], "W": [[0], [0]], "b_w": [0], "mu": [[0.5, 1], [0.5, 1]]}"#,
    );
    assert!(msg.contains("`mu`") && msg.contains("2×1"), "{msg}");
    let msg = reject(r#"{"V": [[1, 2], [3, 4]], "b_v": [0, 0], "W": [[0], [0]], "b_w": [0]}"#);
    assert!(msg.contains("missing field `mu`"), "{msg}");
    let msg = reject(
        r#"{"V": [[1, 2], [3, 4]], "b_v": [0, 0], "W": [[0], [0]], "b_w": [0], "mu": [[0.5], [0.5]], "x": 1}"#,
    );
    assert!(msg.contains("unknown field `x`"), "{msg}");
    let msg = reject(
        r#"{"V": [[1, 2], [3, null]], "b_v": [0, 0], "W": [[0], [0]], "b_w": [0], "mu": [[0.5], [0.5]]}"#,
    );
    assert!(msg.contains("weights JSON"), "{msg}");
    let msg = reject(
        r#"{"V": [[1, 2], [3, 1e999]], "b_v": [0, 0], "W": [[0], [0]], "b_w": [0], "mu": [[0.5], [0.5]]}"#,
    );
    assert!(msg.contains("weights JSON"), "{msg}");
    assert!(reject("not json").contains("weights JSON"));
}

#[test]
fn non_finite_weights_are_named() {
    let mut w = Weights::seeded(2, 1, 2, 1, 0);
    w.mu[(1, 0)] = f64::INFINITY;
    let err = w.check(2, 1, 2, 1).unwrap_err();
    assert!(matches!(
        err,
        WeightsError::NonFinite {
            key: "mu",
            row: 1,
            col: 0,
            ..
        }
    ));
    assert_eq!(
        err.to_string(),
        "weights key `mu`[1][0] = inf is not finite"
    );
    let text = w.to_json_string();
    assert!(
        text.contains("null"),
        "a non-finite value is written as null: {text}"
    );
    assert!(Weights::from_json_str(&text, 2, 1, 2, 1).is_err());
}
