//! vinsect-scenario
