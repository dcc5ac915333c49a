//! Collision-aware trajectory optimization. (Being written: see issue 5.)
