//! ROS 2 message types for folla (filled by the foundation issue).
