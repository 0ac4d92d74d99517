//! End-to-end tests across crates: the paper's flights, their snapshots and their
//! physical and control properties, and the hover linearisation.

mod common;
mod flights;
mod hover;
