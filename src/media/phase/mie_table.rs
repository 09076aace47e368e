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

    /// Ratios at cosθ, from the node nearest in wavelength.
    pub fn ratios(&self, lambda_nm: f64, cos_theta: f64) -> [f64; 3] {
        let (i, f) = self.locate(lambda_nm);
        self.node_ratios(&self.nodes[if f > 0.5 { i + 1 } else { i }], cos_theta)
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
