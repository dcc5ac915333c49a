//! The mathematical program (being written).
