//! kinema-anim
