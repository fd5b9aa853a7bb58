//! ROS 2 plumbing for folla nodes (filled by the foundation issue).
