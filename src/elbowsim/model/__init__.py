"""The planar elbow model: anthropometrics, kinematics, joint moment, geometry, muscles."""
