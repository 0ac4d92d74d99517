//! vinsect-dynamics
