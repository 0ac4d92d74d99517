//! vinsect-kinematics
