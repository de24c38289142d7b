//! Consistency checks of a design and of controller parameters before a controller is built.

use nalgebra::DMatrix;

use crate::design::Design;
use crate::error::ControllerError;
use crate::params::ControllerParams;

/// Fails unless the design's matrices agree with each other and `h` is usable.
pub(crate) fn check_design(design: &Design) -> Result<(), ControllerError> {
    let n = design.n();
    let m = design.m();
    let parts: [(&'static str, &DMatrix<f64>, (usize, usize)); 4] = [
        ("design.k", &design.k, (m, n)),
        ("design.a_ref", &design.a_ref, (n, n)),
        ("design.pb", &design.pb, (n, m)),
        ("design.phi", &design.phi, (n, n)),
    ];
    for (what, mat, (rows, cols)) in parts {
        if mat.shape() != (rows, cols) {
            return Err(ControllerError::Dimension {
                what,
                expected: format!("{rows}×{cols}"),
                got: format!("{}×{}", mat.nrows(), mat.ncols()),
            });
        }
    }
    if design.gamma.len() != n {
        return Err(ControllerError::Dimension {
            what: "design.gamma",
            expected: format!("length {n}"),
            got: format!("length {}", design.gamma.len()),
        });
    }
    if !(design.h.is_finite() && design.h > 0.0) {
        return Err(ControllerError::InvalidGain {
            name: "h",
            value: design.h,
        });
    }
    Ok(())
}

/// Fails on a zero hidden layer, a non-finite or negative gain, or an empty clamp range.
pub(crate) fn check_params(params: &ControllerParams) -> Result<(), ControllerError> {
    if params.n_hidden == 0 {
        return Err(ControllerError::InvalidCount {
            name: "n_hidden",
            value: 0,
        });
    }
    let gains = [
        ("c_w", params.c_w),
        ("w_q", params.w_q),
        ("gamma_w", params.gamma_w),
        ("gamma_v", params.gamma_v),
        ("kappa", params.kappa),
        ("k_z", params.k_z),
        ("z_m", params.z_m),
    ];
    for (name, value) in gains {
        if !(value.is_finite() && value >= 0.0) {
            return Err(ControllerError::InvalidGain { name, value });
        }
    }
    let lo = params.u_min.unwrap_or(f64::NEG_INFINITY);
    let hi = params.u_max.unwrap_or(f64::INFINITY);
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return Err(ControllerError::InvalidClamp {
            u_min: lo,
            u_max: hi,
        });
    }
    Ok(())
}
