//! kinema-bvh
