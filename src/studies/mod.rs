//! Studies: sweeps of one or two input values of a model (issue 5 item 1).
//!
//! A study is a grid of points ([`sweep`]); each point is a normal job of the model with the
//! point's values set in its input. The points run warm-started from their neighbours
//! ([`continuation`] decides who starts from whom, [`runner`] submits the jobs as parents
//! finish). [`table`] turns the finished points into rows, a CSV and a plot.
//! No SQL here (that is `crate::store::studies`) and no HTTP (`crate::api::studies`).

pub mod continuation;
pub mod runner;
pub mod sweep;
pub mod table;
