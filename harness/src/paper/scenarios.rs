//! The paper's scenarios: the committed `configs/` files, embedded at build time
//! so that `mannhil paper` runs exactly what the repository documents.

use super::Role;

/// One embedded scenario config.
#[derive(Debug, Clone, Copy)]
pub struct PaperScenario {
    /// The paper's uncertainty example, 1–4.
    pub example: u32,
    /// Which controller of the comparison it is.
    pub role: Role,
    /// The config file's name in `configs/`.
    pub name: &'static str,
    /// The config file's text.
    pub toml: &'static str,
}

/// Every scenario `mannhil paper` runs, example by example.
pub const SCENARIOS: &[PaperScenario] = &[
    PaperScenario {
        example: 1,
        role: Role::NnI,
        name: "ex1_nn_n4",
        toml: include_str!("../../../configs/ex1_nn_n4.toml"),
    },
    PaperScenario {
        example: 1,
        role: Role::NnII,
        name: "ex1_nn_n5",
        toml: include_str!("../../../configs/ex1_nn_n5.toml"),
    },
    PaperScenario {
        example: 1,
        role: Role::Mann,
        name: "ex1_mann_n4",
        toml: include_str!("../../../configs/ex1_mann_n4.toml"),
    },
    PaperScenario {
        example: 1,
        role: Role::MannNoCw,
        name: "ex1_mann_n4_no_cw",
        toml: include_str!("../../../configs/ex1_mann_n4_no_cw.toml"),
    },
    PaperScenario {
        example: 1,
        role: Role::MannNoWq,
        name: "ex1_mann_n4_no_wq",
        toml: include_str!("../../../configs/ex1_mann_n4_no_wq.toml"),
    },
    PaperScenario {
        example: 1,
        role: Role::MannSigmaPlusMemory,
        name: "ex1_mann_n4_sigma_plus_memory",
        toml: include_str!("../../../configs/ex1_mann_n4_sigma_plus_memory.toml"),
    },
    PaperScenario {
        example: 2,
        role: Role::NnI,
        name: "ex2_nn_n5",
        toml: include_str!("../../../configs/ex2_nn_n5.toml"),
    },
    PaperScenario {
        example: 2,
        role: Role::NnII,
        name: "ex2_nn_n6",
        toml: include_str!("../../../configs/ex2_nn_n6.toml"),
    },
    PaperScenario {
        example: 2,
        role: Role::Mann,
        name: "ex2_mann_n5",
        toml: include_str!("../../../configs/ex2_mann_n5.toml"),
    },
    PaperScenario {
        example: 2,
        role: Role::MannNoCw,
        name: "ex2_mann_n5_no_cw",
        toml: include_str!("../../../configs/ex2_mann_n5_no_cw.toml"),
    },
    PaperScenario {
        example: 2,
        role: Role::MannNoWq,
        name: "ex2_mann_n5_no_wq",
        toml: include_str!("../../../configs/ex2_mann_n5_no_wq.toml"),
    },
    PaperScenario {
        example: 2,
        role: Role::MannSigmaPlusMemory,
        name: "ex2_mann_n5_sigma_plus_memory",
        toml: include_str!("../../../configs/ex2_mann_n5_sigma_plus_memory.toml"),
    },
    PaperScenario {
        example: 3,
        role: Role::NnI,
        name: "ex3_nn_n4",
        toml: include_str!("../../../configs/ex3_nn_n4.toml"),
    },
    PaperScenario {
        example: 3,
        role: Role::NnII,
        name: "ex3_nn_n5",
        toml: include_str!("../../../configs/ex3_nn_n5.toml"),
    },
    PaperScenario {
        example: 3,
        role: Role::Mann,
        name: "ex3_mann_n4",
        toml: include_str!("../../../configs/ex3_mann_n4.toml"),
    },
    PaperScenario {
        example: 3,
        role: Role::MannNoCw,
        name: "ex3_mann_n4_no_cw",
        toml: include_str!("../../../configs/ex3_mann_n4_no_cw.toml"),
    },
    PaperScenario {
        example: 3,
        role: Role::MannNoWq,
        name: "ex3_mann_n4_no_wq",
        toml: include_str!("../../../configs/ex3_mann_n4_no_wq.toml"),
    },
    PaperScenario {
        example: 3,
        role: Role::MannSigmaPlusMemory,
        name: "ex3_mann_n4_sigma_plus_memory",
        toml: include_str!("../../../configs/ex3_mann_n4_sigma_plus_memory.toml"),
    },
    PaperScenario {
        example: 4,
        role: Role::NnI,
        name: "ex4_nn_n4",
        toml: include_str!("../../../configs/ex4_nn_n4.toml"),
    },
    PaperScenario {
        example: 4,
        role: Role::NnII,
        name: "ex4_nn_n5",
        toml: include_str!("../../../configs/ex4_nn_n5.toml"),
    },
    PaperScenario {
        example: 4,
        role: Role::Mann,
        name: "ex4_mann_n4",
        toml: include_str!("../../../configs/ex4_mann_n4.toml"),
    },
    PaperScenario {
        example: 4,
        role: Role::MannNoCw,
        name: "ex4_mann_n4_no_cw",
        toml: include_str!("../../../configs/ex4_mann_n4_no_cw.toml"),
    },
    PaperScenario {
        example: 4,
        role: Role::MannNoWq,
        name: "ex4_mann_n4_no_wq",
        toml: include_str!("../../../configs/ex4_mann_n4_no_wq.toml"),
    },
    PaperScenario {
        example: 4,
        role: Role::MannSigmaPlusMemory,
        name: "ex4_mann_n4_sigma_plus_memory",
        toml: include_str!("../../../configs/ex4_mann_n4_sigma_plus_memory.toml"),
    },
];
