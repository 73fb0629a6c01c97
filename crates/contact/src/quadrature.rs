//! Gauss–Legendre quadrature rules, computed once at model construction and
//! shared by the terramechanics models (the wheel's contact arc, the track's
//! contact patch).
//!
//! Nodes are the roots of the Legendre polynomial `P_N` on [−1, 1], found by
//! Newton's method from the Tricomi initial guess
//! `x_k ≈ cos(π(k − 1/4)/(N + 1/2))`; weights `w_k = 2/((1 − x_k²)·P_N'(x_k)²)`
//! (Abramowitz & Stegun 25.4.29). `P_N` is evaluated by Bonnet's recurrence
//! `(m+1)P_{m+1} = (2m+1)x P_m − m P_{m−1}`.

/// An N-point Gauss–Legendre rule on [−1, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct GaussLegendre {
    /// Nodes, ascending.
    pub nodes: Vec<f64>,
    /// Weights (sum to 2).
    pub weights: Vec<f64>,
}

impl GaussLegendre {
    /// The rule of order `n` (an order of 0 is taken as 1).
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        let nf = n as f64;
        for k in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (nf + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (p, d) = legendre(n, x);
                dp = d;
                let dx = p / d;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, d) = legendre(n, x);
            if d.is_finite() {
                dp = d;
            }
            let w = 2.0 / ((1.0 - x * x) * dp * dp);
            nodes[k] = -x;
            weights[k] = w;
            nodes[n - 1 - k] = x;
            weights[n - 1 - k] = w;
        }
        if n % 2 == 1 {
            nodes[n / 2] = 0.0;
        }
        GaussLegendre { nodes, weights }
    }
}

/// `(P_n(x), P_n'(x))`.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let mut p0 = 1.0;
    let mut p1 = x;
    if n == 0 {
        return (1.0, 0.0);
    }
    for m in 1..n {
        let mf = m as f64;
        let p2 = ((2.0 * mf + 1.0) * x * p1 - mf * p0) / (mf + 1.0);
        p0 = p1;
        p1 = p2;
    }
    let d = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn n_point_rule_integrates_polynomials_of_degree_2n_minus_1_exactly() {
        for n in [1usize, 2, 3, 8, 17, 64] {
            let q = GaussLegendre::new(n);
            assert_relative_eq!(q.weights.iter().sum::<f64>(), 2.0, max_relative = 1e-13);
            let deg = 2 * n - 1;
            // ∫_{-1}^{1} x^deg' dx for the even degree just below: 2/(deg'+1)
            let even = deg - 1;
            let got: f64 = q
                .nodes
                .iter()
                .zip(&q.weights)
                .map(|(x, w)| w * x.powi(even as i32))
                .sum();
            assert_relative_eq!(got, 2.0 / (even as f64 + 1.0), max_relative = 1e-12);
            // odd degree: zero by symmetry
            let odd: f64 = q
                .nodes
                .iter()
                .zip(&q.weights)
                .map(|(x, w)| w * x.powi(deg as i32))
                .sum();
            assert!(odd.abs() < 1e-13, "n = {n}: {odd}");
        }
    }

    #[test]
    fn rule_integrates_cosine_to_its_closed_form() {
        let q = GaussLegendre::new(10);
        let got: f64 = q
            .nodes
            .iter()
            .zip(&q.weights)
            .map(|(x, w)| w * x.cos())
            .sum();
        assert_relative_eq!(got, 2.0 * 1.0_f64.sin(), max_relative = 1e-14);
    }
}
