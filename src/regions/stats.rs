//! The one-sided binomial test that stops IRIS-ZO, and the matching upper bound for reports.
//!
//! With `M` independent uniform particles in a polytope whose collision fraction is `p`, the
//! number in collision is `X ~ Bin(M, p)`. The test accepts "p ≤ ε" when `X ≤ k*`, with
//! `k* = max{k : P[Bin(M, ε) ≤ k] ≤ δ}`. Since `P[Bin(M, p) ≤ k]` decreases in `p`, a
//! polytope with `p > ε` is accepted with probability at most `δ` (an exact test, no normal
//! approximation). IRIS-ZO runs one test per separating round; round `j` uses
//! `δ_j = 6δ/(π² j²)`, so that all rounds together err with probability at most `δ`.

/// Natural log of `P[Bin(m, p) ≤ k]`, summed in log space (no underflow for large `m`).
fn log_cdf(m: usize, p: f64, k: usize) -> f64 {
    if p <= 0.0 {
        return 0.0;
    }
    if p >= 1.0 {
        return if k >= m { 0.0 } else { f64::NEG_INFINITY };
    }
    let (lp, lq) = (p.ln(), (1.0 - p).ln());
    let mut log_pmf = m as f64 * lq; // k = 0
    let mut acc = log_pmf;
    for i in 0..k.min(m) {
        log_pmf += ((m - i) as f64 / (i + 1) as f64).ln() + lp - lq;
        let (hi, lo) = if acc > log_pmf { (acc, log_pmf) } else { (log_pmf, acc) };
        acc = hi + (lo - hi).exp().ln_1p();
    }
    acc.min(0.0)
}

/// The largest number of colliding particles out of `m` that still proves a collision
/// fraction ≤ `epsilon` at confidence `1 − delta`; `None` when even zero does not (too few
/// particles: `(1 − ε)^m > δ`).
pub fn binomial_threshold(m: usize, epsilon: f64, delta: f64) -> Option<usize> {
    let log_delta = delta.ln();
    if log_cdf(m, epsilon, 0) > log_delta {
        return None;
    }
    // log_cdf grows with k: find the last k with log_cdf ≤ log δ by bisection.
    let (mut lo, mut hi) = (0usize, m);
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        if log_cdf(m, epsilon, mid) <= log_delta {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    Some(lo)
}

/// The number of particles IRIS-ZO draws per round: `⌈2·ln(1/δ) / (ε·τ²)⌉` (the bound of
/// Werner et al. for its unadaptive test with slack `τ ∈ (0, 1)`; with the exact threshold of
/// [`binomial_threshold`] the test is at least as strict and somewhat more permissive in
/// the number of collisions it tolerates).
pub fn particles_for(epsilon: f64, delta: f64, tau: f64) -> usize {
    (2.0 * (1.0 / delta).ln() / (epsilon * tau * tau)).ceil().max(1.0) as usize
}

/// `δ_j` of round `j ≥ 1`: `6δ / (π² j²)`.
pub(crate) fn round_delta(delta: f64, j: usize) -> f64 {
    6.0 * delta / (std::f64::consts::PI.powi(2) * (j as f64).powi(2))
}

/// One-sided upper confidence bound on a fraction after `k` hits in `n` samples: the `p`
/// with `P[Bin(n, p) ≤ k] = alpha` (Clopper-Pearson; e.g. `alpha = 0.05` for 95 %).
pub fn upper_bound(k: usize, n: usize, alpha: f64) -> f64 {
    if n == 0 || k >= n {
        return 1.0;
    }
    let target = alpha.ln();
    let (mut lo, mut hi) = (k as f64 / n as f64, 1.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if log_cdf(n, mid, k) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_is_exact() {
        // Bin(2795, 0.01): mean 27.95; the 3 % quantile is about 18.
        let m = particles_for(0.01, round_delta(0.05, 1), 0.5);
        assert_eq!(m, 2795);
        let k = binomial_threshold(m, 0.01, round_delta(0.05, 1)).unwrap();
        assert!((15..=21).contains(&k), "{k}");
        assert!(log_cdf(m, 0.01, k) <= round_delta(0.05, 1).ln());
        assert!(log_cdf(m, 0.01, k + 1) > round_delta(0.05, 1).ln());
        // Too few particles: (0.99)^100 = 0.37 > 0.05.
        assert_eq!(binomial_threshold(100, 0.01, 0.05), None);
        // Large m does not underflow.
        assert!(binomial_threshold(1_000_000, 0.01, 0.05).unwrap() > 9000);
    }

    #[test]
    fn upper_bound_brackets() {
        // 0 in 10 000: the 95 % bound is ln(20)/10 000 ≈ 3.0e-4.
        let u = upper_bound(0, 10_000, 0.05);
        assert!((u - 2.9955e-4).abs() < 2e-6, "{u}");
        let u = upper_bound(50, 10_000, 0.05);
        assert!(u > 0.005 && u < 0.007, "{u}");
    }
}
