//! vinsect-bem
