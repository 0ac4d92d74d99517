//! vinsect-plot
