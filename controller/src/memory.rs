//! The MANN's external working memory: Memory Read and Memory Write (paper eq. memop).

/// Replaces `v` by `softmax(v)`, subtracting `max v` before `exp` so that large
/// scores cannot overflow (docs/model.md §2.3).
pub fn softmax_in_place(v: &mut [f64]) {
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut sum = 0.0;
    for x in v.iter_mut() {
        *x = (*x - max).exp();
        sum += *x;
    }
    for x in v.iter_mut() {
        *x /= sum;
    }
}

/// docs/model.md §2.3: `z = softmax(μᵀ a)`, `M_r = μ z`, for the column-major `N × n_s` slice `mu`.
pub(crate) fn read(mu: &[f64], a: &[f64], z: &mut [f64], m_r: &mut [f64]) {
    let nh = a.len();
    for (zi, col) in z.iter_mut().zip(mu.chunks_exact(nh)) {
        *zi = crate::core::dot(col, a);
    }
    softmax_in_place(z);
    m_r.fill(0.0);
    for (zi, col) in z.iter().zip(mu.chunks_exact(nh)) {
        for (mr, mji) in m_r.iter_mut().zip(col) {
            *mr += mji * zi;
        }
    }
}

/// Gains of the Memory Write.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WriteGains {
    /// Period `h` of the forward-Euler step.
    pub(crate) h: f64,
    /// `c_w`.
    pub(crate) c_w: f64,
    /// `w_q`.
    pub(crate) w_q: f64,
}

/// docs/model.md §2.8 Memory Write, forward Euler, for every column `i` of the column-major `mu`:
/// `μ_i ← μ_i + h (−z_i μ_i + c_w z_i a + w_q z_i r)` with `r = Ŵ q_μᵀ` (start-of-tick `Ŵ`).
pub(crate) fn write(mu: &mut [f64], z: &[f64], a: &[f64], r: &[f64], gains: WriteGains) {
    let nh = a.len();
    for (zi, col) in z.iter().zip(mu.chunks_exact_mut(nh)) {
        for ((mji, aj), rj) in col.iter_mut().zip(a).zip(r) {
            *mji += gains.h * (-zi * *mji + gains.c_w * zi * aj + gains.w_q * zi * rj);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn softmax_sums_to_one_and_survives_large_scores() {
        let mut v = [1e3, 1e3 - 1.0, -1e3, 1e308];
        softmax_in_place(&mut v);
        assert!(v.iter().all(|x| x.is_finite()));
        assert_eq!(v[3], 1.0);
        let mut v = [1e3, 1e3, 1e3 - 2.0];
        softmax_in_place(&mut v);
        let e2 = (-2f64).exp();
        assert!((v[0] - 1.0 / (2.0 + e2)).abs() < 1e-15);
        assert!((v.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn single_location_reads_itself() {
        let mu = [0.5, -1.0, 2.0];
        let a = [0.1, 0.2, 0.3];
        let mut z = [0.0];
        let mut m_r = [9.0; 3];
        read(&mu, &a, &mut z, &mut m_r);
        assert_eq!(z, [1.0]);
        assert_eq!(m_r, mu);
    }
}
