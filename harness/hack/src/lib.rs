//! Intentionally empty: this crate exists for its dependencies' features
//! (see its Cargo.toml), the workspace-hack pattern of cargo-hakari.
