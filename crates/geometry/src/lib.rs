//! Smooth convex bodies, superquadric smoothing of polytopes, exact
//! distances and the MOTT pair query. (Being written: see issue 3.)
