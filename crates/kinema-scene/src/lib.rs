//! kinema-scene
