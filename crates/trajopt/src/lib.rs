//! Collision-aware trajectory optimization with MOTT constraints (issue 5,
//! being written).

pub mod report;
pub mod scene;
pub use report::SolveReport;
