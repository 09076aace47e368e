//! Polarization: Stokes vectors with an explicit reference frame and the
//! Mueller matrices of each interaction.
//!
//! Conventions (Bohren & Huffman 1983, "BH", §2.11 and eq. 2.84), written
//! once here:
//! - A ray travelling along d carries (I, Q, U, V) referred to a unit vector
//!   `par` ⊥ d (BH's e∥) and `perp = par × d` (BH's e⊥), so that
//!   e⊥ × e∥ = d as in BH. Q > 0: linear polarization along `par`;
//!   U > 0: along (par + perp)/√2; V as BH eq. 2.84 with time dependence e^{−iωt}.
//! - Rotating the frame so that the new par' = cos φ par + sin φ perp gives
//!   Q' = Q cos 2φ + U sin 2φ, U' = −Q sin 2φ + U cos 2φ, V' = V (BH eq. 2.87).
//! - An interaction in a plane (incidence or scattering) uses e⊥ normal to the
//!   plane and e∥ = d × e⊥ in it, before and after; its Mueller matrix is
//!   [[M11, M12, 0, 0], [M12, M11, 0, 0], [0, 0, M33, M34], [0, 0, −M34, M33]]
//!   built from the amplitude pair (A∥, A⊥) as M11 = (|A∥|²+|A⊥|²)/2,
//!   M12 = (|A∥|²−|A⊥|²)/2, M33 = Re(A∥A⊥*), M34 = Im(A∥A⊥*) (BH eq. 3.16 with
//!   S2 = A∥, S1 = A⊥; Fresnel: A∥ = r_p, A⊥ = r_s in Hecht's sign convention).
//! - The tracer keeps I = 1 and the ray's flux in its weight: an interaction
//!   that splits light (reflect/refract) picks a branch with probability equal
//!   to that branch's share of I, so weights never change.

pub mod mueller;
pub mod row;
pub mod stokes;

pub use mueller::PlaneMueller;
pub use row::ObserverRow;
pub use stokes::Stokes;
