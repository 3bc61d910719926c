//! The SQP solver: `solve(&problem, &start, &settings, &mut on_iteration)`.
//!
//! Modules follow the structure of Clarabel.rs: problem data and scaling ([`data`]), QP
//! construction and solution ([`qp`]), the QP Hessian ([`hessian`]), globalization
//! ([`filter`] by default, [`merit`]), KKT residuals ([`residuals`]), the second-order check at the end
//! ([`second_order`]) and the loop that reads like the algorithm
//! ([`solver`]).

pub mod data;
pub mod filter;
pub mod hessian;
pub mod merit;
pub mod newton;
pub mod qp;
pub mod residuals;
pub mod second_order;
pub mod solver;

pub use solver::{InputError, solve, validate};
