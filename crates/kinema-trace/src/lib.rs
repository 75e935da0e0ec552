//! kinema-trace
