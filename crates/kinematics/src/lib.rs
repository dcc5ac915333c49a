//! URDF kinematic trees and forward kinematics. (Being written: see issue 4.)
