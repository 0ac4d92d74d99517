//! vinsect-lqr
