//! Random streams and shared sampling building blocks (tabulated angular
//! distributions used by both phase functions and LED patterns).

pub mod alias;
pub mod angular;
pub mod rng;

pub use alias::AliasTable;
pub use angular::AngularTable;
pub use rng::Rng;
