//! A tabulated Mie phase matrix over wavelength nodes: per node, S11 as an
//! exactly sampled piecewise-linear p(θ) (AngularTable) and the normalized
//! elements S12/S11, S33/S11, S34/S11 on the same θ grid. Between nodes the
//! phase function is the linear mix of its neighbours, and sampling picks the
//! lower or upper node with the mixing weight, so evaluation and sampling
//! describe the same density.

use crate::sampling::{AngularTable, Rng};

#[derive(Clone, Debug)]
pub struct MieNode {
    pub lambda_nm: f64,
    pub p: AngularTable,
    /// S12/S11, S33/S11, S34/S11 at each θ node.
    pub ratios: Vec<[f64; 3]>,
    /// Asymmetry parameter from the Mie series (exact, not from the table).
    pub g: f64,
}

#[derive(Clone, Debug)]
pub struct MieTable {
    pub theta: Vec<f64>,
    pub nodes: Vec<MieNode>,
}

impl MieTable {
    /// (lower node, weight of the upper node) at λ; clamped at the ends.
    #[inline]
    fn locate(&self, lambda_nm: f64) -> (usize, f64) {
        let n = self.nodes.len();
        if n == 1 || lambda_nm <= self.nodes[0].lambda_nm {
            return (0, 0.0);
        }
        if lambda_nm >= self.nodes[n - 1].lambda_nm {
            return (n - 1, 0.0);
        }
        let i = self
            .nodes
            .partition_point(|nd| nd.lambda_nm <= lambda_nm)
            .clamp(1, n - 1)
            - 1;
        let (a, b) = (self.nodes[i].lambda_nm, self.nodes[i + 1].lambda_nm);
        (i, (lambda_nm - a) / (b - a))
    }

    pub fn eval(&self, lambda_nm: f64, cos_theta: f64) -> f64 {
        let (i, f) = self.locate(lambda_nm);
        let p0 = self.nodes[i].p.eval(cos_theta);
        if f == 0.0 {
            p0
        } else {
            (1.0 - f) * p0 + f * self.nodes[i + 1].p.eval(cos_theta)
        }
    }

    pub fn g(&self, lambda_nm: f64) -> f64 {
        let (i, f) = self.locate(lambda_nm);
        if f == 0.0 {
            self.nodes[i].g
        } else {
            (1.0 - f) * self.nodes[i].g + f * self.nodes[i + 1].g
        }
    }

    /// A node's ratios at cosθ, linear in θ between grid angles.
    fn node_ratios(&self, node: &MieNode, cos_theta: f64) -> [f64; 3] {
        let th = cos_theta.clamp(-1.0, 1.0).acos();
        let n = self.theta.len();
        let j = self.theta.partition_point(|&x| x <= th).clamp(1, n - 1);
        let w = ((th - self.theta[j - 1]) / (self.theta[j] - self.theta[j - 1])).clamp(0.0, 1.0);
        let (a, b) = (node.ratios[j - 1], node.ratios[j]);
        std::array::from_fn(|k| a[k] + (b[k] - a[k]) * w)
    }

    /// Ratios at cosθ of the mixed phase matrix between the two nodes
    /// ((1 − f) M_i + f M_{i+1}, whose S11 is `eval`): each element mixed with
    /// its node's S11 as weight, divided by the mixed S11.
    pub fn ratios(&self, lambda_nm: f64, cos_theta: f64) -> [f64; 3] {
        let (i, f) = self.locate(lambda_nm);
        let a = self.node_ratios(&self.nodes[i], cos_theta);
        if f == 0.0 {
            return a;
        }
        let b = self.node_ratios(&self.nodes[i + 1], cos_theta);
        let pa = (1.0 - f) * self.nodes[i].p.eval(cos_theta);
        let pb = f * self.nodes[i + 1].p.eval(cos_theta);
        let s = pa + pb;
        if s > 0.0 {
            std::array::from_fn(|k| (pa * a[k] + pb * b[k]) / s)
        } else {
            a
        }
    }

    /// cosθ and the ratios at it, from the node picked for this event.
    pub fn sample_polarized(&self, lambda_nm: f64, rng: &mut Rng) -> (f64, [f64; 3]) {
        let (i, f) = self.locate(lambda_nm);
        let node = &self.nodes[if f > 0.0 && rng.uniform() < f {
            i + 1
        } else {
            i
        }];
        let c = node.p.sample_cos(rng);
        (c, self.node_ratios(node, c))
    }

    #[inline]
    pub fn sample_cos(&self, lambda_nm: f64, rng: &mut Rng) -> f64 {
        let (i, f) = self.locate(lambda_nm);
        let k = if f > 0.0 && rng.uniform() < f {
            i + 1
        } else {
            i
        };
        self.nodes[k].p.sample_cos(rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(lambda_nm: f64, p: f64, r: f64) -> MieNode {
        let theta = vec![0.0, std::f64::consts::PI];
        MieNode {
            lambda_nm,
            p: AngularTable::new(theta, vec![p, p]).unwrap(),
            ratios: vec![[r, 1.0, 0.0]; 2],
            g: 0.0,
        }
    }

    /// Between two nodes the ratios are those of the mixed matrix, not the
    /// nearest node's: S12/S11 = ((1 − f) p_a r_a + f p_b r_b)/((1 − f) p_a + f p_b).
    #[test]
    fn ratios_between_nodes_are_those_of_the_mixed_matrix() {
        let t = MieTable {
            theta: vec![0.0, std::f64::consts::PI],
            nodes: vec![node(500.0, 1.0, -0.2), node(600.0, 1.0, -0.6)],
        };
        // p is normalised per node, so both nodes have the same S11 here.
        let r = t.ratios(520.0, 0.3)[0];
        assert!((r - (0.8 * -0.2 + 0.2 * -0.6)).abs() < 1e-12, "{r}");
        assert!((t.ratios(500.0, 0.3)[0] + 0.2).abs() < 1e-12);
        assert!((t.ratios(600.0, 0.3)[0] + 0.6).abs() < 1e-12);
    }
}
